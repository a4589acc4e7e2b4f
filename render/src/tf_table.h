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
    // Maximum-intensity images: each pixel's largest scalar (`best`, < 0 where
    // no ray sample fell) classified once as premultiplied (c * alpha, alpha)
    // into the n RGBA pixels at `px`; pixels without a sample are left alone.
    void classify_maxima(const float* best, int n_pixels, float* px) const {
        for (int x = 0; x < n_pixels; ++x, px += 4) {
            if (best[x] < 0) continue;
            float e[4];
            lookup(best[x], e);
            px[0] = e[0] * e[3];
            px[1] = e[1] * e[3];
            px[2] = e[2] * e[3];
            px[3] = e[3];
        }
    }
    float alpha(float t) const {
        float x = std::clamp(t, 0.0f, 1.0f) * static_cast<float>(n - 1);
        int i = std::min(static_cast<int>(x), n - 2);
        float f = x - static_cast<float>(i);
        return rgba[4 * i + 3] + f * (rgba[4 * i + 7] - rgba[4 * i + 3]);
    }
};

// evaluate() at x = lo + i / (n - 1) * (hi - lo); opacities clamped to [0, 1].
TfTable make_tf_table(const TransferFunction& tf, double lo, double hi, int n);

}  // namespace volio::render
