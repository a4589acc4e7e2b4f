#include "reference.h"

#include <cmath>
#include <limits>
#include <vector>

#include "common/cut_face.h"
#include "common/memory.h"
#include "common/view.h"

namespace volio::render {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

}  // namespace

Result<Image> render_reference(const Field& f, const TfTable& fine, const Options& o, ThreadPool& pool,
                               bool mip, std::vector<float> pixels) {
    const View view = make_view(o.camera, o.width, o.height, f);
    Image img = transparent_image(o.width, o.height, std::move(pixels));
    const double step = (o.reference_step > 0 && std::isfinite(o.reference_step) ? o.reference_step : 1.0 / 32) * f.d0;
    // Total variation of the transfer function up to each entry: where a step
    // crosses much of it, the step is cut into sub-steps (steep transfer functions).
    std::vector<double> variation(fine.n, 0.0);
    for (int i = 1; i < fine.n; ++i) {
        const float* e = &fine.rgba[4 * i];
        double v = std::abs(static_cast<double>(e[3]) - e[-1]);
        for (int c = 0; c < 3; ++c) v = std::max(v, std::abs(static_cast<double>(e[c]) * e[3] - static_cast<double>(e[c - 4]) * e[-1]));
        variation[i] = variation[i - 1] + v;
    }
    auto var_at = [&](double t) {
        const double x = std::clamp(t, 0.0, 1.0) * (fine.n - 1);
        const int i = std::min(static_cast<int>(x), fine.n - 2);
        return variation[i] + (x - i) * (variation[i + 1] - variation[i]);
    };
    const double per_variation = 16.0 / (step / f.d0);  // sub-steps per unit of variation
    V3 blo, bhi;
    drawn_box(f, o, blo, bhi);

    pool.run(o.height, [&](int row, int) {
        for (int c = 0; c < o.width; ++c) {
            const RaySpan span = ray_span(view, c, row, blo, bhi, o.clip);
            if (!span.drawn()) continue;
            const V3& org = span.org;
            const V3& dir = span.dir;
            double t0 = span.t0, t1 = span.t1;
            const double face = span.face;
            auto at = [&](double t, double rgb[3]) {
                double q[3];
                for (int a = 0; a < 3; ++a) q[a] = f.voxel(a, org[a] + t * dir[a]);
                return trilinear(f, q, rgb);
            };
            double acc[3] = {0, 0, 0}, T = 1;
            if (mip) {
                const int steps = std::max(1, static_cast<int>(std::ceil((t1 - t0) / step)));
                double best = -1;
                for (int s = 0; s <= steps; ++s) best = std::max(best, at(t0 + (t1 - t0) * s / steps, nullptr));
                fine.classify_maximum(best, img.pixel(c, row));
                continue;
            }
            if (face > -inf && o.clip->opaque) {
                double rgb[3] = {0, 0, 0}, e[4];
                const double s = at(face, rgb);
                fine.lookup(s, e);
                if (e[3] > 0) {
                    float* px = img.pixel(c, row);
                    for (int k = 0; k < 3; ++k) px[k] = static_cast<float>(f.data_colour ? rgb[k] : e[k]);
                    px[3] = 1.0f;
                    continue;
                }
            }
            // Midpoint rule on steps of at most `step`, each cut further where the
            // transfer function changes fast along it.
            const int steps = std::max(1, static_cast<int>(std::ceil((t1 - t0) / step)));
            const double h = (t1 - t0) / steps;
            double s_prev = at(t0, nullptr);
            for (int s = 0; s < steps && T > 1e-12; ++s) {
                const double ta = t0 + s * h, s_next = at(ta + h, nullptr);
                const int m = std::clamp(
                    static_cast<int>(std::ceil(std::abs(var_at(s_next) - var_at(s_prev)) * per_variation)), 1, 4096);
                s_prev = s_next;
                const double hs = h / m, k = hs / f.d0;
                for (int i = 0; i < m; ++i) {
                    double rgb[3] = {0, 0, 0}, e[4];
                    fine.lookup(at(ta + (i + 0.5) * hs, rgb), e);
                    if (e[3] <= 0) continue;
                    const double alpha = e[3] >= 1 ? 1.0 : -std::expm1(k * std::log1p(-e[3]));
                    const double* col = f.data_colour ? rgb : e;
                    for (int j = 0; j < 3; ++j) acc[j] += T * alpha * col[j];
                    T *= 1 - alpha;
                }
            }
            float* px = img.pixel(c, row);
            for (int j = 0; j < 3; ++j) px[j] = static_cast<float>(acc[j]);
            px[3] = static_cast<float>(1 - T);
        }
    });
    return img;
}

}  // namespace volio::render
