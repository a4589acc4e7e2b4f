#include "persp_composite.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "persp_resample.h"
#include "persp_rows.h"

namespace volio::render::persp {

namespace {

// A row's non-transparent columns as one span [lo, hi] (lo > hi: empty).
inline void row_span(const StackView& s, std::size_t r, int& lo, int& hi) {
    if (!s.run_start) {
        lo = 0;
        hi = s.na - 1;
        return;
    }
    const std::uint32_t b = s.run_start[r], e = s.run_start[r + 1];
    if (b == e) {
        lo = 0;
        hi = -1;
        return;
    }
    lo = static_cast<int>(s.runs[b]);
    hi = static_cast<int>(s.runs[e - 1]) - 1;
}

}  // namespace

SliceWeights slice_weights(const Factorization& f, const SliceRange& slices,
                           const IntermediateGrid& g, int na, int nb, double near_depth) {
    SliceWeights w;
    const std::size_t n = static_cast<std::size_t>(std::max(slices.count, 0));
    w.a.resize(n);
    w.b.resize(n);
    w.segment.resize(n);
    w.cell.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const int k = slices.at(static_cast<int>(i));
        const SliceMap m = slice_map(f, g, k);
        build_taps(m.offset_a, m.scale, na, g.width, w.a[i], f.lo[0], f.hi[0]);
        build_taps(m.offset_b, m.scale, nb, g.height, w.b[i], f.lo[1], f.hi[1]);
        w.cell[i] = slice_cell(f, k, near_depth, i == 0);
        w.segment[i] = static_cast<float>(w.cell[i].hi - w.cell[i].lo);
    }
    return w;
}

void RowClip::compute(const ClipIndex& clip, const IntermediateGrid& g, int v) {
    const std::size_t w = static_cast<std::size_t>(std::max(g.width, 0));
    lo.resize(w);
    hi.resize(w);
    const double q = g.q0 + v * g.pitch;
    for (std::size_t u = 0; u < w; ++u) {
        const DepthRange k = clip.kept(g.p0 + static_cast<double>(u) * g.pitch, q);
        lo[u] = k.lo;
        hi[u] = k.hi;
    }
}

namespace {

// Opacity correction with a different exponent per ray: 1 - 2^(e * log2(1 - a)),
// log2(1 - a) from a table (linear between entries), 2^x by its Taylor series
// on [-1/2, 1/2] (relative error below 1e-7) times a power of two.
class PerRayCorrection {
public:
    PerRayCorrection() {
        for (int i = 0; i <= N; ++i) {
            const double a = std::min(static_cast<double>(i) / N, 1.0 - 1.0 / (1 << 24));
            log2_[i] = static_cast<float>(std::log2(1.0 - a));
        }
    }
    // Corrected opacity of a in (0, 1] for a segment of e unit lengths.
    float operator()(float a, float e) const {
        const float x = a * N;
        const int i = std::min(static_cast<int>(x), N - 1);
        const float l = log2_[i] + (x - static_cast<float>(i)) * (log2_[i + 1] - log2_[i]);
        return 1.0f - exp2_negative(e * l);
    }

private:
    static constexpr int N = 4096;
    std::array<float, N + 1> log2_{};
};

struct StandardScratch {
    std::vector<float> row;     // one slice row filtered along b, 4 per column
    std::vector<float> length;  // per intermediate pixel of the row: ray length per unit of c
    RowClip clip;
    float* im = nullptr;        // the row
    int open_lo = 0, open_hi = -1;  // pixels not yet opaque
};

// The standard operator: each drawn slice resampled along b, then along a per
// pixel, opacity corrected for the ray's own segment and composited under.
struct StandardOp {
    using Scratch = StandardScratch;
    const StackView& stack;
    const Factorization& f;
    const IntermediateGrid& g;
    const SliceRange& slices;
    const CompositeSettings& s;
    Intermediate& out;
    const std::vector<float>& segment;
    const std::vector<DepthRange>& cell;
    const ClipIndex* clip;
    const PerRayCorrection& correct;
    float ert_level;
    std::size_t columns;
    bool eye_sample;
    const float* eye_rgba;
    double eye_end;
    float eye_segment;
    static constexpr float unit = 1.0f / 65535.0f;

