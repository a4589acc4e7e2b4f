#include "shearwarp_ortho.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "common/cut_face.h"
#include "common/view.h"
#include "texture/texture_mode.h"

namespace volio::render {

namespace {

constexpr float eps = 1e-5f;
constexpr int max_sub = 8;

// The factorisation of one view: slice k is sampled at a = x / q + a0 + k * sa,
// b = y / q + b0 + k * sb for intermediate pixel (x, y).
struct Factor {
    int c = 2;
    Permutation p;
    int na = 0, nb = 0, nc = 0;
    double sa = 0, sb = 0, a0 = 0, b0 = 0, q = 1;
    int W = 0, H = 0;
    bool back_to_front_k = false;  // front slice is k = nc - 1
    double k_len = 1;              // slab length / d0
    std::array<double, 9> warp{};
};

Factor factor(const Field& f, const View& v, double quality) {
    Factor fc;
    V3 vd;
    for (int a = 0; a < 3; ++a) vd[a] = v.d[a] / f.s[a];  // view direction in voxel units
    fc.c = 2;  // the principal axis: the largest component, ties to z, then x
    if (std::abs(vd[0]) > std::abs(vd[fc.c])) fc.c = 0;
    if (std::abs(vd[1]) > std::abs(vd[fc.c])) fc.c = 1;
    fc.p = permutation_for(fc.c);
    fc.na = f.n[fc.p.a];
    fc.nb = f.n[fc.p.b];
    fc.nc = f.n[fc.p.c];
    fc.sa = vd[fc.p.a] / vd[fc.c];
    fc.sb = vd[fc.p.b] / vd[fc.c];
    fc.q = std::clamp(std::isfinite(quality) ? quality : 1.0, 0.25, 16.0);
    const double off_a = std::max(0.0, (fc.nc - 1) * fc.sa), off_b = std::max(0.0, (fc.nc - 1) * fc.sb);
    fc.a0 = -off_a;
    fc.b0 = -off_b;
    fc.W = static_cast<int>(std::ceil((fc.na - 1 + std::abs(fc.sa) * (fc.nc - 1)) * fc.q)) + 2;
    fc.H = static_cast<int>(std::ceil((fc.nb - 1 + std::abs(fc.sb) * (fc.nc - 1)) * fc.q)) + 2;
    fc.back_to_front_k = vd[fc.c] > 0;
    const double la = fc.sa * f.s[fc.p.a], lb = fc.sb * f.s[fc.p.b], lc = f.s[fc.c];
    fc.k_len = std::sqrt(la * la + lb * lb + lc * lc) / f.d0;

    // Output pixel -> intermediate pixel: through the world point on the image
    // plane, along the view direction to the plane c = 0.
    auto map = [&](double col, double row, double& x, double& y) {
        const V3 P = (v.nx(col) * v.S) * v.r + (v.ny(row) * v.S) * v.u;
        V3 qv;
        for (int a = 0; a < 3; ++a) qv[a] = f.voxel(a, P[a]);
        const double t = qv[fc.c] / vd[fc.c];
        x = (qv[fc.p.a] - t * vd[fc.p.a] - fc.a0) * fc.q;
        y = (qv[fc.p.b] - t * vd[fc.p.b] - fc.b0) * fc.q;
    };
    double x00, y00, x10, y10, x01, y01;
    map(0, 0, x00, y00);
    map(1, 0, x10, y10);
    map(0, 1, x01, y01);
    fc.warp = {x10 - x00, x01 - x00, x00, y10 - y00, y01 - y00, y00, 0, 0, 1};
    return fc;
}

// Clip plane and probe, per slice row: the intermediate pixels [x0, x1] kept.
struct Limits {
    const Field& f;
    const Factor& fc;
    const Options& o;
    std::array<double, 3> pmin{}, pmax{};  // probe in voxel units

