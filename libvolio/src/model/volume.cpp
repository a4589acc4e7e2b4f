#include "volio/volume.h"

namespace volio {

namespace {
Channel default_channel(SampleType t) {
    auto [lo, hi] = natural_range(t);
    return Channel{"", Range{lo, hi}, Range{0.0, 1.0}};
}
}  // namespace

void Spec::set_channels(std::uint32_t n) {
    channels.resize(n, default_channel(type));
}

void Spec::reset_ranges() {
    for (auto& c : channels) {
        auto d = default_channel(type);
        c.range = d.range;
        c.mapped = d.mapped;
    }
}

// new T[] without "()" leaves the bytes uninitialised: the reader's first
// write is the first touch of each page, which matters on big volumes.
FrameBuffer::FrameBuffer(std::size_t bytes)
    : data_(bytes ? new std::byte[bytes] : nullptr), size_(bytes) {}

Volume Volume::allocate(Spec spec) {
    Volume v;
    v.frames.reserve(spec.frames);
    for (std::uint64_t f = 0; f < spec.frames; ++f) v.frames.emplace_back(spec.bytes_per_frame());
    v.spec = std::move(spec);
    return v;
}

}  // namespace volio