    void start(Scratch& sc) const {
        sc.row.resize(columns * 4);
        sc.length.resize(static_cast<std::size_t>(g.width));
    }
    void begin_row(int v, Scratch& sc) const {
        sc.im = out.row(v);
        ray_lengths(f, g, v, stack.alpha_length, sc.length);
        if (eye_sample) {
            const float a = std::min(eye_rgba[3] * unit, 1.0f);
            for (int u = 0; u < g.width; ++u) {
                float eseg = eye_segment;
                if (clip) {
                    eseg = static_cast<float>(std::max(
                        0.0, std::min(eye_end, sc.clip.hi[u]) - std::max(s.near_depth, sc.clip.lo[u])));
                    if (!(eseg > 0)) continue;
                }
                const float corrected = correct(a, sc.length[u] * eseg);
                const float scale = corrected / a * unit;
                composite_under(sc.im + 4 * u, scale * eye_rgba[0], scale * eye_rgba[1],
                                scale * eye_rgba[2], corrected);
            }
        }
        sc.open_lo = 0;
        sc.open_hi = g.width - 1;
    }
    bool open(const Scratch& sc) const { return sc.open_lo <= sc.open_hi; }
    void slice(int n, int, const Taps& ta, Taps::Pixel rb, Scratch& sc) const {
        // Locals, not members: the pixel stores below cannot alias them.
        const float ert = ert_level;
        const std::size_t na = columns;
        float* const im = sc.im;
        if (rb.count == 0 || ta.empty()) return;
        const int rows = rb.count, j0 = rb.start;
        const float* wv = rb.weight;
        const std::size_t slice_row0 = static_cast<std::size_t>(slices.at(n)) * stack.nb;
        // The columns the still open pixels read, cut to the rows' non-empty spans.
        const int u_lo = std::max(ta.first, sc.open_lo), u_hi = std::min(ta.last, sc.open_hi);
        if (u_lo > u_hi) return;
        const std::size_t pl = static_cast<std::size_t>(u_lo - ta.first);
        const std::size_t ph = static_cast<std::size_t>(u_hi - ta.first);
        int lo = ta.start[pl], hi = ta.start[ph] + std::max(ta.count[ph], 1) - 1;
        int span_lo = stack.na, span_hi = -1;
        for (int t = 0; t < rows; ++t) {
            int a, b;
            row_span(stack, slice_row0 + static_cast<std::size_t>(j0 + t), a, b);
            if (a > b) continue;
            span_lo = std::min(span_lo, a);
            span_hi = std::max(span_hi, b);
        }
        lo = std::max(lo, span_lo);
        hi = std::min(hi, span_hi);
        if (lo > hi) return;
        // Resample along b: one filtered row of columns lo..hi (16-bit units).
        float* row = sc.row.data();
        // The first tap (or the two of a bilinear sample) written, not added to
        // a cleared row: one pass over the row instead of three.
        const std::size_t e0 = static_cast<std::size_t>(lo) * 4, e1 = static_cast<std::size_t>(hi + 1) * 4;
        if (stack.index) {
            // Indexed: the same sums with each voxel's RGBA from the palette.
            const auto src_row = [&](int t) {
                return stack.index + (slice_row0 + static_cast<std::size_t>(j0 + t)) * na;
            };
            const float* pal = stack.palette;
            const std::uint8_t* s0 = src_row(0);
            const float w0 = wv[0];
            if (rows >= 2) {
                const std::uint8_t* s1 = src_row(1);
                const float w1 = wv[1];
                for (int i = lo; i <= hi; ++i) {
                    const float* p0 = pal + 4 * s0[i];
                    const float* p1 = pal + 4 * s1[i];
                    for (int c = 0; c < 4; ++c) row[4 * i + c] = w0 * p0[c] + w1 * p1[c];
                }
            } else {
                for (int i = lo; i <= hi; ++i)
                    for (int c = 0; c < 4; ++c) row[4 * i + c] = w0 * pal[4 * s0[i] + c];
            }
            for (int t = 2; t < rows; ++t) {
                const float w = wv[t];
                const std::uint8_t* src = src_row(t);
                for (int i = lo; i <= hi; ++i)
                    for (int c = 0; c < 4; ++c) row[4 * i + c] += w * pal[4 * src[i] + c];
            }
        }
        const auto src_row = [&](int t) {
            return stack.rgba + (slice_row0 + static_cast<std::size_t>(j0 + t)) * na * 4;
        };
        if (!stack.index) {
            const std::uint16_t* s0 = src_row(0);
            const float w0 = wv[0];
            if (rows >= 2) {
                const std::uint16_t* s1 = src_row(1);
                const float w1 = wv[1];
                for (std::size_t e = e0; e < e1; ++e)
                    row[e] = w0 * static_cast<float>(s0[e]) + w1 * static_cast<float>(s1[e]);
            } else {
                for (std::size_t e = e0; e < e1; ++e) row[e] = w0 * static_cast<float>(s0[e]);
            }
        }
        for (int t = 2; t < rows && !stack.index; ++t) {
            const float w = wv[t];
            const std::uint16_t* src = src_row(t);
            for (std::size_t e = e0; e < e1; ++e) row[e] += w * static_cast<float>(src[e]);
        }
        const float seg = segment[n];
        // Resample along a and composite front to back ("under").
        for (int u = u_lo; u <= u_hi; ++u) {
            const std::size_t pu = static_cast<std::size_t>(u - ta.first);
            const int cnt = ta.count[pu];
            const int m0 = ta.start[pu];
            if (cnt == 0 || m0 + cnt - 1 < lo) continue;
            if (m0 > hi) break;
            float* px = im + static_cast<std::size_t>(u) * 4;
            const float acc_a = px[3];
            if (acc_a >= ert) continue;
            const float* wu = ta.weight.data() + pu * ta.stride;
            const int t0 = std::max(0, lo - m0), t1 = std::min(cnt - 1, hi - m0);
            const float* src0 = row + static_cast<std::size_t>(m0) * 4;
            // Opacity first: a third of the samples in the spans are transparent.
            float smp[4] = {0, 0, 0, 0};
            for (int t = t0; t <= t1; ++t) smp[3] += wu[t] * src0[4 * t + 3];
            if (!(smp[3] > 0.5f)) continue;  // below half a 16-bit step: transparent
            for (int t = t0; t <= t1; ++t) {
                const float* src = src0 + 4 * t;
                for (int ch = 0; ch < 3; ++ch) smp[ch] += wu[t] * src[ch];
            }
            float len = seg;
            if (clip) {  // the part of the segment on the kept side
                const double c0 = std::max(cell[n].lo, sc.clip.lo[u]), c1 = std::min(cell[n].hi, sc.clip.hi[u]);
                if (!(c1 > c0)) continue;
                len = static_cast<float>(c1 - c0);
            }
            // Opacity and colour correction for this ray's own segment.
            const float a = std::min(smp[3] * unit, 1.0f);
            const float corrected = correct(a, sc.length[u] * len);
            const float scale = corrected / a * unit;
            composite_under(px, scale * smp[0], scale * smp[1], scale * smp[2], corrected);
        }
        while (sc.open_lo <= sc.open_hi && im[4 * sc.open_lo + 3] >= ert) ++sc.open_lo;
        while (sc.open_hi >= sc.open_lo && im[4 * sc.open_hi + 3] >= ert) --sc.open_hi;
    }
    void end_row(int, Scratch&) const {}
};

}  // namespace

