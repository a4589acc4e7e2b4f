// The 2-D warp of the shear-warp factorisation (warp.h): output
// pixel -> intermediate image, bilinear, with the footprint rule at silhouettes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "warp.h"

#include "memory.h"

namespace volio::render {

void Intermediate::reset(int width, int height) {
    w = width;
    h = height;
    resize_prefaulted(rgba, static_cast<std::size_t>(w) * h * 4);
    std::fill(rgba.begin(), rgba.end(), 0.0f);
}

bool Footprint::inside(double x, double y) const {
    // u in [0, nc - 1] with a(u) in [0, na - 1] and b(u) in [0, nb - 1].
    double u0 = 0, u1 = nc - 1;
    auto keep = [&](double p, double d, double hi) {
        if (d == 0) {
            if (p < -1e-9 || p > hi + 1e-9) u1 = -1;
            return;
        }
        double ua = -p / d, ub = (hi - p) / d;
        if (ua > ub) std::swap(ua, ub);
        u0 = std::max(u0, ua);
        u1 = std::min(u1, ub);
    };
    keep(x / q + a0, sa, na - 1);
    keep(y / q + b0, sb, nb - 1);
    return u1 > u0;
}

void Footprint::row_span(int y, int& xlo, int& xhi) const {
    xlo = 1;
    xhi = 0;
    double u0 = 0, u1 = nc - 1;
    const double pb = y / q + b0;
    if (sb == 0) {
        if (pb < -1e-9 || pb > nb - 1 + 1e-9) return;
    } else {
        double ua = -pb / sb, ub = (nb - 1 - pb) / sb;
        if (ua > ub) std::swap(ua, ub);
        u0 = std::max(u0, ua);
        u1 = std::min(u1, ub);
    }
    if (u1 < u0) return;
    const double lo = std::min(-u0 * sa, -u1 * sa), hi = na - 1 + std::max(-u0 * sa, -u1 * sa);
    xlo = static_cast<int>(std::clamp(std::ceil(q * (lo - a0) - 1e-9), -1e9, 1e9));
    xhi = static_cast<int>(std::clamp(std::floor(q * (hi - a0) + 1e-9), -1e9, 1e9));
}

namespace {

// What an output pixel whose sample falls in intermediate cell (x0, y0) (its
// neighbours (x0..x0+1, y0..y0+1)) needs. Decided once per cell, not per pixel:
// at a few output pixels per voxel the per-pixel tests cost more than the sample.
enum Cell : std::uint8_t {
    black,     // no neighbour's ray crosses the box
    interior,  // all four neighbours in the image (and in the footprint): plain bilinear
    edge,      // at the image border or the silhouette: edge_pixel()
};

struct Warp {
    const float* src = nullptr;  // the intermediate image
    int w = 0, h = 0;
    std::array<double, 9> m{};
    bool affine = true;
    const Footprint* fp = nullptr;
    std::vector<int> span_lo, span_hi;  // with a footprint: per intermediate row, the pixels inside
    std::vector<std::uint8_t> cells;    // (w + 1) x (h + 1): cell (x0, y0) at (y0 + 1) (w + 1) + x0 + 1

    // All four neighbours inside both rows' spans (the footprint is convex).
    bool all_inside(int x0, int y0) const {
        return y0 >= 0 && y0 + 1 < h && x0 >= span_lo[y0] && x0 + 1 <= span_hi[y0] && x0 >= span_lo[y0 + 1] &&
               x0 + 1 <= span_hi[y0 + 1];
    }
    // All four neighbours left or right of both rows' spans.
    bool all_outside(int x0, int y0) const {
        for (int yy = y0; yy <= y0 + 1; ++yy) {
            if (yy < 0 || yy >= h || span_lo[yy] > span_hi[yy]) continue;
            if (x0 + 1 >= span_lo[yy] && x0 <= span_hi[yy]) return false;
        }
        return true;
    }

    void classify_cells() {
        if (fp) {
            span_lo.resize(h);
            span_hi.resize(h);
            for (int y = 0; y < h; ++y) fp->row_span(y, span_lo[y], span_hi[y]);
        }
        cells.resize(static_cast<std::size_t>(w + 1) * (h + 1));
        std::uint8_t* c = cells.data();
        for (int y0 = -1; y0 < h; ++y0)
            for (int x0 = -1; x0 < w; ++x0) {
                const bool in_image = x0 >= 0 && y0 >= 0 && x0 + 1 < w && y0 + 1 < h;
                *c++ = in_image && (!fp || all_inside(x0, y0)) ? interior
                       : fp && all_outside(x0, y0)             ? black
                                                               : edge;
            }
    }

