// The histogram transfer function and the named presets (volio/tf_auto.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "model/dispatch.h"
#include "volio/tf_auto.h"

namespace volio {

namespace {

constexpr std::size_t kBins = 256;

Ramp ramp(float lo, float hi, float opacity) {
    return Ramp{.pos = (lo + hi) / 2, .width = hi - lo, .ascending = true, .opacity = opacity};
}

// The longest side of the box in units of the smallest spacing (the TF's d0).
double longest_side_in_d0(const Spec& s) {
    double d0 = 0, longest = 0;
    for (int a = 0; a < 3; ++a) {
        const double sp = s.spacing[a] > 0 && std::isfinite(s.spacing[a]) ? s.spacing[a] : 1.0;
        d0 = a == 0 ? sp : std::min(d0, sp);
        longest = std::max(longest, static_cast<double>(s.dims[a]) * sp);
    }
    return longest / d0;
}

}  // namespace

Range tf_domain(const Spec& spec, std::uint32_t channel) {
    const Channel& c = spec.channels.at(channel);
    return is_float(spec.type) ? c.range : c.mapped;
}

TransferFunction default_transfer_function(const Volume& v, std::uint64_t frame, std::uint32_t channel) {
    const Spec& s = v.spec;
    const Range dom = tf_domain(s, channel);
    const double lo = dom.min, width = dom.max > dom.min ? dom.max - dom.min : 1.0;
    const auto [nat_lo, nat_hi] = natural_range(s.type);
    const Channel& c = s.channels[channel];
    const bool flt = is_float(s.type);

    // Histogram of the channel in mapped units over the domain (clamped).
    std::array<std::uint64_t, kBins> hist{};
    std::uint64_t total = 0;
    visit_sample_type(s.type, [&](auto tag) {
        using T = decltype(tag);
        const auto samples = v.samples<T>(frame);
        const std::size_t nch = s.channels.size();
        for (std::size_t i = channel; i < samples.size(); i += nch) {
            const double raw = static_cast<double>(samples[i]);
            if (!std::isfinite(raw)) continue;
            const double x = flt ? raw
                                 : c.mapped.min + (raw - nat_lo) / (nat_hi - nat_lo) * (c.mapped.max - c.mapped.min);
            const double u = (x - lo) / width * kBins;
            const auto bin = static_cast<std::size_t>(std::clamp(u, 0.0, double(kBins - 1)));
            ++hist[bin];
            ++total;
        }
    });

    TransferFunction tf;
    tf.name = "auto";
    const double side = longest_side_in_d0(s);
    const float opacity = static_cast<float>(std::min(1.0, std::max(0.02, 4.0 / side)));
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

std::span<const std::string_view> tf_preset_names() {
    static constexpr std::array<std::string_view, 4> names{"grey", "hot", "bone", "cool-warm"};
    return names;
}

std::optional<TransferFunction> tf_preset(std::string_view name, Range domain) {
    const double lo = domain.min, width = domain.max > domain.min ? domain.max - domain.min : 1.0;
    const auto at = [&](double u) { return static_cast<float>(lo + u * width); };
    TransferFunction tf;
    tf.name = std::string(name);
    if (name == "grey") {  // white, opacity growing with the value
        tf.widgets.push_back({"ramp", ramp(at(0.0), at(1.0), 0.1f)});
    } else if (name == "hot") {  // black body: red, yellow, white
        tf.colors = {{at(0.0), {0.5f, 0.0f, 0.0f}}, {at(0.4), {1.0f, 0.0f, 0.0f}},
                     {at(0.7), {1.0f, 1.0f, 0.0f}}, {at(1.0), {1.0f, 1.0f, 1.0f}}};
        tf.widgets.push_back({"ramp", ramp(at(0.1), at(1.0), 0.2f)});
    } else if (name == "bone") {  // the upper values nearly opaque (CT bone, bright MRI)
        tf.colors = {{at(0.5), {0.9f, 0.85f, 0.7f}}, {at(1.0), {1.0f, 1.0f, 1.0f}}};
        tf.widgets.push_back({"ramp", ramp(at(0.5), at(0.8), 0.8f)});
    } else if (name == "cool-warm") {  // diverging blue - grey - red, low opacity
        tf.colors = {{at(0.0), {0.23f, 0.3f, 0.75f}}, {at(0.5), {0.87f, 0.87f, 0.87f}},
                     {at(1.0), {0.7f, 0.02f, 0.15f}}};
        tf.widgets.push_back({"ramp", ramp(at(0.0), at(1.0), 0.1f)});
    } else {
        return std::nullopt;
    }
    return tf;
}

}  // namespace volio