    Limits(const Field& field, const Factor& factor, const Options& opt) : f(field), fc(factor), o(opt) {
        if (!o.probe) return;
        for (int a = 0; a < 3; ++a) {
            const double u = f.voxel(a, o.probe->min[a]), w = f.voxel(a, o.probe->max[a]);
            pmin[a] = std::min(u, w);
            pmax[a] = std::max(u, w);
        }
    }
    bool slice_kept(int k) const { return !o.probe || (k >= pmin[fc.c] - eps && k <= pmax[fc.c] + eps); }
    bool row_kept(double b) const { return !o.probe || (b >= pmin[fc.p.b] - eps && b <= pmax[fc.p.b] + eps); }
    // Cuts [x0, x1] to the probe along a; `cut` receives the part the clip plane removes.
    void columns(int k, double b, double a0, int& x0, int& x1, int& cut0, int& cut1) const {
        cut0 = 0;
        cut1 = -1;
        const double q = fc.q;
        if (o.probe) {
            // clamped before the conversion: a probe may reach far beyond the volume
            x0 = std::max(x0, static_cast<int>(std::clamp(std::ceil((pmin[fc.p.a] - a0) * q - eps), -1e9, 1e9)));
            x1 = std::min(x1, static_cast<int>(std::clamp(std::floor((pmax[fc.p.a] - a0) * q + eps), -1e9, 1e9)));
        }
        if (!o.clip || x0 > x1) return;
        const V3 n = o.clip->normal;
        const double g0 = n[fc.p.a] * f.world(fc.p.a, a0) + n[fc.p.b] * f.world(fc.p.b, b) + n[fc.c] * f.world(fc.c, k);
        const double g1 = n[fc.p.a] * f.s[fc.p.a] / q, rest = o.clip->offset - g0;
        int k0 = x0, k1 = x1;  // kept
        if (g1 == 0) {
            if (rest < 0) k1 = k0 - 1;
        } else if (g1 > 0) {
            k1 = std::min(x1, static_cast<int>(std::floor(std::min(rest / g1, 1e9))));
        } else {
            k0 = std::max(x0, static_cast<int>(std::ceil(std::max(rest / g1, -1e9))));
        }
        if (k1 < k0) {
            cut0 = x0;
            cut1 = x1;
        } else if (k0 > x0) {
            cut0 = x0;
            cut1 = k0 - 1;
        } else if (k1 < x1) {
            cut0 = k1 + 1;
            cut1 = x1;
        }
        x0 = k0;
        x1 = k1;
    }
};

// One slice row's geometry for intermediate row y.
struct RowSample {
    int bi = 0, bstep = 0;  // first row and the offset to the second (0 when 1 row)
    float fb = 0;
    double b = 0;           // b coordinate (voxels), not clamped
    double a0 = 0;          // a at x = 0
    int x0 = 0, x1 = -1;    // intermediate pixels whose a lies within `reach` slabs of [0, na - 1]
};

// Samples up to `reach` slabs outside the box still count: the ray segment they
// stand for may cross a side face (they are sampled at the nearest voxels).
bool row_sample(const Factor& fc, int y, int k, double reach, RowSample& rs) {
    const double rb = reach * std::abs(fc.sb), ra = reach * std::abs(fc.sa);
    rs.b = y / fc.q + fc.b0 + k * fc.sb;
    if (rs.b < -rb - eps || rs.b > fc.nb - 1 + rb + eps) return false;
    const double b = std::clamp(rs.b, 0.0, static_cast<double>(fc.nb - 1));
    rs.bi = fc.nb > 1 ? std::min(static_cast<int>(b), fc.nb - 2) : 0;
    rs.fb = static_cast<float>(b - rs.bi);
    rs.bstep = fc.nb > 1 ? 1 : 0;
    rs.a0 = fc.a0 + k * fc.sa;
    rs.x0 = std::max(0, static_cast<int>(std::ceil((-ra - rs.a0) * fc.q - eps)));
    rs.x1 = std::min(fc.W - 1, static_cast<int>(std::floor((fc.na - 1 + ra - rs.a0) * fc.q + eps)));
    return rs.x0 <= rs.x1;
}

// Shrinks [u0, u1] to where lo <= p + u d <= hi.
inline void keep_inside(double p, double d, double lo, double hi, double& u0, double& u1) {
    if (d == 0) {
        if (p < lo - eps || p > hi + eps) u1 = u0 - 1;
        return;
    }
    double ua = (lo - p) / d, ub = (hi - p) / d;
    if (ua > ub) std::swap(ua, ub);
    u0 = std::max(u0, ua);
    u1 = std::min(u1, ub);
}

// a coordinate -> first column and weight of the second.
inline void column(const Factor& fc, double a, int& ai, float& fa) {
    a = std::clamp(a, 0.0, static_cast<double>(fc.na - 1));
    ai = fc.na > 1 ? std::min(static_cast<int>(a), fc.na - 2) : 0;
    fa = static_cast<float>(a - ai);
}

struct Scratch {
    std::vector<std::uint32_t> merged;  // voxel runs of the two rows
    std::vector<float> front;           // pre-integration: the buffer slice
    std::vector<float> cur;             // pre-integration: this slice's samples
    std::vector<float> col;             // one slice row blended along b (na values)
    std::vector<float> inner;           // sub-slab inner samples: (sub - 1) x W
    // Pre-integration, along the row: the pixels the previous slice covered,
    // its scalar range, its row sample and slice.
    int px0 = 0, px1 = -1;
    float prev_lo = 1, prev_hi = 0;
    RowSample prev;
    int prev_k = 0;
    int y = 0;                  // the intermediate row
    std::uint64_t samples = 0;  // RenderStats: samples taken
};

// Union of the runs of two rows (sorted, disjoint) into `out`, dilated by one
// voxel to the left (voxel v reaches the pixels whose first column is v - 1).
void merge_runs(const ClassifiedStack& s, std::size_t r0, std::size_t r1, bool two, std::vector<std::uint32_t>& out) {
    out.clear();
    const std::uint32_t* p = s.runs.data() + s.run_start[r0];
    const std::uint32_t* pe = s.runs.data() + s.run_start[r0 + 1];
    const std::uint32_t* q = two ? s.runs.data() + s.run_start[r1] : pe;
    const std::uint32_t* qe = two ? s.runs.data() + s.run_start[r1 + 1] : pe;
    while (p < pe || q < qe) {
        const std::uint32_t* n;
        if (q >= qe || (p < pe && p[0] <= q[0])) n = p, p += 2;
        else n = q, q += 2;
        const std::uint32_t b = n[0] > 0 ? n[0] - 1 : 0, e = n[1];
        if (!out.empty() && b <= out.back()) out.back() = std::max(out.back(), e);
        else out.insert(out.end(), {b, e});
    }
}

struct Job {
    const Field& f;
    const Factor& fc;
    const Options& o;
    const Limits& lim;
    Intermediate& im;
    float ert;
    int sub;  // pre-integration: sub-slabs per slab
};

// Slice k's row for intermediate row y, sampled within `reach` of the box and
// kept by the probe.
inline bool kept_row(const Job& j, int y, int k, double reach, RowSample& rs) {
    return j.lim.slice_kept(k) && row_sample(j.fc, y, k, reach, rs) && j.lim.row_kept(rs.b);
}

// alpha' / alpha for a segment of `frac` slabs: tables for the common cases.
struct Correction {
    const OpacityCorrection& full;
    const OpacityCorrection& half;
    double k_len;
    float ratio(float a, double frac) const {
        if (frac >= 1 - 1e-9) return full.ratio(a);
        if (std::abs(frac - 0.5) < 1e-9) return half.ratio(a);
        if (a >= 1) return 1;
        return static_cast<float>(-std::expm1(frac * k_len * std::log1p(-static_cast<double>(a))) / a);
    }
};

#if defined(__SSE2__)
// Four voxel components in 16-bit units as floats.
inline __m128 load_voxel(const std::uint16_t* v) {
    return _mm_cvtepi32_ps(_mm_unpacklo_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(v)), _mm_setzero_si128()));
}
inline __m128 load_voxel(const float* v) { return _mm_loadu_ps(v); }
#endif