    // Neighbours outside the image count as transparent black; with a
    // footprint, those whose ray misses the box are left out and the weights
    // of the others renormalised (silhouettes stay sharp).
    void edge_pixel(double x, double y, int x0, int y0, float fx, float fy, float* px) const {
        const Footprint* e = fp && !all_inside(x0, y0) ? fp : nullptr;
        if (e && !e->inside(x, y)) {
            px[0] = px[1] = px[2] = px[3] = 0;
            return;
        }
        float acc[4] = {0, 0, 0, 0}, wsum = 0;
        bool dropped = false;
        for (int j = 0; j < 2; ++j) {
            const int yy = y0 + j;
            if (yy < 0 || yy >= h) continue;
            const float wy = j ? fy : 1 - fy;
            for (int i = 0; i < 2; ++i) {
                const int xx = x0 + i;
                if (xx < 0 || xx >= w) continue;
                const float wt = wy * (i ? fx : 1 - fx);
                if (e && !e->inside(xx, yy)) {
                    dropped = true;
                    continue;
                }
                const float* s = src + (static_cast<std::size_t>(yy) * w + xx) * 4;
                for (int k = 0; k < 4; ++k) acc[k] += wt * s[k];
                wsum += wt;
            }
        }
        const float norm = dropped && wsum > 1e-6f ? 1.0f / wsum : 1.0f;
        for (int k = 0; k < 4; ++k) px[k] = acc[k] * norm;
    }

    // The plain bilinear sample of an interior cell.
    void interior_pixel(int x0, int y0, float fx, float fy, float* out) const {
        const float* s0 = src + (static_cast<std::size_t>(y0) * w + x0) * 4;
        const float* s1 = s0 + static_cast<std::size_t>(w) * 4;
#if defined(__SSE2__)
        const __m128 a = _mm_loadu_ps(s0), b = _mm_loadu_ps(s1);
        const __m128 vx = _mm_set1_ps(fx);
        const __m128 top = _mm_add_ps(a, _mm_mul_ps(vx, _mm_sub_ps(_mm_loadu_ps(s0 + 4), a)));
        const __m128 bot = _mm_add_ps(b, _mm_mul_ps(vx, _mm_sub_ps(_mm_loadu_ps(s1 + 4), b)));
        _mm_storeu_ps(out, _mm_add_ps(top, _mm_mul_ps(_mm_set1_ps(fy), _mm_sub_ps(bot, top))));
#else
        for (int k = 0; k < 4; ++k) {
            const float top = s0[k] + fx * (s0[4 + k] - s0[k]), bot = s1[k] + fx * (s1[4 + k] - s1[k]);
            out[k] = top + fy * (bot - top);
        }
#endif
    }

    void pixel(double x, double y, int x0, int y0, float* out) const {
        const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
        const std::uint8_t kind = cells[static_cast<std::size_t>(y0 + 1) * (w + 1) + x0 + 1];
        if (kind == interior) interior_pixel(x0, y0, fx, fy, out);
        else if (kind == black) out[0] = out[1] = out[2] = out[3] = 0;
        else edge_pixel(x, y, x0, y0, fx, fy, out);
    }

    // Output pixels [c0, c1) of row r of a projective warp; out points at pixel c0.
    void row(int r, int c0, int c1, float* out) const {
        const double xr = m[1] * r + m[2], yr = m[4] * r + m[5], wr = m[7] * r + m[8];
        for (int c = c0; c < c1; ++c, out += 4) {
            const double wc = m[6] * c + wr;
            if (!(wc > 0)) {  // behind the eye
                out[0] = out[1] = out[2] = out[3] = 0;
                continue;
            }
            const double x = (xr + m[0] * c) / wc, y = (yr + m[3] * c) / wc;
            if (!(x > -1 && y > -1 && x < w && y < h)) {
                out[0] = out[1] = out[2] = out[3] = 0;
                continue;
            }
            pixel(x, y, static_cast<int>(x + 1) - 1, static_cast<int>(y + 1) - 1, out);  // floor: x > -1
        }
    }

