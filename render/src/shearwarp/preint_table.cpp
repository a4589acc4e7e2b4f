// The pre-integration table. The scalar is linear across a slab; the table
// holds, for the front and the back half of the segment from sf to sb, the
// mean extinction (from the exact integral of the extinction over the scalar)
// and the extinction-weighted mean colour. Opacity follows exactly for any slab
// length; colour is exact where it is constant over each half.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "shearwarp_common.h"

namespace volio::render {

namespace {

constexpr int fine_per_cell = 16;

struct Integrals {
    int m = 0;                  // fine samples over t in [0, 1]
    std::vector<double> tau;    // extinction per d0 at each sample
    std::vector<double> col;    // 3 per sample
    std::vector<double> T, K;   // prefix integrals of tau and tau * colour (K: 3 per sample)

    double at(const std::vector<double>& v, int stride, int c, double x) const {
        double p = std::clamp(x, 0.0, 1.0) * (m - 1);
        int i = std::min(static_cast<int>(p), m - 2);
        double f = p - i;
        return v[i * stride + c] + f * (v[(i + 1) * stride + c] - v[i * stride + c]);
    }
    // Mean extinction and colour of the scalar interval from x to y.
    void mean(double x, double y, float& tau_out, float* col_out) const {
        const double dt = at(T, 1, 0, y) - at(T, 1, 0, x);
        if (std::abs(y - x) < 1e-9 || std::abs(dt) < 1e-300) {
            const double mid = 0.5 * (x + y);
            tau_out = static_cast<float>(std::abs(y - x) < 1e-9 ? at(tau, 1, 0, mid) : 0.0);
            for (int c = 0; c < 3; ++c) col_out[c] = static_cast<float>(at(col, 3, c, mid));
            return;
        }
        tau_out = static_cast<float>(std::max(0.0, dt / (y - x)));
        for (int c = 0; c < 3; ++c)
            col_out[c] = static_cast<float>(std::clamp((at(K, 3, c, y) - at(K, 3, c, x)) / dt, 0.0, 1.0));
    }
};

}  // namespace

PreintTable make_preint_table(const TransferFunction& tf, double lo, double hi, int n, double dom_lo, double dom_hi) {
    Integrals in;
    in.m = (n - 1) * fine_per_cell + 1;
    const TfTable fine = make_tf_table(tf, lo, hi, in.m, dom_lo, dom_hi);
    in.tau.resize(in.m);
    in.col.resize(3 * in.m);
    in.T.assign(in.m, 0.0);
    in.K.assign(3 * in.m, 0.0);
    for (int i = 0; i < in.m; ++i) {
        const float* e = &fine.rgba[4 * i];
        in.tau[i] = -std::log1p(-std::min<double>(e[3], 1 - 1e-6));
        for (int c = 0; c < 3; ++c) in.col[3 * i + c] = e[c];
    }
    const double h = 1.0 / (in.m - 1);
    for (int i = 1; i < in.m; ++i) {  // trapezoid prefix sums
        in.T[i] = in.T[i - 1] + 0.5 * h * (in.tau[i - 1] + in.tau[i]);
        for (int c = 0; c < 3; ++c)
            in.K[3 * i + c] = in.K[3 * (i - 1) + c] +
                              0.5 * h * (in.tau[i - 1] * in.col[3 * (i - 1) + c] + in.tau[i] * in.col[3 * i + c]);
    }
    PreintTable t;
    t.n = n;
    const std::size_t cells = static_cast<std::size_t>(n) * n;
    t.tau.resize(2 * cells);
    t.colour.resize(6 * cells);
    t.visible.resize(cells);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const std::size_t e = static_cast<std::size_t>(i) * n + j;
            const double sf = static_cast<double>(i) / (n - 1), sb = static_cast<double>(j) / (n - 1);
            const double mid = 0.5 * (sf + sb);
            in.mean(sf, mid, t.tau[2 * e], &t.colour[6 * e]);
            in.mean(mid, sb, t.tau[2 * e + 1], &t.colour[6 * e + 3]);
            t.visible[e] = t.tau[2 * e] > 0 || t.tau[2 * e + 1] > 0;
        }
    int first = -1, last = -1;
    for (int i = 0; i < in.m; ++i)
        if (in.tau[i] > 0) {
            if (first < 0) first = i;
            last = i;
        }
    if (first >= 0) {
        const float cell = 1.0f / (n - 1), h1 = 1.0f / (in.m - 1);
        t.visible_lo = (first - 1) * h1 - cell;
        t.visible_hi = (last + 1) * h1 + cell;
    }
    t.visible_prefix.assign(static_cast<std::size_t>(n + 1) * (n + 1), 0);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            t.visible_prefix[(i + 1) * (n + 1) + j + 1] = t.visible[static_cast<std::size_t>(i) * n + j] +
                                                          t.visible_prefix[i * (n + 1) + j + 1] +
                                                          t.visible_prefix[(i + 1) * (n + 1) + j] -
                                                          t.visible_prefix[i * (n + 1) + j];
    return t;
}

bool PreintTable::any_visible(float lo, float hi) const {
    const int i0 = std::clamp(static_cast<int>(std::floor(lo * (n - 1))), 0, n - 1);
    const int i1 = std::clamp(static_cast<int>(std::ceil(hi * (n - 1))), 0, n - 1) + 1;
    const auto sum = visible_prefix[i1 * (n + 1) + i1] - visible_prefix[i0 * (n + 1) + i1] -
                     visible_prefix[i1 * (n + 1) + i0] + visible_prefix[i0 * (n + 1) + i0];
    return sum > 0;
}

