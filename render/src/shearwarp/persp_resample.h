// Resampling one slice onto the perspective intermediate image. A slice's
// voxels map to intermediate pixels by a uniform scale (spec/render.md,
// "Perspective"), separable in the slice's two axes, so each axis gets its own
// list of weights per intermediate pixel, computed once per slice:
//   growing slices (a pixel is at most one voxel wide): bilinear, the tent
//   reconstruction sampled at the pixel centre;
//   shrinking slices (a pixel spans several voxels): the footprint average,
//   the tent reconstruction averaged over the pixel's footprint, so that
//   distant slices do not alias.
// The footprint width ramps from 0 at scale 1 to the full pixel at scale 2, so
// the weights change continuously as the eye moves.
#pragma once

#include <cstddef>
#include <vector>

namespace volio::render::persp {

// Width (voxels) of the box averaged for one pixel at `scale` voxels per pixel.
double footprint_width(double scale);

// Weights along one axis for the pixels [first, last] that touch the slice.
struct Taps {
    int first = 0, last = -1;  // pixel range; empty when last < first
    int stride = 0;            // entries per pixel in `weight`
    std::vector<int> start;    // per pixel: the first voxel it reads
    std::vector<int> count;    // per pixel: how many voxels (0: none)
    std::vector<float> weight; // per pixel: `stride` weights, the first `count` used
    bool empty() const { return last < first; }
    // Pixel u's taps: `count` weights for the voxels from `start` (none outside [first, last]).
    struct Pixel {
        int start = 0, count = 0;
        const float* weight = nullptr;
    };
    Pixel pixel(int u) const {
        if (u < first || u > last) return {};
        const std::size_t p = static_cast<std::size_t>(u - first);
        return {start[p], count[p], weight.data() + p * static_cast<std::size_t>(stride)};
    }
    // Pixel u's weighted sum of row[start ..]; `coverage` receives its weights' sum.
    float sum(int u, const float* row, float& coverage) const {
        const Pixel px = pixel(u);
        const float* v = row + px.start;
        float value = 0;
        coverage = 0;
        for (int t = 0; t < px.count; ++t) {
            value += px.weight[t] * v[t];
            coverage += px.weight[t];
        }
        return value;
    }
};

// Pixel u samples voxel coordinate x = offset + scale * u of an axis of
// `voxels` samples; the drawn domain is [lo, hi] within [0, voxels - 1]
// (default: all of it), nothing outside; pixels are 0 .. pixels - 1. Reuses
// `out`'s storage.
void build_taps(double offset, double scale, int voxels, int pixels, Taps& out, double lo = 0,
                double hi = -1);

// One resampled row: out[m] = sum over t < rows of w[t] * row(t)[m] for the
// columns m in [lo, hi], where row(t) = first + t * stride (the first two taps
// written in one pass, the rest added). Returns the sum of the weights.
inline float blend_rows(const float* first, std::size_t stride, const float* w, int rows, int lo, int hi,
                        float* out) {
    const float* s0 = first;
    float coverage = w[0];
    if (rows >= 2) {
        const float* s1 = first + stride;
        const float w0 = w[0], w1 = w[1];
        for (int m = lo; m <= hi; ++m) out[m] = w0 * s0[m] + w1 * s1[m];
        coverage += w1;
    } else {
        for (int m = lo; m <= hi; ++m) out[m] = w[0] * s0[m];
    }
    for (int t = 2; t < rows; ++t) {
        const float wt = w[t];
        const float* src = first + static_cast<std::size_t>(t) * stride;
        coverage += wt;
        for (int m = lo; m <= hi; ++m) out[m] += wt * src[m];
    }
    return coverage;
}

}  // namespace volio::render::persp
