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
    return t;
}

}  // namespace volio::render
