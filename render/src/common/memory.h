// Memory for the renderer's large buffers: huge pages and faulting in at once.
#pragma once

#include <cstddef>
#include <vector>

#include "volio/render.h"

namespace volio::render {

// Large buffers that are written once right after allocation (the classified
// stack): on Linux backed by transparent huge pages where the system allows
// it, since first-touch page faults were a large part of the first image on
// the virtual machines measured (bench/RESULTS.md).
struct HugeFree {
    void operator()(void* p) const;
};
void* allocate_huge(std::size_t bytes);  // never null (throws std::bad_alloc)
// Faults in the pages of [p, p + bytes) for writing in one system call where
// Linux offers it (MADV_POPULATE_WRITE, 5.14+; elsewhere nothing): one fault
// per 4 KiB page cost ~10 us on the virtual machines measured, 2.7 ms for a
// 256^2 float image against 1.2 ms populated.
void prefault(void* p, std::size_t bytes);
// `v` holding n elements of no meaning (new memory faulted in at once).
void resize_prefaulted(std::vector<float>& v, std::size_t n);
// A width x height image, every pixel transparent black, in the memory of
// `pixels` (a caller's buffer reused from frame to frame).
Image transparent_image(int width, int height, std::vector<float> pixels);

}  // namespace volio::render
