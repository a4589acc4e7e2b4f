// The transfer function sampled over its domain t in [0, 1] (both ends
// included) as float RGBA: colour not premultiplied, opacity per unit length
// d0. Float on purpose: 8-bit opacities (VolPack, Virvo) are a measured error
// source for faint transfer functions.
#pragma once

#include <algorithm>
#include <vector>

#include "volio/tf.h"

namespace volio::render {

struct TfTable {
    int n = 0;
    std::vector<float> rgba;  // n * 4

    // Linear interpolation between entries; t is clamped to [0, 1].
    template <class R>
    void lookup(R t, R out[4]) const {
        R x = std::clamp<R>(t, 0, 1) * static_cast<R>(n - 1);
        int i = std::min(static_cast<int>(x), n - 2);
        R f = x - static_cast<R>(i);
        const float* e = rgba.data() + 4 * i;
        for (int c = 0; c < 4; ++c) out[c] = e[c] + f * (e[c + 4] - e[c]);
    }
    // The largest opacity of any entry: MIP shows the TF's most opaque value at
    // full intensity (spec/render.md 2.4).
    float alpha_max = 0;

    // A maximum-intensity pixel: the largest scalar t classified once, as
    // premultiplied (c * a, a) with a = alpha / alpha_max, the opacity relative
    // to the TF's largest (not the per-d0 opacity, which a MIP does not
    // accumulate: a preset's 0.1 would draw the maximum at a tenth of its colour).
    template <class R>
    void classify_maximum(R t, float px[4]) const {
        R e[4];
        lookup(t, e);
        const R a = alpha_max > 0 ? std::min<R>(e[3] / static_cast<R>(alpha_max), 1) : 0;
        for (int c = 0; c < 3; ++c) px[c] = static_cast<float>(e[c] * a);
        px[3] = static_cast<float>(a);
    }
    // Each pixel's largest scalar (`best`, < 0 where no ray sample fell)
    // classified by classify_maximum() into the n RGBA pixels at `px`; pixels
    // without a sample are left alone.
    void classify_maxima(const float* best, int n_pixels, float* px) const {
        for (int x = 0; x < n_pixels; ++x, px += 4)
            if (best[x] >= 0) classify_maximum(best[x], px);
    }
    float alpha(float t) const {
        float x = std::clamp(t, 0.0f, 1.0f) * static_cast<float>(n - 1);
        int i = std::min(static_cast<int>(x), n - 2);
        float f = x - static_cast<float>(i);
        return rgba[4 * i + 3] + f * (rgba[4 * i + 7] - rgba[4 * i + 3]);
    }
};

// evaluate() at x = lo + i / (n - 1) * (hi - lo); opacities clamped to [0, 1].
// [dom_lo, dom_hi] is the channel's whole mapped range, where a lookup-table TF
// and discrete colour bands lie (wider than [lo, hi] for wide integers, whose t
// spans their data: spec/render.md §1).
TfTable make_tf_table(const TransferFunction& tf, double lo, double hi, int n, double dom_lo, double dom_hi);
inline TfTable make_tf_table(const TransferFunction& tf, double lo, double hi, int n) {
    return make_tf_table(tf, lo, hi, n, lo, hi);
}

}  // namespace volio::render
