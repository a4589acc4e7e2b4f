#include "field.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include "volio/render_modes.h"

namespace volio::render {

namespace {

Error usage(std::string msg) { return make_error(Errc::usage, "", std::nullopt, std::move(msg)); }

// Sample -> t in [0, 1] over [lo, hi] (integers: their natural range, so that
// t = 0..1 is the mapped interval). NaN and -inf go to 0, +inf to 1.
struct Normaliser {
    double lo, inv;
    float operator()(double v) const {
        double t = (v - lo) * inv;
        if (!(t > 0)) return 0.0f;  // NaN too
        if (t >= 1) return 1.0f;
        return static_cast<float>(t);
    }
};

Normaliser normaliser(const Spec& s, unsigned c) {
    double lo, hi;
    if (is_float(s.type)) {
        lo = s.channels[c].range.min;
        hi = s.channels[c].range.max;
    } else {
        std::tie(lo, hi) = natural_range(s.type);
    }
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) return {lo, 0.0};
    return {lo, 1.0 / (hi - lo)};
}

// Integers wider than 8 bits: the smallest and largest sample of the frame's
// channel, when they differ. t then spans the data rather than the type, so the
// classification tables (4096 entries over t) resolve a dose grid that fills a
// ten-thousandth of uint32's range. The TF still sees the same mapped values.
template <class T>
std::optional<std::pair<double, double>> wide_int_range(const Volume& v, std::uint64_t frame, unsigned channel) {
    if constexpr (std::is_floating_point_v<T> || sizeof(T) == 1) {
        return std::nullopt;
    } else {
        const std::size_t nc = v.spec.channels.size();
        const T* p = reinterpret_cast<const T*>(v.frames[frame].data());
        const std::size_t count = v.spec.voxels_per_frame();
        if (count == 0) return std::nullopt;
        T lo = p[channel], hi = p[channel];
        for (std::size_t i = 1; i < count; ++i) {
            const T x = p[i * nc + channel];
            lo = std::min(lo, x);
            hi = std::max(hi, x);
        }
        if (!(hi > lo)) return std::nullopt;
        return std::pair{static_cast<double>(lo), static_cast<double>(hi)};
    }
}

std::optional<std::pair<double, double>> data_extent(const Volume& v, std::uint64_t frame, unsigned channel) {
    switch (v.spec.type) {
        case SampleType::u16: return wide_int_range<std::uint16_t>(v, frame, channel);
        case SampleType::i16: return wide_int_range<std::int16_t>(v, frame, channel);
        case SampleType::u32: return wide_int_range<std::uint32_t>(v, frame, channel);
        case SampleType::i32: return wide_int_range<std::int32_t>(v, frame, channel);
        default: return std::nullopt;
    }
}

template <class T>
void fill(const Volume& v, std::uint64_t frame, unsigned channel, Field& f) {
    const Spec& s = v.spec;
    const std::size_t nc = s.channels.size(), count = f.t.size();
    const T* p = reinterpret_cast<const T*>(v.frames[frame].data());
    const Normaliser nt{f.raw_lo, f.raw_inv};
    if constexpr (sizeof(T) == 1) {  // the per-byte table: no conversion per voxel
        const auto* b = reinterpret_cast<const std::uint8_t*>(p);
        for (std::size_t i = 0; i < count; ++i) f.t[i] = f.t_of_byte[b[i * nc + channel]];
    } else {
        for (std::size_t i = 0; i < count; ++i) f.t[i] = nt(static_cast<double>(p[i * nc + channel]));
    }
    if (!f.data_colour) return;
    const Normaliser nr = normaliser(s, 0), ng = normaliser(s, 1), nb = normaliser(s, 2);
    for (std::size_t i = 0; i < count; ++i) {
        const T* q = p + i * nc;
        f.rgb[3 * i + 0] = nr(static_cast<double>(q[0]));
        f.rgb[3 * i + 1] = ng(static_cast<double>(q[1]));
        f.rgb[3 * i + 2] = nb(static_cast<double>(q[2]));
    }
}

}  // namespace

