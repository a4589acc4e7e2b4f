#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "model/dispatch.h"
#include "volio/ops.h"

namespace volio {

std::optional<Range> data_range(const Volume& v, std::uint32_t channel) {
    const std::size_t nch = v.spec.channels.size();
    if (channel >= nch) return std::nullopt;
    return visit_sample_type(v.spec.type, [&](auto tag) -> std::optional<Range> {
        using T = decltype(tag);
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (std::size_t f = 0; f < v.frames.size(); ++f) {
            auto s = v.samples<T>(f);
            if constexpr (std::is_floating_point_v<T>) {
                for (std::size_t i = channel; i < s.size(); i += nch) {
                    double x = static_cast<double>(s[i]);
                    if (!std::isfinite(x)) continue;
                    lo = std::min(lo, x);
                    hi = std::max(hi, x);
                }
            } else {
                T tlo = std::numeric_limits<T>::max(), thi = std::numeric_limits<T>::lowest();
                for (std::size_t i = channel; i < s.size(); i += nch) {
                    tlo = std::min(tlo, s[i]);
                    thi = std::max(thi, s[i]);
                }
                if (!s.empty()) {
                    lo = std::min(lo, static_cast<double>(tlo));
                    hi = std::max(hi, static_cast<double>(thi));
                }
            }
        }
        if (lo > hi) return std::nullopt;
        return Range{lo, hi};
    });
}

namespace {

template <class D>
D clamp_round(double x) {
    if constexpr (std::is_floating_point_v<D>) {
        return static_cast<D>(x);
    } else {
        constexpr double lo = static_cast<double>(std::numeric_limits<D>::lowest());
        constexpr double hi = static_cast<double>(std::numeric_limits<D>::max());
        if (std::isnan(x)) return std::numeric_limits<D>::lowest();
        if (x <= lo) return std::numeric_limits<D>::lowest();
        if (x >= hi) return std::numeric_limits<D>::max();
        return static_cast<D>(std::nearbyint(x));
    }
}

}  // namespace

Range requantised_mapping(const Spec& source, std::uint32_t channel, Range stored) {
    const bool from_float = is_float(source.type);
    // Not structured bindings: clang 14 (the fuzz build) cannot capture those.
    const auto natural = natural_range(source.type);
    const double src_lo = natural.first, src_hi = natural.second;
    const Range& m = source.channels.at(channel).mapped;
    const auto physical = [&](double x) {
        return from_float ? x : m.min + (x - src_lo) / (src_hi - src_lo) * (m.max - m.min);
    };
    const double width = from_float ? 1.0 : m.max - m.min;
    return stored.max > stored.min ? Range{physical(stored.min), physical(stored.max)}
                                   : Range{physical(stored.min), physical(stored.min) + width};
}

Result<Volume> convert_type(const Volume& v, SampleType target, std::optional<Range> range) {
    if (range && !(range->min < range->max) && !is_float(target))
        return make_error(Errc::usage, "", std::nullopt,
                          "--range needs MIN < MAX, got " + std::to_string(range->min) + " " +
                              std::to_string(range->max));
    Range r;
    if (range) {
        r = *range;
    } else {
        bool any = false;
        for (std::uint32_t c = 0; c < v.spec.channel_count(); ++c) {
            if (auto dr = data_range(v, c)) {
                r = any ? Range{std::min(r.min, dr->min), std::max(r.max, dr->max)} : *dr;
                any = true;
            }
        }
        if (!any) r = Range{0.0, 0.0};
    }

    Spec s = v.spec;
    s.type = target;
    Volume out = Volume::allocate(s);
    const bool to_float = is_float(target);
    const auto nat = natural_range(target);
    const double tlo = nat.first, thi = nat.second;
    // Integer target: [r.min, r.max] -> [tlo, thi]; a degenerate range maps onto tlo.
    const double scale = (r.max > r.min) ? (thi - tlo) / (r.max - r.min) : 0.0;

    visit_sample_type(v.spec.type, [&](auto stag) {
        using S = decltype(stag);
        visit_sample_type(target, [&](auto dtag) {
            using D = decltype(dtag);
            for (std::size_t f = 0; f < v.frames.size(); ++f) {
                auto in = v.samples<S>(f);
                auto o = out.samples<D>(f);
                for (std::size_t i = 0; i < in.size(); ++i) {
                    double x = static_cast<double>(in[i]);
                    if (to_float) {
                        if (range && !std::isnan(x)) x = std::clamp(x, r.min, r.max);
                        o[i] = clamp_round<D>(x);
                    } else {
                        o[i] = clamp_round<D>(std::isnan(x) ? x : tlo + (x - r.min) * scale);
                    }
                }
            }
        });
    });

    // The channels now describe the new samples: an integer target spans its
    // full range; a float target keeps the values, so its range is the data's.
    // An integer target's mapping keeps the physical meaning: its full range
    // stands for what [r.min, r.max] stood for in the source (the source's
    // mapping for integers, the values themselves for floats).
    for (std::uint32_t c = 0; c < out.spec.channel_count(); ++c) {
        auto& ch = out.spec.channels[c];
        if (to_float) {
            if (auto dr = data_range(out, c)) ch.range = *dr;
            continue;
        }
        ch.range = Range{tlo, thi};
        ch.mapped = requantised_mapping(v.spec, c, r);
    }
    return out;
}

Result<Volume> select_frames(Volume v, std::uint64_t first, std::uint64_t count) {
    if (count == 0 || first >= v.spec.frames || count > v.spec.frames - first)
        return make_error(Errc::usage, "", std::nullopt,
                          (count == 0 ? std::string("no time steps asked")
                                      : "time steps " + std::to_string(first) + ".." +
                                            std::to_string(first + count - 1) + " asked") +
                              ", volume has 0.." + std::to_string(v.spec.frames - 1));
    Volume out;
    out.spec = std::move(v.spec);
    out.spec.frames = count;
    for (std::uint64_t f = first; f < first + count; ++f) out.frames.push_back(std::move(v.frames[f]));
    return out;
}

Result<Volume> select_channel(const Volume& v, std::uint32_t channel) {
    const std::uint32_t nch = v.spec.channel_count();
    if (channel >= nch)
        return make_error(Errc::usage, "", std::nullopt,
                          "channel " + std::to_string(channel) + " asked, volume has 0.." +
                              std::to_string(nch - 1));
    Spec s = v.spec;
    s.channels = {v.spec.channels[channel]};
    Volume out = Volume::allocate(s);
    const std::size_t ss = sample_size(v.spec.type);
    for (std::size_t f = 0; f < v.frames.size(); ++f) {
        const std::byte* in = v.frames[f].data() + channel * ss;
        std::byte* o = out.frames[f].data();
        const std::uint64_t n = v.spec.voxels_per_frame();
        for (std::uint64_t i = 0; i < n; ++i) std::memcpy(o + i * ss, in + i * nch * ss, ss);
    }
    return out;
}

}  // namespace volio