void composite_slices(const StackView& stack, const Factorization& f, const SliceRange& slices,
                      const IntermediateGrid& g, const CompositeSettings& s, Intermediate& out,
                      ThreadPool& pool) {
    out.reset(std::max(g.width, 0), std::max(g.height, 0));
    if (g.empty() || slices.count <= 0 || (!stack.rgba && !(stack.index && stack.palette))) return;

    // Weights per slice, shared by all bands (cheap: slices x (width + height)).
    SliceWeights weights = slice_weights(f, slices, g, stack.na, stack.nb, s.near_depth);
    static const PerRayCorrection correct;
    // The eye inside the volume: every ray starts at the eye's own sample, which
    // stands for the stretch from the eye to the front slice's cell.
    float eye_rgba[4] = {0, 0, 0, 0};
    const double eye_end = slice_depth(f, slices.first) - 0.5;
    const float eye_segment = static_cast<float>(eye_end - s.near_depth);
    const bool eye_sample = eye_segment > 0 &&
                            in_box(f, f.eye) &&
                            (stack.rgba ? stack_sample(stack.rgba, stack.na, stack.nb, stack.nc, 4, f.eye, eye_rgba)
                                        : stack_sample_of(stack.na, stack.nb, stack.nc, 4, f.eye, eye_rgba,
                                                          [&](std::size_t i) { return stack.palette + 4 * stack.index[i]; })) &&
                            eye_rgba[3] > 0.5f;
    if (eye_sample) {  // the front slice keeps its own cell only
        weights.cell[0] = slice_cell(f, slices.first, s.near_depth, false);
        weights.segment[0] = static_cast<float>(weights.cell[0].hi - weights.cell[0].lo);
    }
    const ClipIndex* clip = s.clip ? &*s.clip : nullptr;
    StandardOp op{stack, f, g, slices, s, out, weights.segment, weights.cell, clip, correct, s.ert_threshold,
                  static_cast<std::size_t>(stack.na), eye_sample, eye_rgba, eye_end, eye_segment};
    composite_rows(op, weights, slices, g, clip, pool, s.rows);
}

