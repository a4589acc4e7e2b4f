#include "volio/icon.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "model/dispatch.h"

namespace volio {

namespace {

Error usage(std::string msg) { return make_error(Errc::usage, "", std::nullopt, std::move(msg)); }

double positive_or_one(double d) { return std::isfinite(d) && d > 0 ? d : 1.0; }

std::uint8_t to_byte(double v) {
    if (!(v > 0)) return 0;  // also NaN
    if (v >= 1) return 255;
    return static_cast<std::uint8_t>(std::lround(v * 255.0));
}

}  // namespace

Result<Icon> make_icon(const Volume& v, std::uint32_t size, std::uint32_t channel, const TransferFunction* tf) {
    const Spec& s = v.spec;
    if (size == 0 || size > 4096)
        return usage("icon size " + std::to_string(size) + " is not in 1..4096");
    if (channel >= s.channels.size())
        return usage("channel " + std::to_string(channel) + " asked, the volume has " +
                     std::to_string(s.channels.size()));
    if (v.frames.empty() || v.frames[0].size() != s.bytes_per_frame())
        return usage("the volume has no voxels to make an icon from");

    const std::uint64_t w = s.dims[0], h = s.dims[1], d = s.dims[2], nc = s.channels.size();
    constexpr double none = -std::numeric_limits<double>::infinity();
    std::vector<double> mip(w * h, none);
    std::vector<bool> any(w * h, false);
    visit_sample_type(s.type, [&](auto tag) {
        using T = decltype(tag);
        const auto smp = v.samples<T>(0);
        for (std::uint64_t z = 0; z < d; ++z)
            for (std::uint64_t y = 0; y < h; ++y) {
                const T* row = smp.data() + ((z * h + y) * w) * nc + channel;
                double* m = mip.data() + y * w;
                for (std::uint64_t x = 0; x < w; ++x) {
                    const double val = static_cast<double>(row[x * nc]);
                    if (std::isnan(val)) continue;
                    if (!any[y * w + x] || val > m[x]) m[x] = val;
                    any[y * w + x] = true;
                }
            }
    });

    // Content rectangle: longer physical side = size, centred.
    const double pw = static_cast<double>(w) * positive_or_one(s.spacing[0]);
    const double ph = static_cast<double>(h) * positive_or_one(s.spacing[1]);
    std::uint64_t cw = size, ch = size;
    if (pw >= ph) ch = std::clamp<std::uint64_t>(static_cast<std::uint64_t>(std::lround(size * ph / pw)), 1, size);
    else cw = std::clamp<std::uint64_t>(static_cast<std::uint64_t>(std::lround(size * pw / ph)), 1, size);
    const std::uint64_t ox = (size - cw) / 2, oy = (size - ch) / 2;

    const Channel& c = s.channels[channel];
    const auto [nat_lo, nat_hi] = natural_range(s.type);
    const bool flt = is_float(s.type);
    const Range tf_range = flt ? c.range : c.mapped;

    Icon icon;
    icon.size = size;
    icon.rgba.assign(std::size_t{size} * size * 4, 0);
    for (std::size_t i = 3; i < icon.rgba.size(); i += 4) icon.rgba[i] = 255;
    for (std::uint64_t j = 0; j < ch; ++j) {
        const std::uint64_t y0 = j * h / ch, y1 = std::max(y0 + 1, (j + 1) * h / ch);
        for (std::uint64_t i = 0; i < cw; ++i) {
            const std::uint64_t x0 = i * w / cw, x1 = std::max(x0 + 1, (i + 1) * w / cw);
            bool have = false;
            double m = none;
            for (std::uint64_t y = y0; y < y1; ++y)
                for (std::uint64_t x = x0; x < x1; ++x)
                    if (any[y * w + x] && (!have || mip[y * w + x] > m)) {
                        m = mip[y * w + x];
                        have = true;
                    }
            std::uint8_t* px = icon.rgba.data() + ((oy + j) * size + ox + i) * 4;
            if (!have) continue;  // black
            if (tf) {
                const double x = flt ? m
                                     : c.mapped.min + (m - nat_lo) / (nat_hi - nat_lo) * (c.mapped.max - c.mapped.min);
                const Rgba col = evaluate(*tf, x, tf_range.min, tf_range.max);
                px[0] = to_byte(static_cast<double>(col.r) * col.a);
                px[1] = to_byte(static_cast<double>(col.g) * col.a);
                px[2] = to_byte(static_cast<double>(col.b) * col.a);
            } else {
                const double lo = c.range.min, hi = c.range.max;
                const double n = hi != lo ? (m - lo) / (hi - lo) : (m > lo ? 1.0 : 0.0);
                px[0] = px[1] = px[2] = to_byte(n);
            }
        }
    }
    return icon;
}

}  // namespace volio
