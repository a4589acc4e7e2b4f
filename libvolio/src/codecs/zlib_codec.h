// zlib/gzip streams through zlib itself, with a bounded output.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace volio::zlib_codec {

enum class Wrapper { zlib, gzip, automatic };  // automatic = zlib or gzip by header

// Inflates `in` into `out`, which must be filled exactly; extra output or a
// short stream is an error. Returns the reason on failure.
std::optional<std::string> inflate_exact(std::span<const std::byte> in, std::span<std::byte> out,
                                         Wrapper w = Wrapper::automatic);

std::vector<std::byte> deflate(std::span<const std::byte> in, int level = 6,
                               Wrapper w = Wrapper::zlib);

// One deflate stream reused for many inputs (many small strips): zlib's state,
// a few hundred KiB, is made once instead of once per input. Not shared
// between threads; one per thread.
class Deflater {
public:
    explicit Deflater(int level = 6, Wrapper w = Wrapper::zlib);
    ~Deflater();
    Deflater(const Deflater&) = delete;
    Deflater& operator=(const Deflater&) = delete;
    // The most bytes one input of n bytes can take.
    std::size_t bound(std::size_t n) const;
    // `in` as one whole stream into `out` (bound(in.size()) bytes are always
    // enough); the stream's size, or nullopt when it does not fit.
    std::optional<std::size_t> deflate(std::span<const std::byte> in, std::span<std::byte> out);

private:
    struct State;
    std::unique_ptr<State> s_;
};

}  // namespace volio::zlib_codec
