#include "tf_table.h"

#include <cmath>

namespace volio::render {

TfTable make_tf_table(const TransferFunction& tf, double lo, double hi, int n, double dom_lo, double dom_hi) {
    TfTable t;
    t.n = std::max(n, 2);
    t.rgba.resize(4 * static_cast<std::size_t>(t.n));
    for (int i = 0; i < t.n; ++i) {
        const double x = lo + (hi - lo) * i / (t.n - 1);
        const Rgba c = evaluate(tf, x, dom_lo, dom_hi);
        float* e = t.rgba.data() + 4 * i;
        const float v[4] = {c.r, c.g, c.b, c.a};
        for (int k = 0; k < 4; ++k) e[k] = std::isfinite(v[k]) ? std::clamp(v[k], 0.0f, 1.0f) : 0.0f;
        t.alpha_max = std::max(t.alpha_max, e[3]);
    }
    // The largest opacity is the TF's over its whole domain, not over [lo, hi]
    // (which may span only the data, field.cpp): MIP and 2-D images read
    // opacity relative to it, the same for 8-bit data as for 16-bit.
    if (lo > dom_lo || hi < dom_hi)
        for (int i = 0; i < 4096; ++i) {
            const float a = evaluate(tf, dom_lo + (dom_hi - dom_lo) * i / 4095.0, dom_lo, dom_hi).a;
            if (std::isfinite(a)) t.alpha_max = std::max(t.alpha_max, std::clamp(a, 0.0f, 1.0f));
        }
    return t;
}

}  // namespace volio::render
