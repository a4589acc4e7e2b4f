#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "shearwarp_common.h"

namespace volio::render {

void HugeFree::operator()(void* p) const { std::free(p); }

void* allocate_huge(std::size_t bytes) {
    constexpr std::size_t huge = std::size_t{2} << 20;
    void* p = nullptr;
#if defined(__linux__)
    if (bytes >= huge) {
        const std::size_t rounded = (bytes + huge - 1) / huge * huge;
        p = std::aligned_alloc(huge, rounded);
        if (p) madvise(p, rounded, MADV_HUGEPAGE);  // a hint: ignored where THP is off
    }
#endif
    if (!p) p = std::malloc(bytes ? bytes : 1);
    if (!p) throw std::bad_alloc();
    return p;
}

Permutation permutation_for(int c) {
    if (c == 0) return {1, 2, 0};
    if (c == 1) return {2, 0, 1};
    return {0, 1, 2};
}

Status SliceStacks::prepare(const Options& o) {
    if (!pool_ || pool_->size() != resolve_threads(o.threads))
        pool_ = std::make_unique<ThreadPool>(resolve_threads(o.threads));
    const bool same_field = field_ && field_->frame == o.frame && field_->channel == o.channel;
    if (!same_field) {
        auto f = make_field(volume_, o.frame, o.channel, false);  // t only when a mode needs it
        if (!f) return f.take_error();
        field_ = std::move(f.value());
    }
    if (!same_field || !have_tf_ || !(tf_ == o.tf)) {
        tf_ = o.tf;
        have_tf_ = true;
        classify_.reset();
        fine_.reset();
        for (auto& s : classified_) s.reset();
        preint_.reset();
    }
    if (!same_field)
        for (auto& s : scalars_) s.reset();
    return Status::success();
}

const Field& SliceStacks::values() {
    fill_values(volume_, *field_);
    return *field_;
}

const TfTable& SliceStacks::classify_table() {
    if (!classify_) classify_ = make_tf_table(tf_, field_->lo, field_->hi, 4096);
    return *classify_;
}

const TfTable& SliceStacks::fine_table() {
    if (!fine_) fine_ = make_tf_table(tf_, field_->lo, field_->hi, 65537);
    return *fine_;
}

namespace {

// Calls fn(k, b, a, voxel index) over a stack's rows of slice k, in stack order.
template <class Fn>
void for_slice(const Field& f, Permutation p, int k, Fn&& fn) {
    const std::size_t stride[3] = {1, static_cast<std::size_t>(f.n[0]),
                                   static_cast<std::size_t>(f.n[0]) * f.n[1]};
    const int na = f.n[p.a], nb = f.n[p.b];
    for (int b = 0; b < nb; ++b) {
        const std::size_t base = stride[p.c] * k + stride[p.b] * b;
        for (int a = 0; a < na; ++a) fn(b, a, base + stride[p.a] * a);
    }
}

}  // namespace

const ClassifiedStack& SliceStacks::classified(int axis) {
    if (classified_[axis]) return *classified_[axis];
    // 8-bit data without colour channels: one classification per byte value, read
    // straight from the volume's bytes (no float field).
    const bool per_byte = field_->eight_bit && !field_->data_colour && field_->bytes;
    const Field& f = per_byte ? *field_ : values();
    const TfTable& lut = classify_table();
    auto st = std::make_unique<ClassifiedStack>();
    st->p = permutation_for(axis);
    st->na = f.n[st->p.a];
    st->nb = f.n[st->p.b];
    st->nc = f.n[st->p.c];
    const std::size_t rows = static_cast<std::size_t>(st->nc) * st->nb;
    st->rgba.reset(static_cast<std::uint16_t*>(allocate_huge(rows * st->na * 4 * sizeof(std::uint16_t))));
    std::vector<std::vector<std::uint32_t>> slice_runs(st->nc);
    std::vector<std::uint32_t> row_runs(rows);  // per row: where its runs begin in its slice's list
    ClassifiedStack& s = *st;
    auto classify = [&lut](float t, const float* rgb, std::uint16_t* out) {
        float e[4];
        lut.lookup(t, e);
        const float* col = rgb ? rgb : e;
        const float al = e[3];
        for (int c = 0; c < 3; ++c)
            out[c] = static_cast<std::uint16_t>(std::clamp(col[c] * al, 0.0f, 1.0f) * 65535.0f + 0.5f);
        out[3] = static_cast<std::uint16_t>(al * 65535.0f + 0.5f);
    };
    std::array<std::uint64_t, 256> per_value{};  // 4 x u16 per byte value, as stored
    if (per_byte)
        for (int v = 0; v < 256; ++v) {
            std::uint16_t e[4];
            classify(f.t_of_byte[v], nullptr, e);
            std::memcpy(&per_value[v], e, 8);
        }
    const std::size_t stride[3] = {1, static_cast<std::size_t>(f.n[0]), static_cast<std::size_t>(f.n[0]) * f.n[1]};
    const std::size_t sa = stride[s.p.a], sb = stride[s.p.b], sc = stride[s.p.c];
    pool_->run(s.nc, [&](int k, int) {
        auto& runs = slice_runs[k];
        for (int b = 0; b < s.nb; ++b) {
            row_runs[s.row_id(k, b)] = static_cast<std::uint32_t>(runs.size());
            std::uint16_t* out = s.rgba.get() + s.row_id(k, b) * s.na * 4;
            const std::size_t base = sc * k + sb * b;
            if (per_byte) {
                const std::uint8_t* src = f.bytes;
                const std::size_t step = sa * f.byte_stride;
                const std::uint8_t* p = src + base * f.byte_stride;
                for (int a = 0; a < s.na; ++a, p += step) std::memcpy(out + 4 * a, &per_value[*p], 8);
            } else {
                for (int a = 0; a < s.na; ++a) {
                    const std::size_t i = base + sa * a;
                    classify(f.t[i], f.data_colour ? &f.rgb[3 * i] : nullptr, out + 4 * a);
                }
            }
            // Runs of non-transparent voxels.
            int a = 0;
            while (a < s.na) {
                while (a < s.na && out[4 * a + 3] == 0) ++a;
                if (a == s.na) break;
                const int begin = a;
                while (a < s.na && out[4 * a + 3] != 0) ++a;
                runs.push_back(static_cast<std::uint32_t>(begin));
                runs.push_back(static_cast<std::uint32_t>(a));
            }
        }
    });
    s.run_start.resize(rows + 1);
    std::size_t total = 0;
    for (int k = 0; k < s.nc; ++k) {
        for (int b = 0; b < s.nb; ++b) s.run_start[s.row_id(k, b)] = static_cast<std::uint32_t>(total + row_runs[s.row_id(k, b)]);
        total += slice_runs[k].size();
    }
    s.run_start[rows] = static_cast<std::uint32_t>(total);
    s.runs.reserve(total);
    for (auto& r : slice_runs) s.runs.insert(s.runs.end(), r.begin(), r.end());
    classified_[axis] = std::move(st);
    return *classified_[axis];
}

const ScalarStack& SliceStacks::scalars(int axis) {
    if (scalars_[axis]) return *scalars_[axis];
    const Field& f = values();
    auto st = std::make_unique<ScalarStack>();
    ScalarStack& s = *st;
    s.p = permutation_for(axis);
    s.na = f.n[s.p.a];
    s.nb = f.n[s.p.b];
    s.nc = f.n[s.p.c];
    const std::size_t rows = static_cast<std::size_t>(s.nc) * s.nb;
    s.t.resize(rows * s.na);
    s.row_min.assign(rows, 1.0f);
    s.row_max.assign(rows, 0.0f);
    pool_->run(s.nc, [&](int k, int) {
        for_slice(f, s.p, k, [&](int b, int a, std::size_t i) {
            const std::size_t r = static_cast<std::size_t>(k) * s.nb + b;
            const float v = f.t[i];
            s.t[r * s.na + a] = v;
            s.row_min[r] = std::min(s.row_min[r], v);
            s.row_max[r] = std::max(s.row_max[r], v);
        });
    });
    scalars_[axis] = std::move(st);
    return *scalars_[axis];
}

PreintTable& SliceStacks::preint(int n) {
    n = std::clamp(n, 2, 1024);
    if (!preint_ || preint_->n != n) preint_ = std::make_unique<PreintTable>(make_preint_table(tf_, field_->lo, field_->hi, n));
    return *preint_;
}

void OpacityCorrection::set(double k) {
    // log(1 - i/N) does not depend on the view: computed once per process.
    static const std::array<double, N> log_transmit = [] {
        std::array<double, N> t{};
        for (int i = 0; i < N; ++i) t[i] = std::log1p(-static_cast<double>(i) / N);
        return t;
    }();
    table_[0] = static_cast<float>(k);
    for (int i = 1; i < N; ++i) table_[i] = static_cast<float>(-std::expm1(k * log_transmit[i]) * N / i);
    table_[N] = 1.0f;
}

void OpacityCorrection::set_half_of(const OpacityCorrection& full) {
    table_[0] = 0.5f * full.table_[0];
    for (int i = 1; i <= N; ++i) {
        const double a = static_cast<double>(i) / N, r = full.table_[i];
        table_[i] = static_cast<float>(r / (1 + std::sqrt(std::max(0.0, 1 - a * r))));
    }
}

void Intermediate::reset(int width, int height) {
    w = width;
    h = height;
    rgba.assign(static_cast<std::size_t>(w) * h * 4, 0.0f);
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

void warp(const Intermediate& im, const std::array<double, 9>& m, Image& out, ThreadPool& pool,
          const Footprint* fp) {
    const bool affine = m[6] == 0 && m[7] == 0 && m[8] == 1;
    // Per intermediate row, the pixels whose rays cross the box: a neighbourhood
    // inside those spans needs no further test (the footprint is convex).
    std::vector<int> span_lo, span_hi;
    if (fp) {
        span_lo.resize(im.h);
        span_hi.resize(im.h);
        for (int y = 0; y < im.h; ++y) fp->row_span(y, span_lo[y], span_hi[y]);
    }
    auto all_inside = [&](int x0, int y0) {
        return y0 >= 0 && y0 + 1 < im.h && x0 >= span_lo[y0] && x0 + 1 <= span_hi[y0] && x0 >= span_lo[y0 + 1] &&
               x0 + 1 <= span_hi[y0 + 1];
    };
    // All four neighbours left or right of both rows' spans: a cheap test that
    // spares the exact one (Footprint::inside) for most pixels around the silhouette.
    auto all_outside = [&](int x0, int y0) {
        for (int yy = y0; yy <= y0 + 1; ++yy) {
            if (yy < 0 || yy >= im.h || span_lo[yy] > span_hi[yy]) continue;
            if (x0 + 1 >= span_lo[yy] && x0 <= span_hi[yy]) return false;
        }
        return true;
    };
    pool.run(out.height, [&](int r, int) {
        int c_begin = 0, c_end = out.width;  // affine: the columns that can map into the image
        if (affine) {
            double lo = -1e300, hi = 1e300;
            auto cut = [&](double slope, double at0, double limit) {  // -1 < at0 + slope c < limit
                if (slope == 0) {
                    if (!(at0 > -1 && at0 < limit)) hi = -1e300;
                    return;
                }
                double c0 = (-1 - at0) / slope, c1 = (limit - at0) / slope;
                if (c0 > c1) std::swap(c0, c1);
                lo = std::max(lo, c0);
                hi = std::min(hi, c1);
            };
            cut(m[0], m[1] * r + m[2], im.w);
            cut(m[3], m[4] * r + m[5], im.h);
            // one column of slack each side: the per-pixel test below stays exact
            c_begin = hi < lo ? out.width : static_cast<int>(std::clamp(std::floor(lo) - 1, 0.0, double(out.width)));
            c_end = hi < lo ? out.width : static_cast<int>(std::clamp(std::ceil(hi) + 2, 0.0, double(out.width)));
            if (c_end < c_begin) c_end = c_begin;
            std::fill(out.pixel(0, r), out.pixel(0, r) + 4 * c_begin, 0.0f);
            std::fill(out.pixel(0, r) + 4 * c_end, out.pixel(0, r) + 4 * out.width, 0.0f);
        }
        // Affine: x and y step by (m[0], m[3]) per column (sums of a few hundred
        // exact-enough doubles, far below a pixel's 1e-6).
        const double xr = m[1] * r + m[2], yr = m[4] * r + m[5];
        double xa = m[0] * c_begin + xr, ya = m[3] * c_begin + yr;
        for (int c = c_begin; c < c_end; ++c, xa += m[0], ya += m[3]) {
            double x = xa, y = ya;
            if (!affine) {
                const double w = m[6] * c + m[7] * r + m[8];
                if (!(w > 0)) continue;
                x /= w;
                y /= w;
            }
            float* px = out.pixel(c, r);
            if (!(x > -1 && y > -1 && x < im.w && y < im.h)) {
                px[0] = px[1] = px[2] = px[3] = 0;
                continue;
            }
            const int x0 = static_cast<int>(x + 1) - 1, y0 = static_cast<int>(y + 1) - 1;  // floor: x > -1
            const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
            if (x0 >= 0 && y0 >= 0 && x0 + 1 < im.w && y0 + 1 < im.h && (!fp || all_inside(x0, y0))) {
                // Inside the image and the footprint: the plain bilinear sample.
                const float* s0 = im.rgba.data() + (static_cast<std::size_t>(y0) * im.w + x0) * 4;
                const float* s1 = s0 + static_cast<std::size_t>(im.w) * 4;
                const float w00 = (1 - fy) * (1 - fx), w01 = (1 - fy) * fx, w10 = fy * (1 - fx), w11 = fy * fx;
#if defined(__SSE2__)
                const __m128 v = _mm_add_ps(
                    _mm_add_ps(_mm_mul_ps(_mm_set1_ps(w00), _mm_loadu_ps(s0)), _mm_mul_ps(_mm_set1_ps(w01), _mm_loadu_ps(s0 + 4))),
                    _mm_add_ps(_mm_mul_ps(_mm_set1_ps(w10), _mm_loadu_ps(s1)), _mm_mul_ps(_mm_set1_ps(w11), _mm_loadu_ps(s1 + 4))));
                _mm_storeu_ps(px, v);
#else
                for (int k = 0; k < 4; ++k) px[k] = w00 * s0[k] + w01 * s0[4 + k] + w10 * s1[k] + w11 * s1[4 + k];
#endif
                continue;
            }
            if (fp && all_outside(x0, y0)) {  // no neighbour's ray crosses the box: black
                px[0] = px[1] = px[2] = px[3] = 0;
                continue;
            }
            const Footprint* edge = fp && !all_inside(x0, y0) ? fp : nullptr;  // near the silhouette
            if (edge && !edge->inside(x, y)) {
                px[0] = px[1] = px[2] = px[3] = 0;
                continue;
            }
            float acc[4] = {0, 0, 0, 0}, wsum = 0;
            bool dropped = false;
            for (int j = 0; j < 2; ++j) {
                const int yy = y0 + j;
                if (yy < 0 || yy >= im.h) continue;
                const float wy = j ? fy : 1 - fy;
                for (int i = 0; i < 2; ++i) {
                    const int xx = x0 + i;
                    if (xx < 0 || xx >= im.w) continue;
                    const float w = wy * (i ? fx : 1 - fx);
                    if (edge && !edge->inside(xx, yy)) {
                        dropped = true;
                        continue;
                    }
                    const float* s = im.rgba.data() + (static_cast<std::size_t>(yy) * im.w + xx) * 4;
                    for (int k = 0; k < 4; ++k) acc[k] += w * s[k];
                    wsum += w;
                }
            }
            const float norm = dropped && wsum > 1e-6f ? 1.0f / wsum : 1.0f;  // only near the silhouette
            for (int k = 0; k < 4; ++k) px[k] = acc[k] * norm;
        }
    });
}

}  // namespace volio::render