    // The same for an affine warp, with x + 1 and y + 1 stepped in 32.32 fixed
    // point: no float-integer conversions per pixel (the rounding of the step
    // adds up to 1e-7 pixel over 1000 columns).
    void row_affine(int r, int c0, int c1, float* out) const {
        constexpr double one = 4294967296.0;  // 2^32
        const double x_start = m[1] * r + m[2] + m[0] * c0 + 1, y_start = m[4] * r + m[5] + m[3] * c0 + 1;
        // columns() keeps every pixel within a pixel of the image: no overflow.
        std::int64_t X = std::llround(x_start * one), Y = std::llround(y_start * one);
        const std::int64_t dX = std::llround(m[0] * one), dY = std::llround(m[3] * one);
        const std::int64_t Xend = static_cast<std::int64_t>(w + 1) << 32, Yend = static_cast<std::int64_t>(h + 1) << 32;
        const std::uint8_t* cell = cells.data();
        const std::size_t stride = static_cast<std::size_t>(w) + 1;
        constexpr float frac = 1.0f / 16777216.0f;  // 2^-24: the top 24 bits of the fraction
        for (int c = c0; c < c1; ++c, out += 4, X += dX, Y += dY) {
            if (!(X > 0 && Y > 0 && X < Xend && Y < Yend)) {  // outside (-1, w) x (-1, h)
                out[0] = out[1] = out[2] = out[3] = 0;
                continue;
            }
            const int cx = static_cast<int>(X >> 32), cy = static_cast<int>(Y >> 32);  // x0 + 1, y0 + 1
            const float fx = static_cast<float>(static_cast<std::int32_t>((X & 0xffffffff) >> 8)) * frac;
            const float fy = static_cast<float>(static_cast<std::int32_t>((Y & 0xffffffff) >> 8)) * frac;
            const std::uint8_t kind = cell[cy * stride + cx];
            if (kind == interior) interior_pixel(cx - 1, cy - 1, fx, fy, out);
            else if (kind == black) out[0] = out[1] = out[2] = out[3] = 0;
            else edge_pixel(static_cast<double>(X) / one - 1, static_cast<double>(Y) / one - 1, cx - 1, cy - 1, fx, fy, out);
        }
    }

    // Affine: the columns of row r that can map into (-1, w) x (-1, h), with a
    // column of slack each side (row() tests every pixel exactly).
    void columns(int r, int width, int& c_begin, int& c_end) const {
        double lo = -1e300, hi = 1e300;
        auto cut = [&](double slope, double at0, double limit) {  // -1 < at0 + slope c < limit
            if (slope == 0) {
                if (!(at0 > -1 && at0 < limit)) hi = -1e300;
                return;
            }
            double t0 = (-1 - at0) / slope, t1 = (limit - at0) / slope;
            if (t0 > t1) std::swap(t0, t1);
            lo = std::max(lo, t0);
            hi = std::min(hi, t1);
        };
        cut(m[0], m[1] * r + m[2], w);
        cut(m[3], m[4] * r + m[5], h);
        c_begin = hi < lo ? width : static_cast<int>(std::clamp(std::floor(lo) - 1, 0.0, double(width)));
        c_end = hi < lo ? width : static_cast<int>(std::clamp(std::ceil(hi) + 2, 0.0, double(width)));
        if (c_end < c_begin) c_end = c_begin;
    }
};

}  // namespace

void warp(const Intermediate& im, const std::array<double, 9>& m, Image& out, ThreadPool& pool,
          const Footprint* fp) {
    Warp wp;
    wp.src = im.rgba.data();
    wp.w = im.w;
    wp.h = im.h;
    wp.m = m;
    wp.affine = m[6] == 0 && m[7] == 0 && m[8] == 1;
    wp.fp = fp;
    wp.classify_cells();
    // Blocks of rows, about 8 per thread: a task claimed is two atomic
    // operations on a line every thread writes, ~0.1 us each on 2 cores.
    const int rows_per_task = std::max(1, out.height / (8 * pool.size()));
    const int tasks = (out.height + rows_per_task - 1) / rows_per_task;
    pool.run(tasks, [&](int t, int) {
        for (int r = t * rows_per_task; r < std::min(out.height, (t + 1) * rows_per_task); ++r) {
            float* row = out.pixel(0, r);
            int c_begin = 0, c_end = out.width;
            if (wp.affine) {
                wp.columns(r, out.width, c_begin, c_end);
                std::fill(row, row + 4 * c_begin, 0.0f);
                std::fill(row + 4 * c_end, row + 4 * out.width, 0.0f);
            }
            if (wp.affine) wp.row_affine(r, c_begin, c_end, row + 4 * c_begin);
            else wp.row(r, c_begin, c_end, row + 4 * c_begin);
        }
    });
}

}  // namespace volio::render
