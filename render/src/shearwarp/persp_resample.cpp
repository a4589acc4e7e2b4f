#include "persp_resample.h"

#include <algorithm>
#include <cmath>

namespace volio::render::persp {

namespace {

// Integral of the tent max(0, 1 - |t|) from -infinity to y.
double tent_integral(double y) {
    if (y <= -1) return 0.0;
    if (y <= 0) return 0.5 * (y + 1) * (y + 1);
    if (y <= 1) return 1.0 - 0.5 * (1 - y) * (1 - y);
    return 1.0;
}

}  // namespace

double footprint_width(double scale) { return std::clamp(2.0 * (scale - 1.0), 0.0, scale); }

void build_taps(double offset, double scale, int voxels, int pixels, Taps& out, double lo,
                double hi) {
    out.first = 0;
    out.last = -1;
    if (voxels <= 0 || pixels <= 0 || !(scale > 0)) return;
    const double width = footprint_width(scale);
    const double last_voxel = voxels - 1.0;
    const double bottom = std::max(lo, 0.0);
    const double top = hi < lo ? last_voxel : std::min(hi, last_voxel);
    if (!(bottom <= top)) return;
    // Pixels whose sample point (or footprint) meets the domain.
    const double u_lo = std::ceil((bottom - width / 2 - offset) / scale);
    const double u_hi = std::floor((top + width / 2 - offset) / scale);
    const double first = std::max(0.0, u_lo), last = std::min(pixels - 1.0, u_hi);
    if (!(first <= last)) return;
    out.first = static_cast<int>(first);
    out.last = static_cast<int>(last);
    // A footprint reads at most every voxel of the axis (a far eye makes it huge).
    out.stride = width > 0 ? static_cast<int>(std::min(std::ceil(width), static_cast<double>(voxels))) + 3 : 2;
    const std::size_t n = static_cast<std::size_t>(out.last - out.first + 1);
    out.start.assign(n, 0);
    out.count.assign(n, 0);
    out.weight.assign(n * static_cast<std::size_t>(out.stride), 0.0f);
    for (std::size_t p = 0; p < n; ++p) {
        const double x = offset + scale * (out.first + static_cast<double>(p));
        float* w = out.weight.data() + p * static_cast<std::size_t>(out.stride);
        if (width == 0) {
            if (x < bottom || x > top) continue;
            const double base = std::min(std::floor(x), last_voxel);
            const double frac = x - base;
            out.start[p] = static_cast<int>(base);
            w[0] = static_cast<float>(1.0 - frac);
            out.count[p] = 1;
            if (base < last_voxel && frac > 0) {
                w[1] = static_cast<float>(frac);
                out.count[p] = 2;
            }
            continue;
        }
        // The box [x - width/2, x + width/2] cut to the domain; the average
        // divides by the whole width (outside the domain is empty).
        const double a = std::max(x - width / 2, bottom), b = std::min(x + width / 2, top);
        if (!(a < b)) continue;
        const int m0 = static_cast<int>(std::floor(a));
        const int m1 = std::min(static_cast<int>(std::ceil(b)), voxels - 1);
        out.start[p] = m0;
        int c = 0;
        for (int m = m0; m <= m1 && c < out.stride; ++m, ++c)
            w[c] = static_cast<float>((tent_integral(b - m) - tent_integral(a - m)) / width);
        out.count[p] = c;
    }
}

}  // namespace volio::render::persp
