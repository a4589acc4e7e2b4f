#include "tf/virvo_widgets.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>

namespace volio::virvo_tf {

namespace {

std::string upper(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return out;
}

template <class T>
std::optional<T> parse_real(std::string_view t) {
    if (!t.empty() && t.front() == '+') {
        t.remove_prefix(1);
        if (!t.empty() && (t.front() == '+' || t.front() == '-')) return std::nullopt;
    }
    if (t.empty()) return std::nullopt;
    T v{};
    auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc{} || r.ptr != t.data() + t.size()) return std::nullopt;
    if (!std::isfinite(v)) return std::nullopt;
    return v;
}

// A count of points: a whole number >= 0 written as any real ("4", "4.0").
std::optional<std::uint64_t> parse_count(std::string_view t) {
    auto v = parse_f64(t);
    if (!v || *v < 0 || *v > 9.0e15 || std::floor(*v) != *v) return std::nullopt;
    return static_cast<std::uint64_t>(*v);
}

std::string name_of(std::string_view token) {
    return token == "UNNAMED" ? std::string() : std::string(token);
}

// A point line of TF_CUSTOM: "opacity x y z".
bool point_line(std::string_view line, Custom::Point* out) {
    auto tok = split_tokens(strip_comment(line));
    if (tok.size() != 4) return false;
    float v[4];
    for (int i = 0; i < 4; ++i) {
        auto f = parse_f32(tok[i]);
        if (!f) return false;
        v[i] = *f;
    }
    if (out) *out = Custom::Point{v[1], v[0]};
    return true;
}

bool close(double a, double b, double scale) {
    return std::fabs(a - b) <= 1e-5 * (1.0 + scale);
}

float bell_peak_from(float opacity, float width) {
    float p = virvo_bell_peak(opacity, width);
    if (std::isfinite(p)) return p;
    // Width 0: Virvo's normalised Gaussian has no finite height.
    return opacity > 0 ? std::numeric_limits<float>::max() : 0.0f;
}

// The Virvo opacity that reproduces `peak` exactly for `width`, when one
// exists near the computed one; of several, the one with the shortest text
// (so that an opacity Virvo wrote is written back as it was).
std::optional<float> bell_opacity_for(float peak, float width) {
    const float o = virvo_bell_opacity(peak, width);
    if (!std::isfinite(o)) return std::nullopt;
    std::optional<float> best;
    std::size_t best_len = 0;
    auto consider = [&](float c) {
        if (!std::isfinite(c) || bell_peak_from(c, width) != peak) return;
        const std::size_t len = format_float(c).size();
        if (!best || len < best_len) {
            best = c;
            best_len = len;
        }
    };
    consider(o);
    float up = o, down = o;
    for (int i = 0; i < 16; ++i) {
        up = std::nextafter(up, std::numeric_limits<float>::infinity());
        down = std::nextafter(down, -std::numeric_limits<float>::infinity());
        consider(up);
        consider(down);
    }
    return best;
}

struct PyramidFields {
    float x, bottom, top, opacity;
};

// A ramp as the pyramid with the same flank whose plateau reaches past [lo, hi].
PyramidFields ramp_pyramid(const Ramp& r, Domain d) {
    const double p = r.pos, w = r.width;
    const double span = d.hi > d.lo ? d.hi - d.lo : 1.0;
    const double a = p - w / 2, b = p + w / 2;
    double x, top;
    if (r.ascending) {
        const double end = std::max(d.hi, b) + span;  // plateau [b, end]
        top = end - b;
        x = (b + end) / 2;
    } else {
        const double start = std::min(d.lo, a) - span;  // plateau [start, a]
        top = a - start;
        x = (start + a) / 2;
    }
    // Ramps near the ends of the float range: stay finite (the hint keeps the ramp exact).
    auto f32 = [](double v) {
        const double m = std::numeric_limits<float>::max();
        return static_cast<float>(std::clamp(v, -m, m));
    };
    return {f32(x), f32(top + 2 * w), f32(top), r.opacity};
}

std::string rgb_text(const Rgb& c) {
    return format_float(c.r) + " " + format_float(c.g) + " " + format_float(c.b);
}

}  // namespace

