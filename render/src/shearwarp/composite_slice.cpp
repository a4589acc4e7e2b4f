#include <algorithm>
#include <cmath>

#include "shearwarp_common.h"

namespace volio::render {

namespace {

template <class Voxels>
void composite_row(const ClassifiedStack& s, const Voxels& vx, int k, double b, double a0, double da, int x0, int x1,
                   const OpacityCorrection& corr, float ert, float* I) {
    b = std::clamp(b, 0.0, static_cast<double>(s.nb - 1));
    const int bi = s.nb > 1 ? std::min(static_cast<int>(b), s.nb - 2) : 0;
    const float fb = static_cast<float>(b - bi);
    const typename Voxels::Row r0 = vx.row(k, bi), r1 = s.nb > 1 ? vx.row(k, bi + 1) : r0;
    const int astep = s.na > 1 ? 1 : 0;
    constexpr float scale = 1.0f / 65535.0f;
    for (int x = x0; x <= x1; ++x) {
        float* px = I + 4 * x;
        if (px[3] >= ert) continue;
        const double a = std::clamp(a0 + x * da, 0.0, static_cast<double>(s.na - 1));
        const int ai = s.na > 1 ? std::min(static_cast<int>(a), s.na - 2) : 0;
        const float fa = static_cast<float>(a - ai);
        const auto* v00 = vx.at(r0, ai);
        const auto* v01 = vx.at(r0, ai + astep);
        const auto* v10 = vx.at(r1, ai);
        const auto* v11 = vx.at(r1, ai + astep);
        const float w00 = (1 - fb) * (1 - fa), w01 = (1 - fb) * fa, w10 = fb * (1 - fa), w11 = fb * fa;
        float c[4];
        for (int e = 0; e < 4; ++e) c[e] = (w00 * v00[e] + w01 * v01[e] + w10 * v10[e] + w11 * v11[e]) * scale;
        if (c[3] <= 0) continue;
        const float r = corr.ratio(std::min(c[3], 1.0f));
        composite_under(px, c[0] * r, c[1] * r, c[2] * r, c[3] * r);
    }
}

}  // namespace

void composite_slice_row(const ClassifiedStack& s, int k, double b, double a0, double da, int x0, int x1,
                         const OpacityCorrection& corr, float ert, float* I) {
    if (k < 0 || k >= s.nc || s.na < 1 || s.nb < 1) return;
    with_voxels(s, [&](const auto& vx) { composite_row(s, vx, k, b, a0, da, x0, x1, corr, ert, I); });
}

}  // namespace volio::render
