// Pre-integrated perspective shear-warp (see persp_composite.h).
#include <algorithm>
#include <cmath>
#include <limits>

#include "persp_composite.h"
#include "persp_rows.h"

namespace volio::render::persp {

namespace {

constexpr float none = -1.0f;        // no scalar from the previous slice
constexpr float below = -2.0f;       // the previous slice's scalar, not resampled: below
constexpr float above = -3.0f;       // ... above what the table can see
constexpr float log2e = 1.44269504f;

struct PreintScratch {
    std::vector<float> row;     // one slice row of scalars filtered along b
    std::vector<float> front;   // the buffer slice: the previous slice's scalar per pixel
    std::vector<float> length;  // per pixel: ray length per index unit of c, in d0
    RowClip clip;
    float* im = nullptr;        // the row
    int prev_lo = 0, prev_hi = -1;  // pixels the previous slice covered
};

// The slab from scalar sf to sb, k unit lengths long, from the table's mean
// extinction and colour of each half (as PreintTable::for_length, per ray).
inline void slab(const PreintTable& t, bool bilinear, float sf, float sb, float k, float out[4]) {
    const int n1 = t.n - 1;
    float tau[2], col[6];
    const float fi = sf * n1, fj = sb * n1;
    if (bilinear) {
        const int i0 = std::min(static_cast<int>(fi), n1 - 1), j0 = std::min(static_cast<int>(fj), n1 - 1);
        const float u = fi - i0, w = fj - j0;
        const std::size_t e00 = static_cast<std::size_t>(i0) * t.n + j0, e01 = e00 + 1,
                          e10 = e00 + t.n, e11 = e10 + 1;
        const float w00 = (1 - u) * (1 - w), w01 = (1 - u) * w, w10 = u * (1 - w), w11 = u * w;
        for (int h = 0; h < 2; ++h)
            tau[h] = w00 * t.tau[2 * e00 + h] + w01 * t.tau[2 * e01 + h] + w10 * t.tau[2 * e10 + h] +
                     w11 * t.tau[2 * e11 + h];
        for (int c = 0; c < 6; ++c)
            col[c] = w00 * t.colour[6 * e00 + c] + w01 * t.colour[6 * e01 + c] +
                     w10 * t.colour[6 * e10 + c] + w11 * t.colour[6 * e11 + c];
    } else {
        const std::size_t e = static_cast<std::size_t>(fi + 0.5f) * t.n + static_cast<std::size_t>(fj + 0.5f);
        tau[0] = t.tau[2 * e];
        tau[1] = t.tau[2 * e + 1];
        std::copy(&t.colour[6 * e], &t.colour[6 * e] + 6, col);
    }
    const float a1 = 1.0f - exp2_negative(-0.5f * k * tau[0] * log2e);
    const float a2 = 1.0f - exp2_negative(-0.5f * k * tau[1] * log2e);
    for (int c = 0; c < 3; ++c) out[c] = col[c] * a1 + (1 - a1) * col[3 + c] * a2;
    out[3] = 1 - (1 - a1) * (1 - a2);
}

// Inside the volume the weights sum to 1: no division (8% of a frame).
inline float normalised(float value, float coverage) {
    return std::clamp(coverage > 0.99999f ? value : value / coverage, 0.0f, 1.0f);
}

// Drawn slice n resampled at intermediate pixel (u, v) alone, with the
// arithmetic of the row-wise resampling (the same float result); `none` where
// the footprint is mostly outside the volume.
float resample_at(const SliceWeights& w, const ScalarView& stack, const SliceRange& slices, int n, int u, int v) {
    const Taps& tb = w.b[static_cast<std::size_t>(n)];
    const Taps& ta = w.a[static_cast<std::size_t>(n)];
    if (u < ta.first || u > ta.last) return none;
    const Taps::Pixel rb = tb.pixel(v), cb = ta.pixel(u);
    const int rows = rb.count, cnt = cb.count;
    if (rows == 0) return none;
    const float* wv = rb.weight;
    const float* wu = cb.weight;
    const std::size_t na = static_cast<std::size_t>(stack.na);
    const std::size_t row0 = static_cast<std::size_t>(slices.at(n)) * stack.nb + static_cast<std::size_t>(rb.start);
    float coverage_b = rows >= 2 ? wv[0] + wv[1] : wv[0];
    for (int t = 2; t < rows; ++t) coverage_b += wv[t];
    float value = 0, coverage = 0;
    for (int i = 0; i < cnt; ++i) {
        const std::size_t m = static_cast<std::size_t>(cb.start + i);
        float r = rows >= 2 ? wv[0] * stack.t[row0 * na + m] + wv[1] * stack.t[(row0 + 1) * na + m]
                            : wv[0] * stack.t[row0 * na + m];
        for (int t = 2; t < rows; ++t) r += wv[t] * stack.t[(row0 + static_cast<std::size_t>(t)) * na + m];
        value += wu[i] * r;
        coverage += wu[i];
    }
    coverage *= coverage_b;
    if (!(coverage >= 0.5f)) return none;
    return normalised(value, coverage);
}

// The pre-integrated operator: per pixel the slab from the previous drawn
// slice's scalar (the buffer slice) to this one's, looked up for the ray's own
// slab length.
struct PreintOp {
    using Scratch = PreintScratch;
    const ScalarView& stack;
    const PreintTable& table;
    bool bilinear;
    const Factorization& f;
    const IntermediateGrid& g;
    const SliceRange& slices;
    Intermediate& out;
    const SliceWeights& weights;
    const ClipIndex* clip;
    const std::vector<double>& depth;
    float lead_length;
    float eye_t;
    float ert_level;
    std::size_t columns;