std::string format_float(float v) {
    char b[48];
    auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
}

std::string format_double(double v) {
    char b[48];
    auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
}

std::vector<std::string_view> split_tokens(std::string_view line) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && static_cast<unsigned char>(line[i]) <= 0x20) ++i;
        std::size_t j = i;
        while (j < line.size() && static_cast<unsigned char>(line[j]) > 0x20) ++j;
        if (j > i) out.push_back(line.substr(i, j - i));
        i = j;
    }
    return out;
}

std::string_view strip_comment(std::string_view line) {
    auto h = line.find('#');
    return h == std::string_view::npos ? line : line.substr(0, h);
}

bool looks_numeric(std::string_view t) {
    if (t.empty()) return false;
    for (char c : t)
        if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-' ||
              c == 'e' || c == 'E'))
            return false;
    return true;
}

bool is_widget_keyword(std::string_view word) {
    const std::string u = upper(word);
    return u == "TF_COLOR" || u == "TF_PYRAMID" || u == "TF_BELL" || u == "TF_SKIP" ||
           u == "TF_CUSTOM" || u == "TF_CUSTOM_2D" || u == "TF_MAP";
}

std::optional<float> parse_f32(std::string_view token) { return parse_real<float>(token); }
std::optional<double> parse_f64(std::string_view token) { return parse_real<double>(token); }

std::string quoted(std::string_view tok) {
    std::string s;
    s.reserve(tok.size() + 8);
    s.push_back('\'');
    static const char* hex = "0123456789abcdef";
    for (std::size_t i = 0; i < tok.size() && i < 40; ++i) {
        unsigned char c = static_cast<unsigned char>(tok[i]);
        if (c >= 0x20 && c < 0x7f && c != '\'') {
            s.push_back(static_cast<char>(c));
        } else {
            s.append("\\x");
            s.push_back(hex[c >> 4]);
            s.push_back(hex[c & 15]);
        }
    }
    if (tok.size() > 40) s.append("...");
    s.push_back('\'');
    return s;
}

std::string widget_token(const std::string& name) {
    if (name.empty()) return "UNNAMED";
    std::string out = name;
    for (char& c : out)
        if (static_cast<unsigned char>(c) <= 0x20 || c == '#') c = '_';
    return out;
}

namespace {
// The text after "# volio:", or nullopt.
std::optional<std::string_view> volio_comment_body(std::string_view line) {
    std::size_t i = 0;
    while (i < line.size() && static_cast<unsigned char>(line[i]) <= 0x20) ++i;
    if (i >= line.size() || line[i] != '#') return std::nullopt;
    std::string_view rest = line.substr(i + 1);
    while (!rest.empty() && static_cast<unsigned char>(rest.front()) <= 0x20) rest.remove_prefix(1);
    if (rest.substr(0, 6) != "volio:") return std::nullopt;
    return rest.substr(6);
}
}  // namespace

bool is_volio_comment(std::string_view line) { return volio_comment_body(line).has_value(); }

bool WidgetParser::comment(std::string_view line, TransferFunction& tf,
                           std::vector<ParseNote>& notes) {
    auto body = volio_comment_body(line);
    if (!body) return false;
    auto tok = split_tokens(*body);
    if (tok.empty()) return true;
    if (tok[0] == "ramp" || tok[0] == "bell" || tok[0] == "custom") {
        hint_.assign(tok.begin(), tok.end());
        return true;
    }
    hint_.clear();
    for (std::size_t i = 0; i < tok.size(); i += 2) {
        const std::string_view key = tok[i];
        if (i + 1 >= tok.size()) {
            notes.push_back({"bad-setting", 0, "volio setting '" + std::string(key) + "' has no value"});
            break;
        }
        const std::string_view val = tok[i + 1];
        if (key == "interpolation" && (val == "hsv" || val == "rgb")) {
            tf.interpolation = val == "hsv" ? ColorSpace::hsv : ColorSpace::rgb;
        } else if (key == "discrete" && parse_count(val) && *parse_count(val) <= 0xffffffffu) {
            tf.discrete_colors = static_cast<std::uint32_t>(*parse_count(val));
        } else {
            notes.push_back({"bad-setting", 0,
                             "volio setting '" + std::string(key) + " " + std::string(val) +
                                 "' is not understood and ignored"});
        }
    }
    return true;
}

