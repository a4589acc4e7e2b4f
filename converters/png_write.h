// 8-bit PNG encoding through libpng, for the images of thumb, render and
// sheets. libpng loads in well under a millisecond; OpenImageIO, which wrote
// PNG before, loaded ~260 shared libraries for it (issue 21).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "volio/error.h"

namespace volio::cli {

// Encodes `pixels` (width * height * channels bytes, row 0 at the top; 3
// channels: RGB, 4: RGBA not premultiplied) as a PNG file's bytes. `name` is
// for messages.
Result<std::vector<std::byte>> encode_png(int width, int height, int channels,
                                          std::span<const std::uint8_t> pixels, const std::string& name);

}  // namespace volio::cli
