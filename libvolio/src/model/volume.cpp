#include <sys/mman.h>

#include <cstdint>
#include <new>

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

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kMapAbove = std::size_t{4} << 20;
}  // namespace

void FrameBuffer::Release::operator()(std::byte* p) const {
    if (mapped) ::munmap(p, mapped);
    else delete[] p;
}

// Uninitialised on purpose: the reader's first write is the first touch of
// each page. Big buffers: an anonymous mapping aligned to 2 MiB and marked for
// transparent huge pages, so one fault maps 2 MiB instead of 4 KiB.
FrameBuffer::FrameBuffer(std::size_t bytes) : size_(bytes) {
    if (bytes == 0) return;
    if (bytes >= kMapAbove) {
        std::size_t len = (bytes + kHugePage - 1) / kHugePage * kHugePage;
        void* raw = ::mmap(nullptr, len + kHugePage, PROT_READ | PROT_WRITE,
                           MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (raw == MAP_FAILED) throw std::bad_alloc();
        auto base = reinterpret_cast<std::uintptr_t>(raw);
        std::uintptr_t aligned = (base + kHugePage - 1) / kHugePage * kHugePage;
        // Give back the slack before and after the aligned block.
        if (aligned > base) ::munmap(raw, aligned - base);
        std::size_t tail = (base + len + kHugePage) - (aligned + len);
        if (tail) ::munmap(reinterpret_cast<void*>(aligned + len), tail);
        ::madvise(reinterpret_cast<void*>(aligned), len, MADV_HUGEPAGE);
        data_ = std::unique_ptr<std::byte, Release>(reinterpret_cast<std::byte*>(aligned), Release{len});
        return;
    }
    data_ = std::unique_ptr<std::byte, Release>(new std::byte[bytes], Release{0});
}

Volume Volume::allocate(Spec spec) {
    Volume v;
    v.frames.reserve(spec.frames);
    for (std::uint64_t f = 0; f < spec.frames; ++f) v.frames.emplace_back(spec.bytes_per_frame());
    v.spec = std::move(spec);
    return v;
}

}  // namespace volio
