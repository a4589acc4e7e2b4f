// Perspective shear-warp, the per-frame work: composite the visible slices of
// one classified stack front to back into the intermediate image (each slice
// scaled and shifted by its own SliceMap, resampled with persp_resample's
// weights, opacity corrected for each ray's own segment length), then warp the
// intermediate image onto the output image through the projective warp matrix
// (common/warp.h's warp, which both shear-warps share).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <optional>
#include <vector>

#include "persp_geometry.h"
#include "persp_resample.h"
#include "shearwarp_common.h"
#include "volio/render.h"

namespace volio::render::persp {

// One principal axis' classified slices in permuted order (shearwarp_common.h's
// ClassifiedStack): premultiplied RGBA, 16 bits per component (65535 = 1),
// voxel (a, b) of slice c at ((c * nb + b) * na + a) * 4.
struct StackView {
    const std::uint16_t* rgba = nullptr;
    // Or, indexed (8-bit data): one byte per voxel at (c * nb + b) * na + a,
    // its RGBA in the same 16-bit units at palette[4 * byte].
    const std::uint8_t* index = nullptr;
    const float* palette = nullptr;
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
    std::optional<ClipIndex> clip;  // the clip plane, when there is one
    RowSection rows;                // the intermediate rows composited (the rest stay zero)
};

// The clip plane along one intermediate row: per pixel the depths it keeps.
// (The opaque cut face is drawn per output pixel after the warp: draw_cut_face.)
struct RowClip {
    std::vector<double> lo, hi;
    void compute(const ClipIndex& clip, const IntermediateGrid& g, int v);
};

// Composites into `out` (reset to g.width x g.height; row v = slope q0 + v * pitch),
// all cores over bands of intermediate rows, each band through every slice.
void composite_slices(const StackView& stack, const Factorization& f, const SliceRange& slices,
                      const IntermediateGrid& g, const CompositeSettings& s, Intermediate& out,
                      ThreadPool& pool);

// One principal axis' scalars in permuted order (shearwarp_common.h's
// ScalarStack): t in [0, 1] per voxel at (c * nb + b) * na + a.
struct ScalarView {
    const float* t = nullptr;
    int na = 0, nb = 0, nc = 0;
    double d0 = 1.0;  // the transfer function's unit length (mm)
    // Per slice row c * nb + b its smallest and largest t (MIP skips rows that
    // cannot raise a maximum, pre-integration rows the table cannot see); null:
    // unknown.
    const float* row_min = nullptr;
    const float* row_max = nullptr;
};

// Pre-integrated perspective shear-warp: slabs between consecutive drawn
// slices along each intermediate ray, the back slice's scalars kept per pixel
// (the buffer slice), each slab looked up in `table` (bilinear or nearest) for
// the ray's own slab length; the stretch from the near plane to the front
// slice counts as a slab of constant scalar.
void composite_preintegrated(const ScalarView& stack, const PreintTable& table, bool bilinear,
                             const Factorization& f, const SliceRange& slices,
                             const IntermediateGrid& g, const CompositeSettings& s,
                             Intermediate& out, ThreadPool& pool);

// Maximum-intensity projection: per intermediate ray the largest resampled
// scalar over the drawn slices within the clip plane's kept depths and the
// trilinear scalars at both ends of the ray's drawn part (the eye's own with
// the eye inside), classified once through `lut` as
// premultiplied (c * alpha, alpha). Pixels with no sample stay transparent.
void composite_mip(const ScalarView& stack, const TfTable& lut, const Factorization& f,
                   const SliceRange& slices, const IntermediateGrid& g, const CompositeSettings& s,
                   Intermediate& out, ThreadPool& pool);

// The scalar field the reference samples: t per voxel, x fastest, in the
// volume's own (unpermuted) order, and the data colour of colour volumes.
struct FieldView {
    const float* t = nullptr;
    const float* rgb = nullptr;  // 3 per voxel; null: colour from the transfer function
    std::array<int, 3> n{};
};

// The clip plane's opaque cut face, per output pixel as the reference draws it:
// where the pixel's ray crosses from the removed side into the kept side inside
// the drawn box (beyond the near plane) and the transfer function's opacity at
// the crossing's trilinear scalar is > 0, the pixel becomes the colour there
// with opacity 1. Per output pixel, not through the intermediate image: the
// face's edge is a discontinuity the warp's interpolation would blur.
void draw_cut_face(const FieldView& field, const TfTable& lut, const Factorization& f,
                   const ClipIndex& clip, const Mat3& pixel_to_slope, double near_depth, Image& img,
                   ThreadPool& pool);

// Per drawn slice (in drawing order): the resampling weights along a and b
// and the segment it stands for (index units along c).
struct SliceWeights {
    std::vector<Taps> a, b;
    std::vector<float> segment;
    std::vector<DepthRange> cell;  // the segment's depths (for the clip plane)
};
SliceWeights slice_weights(const Factorization& f, const SliceRange& slices,
                           const IntermediateGrid& g, int na, int nb, double near_depth);

// Trilinear sample of `channels` interleaved values per voxel of a permuted
// stack at index coordinates (a, b, c); false when the point is outside it.
// The same with voxel(i) the channels of voxel i = (c * nb + b) * na + a.
template <class Voxel>
bool stack_sample_of(int na, int nb, int nc, int channels, const Vec3& at, float* out, Voxel&& voxel) {
    const int n[3] = {na, nb, nc};
    int i0[3];
    float fr[3];
    for (int x = 0; x < 3; ++x) {
        if (!(at[x] >= 0 && at[x] <= n[x] - 1)) return false;
        i0[x] = std::min(static_cast<int>(at[x]), std::max(n[x] - 2, 0));
        fr[x] = n[x] > 1 ? static_cast<float>(at[x] - i0[x]) : 0.0f;
    }
    for (int ch = 0; ch < channels; ++ch) out[ch] = 0;
    for (int corner = 0; corner < 8; ++corner) {
        float w = 1;
        std::size_t idx[3];
        for (int x = 0; x < 3; ++x) {
            const int up = (corner >> x) & 1;
            w *= up ? fr[x] : 1 - fr[x];
            idx[x] = static_cast<std::size_t>(std::min(i0[x] + up, n[x] - 1));
        }
        if (w == 0) continue;
        const auto* v = voxel((idx[2] * nb + idx[1]) * na + idx[0]);
        for (int ch = 0; ch < channels; ++ch) out[ch] += w * static_cast<float>(v[ch]);
    }
    return true;
}
template <class T>
bool stack_sample(const T* data, int na, int nb, int nc, int channels, const Vec3& at, float* out) {
    return stack_sample_of(na, nb, nc, channels, at, out, [&](std::size_t i) { return data + i * channels; });
}

// Is index point `at` (permuted) inside the drawn box?
inline bool in_box(const Factorization& f, const Vec3& at) {
    for (int x = 0; x < 3; ++x)
        if (!(at[x] >= f.lo[x] && at[x] <= f.hi[x])) return false;
    return true;
}

// The warp for common/warp.h's warp(): output pixel -> intermediate pixel.
std::array<double, 9> warp_coefficients(const Mat3& warp);

}  // namespace volio::render::persp
