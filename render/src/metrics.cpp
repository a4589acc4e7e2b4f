#include <cmath>
#include <limits>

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

}  // namespace volio::render
