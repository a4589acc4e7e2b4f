// The 2-D warp of the shear-warp factorisation: the intermediate image onto
// the output image, bilinear, with the footprint rule at silhouettes; any
// renderer that composites into an intermediate image shares it. Internal header.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "thread_pool.h"
#include "volio/render.h"

namespace volio::render {

// The intermediate image: premultiplied float RGBA, pixel centres on integers.
struct Intermediate {
    int w = 0, h = 0;
    std::vector<float> rgba;
    void reset(int width, int height);  // keeps the allocation when it fits
    float* row(int y) { return rgba.data() + static_cast<std::size_t>(y) * w * 4; }
};

// Where the rays of an orthographic intermediate image cross the box: pixel
// (x, y) sees slice k at a = x / q + a0 + k sa, b = y / q + b0 + k sb.
struct Footprint {
    double q = 1, a0 = 0, b0 = 0, sa = 0, sb = 0;
    int na = 1, nb = 1, nc = 1;
    bool inside(double x, double y) const;  // the ray crosses the box for a positive length
    // The pixels x of row y whose rays cross the box: [xlo, xhi] (empty when xlo > xhi).
    void row_span(int y, int& xlo, int& xhi) const;
};

// Rows [first, end) of an intermediate image: the scanline section one MPI rank
// composites (spec/remote.md §4). Rows depend on nothing but the view, the
// options and the volume, so sections composited apart are the image
// composited whole, bit for bit.
struct RowSection {
    int first = 0, end = std::numeric_limits<int>::max();
};
// The section to composite of an intermediate image `height` rows high (known
// only once the view is factorised); empty: every row.
using SectionOf = std::function<RowSection(int height)>;

// What a shear-warp's compositing half hands its warp: the matrix and the
// footprint (when the warp uses one), or that the image is black (no ray
// crosses the box, or nothing was composited).
struct WarpSetup {
    bool blank = true;
    std::array<double, 9> m{};
    std::optional<Footprint> footprint;
    RowSection rows;  // the rows composited, within [0, height)
};

// out(c, r) = bilinear sample of `im` at (x, y) = (m0 c + m1 r + m2, m3 c + m4 r + m5) / (m6 c + m7 r + m8);
// outside the intermediate image counts as transparent black. With a footprint,
// pixels whose ray misses the box stay black and the others interpolate only
// the neighbours whose rays cross it (silhouettes stay sharp). All cores over output rows.
void warp(const Intermediate& im, const std::array<double, 9>& m, Image& out, ThreadPool& pool,
          const Footprint* footprint = nullptr);

}  // namespace volio::render
