// Samples stored in fewer bits than the type volio holds them in: 1-7 and
// 9-15-bit integers (to uint8 / uint16) and 16-bit half floats (to float32).
// Packed integers are one bit stream, most significant bit first, as TIFF
// stores them (libtiff has already undone FillOrder 2); halves are in the
// machine's byte order (libtiff swaps 16-bit samples).
#pragma once

#include <cstddef>
#include <cstdint>

namespace volio::packed {

// `n` samples of `bits` bits (1..15, not 8) from `src` into `dst`: one byte
// each for bits <= 8, two (native order) above.
void unpack_bits(const std::byte* src, std::size_t n, unsigned bits, std::byte* dst);

// `n` IEEE 754 half floats into floats (NaN payloads, infinities, subnormals kept).
void halves_to_floats(const std::byte* src, std::size_t n, std::byte* dst);
float half_to_float(std::uint16_t h);

}  // namespace volio::packed
