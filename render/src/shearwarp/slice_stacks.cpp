#include <algorithm>
#include <cmath>
#include <cstring>

#include "shearwarp_common.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace volio::render {

Permutation permutation_for(int c) {
    if (c == 0) return {1, 2, 0};
    if (c == 1) return {2, 0, 1};
    return {0, 1, 2};
}

Status SliceStacks::prepare(const Options& o) {
    pool_ = &ThreadPool::shared(resolve_threads(o.threads));
    budget_ = o.memory_budget;
    const bool same_field =
        field_ && field_->frame == o.frame && field_->channel == o.channel && opacity_unit_ == o.opacity_unit;
    if (!same_field) {
        auto f = make_field(volume_, o.frame, o.channel, false);  // t only when a mode needs it
        if (!f) return f.take_error();
        field_ = std::move(f.value());
        if (o.opacity_unit > 0 && std::isfinite(o.opacity_unit)) field_->d0 = o.opacity_unit;
        opacity_unit_ = o.opacity_unit;
    }
    if (!same_field || !have_tf_ || !(tf_ == o.tf)) {
        tf_ = o.tf;
        have_tf_ = true;
        classify_.reset();
        fine_.reset();
        for (auto& s : classified_) {
            if (same_field && s && s->indexed()) s->run_start.clear();  // the bytes stay; palette and runs go
            else s.reset();
        }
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
    if (!classify_) classify_ = make_tf_table(tf_, field_->lo, field_->hi, 4096, field_->dom_lo, field_->dom_hi);
    return *classify_;
}

const TfTable& SliceStacks::fine_table() {
    if (!fine_) fine_ = make_tf_table(tf_, field_->lo, field_->hi, 65537, field_->dom_lo, field_->dom_hi);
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

std::size_t ClassifiedStack::bytes() const {
    const std::size_t voxels = static_cast<std::size_t>(na) * nb * nc;
    std::size_t b = (run_start.capacity() + runs.capacity()) * sizeof(std::uint32_t) + palette.capacity() * sizeof(float);
    if (rgba) b += voxels * 4 * sizeof(std::uint16_t);
    if (owned_index) b += voxels;
    return b;
}

std::size_t SliceStacks::stack_bytes() const {
    std::size_t b = 0;
    for (const auto& s : classified_)
        if (s) b += s->bytes();
    for (const auto& s : scalars_)
        if (s) b += s->bytes();
    return b;
}

void SliceStacks::make_room(std::size_t bytes, int keep) {
    last_use_[keep] = ++tick_;
    if (budget_ == 0) return;
    auto held = [&](int i) -> std::size_t {
        if (i < 3) return classified_[i] && i != keep ? classified_[i]->bytes() : 0;
        return scalars_[i - 3] && i != keep ? scalars_[i - 3]->bytes() : 0;
    };
    for (;;) {
        std::size_t total = bytes;
        int oldest = -1;
        for (int i = 0; i < 6; ++i) {
            if (held(i) == 0) continue;
            total += held(i);
            if (oldest < 0 || last_use_[i] < last_use_[oldest]) oldest = i;
        }
        if (total <= budget_ || oldest < 0) return;
        if (oldest < 3) classified_[oldest].reset();
        else scalars_[oldest - 3].reset();
    }
}

namespace {

// The x and y stacks of 8-bit data: dst[(k nb + b) na + a] = the byte of stack
// voxel (a, b, k). Volume x is k (principal x) or b (principal y), never a: a
// plain loop would read each byte from another cache line, so the copy goes in
// tiles of 64 x 64 (64 source lines stay cached while their bytes are taken in
// turn), all cores over the remaining axis.
void permute_bytes(const std::uint8_t* src, std::size_t step, const std::size_t stride[3], Permutation p, int na,
                   int nb, int nc, std::uint8_t* dst, ThreadPool& pool) {
    const std::size_t sa = stride[p.a] * step, sb = stride[p.b] * step, sc = stride[p.c] * step;
    if (p.c == 2) {  // a = x: rows stay rows
        pool.run(nc, [&](int k, int) {
            for (int b = 0; b < nb; ++b) {
                const std::uint8_t* s = src + k * sc + b * sb;
                std::uint8_t* d = dst + (static_cast<std::size_t>(k) * nb + b) * na;
                for (int a = 0; a < na; ++a) d[a] = s[a * sa];
            }
        });
        return;
    }
    const bool x_is_k = p.c == 0;  // else x is b
    const int nu = x_is_k ? nc : nb, nw = x_is_k ? nb : nc;
    const std::size_t su = x_is_k ? sc : sb, sw = x_is_k ? sb : sc;
    constexpr int tile = 64;
    pool.run(nw, [&](int w, int) {
        for (int a0 = 0; a0 < na; a0 += tile) {
            const int a1 = std::min(na, a0 + tile);
            for (int u0 = 0; u0 < nu; u0 += tile) {
                const int u1 = std::min(nu, u0 + tile);
                for (int u = u0; u < u1; ++u) {
                    const std::size_t row = x_is_k ? static_cast<std::size_t>(u) * nb + w : static_cast<std::size_t>(w) * nb + u;
                    std::uint8_t* d = dst + row * na;
                    const std::uint8_t* s = src + w * sw + u * su;
                    for (int a = a0; a < a1; ++a) d[a] = s[a * sa];
                }
            }
        }
    });
}

// Skips 16 bytes at a time while all of them lie in [lo, hi] (byte values that
// are all transparent, or all not): most voxels of a CT lie in long stretches of
// air or tissue, and a table lookup per byte was a fifth of a first image.
inline int skip_in_range(const std::uint8_t* r, int a, int n, std::uint8_t lo, std::uint8_t hi) {
    if (lo > hi) return a;
#if defined(__SSE2__)
    const __m128i L = _mm_set1_epi8(static_cast<char>(lo)), H = _mm_set1_epi8(static_cast<char>(hi));
    while (a + 16 <= n) {
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(r + a));
        const __m128i in = _mm_and_si128(_mm_cmpeq_epi8(_mm_max_epu8(v, L), v), _mm_cmpeq_epi8(_mm_min_epu8(v, H), v));
        if (_mm_movemask_epi8(in) != 0xffff) break;
        a += 16;
    }
#endif
    while (a < n && r[a] >= lo && r[a] <= hi) ++a;
    return a;
}

// The runs of non-transparent voxels of every row, all cores over slices:
// scan(row (k, b), runs) appends the row's [begin, end) pairs.
template <class Scan>
void find_runs(ClassifiedStack& s, ThreadPool& pool, Scan&& scan) {
    const std::size_t rows = static_cast<std::size_t>(s.nc) * s.nb;
    std::vector<std::vector<std::uint32_t>> slice_runs(s.nc);
    std::vector<std::uint32_t> row_runs(rows);  // per row: where its runs begin in its slice's list
    pool.run(s.nc, [&](int k, int) {
        auto& runs = slice_runs[k];
        for (int b = 0; b < s.nb; ++b) {
            row_runs[s.row_id(k, b)] = static_cast<std::uint32_t>(runs.size());
            scan(k, b, runs);
        }
    });
    s.run_start.resize(rows + 1);
    std::size_t total = 0;
    for (int k = 0; k < s.nc; ++k) {
        for (int b = 0; b < s.nb; ++b) s.run_start[s.row_id(k, b)] = static_cast<std::uint32_t>(total + row_runs[s.row_id(k, b)]);
        total += slice_runs[k].size();
    }
    s.run_start[rows] = static_cast<std::uint32_t>(total);
    s.runs.clear();
    s.runs.reserve(total);
    for (auto& r : slice_runs) s.runs.insert(s.runs.end(), r.begin(), r.end());
}

}  // namespace

const ClassifiedStack& SliceStacks::classified(int axis) {
    if (classified_[axis] && !classified_[axis]->run_start.empty()) {
        last_use_[axis] = ++tick_;
        return *classified_[axis];
    }
    auto classify = [](const TfTable& lut, float t, const float* rgb, std::uint16_t* out) {
        float e[4];
        lut.lookup(t, e);
        const float* col = rgb ? rgb : e;
        const float al = e[3];
        for (int c = 0; c < 3; ++c)
            out[c] = static_cast<std::uint16_t>(std::clamp(col[c] * al, 0.0f, 1.0f) * 65535.0f + 0.5f);
        out[3] = static_cast<std::uint16_t>(al * 65535.0f + 0.5f);
    };
    const Permutation p = permutation_for(axis);
    const int na = field_->n[p.a], nb = field_->n[p.b], nc = field_->n[p.c];
    const std::size_t voxels = static_cast<std::size_t>(na) * nb * nc;
    const std::size_t rows = static_cast<std::size_t>(nc) * nb;
    const std::size_t stride[3] = {1, static_cast<std::size_t>(field_->n[0]),
                                   static_cast<std::size_t>(field_->n[0]) * field_->n[1]};
    // 8-bit data without colour channels: the stack holds the data bytes (the
    // volume's own along z), classified per byte value through the palette.
    if (field_->eight_bit && !field_->data_colour && field_->bytes) {
        const Field& f = *field_;
        const bool own = axis != 2 || f.byte_stride != 1;
        std::unique_ptr<ClassifiedStack>& slot = classified_[axis];
        // A new transfer function keeps the bytes: only palette and runs are made anew.
        if (!slot) {
            make_room(own ? voxels : 0, axis);
            slot = std::make_unique<ClassifiedStack>();
            ClassifiedStack& s = *slot;
            s.p = p;
            s.na = na;
            s.nb = nb;
            s.nc = nc;
            if (own) {
                s.owned_index.reset(static_cast<std::uint8_t*>(allocate_huge(voxels)));
                permute_bytes(f.bytes, f.byte_stride, stride, p, na, nb, nc, s.owned_index.get(), *pool_);
                s.index = s.owned_index.get();
            } else {
                s.index = f.bytes;
            }
        } else {
            make_room(0, axis);
        }
        ClassifiedStack& s = *slot;
        const TfTable& lut = classify_table();
        s.palette.assign(256 * 4, 0.0f);
        std::array<bool, 256> clear{};
        for (int v = 0; v < 256; ++v) {
            std::uint16_t e[4];
            classify(lut, f.t_of_byte[v], nullptr, e);
            for (int c = 0; c < 4; ++c) s.palette[4 * v + c] = e[c];
            clear[v] = e[3] == 0;
        }
        // The widest range of transparent byte values around 0 and of visible
        // ones around 255 (a ramp's two sides): skipped 16 bytes at a time.
        int clear_hi = -1, solid_lo = 256;
        while (clear_hi < 255 && clear[clear_hi + 1]) ++clear_hi;
        while (solid_lo > 0 && !clear[solid_lo - 1]) --solid_lo;
        const std::uint8_t zlo = 0, zhi = static_cast<std::uint8_t>(std::max(clear_hi, 0));
        const std::uint8_t olo = static_cast<std::uint8_t>(std::min(solid_lo, 255)), ohi = 255;
        const bool zero_range = clear_hi >= 0, solid_range = solid_lo <= 255;
        find_runs(s, *pool_, [&](int k, int b, std::vector<std::uint32_t>& runs) {
            const std::uint8_t* r = s.index_row(k, b);
            int a = 0;
            while (a < na) {
                for (;;) {  // transparent voxels
                    if (zero_range) a = skip_in_range(r, a, na, zlo, zhi);
                    if (a == na || !clear[r[a]]) break;
                    ++a;
                }
                if (a == na) break;
                const int begin = a;
                for (;;) {  // visible ones
                    if (solid_range) a = skip_in_range(r, a, na, olo, ohi);
                    if (a == na || clear[r[a]]) break;
                    ++a;
                }
                runs.push_back(static_cast<std::uint32_t>(begin));
                runs.push_back(static_cast<std::uint32_t>(a));
            }
        });
        return s;
    }
    const Field& f = values();
    const TfTable& lut = classify_table();
    make_room(voxels * 4 * sizeof(std::uint16_t), axis);
    auto st = std::make_unique<ClassifiedStack>();
    ClassifiedStack& s = *st;
    s.p = p;
    s.na = na;
    s.nb = nb;
    s.nc = nc;
    s.rgba.reset(static_cast<std::uint16_t*>(allocate_huge(rows * s.na * 4 * sizeof(std::uint16_t))));
    const std::size_t sa = stride[s.p.a], sb = stride[s.p.b], sc = stride[s.p.c];
    pool_->run(s.nc, [&](int k, int) {
        for (int b = 0; b < s.nb; ++b) {
            std::uint16_t* out = s.rgba.get() + s.row_id(k, b) * s.na * 4;
            const std::size_t base = sc * k + sb * b;
            for (int a = 0; a < s.na; ++a) {
                const std::size_t i = base + sa * a;
                classify(lut, f.t[i], f.data_colour ? &f.rgb[3 * i] : nullptr, out + 4 * a);
            }
        }
    });
    find_runs(s, *pool_, [&](int k, int b, std::vector<std::uint32_t>& runs) {
        const std::uint16_t* r = s.row(k, b);
        int a = 0;
        while (a < s.na) {
            while (a < s.na && r[4 * a + 3] == 0) ++a;
            if (a == s.na) break;
            const int begin = a;
            while (a < s.na && r[4 * a + 3] != 0) ++a;
            runs.push_back(static_cast<std::uint32_t>(begin));
            runs.push_back(static_cast<std::uint32_t>(a));
        }
    });
    classified_[axis] = std::move(st);
    return *classified_[axis];
}

const ScalarStack& SliceStacks::scalars(int axis) {
    if (scalars_[axis]) {
        last_use_[3 + axis] = ++tick_;
        return *scalars_[axis];
    }
    const Field& f = values();
    make_room(static_cast<std::size_t>(f.n[0]) * f.n[1] * f.n[2] * sizeof(float), 3 + axis);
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
    if (!preint_ || preint_->n != n) preint_ = std::make_unique<PreintTable>(make_preint_table(tf_, field_->lo, field_->hi, n, field_->dom_lo, field_->dom_hi));
    return *preint_;
}

void OpacityCorrection::set(double k) {
    // log2(1 - i/N) does not depend on the view: computed once per process.
    static const std::array<float, N> log2_transmit = [] {
        std::array<float, N> t{};
        for (int i = 0; i < N; ++i) t[i] = static_cast<float>(std::log2(1.0 - static_cast<double>(i) / N));
        return t;
    }();
    // Once per frame, so in float through the inline 2^x (a loop the compiler
    // vectorises; libm's expm1 took 7 % of a 41^3 frame): ratio to 4e-7.
    const float kf = static_cast<float>(k);
    table_[0] = kf;
    for (int i = 1; i < N; ++i)
        table_[i] = one_minus_exp2(kf * log2_transmit[i]) * (static_cast<float>(N) / static_cast<float>(i));
    table_[N] = 1.0f;
}

void OpacityCorrection::set_half_of(const OpacityCorrection& full) {
    table_[0] = 0.5f * full.table_[0];
    for (int i = 1; i <= N; ++i) {
        const float a = static_cast<float>(i) / N, r = full.table_[i];
        table_[i] = r / (1.0f + std::sqrt(std::max(0.0f, 1.0f - a * r)));
    }
}

}  // namespace volio::render
