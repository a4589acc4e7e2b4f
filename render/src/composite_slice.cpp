#include <algorithm>
#include <cmath>

#include "shearwarp_common.h"

namespace volio::render {

void composite_slice_row(const ClassifiedStack& s, int k, double b, double a0, double da, int x0, int x1,
                         const OpacityCorrection& corr, float ert, float* I) {
    if (k < 0 || k >= s.nc || s.na < 1 || s.nb < 1) return;
    b = std::clamp(b, 0.0, static_cast<double>(s.nb - 1));
    const int bi = s.nb > 1 ? std::min(static_cast<int>(b), s.nb - 2) : 0;
    const float fb = static_cast<float>(b - bi);
    const std::uint16_t* r0 = s.row(k, bi);
    const std::uint16_t* r1 = s.nb > 1 ? s.row(k, bi + 1) : r0;
    const int astep = s.na > 1 ? 4 : 0;
    constexpr float scale = 1.0f / 65535.0f;
    for (int x = x0; x <= x1; ++x) {
        float* px = I + 4 * x;
        if (px[3] >= ert) continue;
        const double a = std::clamp(a0 + x * da, 0.0, static_cast<double>(s.na - 1));
        const int ai = s.na > 1 ? std::min(static_cast<int>(a), s.na - 2) : 0;
        const float fa = static_cast<float>(a - ai);
        const std::uint16_t* v0 = r0 + 4 * ai;
        const std::uint16_t* v1 = r1 + 4 * ai;
        const float w00 = (1 - fb) * (1 - fa), w01 = (1 - fb) * fa, w10 = fb * (1 - fa), w11 = fb * fa;
        float c[4];
        for (int e = 0; e < 4; ++e) c[e] = (w00 * v0[e] + w01 * v0[astep + e] + w10 * v1[e] + w11 * v1[astep + e]) * scale;
        if (c[3] <= 0) continue;
        const float r = corr.ratio(std::min(c[3], 1.0f));
        composite_under(px, c[0] * r, c[1] * r, c[2] * r, c[3] * r);
    }
}

}  // namespace volio::render