std::size_t WidgetParser::parse(LineCursor& cursor, TransferFunction& tf,
                                std::vector<ParseNote>& notes, std::string& error) {
    std::vector<std::string> hint;
    hint.swap(hint_);
    auto first = cursor.peek(0);
    if (!first) {
        error = "widget line missing";
        return 0;
    }
    const std::string line(*first);
    const auto tok = split_tokens(strip_comment(line));
    if (tok.empty()) {
        error = "widget line is empty";
        return 0;
    }
    const std::string kw = upper(tok[0]);
    if (kw == "TF_CUSTOM_2D" || kw == "TF_MAP") {
        error = kw + " widgets are 2-D and not part of the 1-D model (Virvo never saves them)";
        return 0;
    }
    const std::size_t need = kw == "TF_COLOR" ? 6 : kw == "TF_PYRAMID" ? 14 : kw == "TF_BELL" ? 11
                             : kw == "TF_SKIP" ? 6 : kw == "TF_CUSTOM" ? 4 : 0;
    if (need == 0) {
        error = quoted(tok[0]) + " is not a Virvo widget";
        return 0;
    }
    if (tok.size() < need + 2) {
        error = kw + " has " + std::to_string(tok.size() - 1) + " fields, needs a name and " +
                std::to_string(need) + " numbers";
        return 0;
    }
    const std::string name = name_of(tok[1]);
    std::vector<float> f(need);
    for (std::size_t i = 0; i < need; ++i) {
        auto v = parse_f32(tok[2 + i]);
        if (!v) {
            error = kw + " field " + std::to_string(i + 2) + " '" + std::string(tok[2 + i]) +
                    "' is not a finite number";
            return 0;
        }
        f[i] = *v;
    }
    if (tok.size() > need + 2)
        notes.push_back({"extra-fields", 0,
                         kw + " has " + std::to_string(tok.size() - need - 2) +
                             " fields more than it needs; ignored"});
    auto own_color = [&](std::size_t i, std::optional<bool>& own) {
        if (f[i] == 0.0f) own = false;
        else if (f[i] == 1.0f) own = true;
        else error = kw + " own-colour flag is " + format_float(f[i]) + ", must be 0 or 1";
    };
    auto hint_is = [&](const char* kind) { return !hint.empty() && hint[0] == kind; };
    auto stale = [&](const std::string& why) {
        notes.push_back({"stale-hint", 0, "the '# volio: " + hint[0] +
                                              "' line before " + kw + " does not match it (" +
                                              why + "); the widget is read as Virvo wrote it"});
        hint.clear();
    };
    // key value pairs of a hint, as floats
    auto hint_value = [&](const char* key) -> std::optional<float> {
        for (std::size_t i = 1; i + 1 < hint.size(); i += 2)
            if (hint[i] == key) return parse_f32(hint[i + 1]);
        return std::nullopt;
    };
    if (!hint.empty() && !((hint_is("ramp") && kw == "TF_PYRAMID") ||
                           (hint_is("bell") && kw == "TF_BELL") ||
                           (hint_is("custom") && kw == "TF_CUSTOM")))
        stale("it is meant for another kind of widget");

    if (kw == "TF_COLOR") {
        tf.colors.push_back(ColorPin{f[0], Rgb{f[3], f[4], f[5]}});
        return 1;
    }
    if (kw == "TF_SKIP") {
        tf.widgets.push_back(NamedWidget{name, Blank{f[0], f[3]}});
        return 1;
    }
    if (kw == "TF_PYRAMID") {
        std::optional<bool> own;
        own_color(12, own);
        if (!own) return 0;
        const float x = f[0], bottom = f[3], top = f[6], opacity = f[13];
        if (hint_is("ramp")) {
            auto pos = hint_value("pos"), width = hint_value("width"), op = hint_value("opacity"),
                 asc = hint_value("ascending");
            if (!pos || !width || !op || !asc || (*asc != 0.0f && *asc != 1.0f)) {
                stale("incomplete ramp parameters");
            } else {
                // The flank of the pyramid must be the ramp's.
                const double a = *pos - *width / 2.0, b = *pos + *width / 2.0;
                const double scale = std::fabs(*pos) + std::fabs(*width) + std::fabs(x) + std::fabs(bottom);
                const bool up = *asc == 1.0f;
                const double fa = up ? x - bottom / 2.0 : x + top / 2.0;
                const double fb = up ? x - top / 2.0 : x + bottom / 2.0;
                if (*own || *op != opacity || !close(a, fa, scale) || !close(b, fb, scale)) {
                    stale("different flank, opacity or colour");
                } else {
                    tf.widgets.push_back(NamedWidget{name, Ramp{*pos, *width, up, *op}});
                    return 1;
                }
            }
        }
        Peak p{x, top, bottom, opacity, std::nullopt};
        if (*own) p.color = Rgb{f[9], f[10], f[11]};
        tf.widgets.push_back(NamedWidget{name, p});
        return 1;
    }
    if (kw == "TF_BELL") {
        std::optional<bool> own;
        own_color(9, own);
        if (!own) return 0;
        const float x = f[0], width = f[3], opacity = f[10];
        float peak = bell_peak_from(opacity, width);
        if (hint_is("bell")) {
            auto hp = hint_value("peak");
            if (!hp) stale("no peak given");
            else if (std::isfinite(peak) && peak != std::numeric_limits<float>::max() &&
                     !close(*hp, peak, std::fabs(peak)))
                stale("different height");
            else peak = *hp;
        }
        Bell b{x, width, peak, std::nullopt};
        if (*own) b.color = Rgb{f[6], f[7], f[8]};
        tf.widgets.push_back(NamedWidget{name, b});
        return 1;
    }
    // TF_CUSTOM: "name w h d n" (Virvo's writer) or "name n w h d" (its reader).
    const auto nw = parse_count(tok[5]);  // writer order: n last
    const auto nr = parse_count(tok[2]);  // reader order: n first
    std::uint64_t cap = 0;
    if (nw) cap = std::max(cap, *nw + 1);
    if (nr) cap = std::max(cap, *nr + 1);
    std::uint64_t k = 0;  // consecutive point lines after the widget line
    while (k < cap) {
        auto l = cursor.peek(static_cast<std::size_t>(k + 1));
        if (!l || !point_line(*l, nullptr)) break;
        ++k;
    }
    const bool valid_w = nw && k >= *nw, valid_r = nr && k >= *nr;
    const bool full_w = valid_w && k == *nw, full_r = valid_r && k == *nr;
    bool writer_order;
    if (full_w) writer_order = true;
    else if (full_r) writer_order = false;
    else if (valid_w) writer_order = true;
    else if (valid_r) writer_order = false;
    else {
        error = "TF_CUSTOM '" + std::string(tok[2]) + " " + std::string(tok[3]) + " " +
                std::string(tok[4]) + " " + std::string(tok[5]) +
                "' is followed by " + std::to_string(k) +
                " point lines, fewer than either field order (w h d n or n w h d) asks for";
        return 0;
    }
    const std::uint64_t n = writer_order ? *nw : *nr;
    Custom c;
    c.pos = 0.5f;
    c.width = writer_order ? f[0] : f[1];
    if (!writer_order)
        notes.push_back({"custom-reader-order", 0,
                         "TF_CUSTOM uses the field order of Virvo's reader (name n w h d), "
                         "not of its writer (name w h d n)"});
    if (hint_is("custom")) {
        auto pos = hint_value("pos");
        if (!pos) stale("no position given");
        else c.pos = *pos;
    }
    c.points.reserve(static_cast<std::size_t>(n));
    for (std::uint64_t i = 0; i < n; ++i) {
        Custom::Point p;
        auto l = cursor.peek(static_cast<std::size_t>(i + 1));
        if (!l || !point_line(*l, &p)) {
            error = "TF_CUSTOM point line " + std::to_string(i + 1) + " vanished";  // cannot happen
            return 0;
        }
        c.points.push_back(p);
    }
    if (!std::is_sorted(c.points.begin(), c.points.end(),
                        [](const Custom::Point& a, const Custom::Point& b) { return a.x < b.x; })) {
        std::stable_sort(c.points.begin(), c.points.end(),
                         [](const Custom::Point& a, const Custom::Point& b) { return a.x < b.x; });
        notes.push_back({"unsorted-points", 0, "TF_CUSTOM points were not sorted by x; sorted"});
    }
    tf.widgets.push_back(NamedWidget{name, std::move(c)});
    return static_cast<std::size_t>(n + 1);
}

