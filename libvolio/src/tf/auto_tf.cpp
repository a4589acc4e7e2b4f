// The histogram transfer function and the named presets (volio/tf_auto.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "model/dispatch.h"
#include "volio/tf_auto.h"

namespace volio {

namespace {

constexpr std::size_t kBins = 256;
// Points at which classifies_nothing() looks: the renderer's classification table.
constexpr int kProbes = 4096;

Ramp ramp(float lo, float hi, float opacity) {
    return Ramp{.pos = (lo + hi) / 2, .width = hi - lo, .ascending = true, .opacity = opacity};
}

// The shortest side of the box in units of the smallest spacing (the TF's d0).
double shortest_side_in_d0(const Spec& s) {
    double d0 = 0, shortest = 0;
    for (int a = 0; a < 3; ++a) {
        const double sp = s.spacing[a] > 0 && std::isfinite(s.spacing[a]) ? s.spacing[a] : 1.0;
        const double side = static_cast<double>(s.dims[a]) * sp;
        d0 = a == 0 ? sp : std::min(d0, sp);
        shortest = a == 0 ? side : std::min(shortest, side);
    }
    return shortest / d0;
}

}  // namespace

Range tf_domain(const Spec& spec, std::uint32_t channel) {
    const Channel& c = spec.channels.at(channel);
    return is_float(spec.type) ? c.range : c.mapped;
}

namespace {

// Stored sample -> mapped units (integers: the full type range onto Channel::mapped).
struct ToMapped {
    double nat_lo, nat_span, m_lo, m_span;
    bool flt;
    double operator()(double raw) const { return flt ? raw : m_lo + (raw - nat_lo) / nat_span * m_span; }
};

ToMapped to_mapped(const Spec& s, std::uint32_t channel) {
    const auto [nat_lo, nat_hi] = natural_range(s.type);
    const Channel& c = s.channels.at(channel);
    return {nat_lo, nat_hi - nat_lo, c.mapped.min, c.mapped.max - c.mapped.min, is_float(s.type)};
}

// Calls fn(x, n) for the finite samples of the frame's channel, in mapped
// units: n samples of value x. One-byte types are counted first (256 calls,
// not one per voxel: a 1 GiB CT's histogram was seconds of double conversions).
template <class Fn>
void for_each_mapped(const Volume& v, std::uint64_t frame, std::uint32_t channel, Fn&& fn) {
    const Spec& s = v.spec;
    if (frame >= v.frames.size() || channel >= s.channels.size()) return;
    const ToMapped m = to_mapped(s, channel);
    visit_sample_type(s.type, [&](auto tag) {
        using T = decltype(tag);
        const auto samples = v.samples<T>(frame);
        const std::size_t nch = s.channels.size();
        if constexpr (sizeof(T) == 1) {
            std::array<std::uint64_t, 256> count{};
            for (std::size_t i = channel; i < samples.size(); i += nch)
                ++count[static_cast<std::uint8_t>(samples[i])];
            for (int b = 0; b < 256; ++b)
                if (count[b]) fn(m(static_cast<double>(static_cast<T>(b))), count[b]);
        } else {
            for (std::size_t i = channel; i < samples.size(); i += nch) {
                const double raw = static_cast<double>(samples[i]);
                if (std::isfinite(raw)) fn(m(raw), std::uint64_t{1});
            }
        }
    });
}

}  // namespace

std::optional<Range> tf_data_range(const Volume& v, std::uint64_t frame, std::uint32_t channel) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for_each_mapped(v, frame, channel, [&](double x, std::uint64_t) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
    });
    if (!(lo <= hi)) return std::nullopt;
    return Range{std::min(lo, hi), std::max(lo, hi)};  // a decreasing mapping flips them
}

Range tf_range(const Volume& v, std::uint64_t frame, std::uint32_t channel) {
    const Range dom = tf_domain(v.spec, channel);
    const auto r = tf_data_range(v, frame, channel);
    if (!r) return dom;
    // Float samples outside the channel's range render clamped to it.
    const double lo = std::max(r->min, std::min(dom.min, dom.max)), hi = std::min(r->max, std::max(dom.min, dom.max));
    return hi > lo ? Range{lo, hi} : dom;
}

Range preset_range(const Volume& v, std::uint64_t frame, std::uint32_t channel) {
    const Range r = tf_range(v, frame, channel);
    if (!(r.max > r.min)) return r;
    // The top: the upper edge of the bin (of 4096 over r) holding the
    // ceil(0.995 n)-th finite sample; a few outliers (a fieldmap's wrapped
    // phase at 4095 over data below 300) must not squeeze the data into the
    // preset's lowest tenth.
    constexpr std::size_t bins = 4096;
    std::vector<std::uint64_t> hist(bins, 0);
    std::uint64_t total = 0;
    const double width = r.max - r.min;
    for_each_mapped(v, frame, channel, [&](double x, std::uint64_t n) {
        const double u = (x - r.min) / width * bins;
        hist[static_cast<std::size_t>(std::clamp(u, 0.0, double(bins - 1)))] += n;
        total += n;
    });
    const auto need = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(0.995 * static_cast<double>(total))));
    std::uint64_t seen = 0;
    std::size_t b = 0;
    for (; b < bins; ++b)
        if ((seen += hist[b]) >= need) break;
    const double top = b + 1 >= bins ? r.max : r.min + width * static_cast<double>(b + 1) / bins;
    return Range{r.min, top};
}