// The inner loop of the standard shear-warp at one voxel per pixel: pixel i of
// `I` samples columns c0 + i and c0 + i + 1 of the voxel rows v0 and v1 with the
// row's constant weights (b: w0, w1 with the 1/65535 scale folded in; a: fa). The
// b-blend of a column serves two pixels, so each voxel is read once per row.
template <class Voxels>
inline int composite_run_q1(const Voxels& vx, typename Voxels::Row v0, typename Voxels::Row v1, int c0, float* I,
                            int count, float w0, float w1, float fa, const OpacityCorrection& corr, float ert) {
#if defined(__SSE2__)
    const __m128 W0 = _mm_set1_ps(w0), W1 = _mm_set1_ps(w1), FA = _mm_set1_ps(fa), GA = _mm_set1_ps(1 - fa);
    const __m128 one = _mm_set1_ps(1.0f);
    auto column = [&](int i) {
        return _mm_add_ps(_mm_mul_ps(W0, load_voxel(vx.at(v0, c0 + i))), _mm_mul_ps(W1, load_voxel(vx.at(v1, c0 + i))));
    };
    __m128 prev = column(0);
    int taken = 0;
    for (int i = 0; i < count; ++i) {
        const __m128 next = column(i + 1);
        float* px = I + 4 * i;
        if (px[3] < ert) {
            ++taken;
            const __m128 c = _mm_add_ps(_mm_mul_ps(GA, prev), _mm_mul_ps(FA, next));
            const float alpha = _mm_cvtss_f32(_mm_shuffle_ps(c, c, 0xff));
            if (alpha > 0) {
                const __m128 p = _mm_loadu_ps(px);
                const __m128 t = _mm_sub_ps(one, _mm_shuffle_ps(p, p, 0xff));
                const __m128 r = _mm_set1_ps(corr.ratio(std::min(alpha, 1.0f)));
                _mm_storeu_ps(px, _mm_add_ps(p, _mm_mul_ps(t, _mm_mul_ps(c, r))));
            }
        }
        prev = next;
    }
    return taken;
#else
    const float ga = 1 - fa;
    int taken = 0;
    for (int i = 0; i < count; ++i) {
        float* px = I + 4 * i;
        if (px[3] >= ert) continue;
        ++taken;
        const auto* a = vx.at(v0, c0 + i);
        const auto* a1 = vx.at(v0, c0 + i + 1);
        const auto* b = vx.at(v1, c0 + i);
        const auto* b1 = vx.at(v1, c0 + i + 1);
        float c[4];
        for (int e = 0; e < 4; ++e)
            c[e] = ga * (w0 * a[e] + w1 * b[e]) + fa * (w0 * a1[e] + w1 * b1[e]);
        if (c[3] <= 0) continue;
        const float r = corr.ratio(std::min(c[3], 1.0f));
        composite_under(px, c[0] * r, c[1] * r, c[2] * r, c[3] * r);
    }
    return taken;
#endif
}

// Standard shear-warp: pre-classified slices, bilinear, opacity-corrected.
// Slice k stands for the ray segment c in [k - 1/2, k + 1/2], cut to the box.
template <class Voxels>
struct StandardOp {
    static constexpr bool front_to_back = true, terminates = true;
    static constexpr double reach = 0.5;  // slabs beyond the box a sample still stands for
    const Job& j;
    const ClassifiedStack& s;
    const Voxels& vx;
    const Correction& corr;