namespace {

// 1 - e^(-y) for y >= 0, branch-free so that the loop over the table
// vectorises: 2^x by a degree-6 polynomial on [-1/2, 1/2] (relative error
// below 3e-7), absolute error of the result below 4e-7.
inline float one_minus_exp_neg(float y) {
    const float x = (y < 80.0f ? y : 80.0f) * -1.44269504f;  // log2(e^-y)
    const float n = (x + 12582912.0f) - 12582912.0f;  // round to nearest (1.5 * 2^23 trick)
    const float f = x - n;
    float p = 1.5353362e-4f;
    p = p * f + 1.3398874e-3f;
    p = p * f + 9.6181291e-3f;
    p = p * f + 5.5504109e-2f;
    p = p * f + 2.4022651e-1f;
    p = p * f + 6.9314718e-1f;
    p = p * f + 1.0f;
    // n >= -116: no underflow below the normal range
    const std::int32_t bits = std::bit_cast<std::int32_t>(p) + (static_cast<std::int32_t>(n) << 23);
    return 1.0f - std::bit_cast<float>(bits);
}

}  // namespace

#if defined(__SSE2__)
// The same for four values.
inline __m128 one_minus_exp_neg4(__m128 y) {
    const __m128 x = _mm_mul_ps(_mm_min_ps(y, _mm_set1_ps(80.0f)), _mm_set1_ps(-1.44269504f));
    const __m128 magic = _mm_set1_ps(12582912.0f);
    const __m128 n = _mm_sub_ps(_mm_add_ps(x, magic), magic);
    const __m128 f = _mm_sub_ps(x, n);
    __m128 p = _mm_set1_ps(1.5353362e-4f);
    p = _mm_add_ps(_mm_mul_ps(p, f), _mm_set1_ps(1.3398874e-3f));
    p = _mm_add_ps(_mm_mul_ps(p, f), _mm_set1_ps(9.6181291e-3f));
    p = _mm_add_ps(_mm_mul_ps(p, f), _mm_set1_ps(5.5504109e-2f));
    p = _mm_add_ps(_mm_mul_ps(p, f), _mm_set1_ps(2.4022651e-1f));
    p = _mm_add_ps(_mm_mul_ps(p, f), _mm_set1_ps(6.9314718e-1f));
    p = _mm_add_ps(_mm_mul_ps(p, f), _mm_set1_ps(1.0f));
    const __m128i bits = _mm_add_epi32(_mm_castps_si128(p), _mm_slli_epi32(_mm_cvtps_epi32(n), 23));
    return _mm_sub_ps(_mm_set1_ps(1.0f), _mm_castsi128_ps(bits));
}
#endif

void PreintTable::for_length(double k, ThreadPool* pool) {
    if (k == length && !rgba.empty()) return;
    length = k;
    const std::size_t cells = static_cast<std::size_t>(n) * n;
    rgba.resize(4 * cells);
    // Once per view (the slab length changes with the view): no branches, no libm.
    const float half = static_cast<float>(0.5 * k);
    const float* tp = tau.data();
    const float* cp = colour.data();
    float* op = rgba.data();
    // Rows of the table in parallel (a multiple of 4 entries each for the SSE loop).
    const int chunks = pool && n >= 64 ? 16 : 1;
    auto part = [&](int chunk, int) {
        const std::size_t begin = cells * chunk / chunks / 4 * 4;
        const std::size_t end = chunk + 1 == chunks ? cells : cells * (chunk + 1) / chunks / 4 * 4;
        std::size_t e = begin;
#if defined(__SSE2__)
        const __m128 h = _mm_set1_ps(half);
        for (; e + 4 <= end; e += 4) {
            const __m128 t01 = _mm_loadu_ps(tp + 2 * e), t23 = _mm_loadu_ps(tp + 2 * e + 4);
            alignas(16) float a1[4], a2[4];
            _mm_store_ps(a1, one_minus_exp_neg4(_mm_mul_ps(h, _mm_shuffle_ps(t01, t23, _MM_SHUFFLE(2, 0, 2, 0)))));
            _mm_store_ps(a2, one_minus_exp_neg4(_mm_mul_ps(h, _mm_shuffle_ps(t01, t23, _MM_SHUFFLE(3, 1, 3, 1)))));
            for (int i = 0; i < 4; ++i) {
                const float* c = cp + 6 * (e + i);
                float* o = op + 4 * (e + i);
                const float t1 = (1 - a1[i]) * a2[i];
                o[0] = c[0] * a1[i] + t1 * c[3];
                o[1] = c[1] * a1[i] + t1 * c[4];
                o[2] = c[2] * a1[i] + t1 * c[5];
                o[3] = a1[i] + t1;
            }
        }
#endif
        for (; e < end; ++e) {
            const float a1 = one_minus_exp_neg(half * tp[2 * e]), a2 = one_minus_exp_neg(half * tp[2 * e + 1]);
            const float* c = cp + 6 * e;
            float* o = op + 4 * e;
            const float t1 = (1 - a1) * a2;
            o[0] = c[0] * a1 + t1 * c[3];
            o[1] = c[1] * a1 + t1 * c[4];
            o[2] = c[2] * a1 + t1 * c[5];
            o[3] = a1 + t1;
        }
    };
    if (chunks > 1) pool->run(chunks, part);
    else part(0, 0);
}

}  // namespace volio::render
