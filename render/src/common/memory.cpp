#include "memory.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace volio::render {

void HugeFree::operator()(void* p) const { std::free(p); }

void* allocate_huge(std::size_t bytes) {
    constexpr std::size_t huge = std::size_t{2} << 20;
    void* p = nullptr;
#if defined(__linux__)
    if (bytes >= huge) {
        const std::size_t rounded = (bytes + huge - 1) / huge * huge;
        p = std::aligned_alloc(huge, rounded);
        if (p) madvise(p, rounded, MADV_HUGEPAGE);  // a hint: ignored where THP is off
    }
#endif
    if (!p) p = std::malloc(bytes ? bytes : 1);
    if (!p) throw std::bad_alloc();
    prefault(p, bytes);
    return p;
}

void prefault(void* p, std::size_t bytes) {
#if defined(__linux__)
    constexpr std::size_t page = 4096, worth = std::size_t{64} << 10;  // below 16 pages: not worth a call
#if !defined(MADV_POPULATE_WRITE)
    constexpr int MADV_POPULATE_WRITE = 23;  // older headers; an older kernel answers EINVAL
#endif
    if (bytes < worth) return;
    const auto begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) / page * page;
    const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) / page * page;
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#else
    (void)p;
    (void)bytes;
#endif
}

void resize_prefaulted(std::vector<float>& v, std::size_t n) {
    if (v.capacity() < n) {
        std::vector<float>().swap(v);  // nothing to keep: no copy into the new memory
        v.reserve(n);
        prefault(v.data(), n * sizeof(float));
    }
    v.resize(n);
}

Image transparent_image(int width, int height, std::vector<float> pixels) {
    Image img;
    img.width = width;
    img.height = height;
    img.rgba = std::move(pixels);
    resize_prefaulted(img.rgba, static_cast<std::size_t>(width) * height * 4);
    std::fill(img.rgba.begin(), img.rgba.end(), 0.0f);
    return img;
}

}  // namespace volio::render