std::string format_widgets(const TransferFunction& tf, Domain domain) {
    std::string out;
    if (tf.interpolation != ColorSpace::rgb || tf.discrete_colors != 0)
        out += std::string("# volio: interpolation ") +
               (tf.interpolation == ColorSpace::hsv ? "hsv" : "rgb") + " discrete " +
               std::to_string(tf.discrete_colors) + "\n";
    for (const auto& pin : tf.colors)
        out += "TF_COLOR UNNAMED " + format_float(pin.pos) + " 0.5 0.5 " + rgb_text(pin.color) + "\n";
    for (const auto& nw : tf.widgets) {
        const std::string name = widget_token(nw.name);
        if (const auto* p = std::get_if<Peak>(&nw.widget)) {
            const Rgb c = p->color.value_or(Rgb{});
            out += "TF_PYRAMID " + name + " " + format_float(p->pos) + " 0.5 0.5 " +
                   format_float(p->bottom) + " 1 1 " + format_float(p->top) + " 1 1 " + rgb_text(c) +
                   (p->color ? " 1 " : " 0 ") + format_float(p->opacity) + "\n";
        } else if (const auto* r = std::get_if<Ramp>(&nw.widget)) {
            const PyramidFields q = ramp_pyramid(*r, domain);
            out += "# volio: ramp pos " + format_float(r->pos) + " width " + format_float(r->width) +
                   " ascending " + (r->ascending ? "1" : "0") + " opacity " +
                   format_float(r->opacity) + "\n";
            out += "TF_PYRAMID " + name + " " + format_float(q.x) + " 0.5 0.5 " +
                   format_float(q.bottom) + " 1 1 " + format_float(q.top) + " 1 1 1 1 1 0 " +
                   format_float(q.opacity) + "\n";
        } else if (const auto* b = std::get_if<Bell>(&nw.widget)) {
            const Rgb c = b->color.value_or(Rgb{});
            auto o = bell_opacity_for(b->peak, b->width);
            if (!o) out += "# volio: bell peak " + format_float(b->peak) + "\n";
            float opacity = o ? *o : virvo_bell_opacity(b->peak, b->width);
            if (!std::isfinite(opacity)) opacity = b->peak;
            out += "TF_BELL " + name + " " + format_float(b->pos) + " 0.5 0.5 " +
                   format_float(b->width) + " 1 1 " + rgb_text(c) + (b->color ? " 1 " : " 0 ") +
                   format_float(opacity) + "\n";
        } else if (const auto* k = std::get_if<Blank>(&nw.widget)) {
            out += "TF_SKIP " + name + " " + format_float(k->pos) + " 0.5 0.5 " +
                   format_float(k->width) + " 1 1\n";
        } else if (const auto* c = std::get_if<Custom>(&nw.widget)) {
            if (c->pos != 0.5f) out += "# volio: custom pos " + format_float(c->pos) + "\n";
            out += "TF_CUSTOM " + name + " " + format_float(c->width) + " 1 1 " +
                   std::to_string(c->points.size()) + "\n";
            for (const auto& pt : c->points)
                out += format_float(pt.opacity) + " " + format_float(pt.x) + " 0 0\n";
        }
    }
    return out;
}

}  // namespace volio::virvo_tf
