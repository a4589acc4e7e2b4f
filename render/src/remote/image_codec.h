// The intermediate image on the wire (spec/remote.md §2 "Encodings"): none,
// run-length, or the window of non-empty pixels run-length encoded; the
// encoder picks the smallest per frame. The decoder checks every count and
// the window against the image before it writes. Internal header.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "remote/protocol.h"

namespace volio::render::remote {

struct EncodedImage {
    Encoding encoding = Encoding::none;
    std::vector<std::byte> bytes;
};

// `rgba`: w x h pixels of 4 floats.
std::vector<std::byte> encode_image(std::span<const float> rgba, int w, int h, Encoding e);
EncodedImage encode_smallest(std::span<const float> rgba, int w, int h);
// Into `out` (resized to w * h * 4): corrupt on any inconsistency;
// limit_exceeded for more than `max_pixels` pixels (checked before allocating).
Status decode_image(Encoding e, std::span<const std::byte> bytes, int w, int h, std::size_t max_pixels,
                    std::vector<float>& out);

}  // namespace volio::render::remote
