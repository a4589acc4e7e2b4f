// The histogram transfer function and the named presets (volio/tf_auto.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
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

// Calls fn(raw, n) for the finite stored samples of the frame's channel: n
// samples of value raw, until fn returns false. One- and two-byte types are
// counted first (at most 65536 calls, not one per voxel: a CT's histogram was
// seconds of double conversions), in the order of their bit patterns.
template <class Fn>
void for_each_raw(const Volume& v, std::uint64_t frame, std::uint32_t channel, Fn&& fn) {
    const Spec& s = v.spec;
    if (frame >= v.frames.size() || channel >= s.channels.size()) return;
    visit_sample_type(s.type, [&](auto tag) {
        using T = decltype(tag);
        const auto samples = v.samples<T>(frame);
        const std::size_t nch = s.channels.size();
        if constexpr (sizeof(T) <= 2 && std::is_integral_v<T>) {
            using U = std::make_unsigned_t<T>;
            std::vector<std::uint64_t> count(std::size_t{1} << (8 * sizeof(T)), 0);
            for (std::size_t i = channel; i < samples.size(); i += nch) ++count[static_cast<U>(samples[i])];
            for (std::size_t b = 0; b < count.size(); ++b)
                if (count[b] && !fn(static_cast<double>(static_cast<T>(static_cast<U>(b))), count[b])) return;
        } else {
            for (std::size_t i = channel; i < samples.size(); i += nch) {
                const double raw = static_cast<double>(samples[i]);
                if (std::isfinite(raw) && !fn(raw, std::uint64_t{1})) return;
            }
        }
    });
}

