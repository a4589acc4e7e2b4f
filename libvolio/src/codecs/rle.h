// Virvo's run-length code (XVF frames and icons). Symbols are `symbol_size`
// bytes (one voxel); control byte X < 128: X+1 literal symbols follow;
// X >= 128: one symbol follows, repeated X-126 times. No format knowledge here.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace volio::rle {

// Encodes `in` (a multiple of symbol_size bytes) into `out`; returns the
// encoded size, or nullopt when it would not fit in `out` (store raw then).
std::optional<std::size_t> encode_into(std::span<const std::byte> in, std::size_t symbol_size,
                                       std::span<std::byte> out);

// A code made of parts (see encode_parts): the pieces, in order, are one stream.
struct PartedCode {
    std::vector<std::unique_ptr<std::byte[]>> buffers;
    std::vector<std::size_t> sizes;
    std::size_t total = 0;
    std::span<const std::byte> piece(std::size_t i) const { return {buffers[i].get(), sizes[i]}; }
};

// For big inputs: cut into parts of at least 4 MiB encoded at once on several
// cores. The cuts depend only on the input size, not on the machine, and the
// concatenation of the parts' codes is one valid stream (a run that spans a cut
// becomes two packets). nullopt when the parts together exceed `max_out` bytes
// or the input is smaller than two parts (use encode_into then).
std::optional<PartedCode> encode_parts(std::span<const std::byte> in, std::size_t symbol_size,
                                       std::size_t max_out);

// The same into a new vector; nullopt when larger than `max_out` bytes.
std::optional<std::vector<std::byte>> encode(std::span<const std::byte> in, std::size_t symbol_size,
                                             std::size_t max_out);

// Decodes into `out`, which must be filled exactly. Never reads past `in` nor
// writes past `out`. On failure returns the reason and sets `bad_offset` to the
// input offset of the offending control byte.
std::optional<std::string> decode(std::span<const std::byte> in, std::size_t symbol_size,
                                  std::span<std::byte> out, std::size_t& bad_offset);

}  // namespace volio::rle
