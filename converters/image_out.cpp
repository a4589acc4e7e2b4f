#include "image_out.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <system_error>
#include <vector>
#include <unistd.h>

#include "io/plugin.h"
#include "oiio_plugin.h"
#include "options.h"

namespace volio::cli {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

using WriteFn = decltype(&volio_oiio_write);

// The OpenImageIO plugin's writer, loaded on first use (libvolio/src/io/plugin.h).
// (A null function and the reason otherwise; Result<> of a function pointer trips -Wshadow.)
WriteFn oiio_writer(std::string& why) {
    return reinterpret_cast<WriteFn>(plugin::oiio_symbol("volio_oiio_write", why));
}

// OIIO picks the file type by extension, so the temporary keeps it.
Status write_with_oiio(const std::string& path, int width, int height, int channels, bool is_float,
                       const void* pixels, bool no_clobber) {
    std::error_code ec;
    if (no_clobber && fs::exists(path, ec))
        return make_error(Errc::output_exists, path, std::nullopt, "exists (--no-clobber)");
    std::string why;
    const WriteFn write = oiio_writer(why);
    if (!write) return make_error(Errc::unsupported, "", std::nullopt, why);
    const fs::path dest(path);
    const fs::path tmp = dest.parent_path() /
                         cat(".", dest.stem().string(), ".tmp", std::to_string(::getpid()),
                             dest.extension().string());
    char err[512] = "";
    if (write(tmp.c_str(), width, height, channels, is_float ? VOLIO_OIIO_F32 : VOLIO_OIIO_U8, pixels, err,
              sizeof err) != 0) {
        fs::remove(tmp, ec);
        return make_error(Errc::output_failed, path, std::nullopt, err);
    }
    fs::rename(tmp, dest, ec);
    if (ec) {
        fs::remove(tmp, ec);
        return make_error(Errc::output_failed, path, std::nullopt, cat("cannot rename the temporary file: ", ec.message()));
    }
    return {};
}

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

Status write_png(const Rgb8& img, const std::string& path, bool no_clobber) {
    return write_with_oiio(path, img.width, img.height, 3, false, img.rgb.data(), no_clobber);
}

Status write_float(const render::Image& img, const std::string& path, bool no_clobber) {
    return write_with_oiio(path, img.width, img.height, 4, true, img.rgba.data(), no_clobber);
}

Status write_image(const render::Image& img, const std::string& path, bool no_clobber) {
    auto png = is_png_path(path);
    if (!png) return png.take_error();
    return *png ? write_png(to_rgb8(img), path, no_clobber) : write_float(img, path, no_clobber);
}

}  // namespace volio::cli