    void begin_row(int, float*, Scratch&) const {}
    void slice(int k, const RowSample* row, float* I, int alo, int ahi, Scratch& sc) const {
        if (!row) return;
        const RowSample& rs = *row;
        const Factor& fc = j.fc;
        const double iq = 1.0 / fc.q, half_sa = 0.5 * std::abs(fc.sa);
        double u0 = std::max(-0.5, -static_cast<double>(k)), u1 = std::min(0.5, fc.nc - 1.0 - k);
        keep_inside(rs.b, fc.sb, 0, fc.nb - 1, u0, u1);
        if (!(u1 > u0 + 1e-9)) return;
        const double row_frac = u1 - u0;
        // Pixels whose whole segment lies inside along a.
        const int xi0 = static_cast<int>(std::ceil((half_sa - rs.a0) * fc.q - eps));
        const int xi1 = static_cast<int>(std::floor((fc.na - 1 - half_sa - rs.a0) * fc.q + eps));
        int x0 = std::max(rs.x0, alo), x1 = std::min(rs.x1, ahi), cut0, cut1;
        j.lim.columns(k, rs.b, rs.a0, x0, x1, cut0, cut1);
        if (x0 > x1) return;
        const typename Voxels::Row r0 = vx.row(k, rs.bi), r1 = vx.row(k, rs.bi + rs.bstep);
        const bool two = rs.fb > 0 && rs.bstep;
        if (j.o.empty_space_skipping) merge_runs(s, s.row_id(k, rs.bi), s.row_id(k, rs.bi + rs.bstep), two, sc.merged);
        else sc.merged.assign({0u, static_cast<std::uint32_t>(s.na)});
        const float wb1 = rs.fb, wb0 = 1 - rs.fb, scale = 1.0f / 65535.0f;
        const int astep = fc.na > 1 ? 1 : 0;
        // The fast path: q = 1, a whole (or half) segment per sample,
        // both columns inside the slice.
        const OpacityCorrection* row_table = std::abs(row_frac - 1) < 1e-9     ? &corr.full
                                             : std::abs(row_frac - 0.5) < 1e-9 ? &corr.half
                                                                               : nullptr;
        const bool fast = fc.q == 1 && row_table && fc.na > 1;
        const int ia0 = static_cast<int>(std::floor(rs.a0));
        const float fa0 = static_cast<float>(rs.a0 - ia0);
        const int fxi0 = std::max(xi0, -ia0), fxi1 = std::min(xi1, fc.na - 2 - ia0);
        for (std::size_t m = 0; m < sc.merged.size(); m += 2) {
            const double va = sc.merged[m], vb = sc.merged[m + 1];
            // Runs touching the first or last voxel also reach the samples beyond the box.
            const int lo = va <= 0 ? x0 : std::max(x0, static_cast<int>(std::floor((va - rs.a0) * fc.q)));
            const int hi = vb >= s.na ? x1 : std::min(x1, static_cast<int>(std::ceil((vb - rs.a0) * fc.q)));
            auto generic = [&](int x) {
                float* px = I + 4 * x;
                const double a = x * iq + rs.a0;
                int ai;
                float fa;
                column(fc, a, ai, fa);
                const auto* v00 = vx.at(r0, ai);
                const auto* v01 = vx.at(r0, ai + astep);
                const auto* v10 = vx.at(r1, ai);
                const auto* v11 = vx.at(r1, ai + astep);
                const float w00 = wb0 * (1 - fa), w01 = wb0 * fa, w10 = wb1 * (1 - fa), w11 = wb1 * fa;
                float c[4];
                for (int e = 0; e < 4; ++e)
                    c[e] = (w00 * v00[e] + w01 * v01[e] + w10 * v10[e] + w11 * v11[e]) * scale;
                if (c[3] <= 0) return;
                double frac = row_frac;
                if (x < xi0 || x > xi1) {  // the segment crosses a side face along a
                    double v0u = u0, v1u = u1;
                    keep_inside(a, fc.sa, 0, fc.na - 1, v0u, v1u);
                    frac = v1u - v0u;
                    if (!(frac > 1e-9)) return;
                }
                const float r = corr.ratio(std::min(c[3], 1.0f), frac);
                composite_under(px, c[0] * r, c[1] * r, c[2] * r, c[3] * r);
            };
            std::uint64_t& taken = sc.samples;
            if (!fast) {
                for (int x = lo; x <= hi; ++x)
                    if (I[4 * x + 3] < j.ert) generic(x), ++taken;
                continue;
            }
            // One voxel per pixel (q = 1): the same weights for the whole row.
            const int flo = std::max(lo, fxi0), fhi = std::min(hi, fxi1);
            for (int x = lo; x < std::min(flo, hi + 1); ++x)
                if (I[4 * x + 3] < j.ert) generic(x), ++taken;
            if (flo <= fhi)
                taken += composite_run_q1(vx, r0, r1, flo + ia0, I + 4 * flo, fhi - flo + 1, wb0 * scale, wb1 * scale,
                                          fa0, *row_table, j.ert);
            for (int x = std::max(fhi + 1, lo); x <= hi; ++x)
                if (I[4 * x + 3] < j.ert) generic(x), ++taken;
        }
    }
    void end_row(float*, Scratch&) const {}
};

// Bilinear scalar of a slice row at a (clamped to the slice).
inline float scalar_at(const Factor& fc, const float* r0, const float* r1, float wb0, float wb1, double a) {
    int ai;
    float fa;
    column(fc, a, ai, fa);
    const int as = fc.na > 1 ? 1 : 0;
    return wb0 * ((1 - fa) * r0[ai] + fa * r0[ai + as]) + wb1 * ((1 - fa) * r1[ai] + fa * r1[ai + as]);
}

inline void preint_lookup(const PreintTable& tab, bool bilinear, float sf, float sb, float c[4]) {
    const int n1 = tab.n - 1;
    const float fi = std::clamp(sf, 0.0f, 1.0f) * n1, fj = std::clamp(sb, 0.0f, 1.0f) * n1;
    if (bilinear) {
        const int i0 = std::min(static_cast<int>(fi), n1 - 1), j0 = std::min(static_cast<int>(fj), n1 - 1);
        const float u = fi - i0, w = fj - j0;
        const float* e00 = tab.entry(i0, j0);
        const float* e01 = e00 + 4;
        const float* e10 = e00 + 4 * tab.n;
        const float* e11 = e10 + 4;
        for (int e = 0; e < 4; ++e)
            c[e] = (1 - u) * ((1 - w) * e00[e] + w * e01[e]) + u * ((1 - w) * e10[e] + w * e11[e]);
    } else {
        const float* e0 = tab.entry(static_cast<int>(fi + 0.5f), static_cast<int>(fj + 0.5f));
        for (int e = 0; e < 4; ++e) c[e] = e0[e];
    }
}

