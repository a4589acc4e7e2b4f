#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "volio/render.h"

namespace volio::render {

double rmse(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size() || a.rgba.empty())
        return std::numeric_limits<double>::quiet_NaN();
    double sum = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) {
        const double d = static_cast<double>(a.rgba[i]) - b.rgba[i];
        sum += d * d;
    }
    return std::sqrt(sum / static_cast<double>(a.rgba.size()));
}

double psnr(const Image& a, const Image& b) {
    const double e = rmse(a, b);
    if (std::isnan(e)) return e;
    if (e == 0) return std::numeric_limits<double>::infinity();
    return 20 * std::log10(1.0 / e);
}

ImageContent image_content(const Image& img) {
    ImageContent c;
    const std::size_t n = img.rgba.size() / 4;
    if (n == 0) return c;
    std::vector<double> y(n);
    for (std::size_t i = 0; i < n; ++i) {
        const float* p = img.rgba.data() + 4 * i;
        y[i] = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    }
    const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
    c.min_luminance = *lo;
    c.max_luminance = *hi;
    const double lit = *lo + kLitStep;
    c.lit_fraction = static_cast<double>(std::count_if(y.begin(), y.end(), [&](double v) { return v >= lit; })) /
                     static_cast<double>(n);
    return c;
}

}  // namespace volio::render
