// Bytes of a Source from an offset on, handed out in chunks (the whole rest at
// once, up to kMaxStep, when the source is already in memory): the input side of
// the streaming decoders (codecs/inflate_stream.h, Nrrd's ascii and hex).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "volio/source.h"

namespace volio::codecs {

class SourceChunks {
public:
    static constexpr std::size_t kChunk = std::size_t{1} << 20;
    static constexpr std::size_t kMaxStep = std::size_t{1} << 30;  // zlib and bzip2 count in unsigned int

    SourceChunks(const Source& src, std::uint64_t pos) : src_(src), pos_(pos) {}
    // The next chunk at the current position (empty at the end); the caller
    // says how much it used with consume().
    Result<std::span<const std::byte>> chunk() {
        if (!pending_.empty()) return pending_;
        if (pos_ >= src_.size()) return std::span<const std::byte>{};
        auto mem = src_.memory();
        if (!mem.empty()) {
            pending_ = mem.subspan(static_cast<std::size_t>(pos_));
            if (pending_.size() > kMaxStep) pending_ = pending_.first(kMaxStep);
            return pending_;
        }
        buf_.resize(kChunk);
        auto n = src_.read_some(pos_, buf_);
        if (!n) return n.take_error();
        pending_ = std::span<const std::byte>(buf_.data(), *n);
        return pending_;
    }
    // Forget the chunk; the next one is read fresh at the same position.
    void reset() { pending_ = {}; }
    void consume(std::size_t n) {
        pos_ += n;
        pending_ = pending_.subspan(n);
    }
    std::uint64_t pos() const { return pos_; }
    const Source& src() const { return src_; }

private:
    const Source& src_;
    std::uint64_t pos_;
    std::vector<std::byte> buf_;
    std::span<const std::byte> pending_;
};

}  // namespace volio::codecs
