#include <algorithm>
#include <cmath>

#include "volio/tf.h"

namespace volio {

namespace {

struct Hsv {
    float h, s, v;  // h in [0, 1)
};

Hsv to_hsv(Rgb c) {
    float mx = std::max({c.r, c.g, c.b}), mn = std::min({c.r, c.g, c.b});
    float d = mx - mn;
    Hsv o{0.0f, mx > 0 ? d / mx : 0.0f, mx};
    if (d > 0) {
        if (mx == c.r) o.h = (c.g - c.b) / d;
        else if (mx == c.g) o.h = 2.0f + (c.b - c.r) / d;
        else o.h = 4.0f + (c.r - c.g) / d;
        o.h /= 6.0f;
        if (o.h < 0) o.h += 1.0f;
    }
    return o;
}

Rgb to_rgb(Hsv c) {
    float h = (c.h - std::floor(c.h)) * 6.0f;
    int i = static_cast<int>(h) % 6;
    float f = h - std::floor(h);
    float p = c.v * (1 - c.s), q = c.v * (1 - c.s * f), t = c.v * (1 - c.s * (1 - f));
    switch (i) {
        case 0: return {c.v, t, p};
        case 1: return {q, c.v, p};
        case 2: return {p, c.v, t};
        case 3: return {p, q, c.v};
        case 4: return {t, p, c.v};
        default: return {c.v, p, q};
    }
}

Rgb mix(Rgb a, Rgb b, float t, ColorSpace space) {
    if (space == ColorSpace::rgb)
        return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
    Hsv ha = to_hsv(a), hb = to_hsv(b);
    float dh = hb.h - ha.h;  // the shorter way round the hue circle
    if (dh > 0.5f) dh -= 1.0f;
    if (dh < -0.5f) dh += 1.0f;
    return to_rgb({ha.h + dh * t, ha.s + (hb.s - ha.s) * t, ha.v + (hb.v - ha.v) * t});
}

Rgb pin_color(const std::vector<ColorPin>& pins, double x, ColorSpace space) {
    if (pins.empty()) return Rgb{};
    const ColorPin* below = nullptr;
    const ColorPin* above = nullptr;
    for (const auto& p : pins) {
        if (p.pos <= x && (!below || p.pos >= below->pos)) below = &p;
        if (p.pos > x && (!above || p.pos < above->pos)) above = &p;
    }
    if (!below) return above->color;
    if (!above) return below->color;
    float t = static_cast<float>((x - below->pos) / (above->pos - below->pos));
    return mix(below->color, above->color, t, space);
}

bool within(double x, double pos, double width) {
    return x >= pos - width / 2 && x <= pos + width / 2;
}

// Opacity of one widget at x; nullopt when it has nothing to say there.
std::optional<float> widget_opacity(const Widget& w, double x) {
    struct V {
        double x;
        std::optional<float> operator()(const Peak& p) const {
            double lo = p.pos - p.bottom / 2, hi = p.pos + p.bottom / 2;
            double tlo = p.pos - p.top / 2, thi = p.pos + p.top / 2;
            if (x < lo || x > hi) return 0.0f;
            if (x >= tlo && x <= thi) return p.opacity;
            double f = x < tlo ? (x - lo) / (tlo - lo) : (hi - x) / (hi - thi);
            return static_cast<float>(p.opacity * std::clamp(f, 0.0, 1.0));
        }
        std::optional<float> operator()(const Ramp& r) const {
            double lo = r.pos - r.width / 2, hi = r.pos + r.width / 2;
            double f = r.width > 0 ? (x - lo) / (hi - lo) : (x >= r.pos ? 1.0 : 0.0);
            f = std::clamp(f, 0.0, 1.0);
            return static_cast<float>(r.opacity * (r.ascending ? f : 1.0 - f));
        }
        std::optional<float> operator()(const Bell& b) const {
            if (!within(x, b.pos, b.width)) return 0.0f;
            double sigma = b.width / 5;
            double v = sigma > 0 ? b.peak * std::exp(-(x - b.pos) * (x - b.pos) / (2 * sigma * sigma)) : b.peak;
            return static_cast<float>(std::min(v, 1.0));
        }
        std::optional<float> operator()(const Blank&) const { return std::nullopt; }
        std::optional<float> operator()(const Custom& c) const {
            if (!within(x, c.pos, c.width)) return std::nullopt;
            double rx = x - c.pos, px = -c.width / 2;
            float po = 0.0f;
            for (const auto& pt : c.points) {
                if (rx <= pt.x) {
                    double span = pt.x - px;
                    double f = span > 0 ? (rx - px) / span : 1.0;
                    return static_cast<float>(po + (pt.opacity - po) * f);
                }
                px = pt.x;
                po = pt.opacity;
            }
            double span = c.width / 2 - px;
            double f = span > 0 ? (rx - px) / span : 1.0;
            return static_cast<float>(po * (1.0 - f));
        }
    };
    return std::visit(V{x}, w);
}

}  // namespace

Rgba evaluate(const TransferFunction& tf, double x, double lo, double hi) {
    if (tf.is_table()) {
        const std::size_t n = tf.table_entries();
        double f = hi > lo ? (x - lo) / (hi - lo) : 0.0;
        if (!(f >= 0)) f = 0;  // NaN too
        auto i = static_cast<std::size_t>(std::lround(std::min(f, 1.0) * static_cast<double>(n - 1)));
        const std::uint8_t* e = &tf.table[4 * i];
        return {e[0] / 255.0f, e[1] / 255.0f, e[2] / 255.0f, e[3] / 255.0f};
    }

    double cx = x;
    if (tf.discrete_colors > 0 && hi > lo) {
        double n = tf.discrete_colors;
        double band = std::clamp(std::floor((x - lo) / (hi - lo) * n), 0.0, n - 1);
        cx = lo + (band + 0.5) / n * (hi - lo);
    }

    Rgb own{0, 0, 0};
    bool has_own = false;
    float alpha = 0.0f;
    bool blanked = false;
    for (const auto& nw : tf.widgets) {
        const Widget& w = nw.widget;
        if (const Blank* b = std::get_if<Blank>(&w); b && within(x, b->pos, b->width)) {
            blanked = true;
            continue;
        }
        if (auto a = widget_opacity(w, x)) alpha = std::max(alpha, *a);
        std::optional<Rgb> c;
        double pos = 0, width = 0;
        if (const Peak* p = std::get_if<Peak>(&w)) { c = p->color; pos = p->pos; width = p->bottom; }
        if (const Bell* b = std::get_if<Bell>(&w)) { c = b->color; pos = b->pos; width = b->width; }
        if (c && within(cx, pos, width)) {
            own = {std::max(own.r, c->r), std::max(own.g, c->g), std::max(own.b, c->b)};
            has_own = true;
        }
    }
    Rgb col = has_own ? own : pin_color(tf.colors, cx, tf.interpolation);
    return {col.r, col.g, col.b, blanked ? 0.0f : alpha};
}

std::vector<std::uint8_t> bake(const TransferFunction& tf, std::size_t entries, double lo, double hi) {
    std::vector<std::uint8_t> out(4 * entries);
    auto byte = [](float v) {
        return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
    };
    for (std::size_t i = 0; i < entries; ++i) {
        double x = entries > 1 ? lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(entries - 1) : lo;
        Rgba c = evaluate(tf, x, lo, hi);
        out[4 * i + 0] = byte(c.r);
        out[4 * i + 1] = byte(c.g);
        out[4 * i + 2] = byte(c.b);
        out[4 * i + 3] = byte(c.a);
    }
    return out;
}

float virvo_bell_peak(float virvo_opacity, float width) {
    return static_cast<float>(0.5 * virvo_opacity / (std::sqrt(2 * M_PI) * width));
}

float virvo_bell_opacity(float peak, float width) {
    return static_cast<float>(peak * std::sqrt(2 * M_PI) * width / 0.5);
}

}  // namespace volio