// out[x] for x in [x0, x1]: the row `col` (na values) linear at a = x / q + a0,
// clamped to the slice.
inline void lerp_row(const Factor& fc, const float* col, double a0, int x0, int x1, float* out) {
    const double iq = 1.0 / fc.q, hi = fc.na - 1;
    if (fc.na < 2) {
        for (int x = x0; x <= x1; ++x) out[x] = col[0];
        return;
    }
    // Pixels whose a lies in [0, na - 1): no clamp, float positions (error ~1e-5 voxel).
    const int in0 = std::max(x0, static_cast<int>(std::ceil(-a0 * fc.q))),
              in1 = std::min(x1, static_cast<int>(std::ceil((hi - a0) * fc.q)) - 1);
    auto clamped = [&](int x) {
        const double a = std::clamp(x * iq + a0, 0.0, hi);
        const int ai = std::min(static_cast<int>(a), fc.na - 2);
        const float f = static_cast<float>(a - ai);
        out[x] = col[ai] + f * (col[ai + 1] - col[ai]);
    };
    int x = x0;
    for (; x <= x1 && x < in0; ++x) clamped(x);
    const float fiq = static_cast<float>(iq), fa0 = static_cast<float>(a0 + in0 * iq);
    for (; x <= in1; ++x) {
        float a = fa0 + static_cast<float>(x - in0) * fiq;
        a = std::clamp(a, 0.0f, static_cast<float>(hi));  // float rounding at the ends
        const int ai = std::min(static_cast<int>(a), fc.na - 2);
        const float f = a - static_cast<float>(ai);
        out[x] = col[ai] + f * (col[ai + 1] - col[ai]);
    }
    for (; x <= x1; ++x) clamped(x);
}

// Bilinear scalar samples of one slice row (voxel rows r0, r1 with weights w0, w1).
inline void sample_row(const Factor& fc, const float* r0, const float* r1, float w0, float w1, double a0, int x0,
                       int x1, std::vector<float>& col, float* out) {
    col.resize(fc.na);
    for (int a = 0; a < fc.na; ++a) col[a] = w0 * r0[a] + w1 * r1[a];
    lerp_row(fc, col.data(), a0, x0, x1, out);
}

// The table's premultiplied RGBA for the slab (sf, sb) composited under px.
inline void lookup_under(const PreintTable& tab, bool bilinear, float sf, float sb, float* px) {
    const int n1 = tab.n - 1;
    const float fi = std::clamp(sf, 0.0f, 1.0f) * n1, fj = std::clamp(sb, 0.0f, 1.0f) * n1;
#if defined(__SSE2__)
    __m128 c;
    if (bilinear) {
        const int i0 = std::min(static_cast<int>(fi), n1 - 1), j0 = std::min(static_cast<int>(fj), n1 - 1);
        const float u = fi - i0, w = fj - j0;
        const float* e00 = tab.entry(i0, j0);
        const float* e10 = e00 + 4 * tab.n;
        const __m128 W = _mm_set1_ps(w), U = _mm_set1_ps(u);
        const __m128 a0 = _mm_loadu_ps(e00), a1 = _mm_loadu_ps(e00 + 4);
        const __m128 b0 = _mm_loadu_ps(e10), b1 = _mm_loadu_ps(e10 + 4);
        const __m128 ra = _mm_add_ps(a0, _mm_mul_ps(W, _mm_sub_ps(a1, a0)));
        const __m128 rb = _mm_add_ps(b0, _mm_mul_ps(W, _mm_sub_ps(b1, b0)));
        c = _mm_add_ps(ra, _mm_mul_ps(U, _mm_sub_ps(rb, ra)));
    } else {
        c = _mm_loadu_ps(tab.entry(static_cast<int>(fi + 0.5f), static_cast<int>(fj + 0.5f)));
    }
    if (!(_mm_cvtss_f32(_mm_shuffle_ps(c, c, 0xff)) > 0)) return;
    const __m128 p = _mm_loadu_ps(px);
    const __m128 t = _mm_sub_ps(_mm_set1_ps(1.0f), _mm_shuffle_ps(p, p, 0xff));
    _mm_storeu_ps(px, _mm_add_ps(p, _mm_mul_ps(t, c)));
#else
    float c[4];
    preint_lookup(tab, bilinear, sf, sb, c);
    if (c[3] > 0) composite_under(px, c[0], c[1], c[2], c[3]);
#endif
}

// Pre-integrated shear-warp: slabs between consecutive slices, the previous
// slice's scalars kept per pixel (the buffer slice). A slab that crosses a side
// face of the box counts for the part inside.
struct PreintOp {
    static constexpr bool front_to_back = true, terminates = true;
    static constexpr double reach = 1.0;
    static constexpr float none = -1.0f;
    const Job& j;
    const ScalarStack& s;
    const PreintTable& tab;