// The same in mapped units: fn(x, n), all samples.
template <class Fn>
void for_each_mapped(const Volume& v, std::uint64_t frame, std::uint32_t channel, Fn&& fn) {
    if (channel >= v.spec.channels.size()) return;
    const ToMapped m = to_mapped(v.spec, channel);
    for_each_raw(v, frame, channel, [&](double raw, std::uint64_t n) {
        fn(m(raw), n);
        return true;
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

namespace {

// True when wherever two face-adjacent voxels differ, their values are next to
// each other in `values` (sorted): a quantised smooth field (a ramp of 32
// grey levels), not labels, where regions of any two values meet.
bool only_steps(const Volume& v, std::uint64_t frame, std::uint32_t channel, const std::vector<double>& values) {
    const Spec& s = v.spec;
    bool steps = true;
    visit_sample_type(s.type, [&](auto tag) {
        using T = decltype(tag);
        const auto samples = v.samples<T>(frame);
        const std::size_t nch = s.channels.size();
        const std::size_t nx = s.dims[0], ny = s.dims[1], nz = s.dims[2];
        const auto rank = [&](std::size_t i) -> long {
            const double x = static_cast<double>(samples[i * nch + channel]);
            if (!std::isfinite(x)) return -2;  // no value: no step to judge
            return static_cast<long>(std::lower_bound(values.begin(), values.end(), x) - values.begin());
        };
        std::vector<long> below(nx * ny, -2), row(nx, -2);  // ranks of the slice and row before
        for (std::size_t z = 0; z < nz && steps; ++z)
            for (std::size_t y = 0; y < ny && steps; ++y)
                for (std::size_t x = 0; x < nx; ++x) {
                    const long r = rank((z * ny + y) * nx + x);
                    const auto jump = [r](long q) { return r >= 0 && q >= 0 && (r > q + 1 || q > r + 1); };
                    if ((x > 0 && jump(row[x - 1])) || (y > 0 && jump(row[x])) || (z > 0 && jump(below[y * nx + x]))) {
                        steps = false;
                        break;
                    }
                    row[x] = r;  // row[x] held (x, y - 1) until now
                    below[y * nx + x] = r;
                }
    });
    return steps;
}

}  // namespace

std::optional<LabelSet> label_set(const Volume& v, std::uint64_t frame, std::uint32_t channel) {
    const Spec& s = v.spec;
    if (frame >= v.frames.size() || channel >= s.channels.size()) return std::nullopt;
    // The distinct values, given up at the first that is not an integer or one too many.
    std::vector<double> values;
    bool labels = true;
    double last = std::numeric_limits<double>::quiet_NaN();
    for_each_raw(v, frame, channel, [&](double x, std::uint64_t) {
        if (x == last) return true;  // wider types: label data comes in runs
        last = x;
        if (std::find(values.begin(), values.end(), x) != values.end()) return true;
        labels = values.size() < kMaxLabelValues && x == std::floor(x);
        values.push_back(x);
        return labels;
    });
    if (!labels || values.size() < 2) return std::nullopt;
    std::sort(values.begin(), values.end());
    if (values.size() > 2 && only_steps(v, frame, channel, values)) return std::nullopt;

    // The background: the value the box's six faces hold most (ties: the
    // smaller); the whole frame's when no face sample is finite.
    std::vector<std::uint64_t> on_faces(values.size(), 0);
    const auto count = [&](double x, std::uint64_t n) {
        const auto it = std::lower_bound(values.begin(), values.end(), x);
        if (it != values.end() && *it == x) on_faces[static_cast<std::size_t>(it - values.begin())] += n;
    };
    visit_sample_type(s.type, [&](auto tag) {
        using T = decltype(tag);
        const auto samples = v.samples<T>(frame);
        const std::size_t nch = s.channels.size();
        const std::size_t nx = s.dims[0], ny = s.dims[1], nz = s.dims[2];
        for (std::size_t z = 0; z < nz; ++z)
            for (std::size_t y = 0; y < ny; ++y) {
                const bool face = z == 0 || z + 1 == nz || y == 0 || y + 1 == ny;
                const std::size_t row = (z * ny + y) * nx;
                for (std::size_t x = 0; x < nx; x += face || x + 1 == nx ? 1 : nx - 1)
                    count(static_cast<double>(samples[(row + x) * nch + channel]), 1);
            }
    });
    if (std::all_of(on_faces.begin(), on_faces.end(), [](std::uint64_t n) { return n == 0; }))
        for_each_raw(v, frame, channel, [&](double x, std::uint64_t n) {
            count(x, n);
            return true;
        });
    const auto most = std::max_element(on_faces.begin(), on_faces.end());  // the first of equals
    LabelSet out;
    out.background = values[static_cast<std::size_t>(most - on_faces.begin())];
    out.values = std::move(values);
    return out;
}

Rgb label_color(double value) {
    // Hue steps by the golden ratio's fractional part (137.5 degrees) from one
    // integer to the next; the saturation cycles through three tones with the
    // value modulo 3, so that labels whose hues come close again (21 apart: 7.7
    // degrees) often differ in tone.
    constexpr double golden = 0.6180339887498949;
    constexpr float saturation[3] = {0.9f, 0.65f, 0.4f};
    const double h = value * golden - std::floor(value * golden);
    const double tone = value - 3 * std::floor(value / 3);
    const float sat = saturation[std::clamp(static_cast<int>(tone), 0, 2)];
    const double h6 = h * 6;
    const int sector = std::clamp(static_cast<int>(h6), 0, 5);
    const float f = static_cast<float>(h6 - sector);
    const float p = 1 - sat, q = 1 - sat * f, t = 1 - sat * (1 - f);
    Rgb c;
    switch (sector) {
        case 0: c = {1, t, p}; break;
        case 1: c = {q, 1, p}; break;
        case 2: c = {p, 1, t}; break;
        case 3: c = {p, q, 1}; break;
        case 4: c = {t, p, 1}; break;
        default: c = {1, p, q}; break;
    }
    // At least kLabelLuminance on black: mixed towards white (deep blues).
    const float y = 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b;
    if (y < kLabelLuminance) {
        const float w = (kLabelLuminance - y) / (1 - y);
        c = {c.r + w * (1 - c.r), c.g + w * (1 - c.g), c.b + w * (1 - c.b)};
    }
    return c;
}

TransferFunction label_transfer_function(const Volume& v, const LabelSet& labels, std::uint32_t channel) {
    TransferFunction tf;
    tf.name = "auto-labels";
    if (channel >= v.spec.channels.size() || labels.values.size() < 2) return tf;
    const ToMapped m = to_mapped(v.spec, channel);
    // In mapped order (a file's mapping may run downwards); each label's
    // plateau reaches two steps of the renderer's classification table to
    // either side (it interpolates between steps), at most half way to its
    // neighbours: values between labels (another file's, in compare) stay clear.
    std::vector<std::pair<double, double>> at;  // (mapped, stored)
    for (double raw : labels.values) at.emplace_back(m(raw), raw);
    std::sort(at.begin(), at.end());
    const std::size_t n = at.size();
    const Range dom = tf_domain(v.spec, channel);
    const bool over_data = !is_float(v.spec.type) && sample_size(v.spec.type) > 1;  // spec/render.md §1
    const double span = over_data ? at[n - 1].first - at[0].first : std::abs(dom.max - dom.min);
    const double reach = 2 * span / (kClassificationSteps - 1);
    for (std::size_t i = 0; i < n; ++i) {
        if (at[i].second == labels.background) continue;
        const double left = i > 0 ? at[i].first - at[i - 1].first : at[1].first - at[0].first;
        const double right = i + 1 < n ? at[i + 1].first - at[i].first : at[n - 1].first - at[n - 2].first;
        // At least 8 float32 steps about the (float32) position: int16's 0
        // and 1 map to 0.500008 and 0.500023, where two table steps over that
        // data (7e-9) are below float32's resolution (6e-8).
        const auto pos = static_cast<float>(at[i].first);
        const double ulp = std::nextafter(pos, std::numeric_limits<float>::infinity()) - pos;
        const double half = std::min({std::max(reach, 8 * ulp), left / 2, right / 2});
        const auto width = static_cast<float>(2 * half);
        char name[40];
        std::snprintf(name, sizeof name, "label %.0f", at[i].second);
        tf.widgets.push_back({name, Peak{.pos = pos, .top = width, .bottom = width,
                                         .opacity = 1.0f, .color = label_color(at[i].second)}});
    }
    return tf;
}

namespace {

// The finite values (mapped units) that each hold at least a tenth of the
// frame's finite samples, with their counts, ascending: at most ten. One- and
// two-byte integers are counted exactly; other types by Misra and Gries'
// frequent-items pass (ten counters keep every value above a share of 1/11),
// whose candidates a second pass counts.
std::vector<std::pair<double, std::uint64_t>> frequent_values(const Volume& v, std::uint64_t frame,
                                                              std::uint32_t channel) {
    std::vector<std::pair<double, std::uint64_t>> c;  // raw value, count
    std::uint64_t total = 0;
    const Spec& s = v.spec;
    if (frame >= v.frames.size() || channel >= s.channels.size()) return c;
    if (sample_size(s.type) <= 2 && !is_float(s.type)) {  // counted exactly by for_each_raw
        for_each_raw(v, frame, channel, [&](double x, std::uint64_t n) {
            total += n;
            c.emplace_back(x, n);
            return true;
        });
    } else {
        constexpr std::size_t slots = 10;
        for_each_raw(v, frame, channel, [&](double x, std::uint64_t n) {
            total += n;
            for (auto& [value, k] : c)
                if (value == x) {
                    k += n;
                    return true;
                }
            if (c.size() < slots) {
                c.emplace_back(x, n);
                return true;
            }
            std::uint64_t least = n;
            for (const auto& e : c) least = std::min(least, e.second);
            for (auto& e : c) e.second -= least;
            std::erase_if(c, [](const auto& e) { return e.second == 0; });
            if (n > least) c.emplace_back(x, n - least);
            return true;
        });
        for (auto& e : c) e.second = 0;
        double last = std::numeric_limits<double>::quiet_NaN();
        std::size_t hit = 0;
        for_each_raw(v, frame, channel, [&](double x, std::uint64_t n) {
            if (x != last) {
                last = x;
                hit = c.size();
                for (std::size_t i = 0; i < c.size(); ++i)
                    if (c[i].first == x) hit = i;
            }
            if (hit < c.size()) c[hit].second += n;
            return true;
        });
    }
    std::erase_if(c, [&](const auto& e) { return e.second * 10 < total; });
    const ToMapped m = to_mapped(s, channel);
    for (auto& e : c) e.first = m(e.first);
    std::sort(c.begin(), c.end());
    return c;
}

// The width (mapped units) of the renderer's classification table: floats and
// one-byte integers over the channel's domain, wider integers over their data
// (`range`, tf_range(); spec/render.md §1).
double classified_span(const Spec& s, std::uint32_t channel, Range range) {
    const Range dom = tf_domain(s, channel);
    if (!is_float(s.type) && sample_size(s.type) > 1) return range.max - range.min;
    return std::abs(dom.max - dom.min);
}

}  // namespace

TransferFunction default_transfer_function(const Volume& v, std::uint64_t frame, std::uint32_t channel) {
    if (const auto labels = label_set(v, frame, channel)) return label_transfer_function(v, *labels, channel);
    const Spec& s = v.spec;
    // The histogram spans the data, not the type: 12-bit CT in uint16 or a dose
    // grid in uint32 would otherwise land in a few bins.
    const Range dom = tf_range(v, frame, channel);
    const double lo = dom.min, width = dom.max > dom.min ? dom.max - dom.min : 1.0;
    const auto bin_of_value = [&](double x) {
        return static_cast<std::size_t>(std::clamp((x - lo) / width * kBins, 0.0, double(kBins - 1)));
    };

    // Histogram of the channel in mapped units over the range (clamped).
    std::array<std::uint64_t, kBins> hist{};
    std::uint64_t total = 0;
    for_each_mapped(v, frame, channel, [&](double x, std::uint64_t n) {
        hist[bin_of_value(x)] += n;
        total += n;
    });

    // Background: bin 0 when it holds at least 10 % of the samples (zeros and
    // the noise about them), left out of the percentiles; and each value that
    // does (air, padding) in or below the median's bin (above it: a saturated
    // top is data), the lowest first, while the samples of neither hold at
    // least 10 % (two halves of 0 and 200: the 200 is the data). Those values
    // stay in the percentiles (the ramp then spans air to bone, showing soft
    // tissue) and are blanked below.
    std::size_t median_bin = 0;
    for (std::uint64_t seen = 0; median_bin + 1 < kBins; ++median_bin)
        if ((seen += hist[median_bin]) * 2 >= total) break;
    std::array<std::uint64_t, kBins> kept_hist = hist;
    if (total > 0 && hist[0] * 10 >= total) kept_hist[0] = 0;
    std::uint64_t kept = 0;
    for (std::uint64_t n : kept_hist) kept += n;
    const auto frequent_counted = frequent_values(v, frame, channel);
    std::vector<double> dominant;
    std::array<std::uint64_t, kBins> object_hist = kept_hist;
    std::uint64_t object = kept;
    for (const auto& [x, n] : frequent_counted) {
        const std::size_t b = bin_of_value(x);
        if (b > median_bin) break;
        const std::uint64_t take = std::min(object_hist[b], n);  // 0 in an excluded bin 0
        if ((object - take) * 10 < total) break;
        object_hist[b] -= take;
        object -= take;
        dominant.push_back(x);
    }
    if (kept == 0) {  // nothing but background: draw it after all
        kept_hist = hist;
        kept = total;
    }

    TransferFunction tf;
    tf.name = "auto";
    const float opacity = auto_opacity(s);
    std::size_t b_lo = 0, b_hi = kBins;  // ramp over [b_lo, b_hi) bins
    if (kept > 0) {
        // The bins holding the median and the 99th percentile of the kept samples.
        auto bin_of = [&](double fraction) {
            const auto need = static_cast<std::uint64_t>(std::ceil(fraction * static_cast<double>(kept)));
            std::uint64_t seen = 0;
            for (std::size_t b = 0; b < kBins; ++b) {
                seen += kept_hist[b];
                if (seen >= std::max<std::uint64_t>(need, 1)) return b;
            }
            return kBins - 1;
        };
        b_lo = bin_of(0.5);
        b_hi = bin_of(0.99) + 1;
    }
    const auto at = [&](std::size_t b) { return static_cast<float>(lo + width * double(b) / kBins); };
    tf.widgets.push_back({"ramp", ramp(at(b_lo), at(b_hi), opacity)});
    // A dominant value the ramp reaches is cut out, two steps of the
    // renderer's classification table wide (it interpolates between steps).
    const double blank = 2 * classified_span(s, channel, dom) / (kClassificationSteps - 1);
    for (double x : dominant)
        if (evaluate(tf, x, lo, lo + width).a > 0)
            tf.widgets.push_back({"background", Blank{.pos = static_cast<float>(x), .width = static_cast<float>(blank)}});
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
