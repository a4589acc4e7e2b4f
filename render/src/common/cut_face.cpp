#include "cut_face.h"

#include <algorithm>
#include <cmath>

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

}  // namespace

void drawn_box(const Field& f, const Options& o, V3& lo, V3& hi) {
    for (int a = 0; a < 3; ++a) {
        lo[a] = f.world(a, 0);
        hi[a] = f.world(a, f.n[a] - 1);
        if (o.probe) {
            lo[a] = std::max(lo[a], std::min(o.probe->min[a], o.probe->max[a]));
            hi[a] = std::min(hi[a], std::max(o.probe->min[a], o.probe->max[a]));
        }
    }
}

RaySpan ray_span(const View& view, double c, double row, const V3& lo, const V3& hi,
                 const std::optional<ClipPlane>& clip) {
    RaySpan s;
    double t0 = 0, t1 = inf;
    view.ray(c, row, s.org, s.dir, t0);
    for (int a = 0; a < 3; ++a) clip_slab(s.org[a], s.dir[a], lo[a], hi[a], t0, t1);
    if (!(t1 > t0)) return s;
    if (clip) {
        const V3 n = clip->normal;
        const double nd = dot(n, s.dir), rest = clip->offset - dot(n, s.org);
        if (nd == 0) {
            if (rest < 0) return s;
        } else if (nd > 0) {
            t1 = std::min(t1, rest / nd);
        } else if (rest / nd > t0) {
            t0 = rest / nd;
            s.face = t0;
        }
        if (!(t1 > t0)) {
            s.face = -inf;
            return s;
        }
    }
    s.t0 = t0;
    s.t1 = t1;
    return s;
}

double trilinear(const Field& f, const double q[3], double rgb[3]) {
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

void draw_cut_face(const Field& f, const TfTable& fine, const View& view, const Options& o, Image& img,
                   ThreadPool& pool) {
    if (!o.clip || !o.clip->opaque || f.t.empty()) return;
    V3 lo, hi;
    drawn_box(f, o, lo, hi);
    pool.run(img.height, [&](int row, int) {
        for (int c = 0; c < img.width; ++c) {
            const RaySpan span = ray_span(view, c, row, lo, hi, o.clip);
            if (!span.drawn() || !(span.face > -inf)) continue;
            double q[3], rgb[3] = {0, 0, 0}, e[4];
            for (int a = 0; a < 3; ++a) q[a] = f.voxel(a, span.org[a] + span.face * span.dir[a]);
            fine.lookup(trilinear(f, q, rgb), e);
            if (!(e[3] > 0)) continue;
            float* px = img.pixel(c, row);
            for (int k = 0; k < 3; ++k) px[k] = static_cast<float>(f.data_colour ? rgb[k] : e[k]);
            px[3] = 1.0f;
        }
    });
}

}  // namespace volio::render
