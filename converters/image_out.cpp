#include "image_out.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <span>
#include <vector>

#include "io/atomic_file.h"
#include "io/plugin.h"
#include "oiio_plugin.h"
#include "options.h"
#include "png_write.h"

namespace volio::cli {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

using EncodeFn = decltype(&volio_oiio_encode);
using FreeFn = decltype(&volio_oiio_free);

// Every image is encoded in memory and its bytes go through AtomicFile as
// every output of volio does: an unnamed file where the file system allows,
// fsync, the name given atomically (through a symbolic link: its target
// replaced, the link kept), --no-clobber race-free, nothing left behind by a
// failure or a signal. The destination is made first, so that --no-clobber
// and an unwritable folder fail before the encoding.
Status write_png_bytes(const std::string& path, const Rgb8& img, bool no_clobber, Durability durability) {
    auto file = AtomicFile::create(path, no_clobber);
    if (!file) return file.take_error();
    if (durability == Durability::cache) (*file)->skip_sync();
    auto bytes = encode_png(img.width, img.height, 3, img.rgb, path);
    if (!bytes) return bytes.take_error();
    VOLIO_TRY((*file)->write(std::span<const std::byte>(*bytes)));
    return (*file)->commit();
}

// TIFF and EXR: OpenImageIO encodes them (its IOProxy writer), loaded only for
// them. Given a path, OIIO would create and truncate files of its own, which no
// signal handler knows of.
Status write_with_oiio(const std::string& path, const char* format, int width, int height, int channels,
                       bool is_float, const void* pixels, bool no_clobber) {
    auto file = AtomicFile::create(path, no_clobber);
    if (!file) return file.take_error();
    std::string why;
    const auto encode = reinterpret_cast<EncodeFn>(plugin::oiio_symbol("volio_oiio_encode", why));
    const auto release = encode ? reinterpret_cast<FreeFn>(plugin::oiio_symbol("volio_oiio_free", why)) : nullptr;
    if (!encode || !release) return make_error(Errc::unsupported, "", std::nullopt, why);
    unsigned char* bytes = nullptr;
    std::size_t len = 0;
    char err[512] = "";
    if (encode(format, width, height, channels, is_float ? VOLIO_OIIO_F32 : VOLIO_OIIO_U8, pixels, &bytes, &len,
               err, sizeof err) != 0)
        return make_error(Errc::output_failed, path, std::nullopt, err);
    Status wrote = (*file)->write(std::span(reinterpret_cast<const std::byte*>(bytes), len));
    release(bytes);
    VOLIO_TRY(wrote);
    return (*file)->commit();
}

// The writer OIIO is to use for a float image: "tif" or "exr".
const char* float_format(const std::string& path) { return lower_extension(path) == ".exr" ? "exr" : "tif"; }

}  // namespace

Rgb8 to_rgb8(const render::Image& img) {
    Rgb8 o;
    o.width = img.width;
    o.height = img.height;
    const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
    o.rgb.resize(n * 3);
    for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
            const float v = img.rgba[i * 4 + c];
            const float x = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
            o.rgb[i * 3 + c] = static_cast<std::uint8_t>(std::lround(x * 255.0f));
        }
    return o;
}

Result<bool> is_png_path(const std::string& path) {
    const std::string ext = lower_extension(path);
    if (ext == ".png") return true;
    if (ext == ".tif" || ext == ".tiff" || ext == ".exr") return false;
    return make_error(Errc::usage, "", std::nullopt,
                      cat("-o ", printable(path), ": the image type is chosen by the extension: .png (8-bit "
                          "RGB), .tif or .exr (float32 RGBA)"));
}

Status write_png(const Rgb8& img, const std::string& path, bool no_clobber, Durability durability) {
    return write_png_bytes(path, img, no_clobber, durability);
}

Status write_float(const render::Image& img, const std::string& path, bool no_clobber) {
    return write_with_oiio(path, float_format(path), img.width, img.height, 4, true, img.rgba.data(), no_clobber);
}

Status write_image(const render::Image& img, const std::string& path, bool no_clobber) {
    auto png = is_png_path(path);
    if (!png) return png.take_error();
    return *png ? write_png(to_rgb8(img), path, no_clobber) : write_float(img, path, no_clobber);
}

}  // namespace volio::cli
