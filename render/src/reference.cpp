#include "reference.h"

#include <cmath>
#include <limits>
#include <vector>

#include "view.h"

namespace volio::render {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// Shrinks [t0, t1] to the part of the ray inside the slab lo <= o + t d <= hi.
void clip_slab(double o, double d, double lo, double hi, double& t0, double& t1) {
    if (d == 0) {
        if (o < lo || o > hi) t1 = -inf;
        return;
    }
    double a = (lo - o) / d, b = (hi - o) / d;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
}

struct Sampler {
    const Field& f;
    // Trilinear t (and data colour) at voxel coordinate q, which lies in the box.
    double scalar(const double q[3], double rgb[3]) const {
        int i0[3];
        double w[3];
        for (int a = 0; a < 3; ++a) {
            if (f.n[a] == 1) {
                i0[a] = 0;
                w[a] = 0;
                continue;
            }
            double x = std::clamp(q[a], 0.0, static_cast<double>(f.n[a] - 1));
            int i = std::min(static_cast<int>(x), f.n[a] - 2);
            i0[a] = i;
            w[a] = x - i;
        }
        const int dx = f.n[0] > 1 ? 1 : 0;
        const std::size_t dy = f.n[1] > 1 ? f.n[0] : 0;
        const std::size_t dz = f.n[2] > 1 ? static_cast<std::size_t>(f.n[0]) * f.n[1] : 0;
        const std::size_t base = f.index(i0[0], i0[1], i0[2]);
        const std::size_t idx[8] = {base,      base + dx,      base + dy,      base + dy + dx,
                                    base + dz, base + dz + dx, base + dz + dy, base + dz + dy + dx};
        double wt[8];
        for (int c = 0; c < 8; ++c)
            wt[c] = ((c & 1) ? w[0] : 1 - w[0]) * ((c & 2) ? w[1] : 1 - w[1]) * ((c & 4) ? w[2] : 1 - w[2]);
        double s = 0;
        for (int c = 0; c < 8; ++c) s += wt[c] * f.t[idx[c]];
        if (rgb && f.data_colour) {
            rgb[0] = rgb[1] = rgb[2] = 0;
            for (int c = 0; c < 8; ++c)
                for (int k = 0; k < 3; ++k) rgb[k] += wt[c] * f.rgb[3 * idx[c] + k];
        }
        return s;
    }
};

}  // namespace

Result<Image> render_reference(const Field& f, const TfTable& fine, const Options& o, ThreadPool& pool,
                               bool mip) {
    const View view = make_view(o.camera, o.width, o.height, f);
    Image img;
    img.width = o.width;
    img.height = o.height;
    img.rgba.assign(static_cast<std::size_t>(o.width) * o.height * 4, 0.0f);
    const double step = (o.reference_step > 0 && std::isfinite(o.reference_step) ? o.reference_step : 1.0 / 32) * f.d0;
    const Sampler smp{f};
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
    V3 blo, bhi;  // the domain: the box of voxel centres, cut to the probe
    for (int a = 0; a < 3; ++a) {
        blo[a] = f.world(a, 0);
        bhi[a] = f.world(a, f.n[a] - 1);
        if (o.probe) {
            blo[a] = std::max(blo[a], std::min(o.probe->min[a], o.probe->max[a]));
            bhi[a] = std::min(bhi[a], std::max(o.probe->min[a], o.probe->max[a]));
        }
    }

    pool.run(o.height, [&](int row, int) {
        for (int c = 0; c < o.width; ++c) {
            V3 org, dir;
            double t0, t1 = inf;
            view.ray(c, row, org, dir, t0);
            for (int a = 0; a < 3; ++a) clip_slab(org[a], dir[a], blo[a], bhi[a], t0, t1);
            if (!(t1 > t0)) continue;
            // Clip plane: keep dot(n, x) <= offset. `face` is where the ray enters the kept side.
            double face = -inf;
            if (o.clip) {
                const V3 n = o.clip->normal;
                const double nd = dot(n, dir), rest = o.clip->offset - dot(n, org);
                if (nd == 0) {
                    if (rest < 0) continue;
                } else if (nd > 0) {
                    t1 = std::min(t1, rest / nd);
                } else if (rest / nd > t0) {
                    t0 = rest / nd;
                    face = t0;
                }
                if (!(t1 > t0)) continue;
            }
            auto at = [&](double t, double rgb[3]) {
                double q[3];
                for (int a = 0; a < 3; ++a) q[a] = f.voxel(a, org[a] + t * dir[a]);
                return smp.scalar(q, rgb);
            };
            double acc[3] = {0, 0, 0}, T = 1;
            if (mip) {
                const int steps = std::max(1, static_cast<int>(std::ceil((t1 - t0) / step)));
                double best = -1;
                for (int s = 0; s <= steps; ++s) best = std::max(best, at(t0 + (t1 - t0) * s / steps, nullptr));
                double e[4];
                fine.lookup(best, e);
                float* px = img.pixel(c, row);
                for (int k = 0; k < 3; ++k) px[k] = static_cast<float>(e[k] * e[3]);
                px[3] = static_cast<float>(e[3]);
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
