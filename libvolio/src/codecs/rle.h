// Virvo's run-length code (XVF frames and icons). Symbols are `symbol_size`
// bytes (one voxel); control byte X < 128: X+1 literal symbols follow;
// X >= 128: one symbol follows, repeated X-126 times. No format knowledge here.
#pragma once

#include <cstddef>
#include <functional>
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

// For big inputs: the code in parts, encoded on all cores and handed to `emit`
// part by part, in order, on the calling thread, while later parts are still
// being encoded; only a few parts' code is held at a time. Parts are
// kPartBytes of input (rounded down to whole symbols), so the cuts depend only
// on the sizes; the parts' codes in order are one stream of `in` (a run across
// a cut becomes two packets). Returns the total code size; nullopt when the
// code grows past `max_out` bytes (store raw then) or when `emit` returns
// false, after which nothing more is emitted. With `prepare`, each part is
// first passed through it into a part-sized scratch of the encoding thread
// (prepare(part, scratch): same size) and the scratch is encoded: a byte
// order or sign conversion costs a few parts of memory, not a copy of `in`.
constexpr std::size_t kPartBytes = std::size_t{1} << 20;
using PreparePart = std::function<void(std::span<const std::byte>, std::byte*)>;
std::optional<std::size_t> encode_parts(std::span<const std::byte> in, std::size_t symbol_size,
                                        std::size_t max_out,
                                        const std::function<bool(std::span<const std::byte>)>& emit,
                                        const PreparePart& prepare = {});

// Byte for byte the code encode() gives for all of `in` (no cut splits a run
// or a literal), handed to `emit` a part of about `part_bytes` of input at a
// time, on the calling thread: one part's code is held, not the whole code.
// Each part's last packets, whose choice could depend on bytes past the cut,
// are encoded again at the start of the next part. Returns the code size;
// nullopt when it grows past `max_out` or `emit` returns false.
std::optional<std::size_t> encode_streamed(std::span<const std::byte> in, std::size_t symbol_size,
                                           std::size_t max_out,
                                           const std::function<bool(std::span<const std::byte>)>& emit,
                                           std::size_t part_bytes = kPartBytes);

// The same into a new vector; nullopt when larger than `max_out` bytes.
std::optional<std::vector<std::byte>> encode(std::span<const std::byte> in, std::size_t symbol_size,
                                             std::size_t max_out);

// Decodes into `out`, which must be filled exactly. Never reads past `in` nor
// writes past `out`. On failure returns the reason and sets `bad_offset` to the
// input offset of the offending control byte.
std::optional<std::string> decode(std::span<const std::byte> in, std::size_t symbol_size,
                                  std::span<std::byte> out, std::size_t& bad_offset);

// One stream fed in pieces (a file read a chunk at a time, so that the code of a
// frame never has to be in memory whole). feed() decodes the whole packets at
// the start of `in` and says how many bytes it used: the caller passes the rest
// again, followed by more input. `last` marks the end of the stream, where the
// output must be full. Errors as for decode(); offsets are from the start of
// the stream.
class Decoder {
public:
    Decoder(std::size_t symbol_size, std::span<std::byte> out) : symbol_size_(symbol_size), out_(out) {}
    std::optional<std::string> feed(std::span<const std::byte> in, bool last, std::size_t& used,
                                    std::size_t& bad_offset);
    // Longest packet: what a caller must be able to hold between two pieces.
    std::size_t max_packet() const { return 1 + 128 * symbol_size_; }

private:
    std::size_t symbol_size_;
    std::span<std::byte> out_;
    std::size_t in_pos_ = 0, out_pos_ = 0;
};

}  // namespace volio::rle