Result<Field> make_field(const Volume& v, std::uint64_t frame, unsigned channel, bool values) {
    const Spec& s = v.spec;
    if (Status c = check_channel(s, channel); !c) return c.error();
    if (frame >= v.frames.size())
        return usage("frame " + std::to_string(frame) + " asked, the volume has " +
                     std::to_string(v.frames.size()));
    if (v.frames[frame].size() != s.bytes_per_frame())
        return usage("frame " + std::to_string(frame) + " holds no voxels");
    Field f;
    for (int a = 0; a < 3; ++a) {
        if (s.dims[a] == 0 || s.dims[a] > (1u << 20)) return usage("volume dimensions out of range");
        f.n[a] = static_cast<int>(s.dims[a]);
        const double sp = s.spacing[a];
        f.s[a] = std::isfinite(sp) && sp > 0 ? sp : 1.0;  // a broken spacing renders as 1 mm
    }
    f.d0 = std::min({f.s[0], f.s[1], f.s[2]});
    const Channel& ch = s.channels[channel];
    const Normaliser nt = normaliser(s, channel);
    f.raw_lo = nt.lo;
    f.raw_inv = nt.inv;
    if (is_float(s.type)) {
        f.lo = ch.range.min;
        f.hi = ch.range.max;
    } else if (auto d = data_extent(v, frame, channel)) {
        // t over the data's samples [d.first, d.second]: the TF domain is their mapped values.
        const auto [nat_lo, nat_hi] = natural_range(s.type);
        const auto mapped = [&](double raw) {
            return ch.mapped.min + (raw - nat_lo) / (nat_hi - nat_lo) * (ch.mapped.max - ch.mapped.min);
        };
        f.raw_lo = d->first;
        f.raw_inv = 1.0 / (d->second - d->first);
        f.lo = mapped(d->first);
        f.hi = mapped(d->second);
    } else {
        f.lo = ch.mapped.min;
        f.hi = ch.mapped.max;
    }
    f.dom_lo = is_float(s.type) ? f.lo : ch.mapped.min;
    f.dom_hi = is_float(s.type) ? f.hi : ch.mapped.max;
    f.frame = frame;
    f.channel = channel;
    f.data_colour = s.channels.size() >= 3;
    f.eight_bit = s.type == SampleType::u8 || s.type == SampleType::i8;
    if (f.eight_bit) {
        f.bytes = reinterpret_cast<const std::uint8_t*>(v.frames[frame].data()) + channel;
        f.byte_stride = s.channels.size();
        for (int b = 0; b < 256; ++b)
            f.t_of_byte[b] = nt(s.type == SampleType::u8 ? static_cast<double>(b)
                                                         : static_cast<double>(static_cast<std::int8_t>(b)));
    }
    if (values) fill_values(v, f);
    return f;
}

void fill_values(const Volume& v, Field& f) {
    const Spec& s = v.spec;
    const std::size_t count = s.voxels_per_frame();
    if (f.t.size() == count) return;
    f.t.resize(count);
    if (f.data_colour) f.rgb.resize(3 * count);
    const std::uint64_t frame = f.frame;
    const unsigned channel = f.channel;
    switch (s.type) {
        case SampleType::u8: fill<std::uint8_t>(v, frame, channel, f); break;
        case SampleType::i8: fill<std::int8_t>(v, frame, channel, f); break;
        case SampleType::u16: fill<std::uint16_t>(v, frame, channel, f); break;
        case SampleType::i16: fill<std::int16_t>(v, frame, channel, f); break;
        case SampleType::u32: fill<std::uint32_t>(v, frame, channel, f); break;
        case SampleType::i32: fill<std::int32_t>(v, frame, channel, f); break;
        case SampleType::f32: fill<float>(v, frame, channel, f); break;
        case SampleType::f64: fill<double>(v, frame, channel, f); break;
    }
}

}  // namespace volio::render