    void begin_row(int y, float*, Scratch& sc) const {
        sc.y = y;
        sc.front.assign(j.fc.W, none);
        sc.cur.resize(j.fc.W);
        sc.px0 = 0;
        sc.px1 = -1;
        sc.prev_lo = 1;
        sc.prev_hi = 0;
        sc.prev = RowSample{};
        sc.prev_k = 0;
    }
    // Slice kk's row (none: not kept): the pixels [x0, x1] it covers (clip plane
    // and probe applied) and its stack rows' scalar range [lo, hi].
    struct SliceRow {
        RowSample rs;
        int x0 = 0, x1 = -1;
        float lo = 1, hi = 0;
    };
    SliceRow slice_row(int kk, const RowSample* row) const {
        SliceRow r;
        if (!row) return r;
        r.rs = *row;
        r.x0 = row->x0;
        r.x1 = row->x1;
        int cut0, cut1;
        j.lim.columns(kk, row->b, row->a0, r.x0, r.x1, cut0, cut1);
        const std::size_t ri = static_cast<std::size_t>(kk) * s.nb + row->bi;
        r.lo = std::min(s.row_min[ri], s.row_min[ri + row->bstep]);
        r.hi = std::max(s.row_max[ri], s.row_max[ri + row->bstep]);
        return r;
    }
    // Can the slab from slice kf (row rf, scalars [flo, fhi]) to slice kb (row
    // rb, [blo, bhi]) hold opacity? The rows' scalar ranges; with sub-slabs also
    // each slice at the other's rows, which the inner samples read.
    bool slab_visible(int kf, const RowSample& rf, float flo, float fhi, int kb, const RowSample& rb, float blo,
                      float bhi) const {
        float slab_lo = std::min(blo, flo), slab_hi = std::max(bhi, fhi);
        if (j.sub > 1 && rf.bi != rb.bi)
            for (const auto& [kk, bb] : {std::pair{kb, rf.bi}, std::pair{kf, rb.bi}})
                for (int e = 0; e <= rb.bstep; ++e) {
                    const std::size_t r = static_cast<std::size_t>(kk) * s.nb + bb + e;
                    slab_lo = std::min(slab_lo, s.row_min[r]);
                    slab_hi = std::max(slab_hi, s.row_max[r]);
                }
        return tab.any_visible(slab_lo, slab_hi);
    }
    void slice(int k, const RowSample* row, float* I, int alo, int ahi, Scratch& sc) const {
        const Factor& fc = j.fc;
        const double iq = 1.0 / fc.q;
        const bool bilinear = j.o.preint_bilinear;
        const int sub = j.sub;
        const SliceRow cur = slice_row(k, row);
        const RowSample& rs = cur.rs;
        const int x0 = cur.x0, x1 = cur.x1;
        const float lo = cur.lo, hi = cur.hi;
        for (int x = sc.px0; x <= sc.px1; ++x)  // pixels the slice no longer covers end their slab
            if (x < x0 || x > x1) sc.front[x] = none;
        if (x0 > x1) {
            sc.px0 = 0;
            sc.px1 = -1;
            return;
        }
        const bool visible =
            sc.px0 <= sc.px1 && slab_visible(sc.prev_k, sc.prev, sc.prev_lo, sc.prev_hi, k, rs, lo, hi);
        // This slice's scalars serve the slab before it and the one after it; when
        // neither can hold opacity they are not resampled (never read: a slab the
        // row test finds invisible makes no lookup).
        bool next_visible = false;
        const int kn = fc.back_to_front_k ? k - 1 : k + 1;
        if (!visible && kn >= 0 && kn < fc.nc) {
            RowSample rn;
            const SliceRow next = slice_row(kn, kept_row(j, sc.y, kn, reach, rn) ? &rn : nullptr);
            next_visible = next.x0 <= next.x1 && slab_visible(k, rs, lo, hi, kn, next.rs, next.lo, next.hi);
        }
        const float* r0 = s.row(k, rs.bi);
        const float* r1 = r0 + static_cast<std::size_t>(rs.bstep) * s.na;
        const float wb1 = rs.fb, wb0 = 1 - rs.fb;
        // The slab from the previous slice: its part inside along b (whole row),
        // and the pixels whose slab stays inside along a.
        double u0 = 0, u1 = 1;
        int xi0 = 0, xi1 = -1;
        if (visible) {
            keep_inside(sc.prev.b, rs.b - sc.prev.b, 0, fc.nb - 1, u0, u1);
            xi0 = static_cast<int>(std::ceil(std::max(-sc.prev.a0, -rs.a0) * fc.q - eps));
            xi1 = static_cast<int>(std::floor((fc.na - 1 - std::max(sc.prev.a0, rs.a0)) * fc.q + eps));
        }
        const bool any_slab = visible && u1 > u0 + 1e-9;
        // This slice's samples: the two voxel rows blended along b once, then
        // linear along a per pixel.
        if (visible || next_visible) sample_row(fc, r0, r1, wb0, wb1, rs.a0, x0, x1, sc.col, sc.cur.data());
        // Sub-slab i of `sub` ends on the trilinear sample at u = i / sub of the
        // slab: both slices bilinear at row b(u) and column a(u), mixed linearly.
        if (any_slab && sub > 1) {
            sc.inner.resize(static_cast<std::size_t>(sub - 1) * fc.W);
            for (int i = 1; i < sub; ++i) {
                const float u = static_cast<float>(i) / sub;
                const double bu = std::clamp(sc.prev.b + u * (rs.b - sc.prev.b), 0.0, fc.nb - 1.0);
                const int bi = fc.nb > 1 ? std::min(static_cast<int>(bu), fc.nb - 2) : 0;
                const float fb = static_cast<float>(bu - bi);
                const float* f0 = s.row(sc.prev_k, bi);
                const float* f1 = s.row(sc.prev_k, bi + rs.bstep);
                const float* b0 = s.row(k, bi);
                const float* b1 = s.row(k, bi + rs.bstep);
                sc.col.resize(fc.na);
                for (int aa = 0; aa < fc.na; ++aa)
                    sc.col[aa] = (1 - u) * ((1 - fb) * f0[aa] + fb * f1[aa]) + u * ((1 - fb) * b0[aa] + fb * b1[aa]);
                lerp_row(fc, sc.col.data(), sc.prev.a0 + u * (rs.a0 - sc.prev.a0), x0, x1,
                         sc.inner.data() + static_cast<std::size_t>(i - 1) * fc.W);
            }
        }
        const float vlo = tab.visible_lo, vhi = tab.visible_hi;
        const bool whole_b = u0 <= 1e-9 && u1 >= 1 - 1e-9;
        const int sx0 = std::max(x0, alo), sx1 = std::min(x1, ahi);
        for (int x = any_slab ? sx0 : sx1 + 1; x <= sx1; ++x) {
            const float sf = sc.front[x], sb = sc.cur[x];
            if (sf < 0) continue;
            if ((sf < vlo && sb < vlo) || (sf > vhi && sb > vhi)) {
                // Both ends on one side of the visible scalars: nothing to add when the
                // scalar is linear between them (one sub-slab). With sub-slabs it is
                // not (an oblique ray through a cell), so an inner sample may still
                // reach the visible range: the grazing rays of a steep TF.
                if (sub == 1) continue;
                bool low = sf < vlo, high = sf > vhi;
                for (int i = 1; i < sub; ++i) {
                    const float s_i = sc.inner[static_cast<std::size_t>(i - 1) * fc.W + x];
                    low = low && s_i < vlo;
                    high = high && s_i > vhi;
                }
                if (low || high) continue;
            }
            float* px = I + 4 * x;
            if (px[3] >= j.ert) continue;
            ++sc.samples;
            auto whole = [&] {  // the whole slab inside: its sub-slabs
                if (sub == 1) {
                    lookup_under(tab, bilinear, sf, sb, px);
                    return;
                }
                float s_prev = sf;
                for (int i = 1; i < sub; ++i) {
                    const float s_i = sc.inner[static_cast<std::size_t>(i - 1) * fc.W + x];
                    lookup_under(tab, bilinear, s_prev, s_i, px);
                    s_prev = s_i;
                }
                lookup_under(tab, bilinear, s_prev, sb, px);
            };
            if (whole_b && x >= xi0 && x <= xi1) {  // the tight path
                whole();
                continue;
            }
            double v0 = u0, v1 = u1;
            if (x < xi0 || x > xi1) {
                const double a = x * iq + rs.a0, af = x * iq + sc.prev.a0;
                keep_inside(af, a - af, 0, fc.na - 1, v0, v1);
                if (!(v1 > v0 + 1e-9)) continue;
            }
            if (v0 <= 1e-9 && v1 >= 1 - 1e-9) {
                whole();
                continue;
            }
            float c[4];
            // A slab cut by a side face: its scalar cut to the part inside, the
            // table (made for a whole sub-slab) shortened to that length.
            const float d = sb - sf;
            preint_lookup(tab, bilinear, sf + static_cast<float>(v0) * d, sf + static_cast<float>(v1) * d, c);
            if (c[3] > 0 && c[3] < 1) {
                const double a2 = -std::expm1((v1 - v0) * sub * std::log1p(-static_cast<double>(c[3])));
                const float r = static_cast<float>(a2 / c[3]);
                for (float& e : c) e *= r;
            }
            if (c[3] <= 0) continue;
            composite_under(px, c[0], c[1], c[2], c[3]);
        }
        if (visible || next_visible) std::copy(sc.cur.begin() + x0, sc.cur.begin() + x1 + 1, sc.front.begin() + x0);
        sc.px0 = x0;
        sc.px1 = x1;
        sc.prev = rs;
        sc.prev_k = k;
        sc.prev_lo = lo;
        sc.prev_hi = hi;
    }
    void end_row(float*, Scratch&) const {}
};

