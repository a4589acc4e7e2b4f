#include "png_write.h"

#include <png.h>

#include <cstring>

namespace volio::cli {

Result<std::vector<std::byte>> encode_png(int width, int height, int channels,
                                          std::span<const std::uint8_t> pixels, const std::string& name) {
    if (width <= 0 || height <= 0 || (channels != 3 && channels != 4) ||
        pixels.size() != static_cast<std::size_t>(width) * height * channels)
        return make_error(Errc::internal, name, std::nullopt, "encode_png: bad image");
    // libpng's simplified API: no setjmp, errors in image.message. It marks the
    // image sRGB (an sRGB chunk), which the renderer's 8-bit output is taken as.
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    image.width = static_cast<png_uint_32>(width);
    image.height = static_cast<png_uint_32>(height);
    image.format = channels == 4 ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
    // An upper bound of the file's size, so that it is encoded once.
    png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(image);
    std::vector<std::byte> bytes(size);
    if (!png_image_write_to_memory(&image, bytes.data(), &size, 0, pixels.data(), 0, nullptr)) {
        const std::string why = image.message;
        png_image_free(&image);
        return make_error(Errc::output_failed, name, std::nullopt, "cannot encode the PNG: " + why);
    }
    bytes.resize(size);
    return bytes;
}

}  // namespace volio::cli
