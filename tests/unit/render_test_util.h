// Helpers of the renderer tests: options for a view, max pixel difference.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "volio/render.h"
#include "volio/test_volumes.h"

namespace volio::render::test {

inline Options view(Mode mode, double az, double el, int size, const TransferFunction& tf) {
    Options o;
    o.mode = mode;
    o.camera.azimuth_deg = az;
    o.camera.elevation_deg = el;
    o.width = o.height = size;
    o.tf = tf;
    return o;
}

// The image of `o`, failing the test (and giving an empty image) when it does not render.
inline Image render_ok(Renderer& r, const Options& o) {
    auto img = r.render(o);
    EXPECT_TRUE(img.ok()) << img.error().to_string();
    return img.ok() ? std::move(img.value()) : Image{};
}

// MIP draws the TF's most opaque value at full intensity (spec/render.md 2.4):
// its images, and their errors, are those at the TF's own opacity times this,
// 1 / the largest opacity (limits measured before that change scale with it).
inline double mip_scale(const TransferFunction& tf) {
    float top = 0;
    for (int i = 0; i <= 4096; ++i) top = std::max(top, evaluate(tf, i / 4096.0).a);
    return top > 0 ? 1.0 / top : 1.0;
}

inline double max_abs_diff(const Image& a, const Image& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) m = std::max(m, std::abs(double(a.rgba[i]) - b.rgba[i]));
    return m;
}

inline bool all_finite(const Image& a) {
    return std::all_of(a.rgba.begin(), a.rgba.end(), [](float v) { return std::isfinite(v) && v >= 0 && v <= 1.0001f; });
}

inline double mean_alpha(const Image& a) {
    double s = 0;
    for (std::size_t i = 3; i < a.rgba.size(); i += 4) s += a.rgba[i];
    return s / (a.rgba.size() / 4);
}

}  // namespace volio::render::test