void draw_cut_face(const FieldView& field, const TfTable& lut, const Factorization& f,
                   const ClipIndex& clip, const Mat3& ps, double near_depth, Image& img,
                   ThreadPool& pool) {
    if (!field.t || lut.n < 2) return;
    pool.run(img.height, [&](int row, int) {
        for (int col = 0; col < img.width; ++col) {
            const Vec3 h = apply(ps, col, row);
            if (!(h[2] > 0)) continue;
            const double p = h[0] / h[2], q = h[1] / h[2];
            bool enters = false;
            const double face = clip.kept(p, q, &enters).lo;
            if (!enters) continue;
            const DepthRange box = ray_in_box(f, p, q, near_depth);
            if (!(box.hi > box.lo && face > box.lo && face < box.hi)) continue;
            // The crossing in the volume's own index order, trilinear as the reference.
            const double slope[3] = {p, q, static_cast<double>(f.sigma)};
            double at[3];
            for (int x = 0; x < 3; ++x)
                at[f.perm[x]] = std::clamp(f.eye[x] + face * slope[x], f.lo[x], f.hi[x]);
            std::size_t base = 0, step[3];
            double w[3];
            std::size_t stride = 1;
            for (int a = 0; a < 3; ++a) {
                const int n = field.n[a];
                const double x = std::clamp(at[a], 0.0, n - 1.0);
                const int i = n > 1 ? std::min(static_cast<int>(x), n - 2) : 0;
                w[a] = n > 1 ? x - i : 0.0;
                base += static_cast<std::size_t>(i) * stride;
                step[a] = n > 1 ? stride : 0;
                stride *= static_cast<std::size_t>(n);
            }
            double t = 0, rgb[3] = {0, 0, 0};
            for (int c = 0; c < 8; ++c) {
                double wt = 1;
                std::size_t idx = base;
                for (int a = 0; a < 3; ++a) {
                    const bool up = (c >> a) & 1;
                    wt *= up ? w[a] : 1 - w[a];
                    if (up) idx += step[a];
                }
                if (wt == 0) continue;
                t += wt * field.t[idx];
                if (field.rgb)
                    for (int k = 0; k < 3; ++k) rgb[k] += wt * field.rgb[3 * idx + k];
            }
            double e[4];
            lut.lookup(t, e);
            if (!(e[3] > 0)) continue;
            float* px = img.pixel(col, row);
            for (int k = 0; k < 3; ++k) px[k] = static_cast<float>(field.rgb ? rgb[k] : e[k]);
            px[3] = 1.0f;
        }
    });
}

std::array<double, 9> warp_coefficients(const Mat3& w) {
    return {w[0][0], w[0][1], w[0][2], w[1][0], w[1][1], w[1][2], w[2][0], w[2][1], w[2][2]};
}

}  // namespace volio::render::persp
