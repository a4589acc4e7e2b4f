// Image files the rendering commands write: 8-bit RGB PNG (the premultiplied
// image over black, rounded; libpng, png_write.h) and float32 RGBA TIFF or
// OpenEXR (the premultiplied image as rendered, row 0 at the top; OpenImageIO,
// loaded only for them). Encoded in memory, then written as every volio output
// (io/atomic_file.h): atomically, nothing left behind when interrupted.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "volio/error.h"
#include "volio/render.h"

namespace volio::cli {

// An 8-bit RGB picture (thumbnails, contact sheets).
struct Rgb8 {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;  // width * height * 3, row 0 at the top
};

// round(255 * clamp(c, 0, 1)) of each colour component (the image is over black).
Rgb8 to_rgb8(const render::Image& img);

// True for .png; false for .tif, .tiff, .exr (float); unsupported otherwise.
Result<bool> is_png_path(const std::string& path);

// How durable an image must be: `cache` images (thumbnails, which a file
// manager or gallery makes again when missing) skip the fsync (AtomicFile::
// skip_sync: still all or nothing, but not kept through a power cut).
enum class Durability { kept, cache };
Status write_png(const Rgb8& img, const std::string& path, bool no_clobber = false,
                 Durability durability = Durability::kept);
Status write_float(const render::Image& img, const std::string& path, bool no_clobber = false);
// By the extension: PNG, or float32 RGBA TIFF/EXR.
Status write_image(const render::Image& img, const std::string& path, bool no_clobber = false);

}  // namespace volio::cli
