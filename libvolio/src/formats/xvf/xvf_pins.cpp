#include "formats/xvf/xvf_pins.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <type_traits>

#include "codecs/endian.h"

namespace volio::xvf {

namespace {

using Pin = std::array<float, kPinFloats>;

void put(std::vector<std::byte>& out, const Pin& p) {
    const std::size_t at = out.size();
    out.resize(at + kPinBytes);
    for (std::size_t i = 0; i < kPinFloats; ++i) endian::store_be_f32(out.data() + at + 4 * i, p[i]);
}

float f(std::uint64_t n) { return static_cast<float>(n); }
float flag(bool b) { return b ? 1.0f : 0.0f; }

bool unit(float c) { return c >= 0.0f && c <= 1.0f; }  // false for NaN
bool unit(const Rgb& c) { return unit(c.r) && unit(c.g) && unit(c.b); }

bool whole(float v) { return std::isfinite(v) && std::floor(v) == v; }

std::string num(float v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", static_cast<double>(v));
    return b;
}

}  // namespace

bool pins_hold(const TransferFunction& tf) {
    if (tf.discrete_colors > kMaxExactCount) return false;
    for (const auto& c : tf.colors)
        if (!unit(c.color)) return false;
    for (const auto& nw : tf.widgets) {
        bool ok = std::visit(
            [](const auto& w) {
                using W = std::decay_t<decltype(w)>;
                if constexpr (std::is_same_v<W, Peak> || std::is_same_v<W, Bell>)
                    return !w.color || unit(*w.color);
                else if constexpr (std::is_same_v<W, Custom>)
                    return w.points.size() <= kMaxExactCount;
                else
                    return true;
            },
            nw.widget);
        if (!ok) return false;
    }
    return true;
}

void encode_pins(const TransferFunction& tf, std::vector<std::byte>& out) {
    if (tf.interpolation != ColorSpace::rgb || tf.discrete_colors != 0)
        put(out, {f(kPinSettings), flag(tf.interpolation == ColorSpace::hsv), f(tf.discrete_colors),
                  0, 0, 0, 0, 0, 0});
    for (const auto& c : tf.colors)
        put(out, {f(kPinColor), c.pos, c.color.r, c.color.g, c.color.b, 0, 0, 0, 0});
    for (const auto& nw : tf.widgets) {
        std::visit(
            [&](const auto& w) {
                using W = std::decay_t<decltype(w)>;
                if constexpr (std::is_same_v<W, Peak>) {
                    const Rgb c = w.color.value_or(Rgb{0, 0, 0});
                    put(out, {f(kPinPeak), w.pos, w.top, w.bottom, w.opacity, flag(w.color.has_value()),
                              c.r, c.g, c.b});
                } else if constexpr (std::is_same_v<W, Ramp>) {
                    put(out, {f(kPinRamp), w.pos, w.width, flag(w.ascending), w.opacity, 0, 0, 0, 0});
                } else if constexpr (std::is_same_v<W, Bell>) {
                    const Rgb c = w.color.value_or(Rgb{0, 0, 0});
                    put(out, {f(kPinBell), w.pos, w.width, w.peak, flag(w.color.has_value()), c.r, c.g,
                              c.b, 0});
                } else if constexpr (std::is_same_v<W, Blank>) {
                    put(out, {f(kPinBlank), w.pos, w.width, 0, 0, 0, 0, 0, 0});
                } else {
                    put(out, {f(kPinCustom), w.pos, w.width, f(w.points.size()), 0, 0, 0, 0, 0});
                    for (const auto& p : w.points)
                        put(out, {f(kPinCustomPoint), p.x, p.opacity, 0, 0, 0, 0, 0, 0});
                }
            },
            nw.widget);
    }
    put(out, {-1, -1, -1, -1, -1, -1, -1, -1, -1});
}

std::optional<std::string> PinDecoder::feed(const std::byte* bytes) {
    Pin v;
    for (std::size_t i = 0; i < kPinFloats; ++i) v[i] = endian::load_be_f32(bytes + 4 * i);
    const float k = v[0];
    if (done_) return "pin after the end of the list";
    ++count_;
    if (k == -1.0f) {
        if (points_left_ > 0)
            return "the list ends while a custom widget still expects " + std::to_string(points_left_) +
                   " point pins";
        done_ = true;
        return std::nullopt;
    }
    if (!whole(k)) return "pin kind " + num(k) + " is not a whole number";
    if (points_left_ > 0) {
        if (k != f(kPinCustomPoint))
            return "a custom widget expects " + std::to_string(points_left_) +
                   " more point pins (kind 6), found a pin of kind " + num(k);
        std::get<Custom>(tf_.widgets.back().widget).points.push_back({v[1], v[2]});
        --points_left_;
        return std::nullopt;
    }
    if (k < -1.0e6f || k > 1.0e6f) return std::nullopt;  // an unknown kind: skipped
    auto colour = [&](float r, float g, float b) -> std::optional<std::string> {
        if (strict_ && !(unit(r) && unit(g) && unit(b)))
            return "colour (" + num(r) + ", " + num(g) + ", " + num(b) + ") outside [0, 1]";
        return std::nullopt;
    };
    auto boolean = [&](float x, const char* what, bool& out) -> std::optional<std::string> {
        if (x == 0.0f) out = false;
        else if (x == 1.0f) out = true;
        else return std::string(what) + " is " + num(x) + ", not 0 or 1";
        return std::nullopt;
    };
    switch (static_cast<int>(k)) {
        case kPinColor: {
            if (auto e = colour(v[2], v[3], v[4])) return "colour pin: " + *e;
            tf_.colors.push_back({v[1], Rgb{v[2], v[3], v[4]}});
            return std::nullopt;
        }
        case kPinPeak: {
            Peak p{v[1], v[2], v[3], v[4], std::nullopt};
            bool has = false;
            if (auto e = boolean(v[5], "peak: has-colour flag", has)) return e;
            if (has) {
                if (auto e = colour(v[6], v[7], v[8])) return "peak: " + *e;
                p.color = Rgb{v[6], v[7], v[8]};
            }
            tf_.widgets.push_back({"", p});
            return std::nullopt;
        }
        case kPinRamp: {
            Ramp r{v[1], v[2], true, v[4]};
            if (auto e = boolean(v[3], "ramp: ascending flag", r.ascending)) return e;
            tf_.widgets.push_back({"", r});
            return std::nullopt;
        }
        case kPinBell: {
            Bell b{v[1], v[2], v[3], std::nullopt};
            bool has = false;
            if (auto e = boolean(v[4], "bell: has-colour flag", has)) return e;
            if (has) {
                if (auto e = colour(v[5], v[6], v[7])) return "bell: " + *e;
                b.color = Rgb{v[5], v[6], v[7]};
            }
            tf_.widgets.push_back({"", b});
            return std::nullopt;
        }
        case kPinBlank:
            tf_.widgets.push_back({"", Blank{v[1], v[2]}});
            return std::nullopt;
        case kPinCustom: {
            const float n = v[3];
            if (!whole(n) || n < 0.0f || n > f(kMaxExactCount))
                return "custom widget: point count " + num(n) + " is not a whole number in 0.." +
                       std::to_string(kMaxExactCount);
            tf_.widgets.push_back({"", Custom{v[1], v[2], {}}});
            points_left_ = static_cast<std::uint64_t>(n);
            return std::nullopt;
        }
        case kPinCustomPoint:
            return "custom point (kind 6) outside a custom widget";
        case kPinSettings: {
            if (settings_seen_) return "second settings pin (kind 7)";
            settings_seen_ = true;
            bool hsv = false;
            if (auto e = boolean(v[1], "settings: interpolation", hsv)) return e;
            const float n = v[2];
            if (!whole(n) || n < 0.0f || n > 4294967295.0f)
                return "settings: discrete colour count " + num(n) + " is not a whole number >= 0";
            tf_.interpolation = hsv ? ColorSpace::hsv : ColorSpace::rgb;
            tf_.discrete_colors = static_cast<std::uint32_t>(n);
            return std::nullopt;
        }
        default:
            return std::nullopt;  // a kind of a later version: skipped
    }
}

void PinDecoder::apply(TransferFunction& tf) const {
    tf.colors = tf_.colors;
    tf.interpolation = tf_.interpolation;
    tf.discrete_colors = tf_.discrete_colors;
    tf.widgets = tf_.widgets;
}

std::optional<std::string> decode_pins(std::span<const std::byte> data, bool strict,
                                       TransferFunction& tf, std::size_t& bad_offset) {
    PinDecoder d(strict);
    std::size_t at = 0;
    for (; at + kPinBytes <= data.size() && !d.done(); at += kPinBytes) {
        if (auto e = d.feed(data.data() + at)) {
            bad_offset = at;
            return e;
        }
    }
    if (!d.done()) {
        bad_offset = at;
        return "the pin list ends without its terminator (a pin of nine -1.0)";
    }
    if (at != data.size()) {
        bad_offset = at;
        return std::to_string(data.size() - at) + " bytes after the pin list's terminator";
    }
    d.apply(tf);
    return std::nullopt;
}

std::size_t table_entries(std::size_t bytes_per_channel) { return bytes_per_channel == 2 ? 4096 : 256; }

void encode_table(const TransferFunction& tf, std::size_t entries, std::vector<std::byte>& out) {
    std::vector<std::uint8_t> baked;
    const std::vector<std::uint8_t>* t = &tf.table;
    if (tf.table.size() != 4 * entries) {
        baked = bake(tf, entries);
        t = &baked;
    }
    const std::size_t at = out.size();
    out.resize(at + 4 * entries);
    for (std::size_t c = 0; c < 4; ++c)
        for (std::size_t i = 0; i < entries; ++i)
            out[at + c * entries + i] = std::byte((*t)[4 * i + c]);
}

std::vector<std::uint8_t> decode_table(std::span<const std::byte> planar) {
    const std::size_t n = planar.size() / 4;
    std::vector<std::uint8_t> t(4 * n);
    for (std::size_t c = 0; c < 4; ++c)
        for (std::size_t i = 0; i < n; ++i) t[4 * i + c] = std::to_integer<std::uint8_t>(planar[c * n + i]);
    return t;
}

}  // namespace volio::xvf