    void start(Scratch& sc) const {
        sc.row.resize(columns);
        sc.front.resize(static_cast<std::size_t>(g.width));
        sc.length.resize(static_cast<std::size_t>(g.width));
    }
    void begin_row(int v, Scratch& sc) const {
        sc.im = out.row(v);
        ray_lengths(f, g, v, stack.d0, sc.length);
        std::fill(sc.front.begin(), sc.front.end(), none);
        sc.prev_lo = 0;
        sc.prev_hi = -1;
    }
    bool open(const Scratch&) const { return true; }
    void slice(int n, int v, const Taps& ta, Taps::Pixel rb, Scratch& sc) const {
        // Locals, not members: the pixel stores below cannot alias them.
        const float ert = ert_level, lead = lead_length, eye_scalar = eye_t;
        const std::size_t na = columns;
        float* const im = sc.im;
        const int rows = rb.count, j0 = rb.start;
        const float* wv = rb.weight;
        const int u_lo = rows > 0 ? ta.first : 0, u_hi = rows > 0 ? ta.last : -1;
        // Rays that leave the volume end their slab.
        for (int u = sc.prev_lo; u <= sc.prev_hi; ++u)
            if (u < u_lo || u > u_hi) sc.front[u] = none;
        sc.prev_lo = u_lo;
        sc.prev_hi = u_hi;
        if (u_lo > u_hi) return;
        const std::size_t row0 = static_cast<std::size_t>(slices.at(n)) * stack.nb;
        // The slab ending at pixel u, from the previous slice's scalar `prev`
        // to this one's `back` (both resolved).
        const auto add_slab = [&](int u, float prev, float back) {
            float* px = im + static_cast<std::size_t>(u) * 4;
            if (px[3] >= ert) return;
            float sf = prev, k = sc.length[u], s_back = back;
            double slab_lo = n > 0 ? depth[static_cast<std::size_t>(n) - 1] : 0.0;
            const double slab_hi = depth[static_cast<std::size_t>(n)];
            if (prev < 0) {
                if (n != 0 || !(lead > 0)) return;
                sf = eye_scalar >= 0 ? eye_scalar : back;
                k *= lead;
                slab_lo = slab_hi - lead;
            }
            if (clip) {  // the slab's part on the kept side: its scalar and length cut
                const double c0 = std::max(slab_lo, sc.clip.lo[u]), c1 = std::min(slab_hi, sc.clip.hi[u]);
                if (!(c1 > c0)) return;
                const double len = slab_hi - slab_lo;
                if (c1 - c0 < len) {
                    const float v0 = static_cast<float>((c0 - slab_lo) / len),
                                v1 = static_cast<float>((c1 - slab_lo) / len), d = back - sf;
                    s_back = sf + v1 * d;
                    sf = sf + v0 * d;
                    k *= static_cast<float>((c1 - c0) / len);
                }
            }
            // Both ends where the table holds no opacity: nothing to add.
            if ((sf < table.visible_lo && s_back < table.visible_lo) ||
                (sf > table.visible_hi && s_back > table.visible_hi))
                return;
            float c[4];
            slab(table, bilinear, sf, s_back, k, c);
            if (c[3] > 0) composite_under(px, c[0], c[1], c[2], c[3]);
        };
        // A front scalar the previous slice left unresolved (below/above): now.
        const auto resolve = [&](float prev, int u) {
            return prev == below || prev == above ? resample_at(weights, stack, slices, n - 1, u, v) : prev;
        };
        // Rows whose scalars all lie below (or all above) what the table can
        // see: a slab from such a scalar to one on the same side adds
        // nothing, so the row is not resampled (57% of the rows of
        // Marschner-Lobb 128^3); pixels whose slab may be visible get their
        // scalar on their own, with the same arithmetic (the image is the same).
        int side = 0;
        if (stack.row_min && stack.row_max && n > 0) {
            float mn = 2, mx = -1;
            for (int t = 0; t < rows; ++t) {
                mn = std::min(mn, stack.row_min[row0 + static_cast<std::size_t>(j0 + t)]);
                mx = std::max(mx, stack.row_max[row0 + static_cast<std::size_t>(j0 + t)]);
            }
            side = mx < table.visible_lo ? -1 : mn > table.visible_hi ? 1 : 0;
        }
        if (side != 0) {
            const float mark = side < 0 ? below : above;
            for (int u = u_lo; u <= u_hi; ++u) {
                const float prev = sc.front[u];
                const bool same = prev == mark || (prev >= 0 && (side < 0 ? prev < table.visible_lo
                                                                       : prev > table.visible_hi));
                if (same || prev == none || im[4 * static_cast<std::size_t>(u) + 3] >= ert) {
                    sc.front[u] = mark;  // resolved if the next slab needs it
                    continue;
                }
                const float back = resample_at(weights, stack, slices, n, u, v);
                sc.front[u] = back;
                if (back < 0) continue;  // mostly outside the volume
                add_slab(u, resolve(prev, u), back);
            }
            return;
        }
        // Resample the scalars along b over the columns the pixels read.
        const int lo = ta.start[0];
        const std::size_t last = static_cast<std::size_t>(ta.last - ta.first);
        const int hi = ta.start[last] + std::max(ta.count[last], 1) - 1;
        const float coverage_b = blend_rows(stack.t + (row0 + static_cast<std::size_t>(j0)) * na, na, wv, rows,
                                            lo, hi, sc.row.data());
        for (int u = u_lo; u <= u_hi; ++u) {
            float coverage = 0;
            const float value = ta.sum(u, sc.row.data(), coverage);
            coverage *= coverage_b;
            // A footprint mostly outside the volume: the ray is outside.
            if (!(coverage >= 0.5f)) {
                sc.front[u] = none;
                continue;
            }
            const float back = normalised(value, coverage);
            const float prev = sc.front[u];
            sc.front[u] = back;
            add_slab(u, resolve(prev, u), back);
        }
    }
    void end_row(int, Scratch&) const {}
};

}  // namespace

void composite_preintegrated(const ScalarView& stack, const PreintTable& table, bool bilinear,
                             const Factorization& f, const SliceRange& slices,
                             const IntermediateGrid& g, const CompositeSettings& s,
                             Intermediate& out, ThreadPool& pool) {
    out.reset(std::max(g.width, 0), std::max(g.height, 0));
    if (g.empty() || slices.count <= 0 || !stack.t || table.n < 2) return;
    const SliceWeights weights = slice_weights(f, slices, g, stack.na, stack.nb, s.near_depth);
    // The stretch from the near plane (or the front face) to the front slice.
    const double front_depth = slice_depth(f, slices.first);
    const double face = std::min(f.sigma * (f.lo[2] - f.eye[2]), f.sigma * (f.hi[2] - f.eye[2]));
    const float lead = static_cast<float>(std::max(0.0, front_depth - std::max(face, s.near_depth)));
    // The eye inside the volume: the lead slab runs from the eye's own scalar.
    float eye_scalar = none;
    if (!in_box(f, f.eye) || !stack_sample(stack.t, stack.na, stack.nb, stack.nc, 1, f.eye, &eye_scalar)) eye_scalar = none;
    const ClipIndex* clip = s.clip ? &*s.clip : nullptr;
    // Slab n ends at slice n's depth; slab 0 (the lead) starts `lead` before it.
    const std::vector<double> depth = slice_depths(f, slices);
    const PreintOp op{stack, table, bilinear, f, g, slices, out, weights, clip, depth, lead, eye_scalar,
                      s.ert_threshold, static_cast<std::size_t>(stack.na)};
    composite_rows(op, weights, slices, g, clip, pool, s.rows);
}

}  // namespace volio::render::persp
