// Perspective shear-warp, the per-frame work: composite the visible slices of
// one classified stack front to back into the intermediate image (each slice
// scaled and shifted by its own SliceMap, resampled with persp_resample's
// weights, opacity corrected for each ray's own segment length), then warp the
// intermediate image onto the output image through the projective warp matrix
// (shearwarp_common.h's warp, which both shear-warps share).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "persp_geometry.h"
#include "shearwarp_common.h"
#include "volio/render.h"

namespace volio::render::persp {

// One principal axis' classified slices in permuted order (shearwarp_common.h's
// ClassifiedStack): premultiplied RGBA, 16 bits per component (65535 = 1),
// voxel (a, b) of slice c at ((c * nb + b) * na + a) * 4.
struct StackView {
    const std::uint16_t* rgba = nullptr;
    int na = 0, nb = 0, nc = 0;
    // Per slice row r = c * nb + b, its runs of non-transparent voxels:
    // [begin, end) pairs runs[run_start[r]] .. runs[run_start[r + 1]). Null:
    // every row is treated as full.
    const std::uint32_t* run_start = nullptr;
    const std::uint32_t* runs = nullptr;
    // The segment length (mm) the stored opacities stand for.
    double alpha_length = 1.0;
};

struct CompositeSettings {
    double near_depth = 0.0;     // index units along the principal axis
    float ert_threshold = 2.0f;  // early ray termination; above 1: off
};

// Composites into `out` (reset to g.width x g.height; row v = slope q0 + v * pitch),
// all cores over bands of intermediate rows, each band through every slice.
void composite_slices(const StackView& stack, const Factorization& f, const SliceRange& slices,
                      const IntermediateGrid& g, const CompositeSettings& s, Intermediate& out,
                      ThreadPool& pool);

// The warp for shearwarp_common.h's warp(): output pixel -> intermediate pixel.
std::array<double, 9> warp_coefficients(const Mat3& warp);

}  // namespace volio::render::persp
