// Virvo's run-length code (XVF frames and icons). Symbols are `symbol_size`
// bytes (one voxel); control byte X < 128: X+1 literal symbols follow;
// X >= 128: one symbol follows, repeated X-126 times. No format knowledge here.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace volio::rle {

// Encodes `in` (a multiple of symbol_size bytes) into `out`; returns the
// encoded size, or nullopt when it would not fit in `out` (store raw then).
std::optional<std::size_t> encode_into(std::span<const std::byte> in, std::size_t symbol_size,
                                       std::span<std::byte> out);

// The same into a new vector; nullopt when larger than `max_out` bytes.
std::optional<std::vector<std::byte>> encode(std::span<const std::byte> in, std::size_t symbol_size,
                                             std::size_t max_out);

// Decodes into `out`, which must be filled exactly. Never reads past `in` nor
// writes past `out`. On failure returns the reason and sets `bad_offset` to the
// input offset of the offending control byte.
std::optional<std::string> decode(std::span<const std::byte> in, std::size_t symbol_size,
                                  std::span<std::byte> out, std::size_t& bad_offset);

}  // namespace volio::rle