// Maximum-intensity projection: the largest bilinear scalar along each
// intermediate ray, then classified.
struct MipOp {
    static constexpr bool front_to_back = false, terminates = false;  // a maximum has no order
    static constexpr double reach = 0.0;
    const Job& j;
    const ScalarStack& s;
    const TfTable& lut;

    void begin_row(int, float*, Scratch& sc) const { sc.front.assign(j.fc.W, -1.0f); }
    void slice(int k, const RowSample* row, float*, int, int, Scratch& sc) const {
        if (!row) return;
        const RowSample& rs = *row;
        const Factor& fc = j.fc;
        const double iq = 1.0 / fc.q;
        int x0 = rs.x0, x1 = rs.x1, cut0, cut1;
        j.lim.columns(k, rs.b, rs.a0, x0, x1, cut0, cut1);
        const float* r0 = s.row(k, rs.bi);
        const float* r1 = r0 + static_cast<std::size_t>(rs.bstep) * s.na;
        const float wb1 = rs.fb, wb0 = 1 - rs.fb;
        for (int x = x0; x <= x1; ++x)
            sc.front[x] = std::max(sc.front[x], scalar_at(fc, r0, r1, wb0, wb1, x * iq + rs.a0));
        if (x0 <= x1) sc.samples += static_cast<std::uint64_t>(x1 - x0 + 1);
    }
    void end_row(float* I, Scratch& sc) const { lut.classify_maxima(sc.front.data(), j.fc.W, I); }
};

// The orthographic row driver: intermediate row y through the slices (front
// to back, or in k order where the operator's result has none), each slice
// row sampled within the operator's reach of the box and kept by the probe
// (else the operator sees no row); with early ray termination the pixels
// still open narrow, and the row ends when none is left.
template <class Op>
void composite_row(const Job& j, const Op& op, int y, Scratch& sc) {
    const Factor& fc = j.fc;
    float* I = j.im.row(y);
    op.begin_row(y, I, sc);
    int alo = 0, ahi = fc.W - 1;  // pixels not yet opaque
    for (int n = 0; n < fc.nc; ++n) {
        const int k = Op::front_to_back && fc.back_to_front_k ? fc.nc - 1 - n : n;
        RowSample rs;
        const bool kept = kept_row(j, y, k, Op::reach, rs);
        op.slice(k, kept ? &rs : nullptr, I, alo, ahi, sc);
        if constexpr (Op::terminates) {
            while (alo <= ahi && I[4 * alo + 3] >= j.ert) ++alo;
            while (ahi >= alo && I[4 * ahi + 3] >= j.ert) --ahi;
            if (alo > ahi) break;
        }
    }
    op.end_row(I, sc);
}