float auto_opacity(const Spec& s) {
    return static_cast<float>(std::min(1.0, std::max(0.02, 4.0 / shortest_side_in_d0(s))));
}

TransferFunction default_transfer_function(const Volume& v, std::uint64_t frame, std::uint32_t channel) {
    const Spec& s = v.spec;
    // The histogram spans the data, not the type: 12-bit CT in uint16 or a dose
    // grid in uint32 would otherwise land in a few bins.
    const Range dom = tf_range(v, frame, channel);
    const double lo = dom.min, width = dom.max > dom.min ? dom.max - dom.min : 1.0;

    // Histogram of the channel in mapped units over the range (clamped).
    std::array<std::uint64_t, kBins> hist{};
    std::uint64_t total = 0;
    for_each_mapped(v, frame, channel, [&](double x, std::uint64_t n) {
        const double u = (x - lo) / width * kBins;
        hist[static_cast<std::size_t>(std::clamp(u, 0.0, double(kBins - 1)))] += n;
        total += n;
    });

    TransferFunction tf;
    tf.name = "auto";
    const float opacity = auto_opacity(s);
    const std::size_t first = total > 0 && hist[0] * 10 >= total ? 1 : 0;  // skip the background
    std::uint64_t kept = 0;
    for (std::size_t b = first; b < kBins; ++b) kept += hist[b];
    std::size_t b_lo = 0, b_hi = kBins;  // ramp over [b_lo, b_hi) bins
    if (kept > 0) {
        // The bins holding the median and the 99th percentile of the kept samples.
        auto bin_of = [&](double fraction) {
            const auto need = static_cast<std::uint64_t>(std::ceil(fraction * static_cast<double>(kept)));
            std::uint64_t seen = 0;
            for (std::size_t b = first; b < kBins; ++b) {
                seen += hist[b];
                if (seen >= std::max<std::uint64_t>(need, 1)) return b;
            }
            return kBins - 1;
        };
        b_lo = bin_of(0.5);
        b_hi = bin_of(0.99) + 1;
    }
    const auto at = [&](std::size_t b) { return static_cast<float>(lo + width * double(b) / kBins); };
    tf.widgets.push_back({"ramp", ramp(at(b_lo), at(b_hi), opacity)});
    return tf;
}

bool classifies_nothing(const TransferFunction& tf, Range domain) {
    const double lo = domain.min, hi = domain.max > domain.min ? domain.max : domain.min + 1.0;
    for (int i = 0; i < kProbes; ++i) {
        const double x = lo + (hi - lo) * i / (kProbes - 1);
        if (evaluate(tf, x, lo, hi).a > 0) return false;
    }
    // A widget narrower than the probes' spacing is seen at its centre.
    for (const NamedWidget& w : tf.widgets) {
        const double pos = std::visit([](const auto& x) { return static_cast<double>(x.pos); }, w.widget);
        if (pos >= lo && pos <= hi && evaluate(tf, pos, lo, hi).a > 0) return false;
    }
    return true;
}

std::span<const std::string_view> tf_preset_names() {
    static constexpr std::array<std::string_view, 4> names{"grey", "hot", "bone", "cool-warm"};
    return names;
}

std::optional<TransferFunction> tf_preset(std::string_view name, Range domain, float unit) {
    const auto op = [&](float factor) { return std::min(1.0f, factor * unit); };
    const double lo = domain.min, width = domain.max > domain.min ? domain.max - domain.min : 1.0;
    const auto at = [&](double u) { return static_cast<float>(lo + u * width); };
    TransferFunction tf;
    tf.name = std::string(name);
    if (name == "grey") {  // white, opacity growing with the value
        tf.widgets.push_back({"ramp", ramp(at(0.0), at(1.0), op(1))});
    } else if (name == "hot") {  // black body: red, yellow, white
        tf.colors = {{at(0.0), {0.5f, 0.0f, 0.0f}}, {at(0.4), {1.0f, 0.0f, 0.0f}},
                     {at(0.7), {1.0f, 1.0f, 0.0f}}, {at(1.0), {1.0f, 1.0f, 1.0f}}};
        tf.widgets.push_back({"ramp", ramp(at(0.1), at(1.0), op(2))});
    } else if (name == "bone") {  // the upper values nearly opaque (CT bone, bright MRI)
        tf.colors = {{at(0.5), {0.9f, 0.85f, 0.7f}}, {at(1.0), {1.0f, 1.0f, 1.0f}}};
        tf.widgets.push_back({"ramp", ramp(at(0.5), at(0.8), op(8))});
    } else if (name == "cool-warm") {  // diverging blue - grey - red, low opacity
        tf.colors = {{at(0.0), {0.23f, 0.3f, 0.75f}}, {at(0.5), {0.87f, 0.87f, 0.87f}},
                     {at(1.0), {0.7f, 0.02f, 0.15f}}};
        tf.widgets.push_back({"ramp", ramp(at(0.0), at(1.0), op(1))});
    } else {
        return std::nullopt;
    }
    return tf;
}

}  // namespace volio
