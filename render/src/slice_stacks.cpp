#include <algorithm>
#include <cmath>
#include <cstring>

#include "shearwarp_common.h"

namespace volio::render {

Permutation permutation_for(int c) {
    if (c == 0) return {1, 2, 0};
    if (c == 1) return {2, 0, 1};
    return {0, 1, 2};
}

Status SliceStacks::prepare(const Options& o) {
    pool_ = &ThreadPool::shared(resolve_threads(o.threads));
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

void Intermediate::reset(int width, int height) {
    w = width;
    h = height;
    resize_prefaulted(rgba, static_cast<std::size_t>(w) * h * 4);
    std::fill(rgba.begin(), rgba.end(), 0.0f);
}

}  // namespace volio::render