// RenderStats of a composited frame: the samples the workers took, the
// (pixel, slice) pairs whose ray crosses the box (within the mode's `reach` of
// slabs beyond it, where a segment still counts), the intermediate pixels.
void frame_stats(const Job& j, const std::vector<Scratch>& scratch, double reach, RenderStats& st) {
    st = RenderStats{};
    for (const Scratch& sc : scratch) st.samples += sc.samples;
    const Factor& fc = j.fc;
    for (int y = 0; y < fc.H; ++y)
        for (int k = 0; k < fc.nc; ++k) {
            RowSample rs;
            if (row_sample(fc, y, k, reach, rs)) st.samples_in_box += static_cast<std::uint64_t>(rs.x1 - rs.x0 + 1);
        }
    st.pixels = static_cast<std::uint64_t>(fc.W) * fc.H;
    for (std::size_t i = 3; i < st.pixels * 4; i += 4) {
        st.pixels_lit += j.im.rgba[i] > 0;
        st.pixels_opaque += j.im.rgba[i] >= j.ert;
    }
}

}  // namespace

WarpSetup composite_shearwarp_orthographic(const Options& o, SliceStacks& stacks, const SectionOf& section) {
    const Field& f = stacks.field();
    const View view = make_view(o.camera, o.width, o.height, f);
    // Quality 0 is the mode's default: 1.5 for pre-integration (with its 2 sub-slabs
    // per slab 41 dB on Marschner-Lobb 41^3 at 256^2, bench/RESULTS.md), else 1.
    const double quality = o.quality > 0 ? o.quality : o.mode == Mode::preintegrated ? 1.5 : 1.0;
    const Factor fc = factor(f, view, quality);
    WarpSetup setup;
    Intermediate& im = stacks.intermediate();
    if (fc.nc < 2 && o.mode != Mode::mip) {  // a flat box holds no segment of any ray
        im.reset(0, 0);
        setup.rows = {0, 0};
        return setup;
    }
    im.reset(fc.W, fc.H);
    setup.rows = section ? section(fc.H) : RowSection{};
    setup.rows.first = std::clamp(setup.rows.first, 0, fc.H);
    setup.rows.end = std::clamp(setup.rows.end, setup.rows.first, fc.H);
    const int y_first = setup.rows.first, y_end = setup.rows.end;
    const Limits lim(f, fc, o);
    const float ert = o.ert_threshold >= 1 || !(o.ert_threshold > 0) ? 2.0f : static_cast<float>(o.ert_threshold);
    // Pre-integration: quality q also cuts each slab into round(q) sub-slabs.
    const int sub = std::clamp(static_cast<int>(std::lround(fc.q)), 1, max_sub);
    const Job job{f, fc, o, lim, im, ert, sub};
    ThreadPool& pool = stacks.pool();
    std::vector<Scratch> scratch(pool.size());
    constexpr int rows_per_task = 4;
    const int tasks = (y_end - y_first + rows_per_task - 1) / rows_per_task;
    // Every row of the section through the operator's row driver, then the frame's RenderStats.
    auto rows = [&](const auto& op) {
        pool.run(tasks, [&](int t, int worker) {
            const int y0 = y_first + t * rows_per_task;
            for (int y = y0; y < std::min(y_end, y0 + rows_per_task); ++y) composite_row(job, op, y, scratch[worker]);
        });
        if (o.stats) frame_stats(job, scratch, std::decay_t<decltype(op)>::reach, *o.stats);
    };
    if (o.mode == Mode::shearwarp) {
        const ClassifiedStack& s = stacks.classified(fc.c);
        OpacityCorrection full, half;
        full.set(fc.k_len);
        half.set_half_of(full);
        const Correction corr{full, half, fc.k_len};
        with_voxels(s, [&](const auto& vx) {
            const StandardOp<std::decay_t<decltype(vx)>> op{job, s, vx, corr};
            rows(op);
        });
    } else if (o.mode == Mode::preintegrated) {
        const ScalarStack& s = stacks.scalars(fc.c);
        PreintTable& tab = stacks.preint(o.preint_table_size);
        tab.for_length(fc.k_len / sub, &pool);
        const PreintOp op{job, s, tab};
        rows(op);
    } else {
        const ScalarStack& s = stacks.scalars(fc.c);
        const TfTable& lut = stacks.classify_table();
        const MipOp op{job, s, lut};
        rows(op);
    }
    Footprint fp;
    fp.q = fc.q;
    fp.a0 = fc.a0;
    fp.b0 = fc.b0;
    fp.sa = fc.sa;
    fp.sb = fc.sb;
    fp.na = fc.na;
    fp.nb = fc.nb;
    fp.nc = fc.nc;
    setup.blank = false;
    setup.m = fc.warp;
    if (!o.probe && o.mode != Mode::mip) setup.footprint = fp;
    return setup;
}

Result<Image> render_shearwarp_orthographic(const Options& o, SliceStacks& stacks) {
    const WarpSetup setup = composite_shearwarp_orthographic(o, stacks, {});
    Image img;
    img.width = o.width;
    img.height = o.height;
    // The warp (affine here) writes every output pixel.
    img.rgba = stacks.take_image(static_cast<std::size_t>(o.width) * o.height * 4, setup.blank);
    if (setup.blank) return img;
    ThreadPool& pool = stacks.pool();
    if (o.gl_warp) {  // one textured quad (texture/texture_mode.h): no footprint rule
        if (Status s = gl_warp(stacks.intermediate(), setup.m, img); !s) return s.error();
    } else {
        warp(stacks.intermediate(), setup.m, img, pool, setup.footprint ? &*setup.footprint : nullptr);
    }
    const View view = make_view(o.camera, o.width, o.height, stacks.field());
    // The opaque cut face per output pixel, as the reference draws it: its edge
    // is a discontinuity that pre-classified slices and the warp would blur.
    if (o.clip && o.clip->opaque && o.mode != Mode::mip)
        draw_cut_face(stacks.values(), stacks.fine_table(), view, o, img, pool);
    return img;
}

}  // namespace volio::render
