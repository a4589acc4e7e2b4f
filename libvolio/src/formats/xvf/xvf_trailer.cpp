#include "formats/xvf/xvf_trailer.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string_view>

#include "codecs/endian.h"
#include "formats/xvf/xvf_pins.h"

namespace volio::xvf {

std::optional<std::string> derive(Header& h) {
    unsigned b = h.bpc_byte;
    if (b == 8 || b == 16 || b == 24 || b == 32) b /= 8;
    if (h.channels_byte == 0) {
        if (b == 3 || b == 4) {
            h.channels = b;  // Virvo: 24/32 bits per voxel without a channel count = RGB/RGBA
            b = 1;
        } else {
            h.channels = 1;
        }
    } else {
        h.channels = h.channels_byte;
    }
    if (b != 1 && b != 2 && b != 4)
        return "bytes per channel " + std::to_string(h.bpc_byte) +
               " is not valid (1, 2, 4 bytes or 8, 16, 32 bits; 24/32 bits or 3/4 bytes mean RGB/RGBA "
               "only without a channel count)";
    h.bpc = b;
    return std::nullopt;
}

SampleType stored_type(const Header& h) {
    return h.bpc == 1 ? SampleType::u8 : h.bpc == 2 ? SampleType::u16 : SampleType::f32;
}

std::uint32_t crc32(std::uint32_t crc, std::span<const std::byte> bytes) {
    // zlib takes uInt lengths: feed big spans in pieces.
    const auto* p = reinterpret_cast<const Bytef*>(bytes.data());
    std::size_t n = bytes.size();
    uLong c = crc;
    while (n > 0) {
        const uInt k = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
        c = ::crc32(c, p, k);
        p += k;
        n -= k;
    }
    return static_cast<std::uint32_t>(c);
}

std::string number_text(double v) {
    if (std::isnan(v)) return std::signbit(v) ? "-nan" : "nan";
    if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
    char b[40];
    return std::string(b, std::to_chars(b, b + sizeof b, v).ptr);
}

std::string hex_text(std::span<const std::byte> b) {
    static constexpr char digits[] = "0123456789abcdef";
    std::string s(2 * b.size(), '0');
    for (std::size_t i = 0; i < b.size(); ++i) {
        const unsigned v = std::to_integer<unsigned>(b[i]);
        s[2 * i] = digits[v >> 4];
        s[2 * i + 1] = digits[v & 15];
    }
    return s;
}

std::vector<std::byte> encode_trailer(const Entries& entries) {
    std::vector<std::byte> out(kTrailerMagicBytes + 4);
    std::memcpy(out.data(), kTrailerMagic, kTrailerMagicBytes);
    endian::store_be32(out.data() + kTrailerMagicBytes, static_cast<std::uint32_t>(entries.size()));
    auto put = [&](const std::string& s) {
        const std::size_t at = out.size();
        out.resize(at + 4 + s.size());
        endian::store_be32(out.data() + at, static_cast<std::uint32_t>(s.size()));
        if (!s.empty()) std::memcpy(out.data() + at + 4, s.data(), s.size());
    };
    for (const auto& [k, v] : entries) {
        put(k);
        put(v);
    }
    const std::uint32_t crc = crc32(0, out);
    const std::size_t at = out.size();
    out.resize(at + 4);
    endian::store_be32(out.data() + at, crc);
    return out;
}

namespace {

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool same(const Range& a, const Range& b) { return same(a.min, b.min) && same(a.max, b.max); }
template <std::size_t N>
bool same(const std::array<double, N>& a, const std::array<double, N>& b) {
    for (std::size_t i = 0; i < N; ++i)
        if (!same(a[i], b[i])) return false;
    return true;
}

template <class It>
std::string numbers(It first, It last) {
    std::string s;
    for (It i = first; i != last; ++i) {
        if (!s.empty()) s += ' ';
        s += number_text(*i);
    }
    return s;
}

// Exactly `n` numbers separated by single spaces.
bool parse_numbers(std::string_view text, std::size_t n, double* out) {
    std::size_t got = 0;
    std::size_t i = 0;
    while (got < n) {
        std::size_t j = text.find(' ', i);
        const std::string_view tok = text.substr(i, j == std::string_view::npos ? std::string_view::npos : j - i);
        if (tok == "nan") out[got] = std::numeric_limits<double>::quiet_NaN();
        else if (tok == "-nan") out[got] = -std::numeric_limits<double>::quiet_NaN();
        else if (tok == "inf") out[got] = std::numeric_limits<double>::infinity();
        else if (tok == "-inf") out[got] = -std::numeric_limits<double>::infinity();
        else {
            if (tok.empty()) return false;
            auto r = std::from_chars(tok.data(), tok.data() + tok.size(), out[got]);
            if (r.ec != std::errc() || r.ptr != tok.data() + tok.size()) return false;
        }
        ++got;
        if (j == std::string_view::npos) return got == n;
        i = j + 1;
    }
    return false;  // more numbers than expected
}

bool parse_uint(std::string_view s, std::uint64_t max, std::uint64_t& out) {
    if (s.empty() || (s.size() > 1 && s[0] == '0')) return false;
    auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return r.ec == std::errc() && r.ptr == s.data() + s.size() && out <= max;
}

bool parse_hex(std::string_view s, std::vector<std::byte>& out) {
    if (s.size() % 2) return false;
    auto digit = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    out.resize(s.size() / 2);
    for (std::size_t i = 0; i < out.size(); ++i) {
        int hi = digit(s[2 * i]), lo = digit(s[2 * i + 1]);
        if (hi < 0 || lo < 0) return false;
        out[i] = std::byte(hi * 16 + lo);
    }
    return true;
}

// "prefix.N.rest" -> N and rest.
bool indexed(std::string_view key, std::string_view prefix, std::uint64_t& n, std::string_view& rest) {
    if (key.substr(0, prefix.size()) != prefix) return false;
    key.remove_prefix(prefix.size());
    const auto dot = key.find('.');
    if (dot == std::string_view::npos) return false;
    if (!parse_uint(key.substr(0, dot), 0xffffffffu, n)) return false;
    rest = key.substr(dot + 1);
    return true;
}

bool same_widgets(const std::vector<NamedWidget>& a, const std::vector<NamedWidget>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!(a[i].widget == b[i].widget)) return false;
    return true;
}

bool same_pins_part(const TransferFunction& a, const TransferFunction& b) {
    return a.colors == b.colors && a.interpolation == b.interpolation &&
           a.discrete_colors == b.discrete_colors && same_widgets(a.widgets, b.widgets);
}

}  // namespace

std::optional<EntryError> build_spec(const Header& h, const std::vector<std::string>& names,
                                     const std::vector<TransferFunction>& tfs, const Entries& entries,
                                     Spec& s, std::vector<std::string>* unknown) {
    auto bad = [](std::size_t i, std::string msg) { return EntryError{i, std::move(msg)}; };

    // The type and what the header's physical range means come first: they set the defaults.
    SampleType type = stored_type(h);
    std::optional<PhysicalRange> sem;
    std::set<std::string_view> seen;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const auto& [k, v] = entries[i];
        if (k.rfind("meta.", 0) != 0 && !seen.insert(k).second)
            return bad(i, "key '" + k + "' appears twice");
        if (k == "type") {
            if (v == "int8" && h.bpc == 1) type = SampleType::i8;
            else if (v == "int16" && h.bpc == 2) type = SampleType::i16;
            else
                return bad(i, "type '" + v + "' does not fit " + std::to_string(h.bpc) +
                                  "-byte samples (int8 needs 1, int16 needs 2)");
        } else if (k == "physical-range") {
            if (v == "mapping") sem = PhysicalRange::mapping;
            else if (v == "range") sem = PhysicalRange::range;
            else return bad(i, "physical-range '" + v + "' is neither 'mapping' nor 'range'");
        }
    }

    s = Spec{};
    s.dims = {h.dims[0], h.dims[1], h.dims[2]};
    s.frames = h.frames;
    s.type = type;
    s.channels.clear();
    s.set_channels(h.channels);
    s.spacing = {h.dist[0], h.dist[1], h.dist[2]};
    s.position = {h.pos[0], h.pos[1], h.pos[2]};
    s.frame_duration = h.dt;
    if (h.has_physical) {
        const Range r{h.phys_min, h.phys_max};
        if (sem.value_or(default_physical(type)) == PhysicalRange::mapping) s.channels[0].mapped = r;
        else s.channels[0].range = r;
    }
    for (std::size_t c = 0; c < names.size() && c < s.channels.size(); ++c) s.channels[c].name = names[c];
    s.transfer_functions = tfs;
    s.compression = h.compression == 1 ? "rle" : "none";

    auto nums = [&](std::size_t i, std::size_t n, double* out) -> std::optional<EntryError> {
        if (!parse_numbers(entries[i].second, n, out))
            return bad(i, "'" + entries[i].first + "' needs " + std::to_string(n) +
                              " numbers separated by single spaces, has '" +
                              entries[i].second.substr(0, 80) + "'");
        return std::nullopt;
    };

    // Widget names last: a "tf.N.pins" entry may bring the widgets they name.
    for (int pass = 0; pass < 2; ++pass) {
        for (std::size_t i = 0; i < entries.size(); ++i) {
            const std::string& k = entries[i].first;
            const std::string& v = entries[i].second;
            std::uint64_t n = 0;
            std::string_view rest;
            const bool is_tf = indexed(k, "tf.", n, rest);
            const bool widget_name = is_tf && rest.substr(0, 7) == "widget.";
            if ((pass == 1) != widget_name) continue;
            if (k == "type" || k == "physical-range") continue;
            if (k == "spacing") {
                if (auto e = nums(i, 3, s.spacing.data())) return e;
            } else if (k == "position") {
                if (auto e = nums(i, 3, s.position.data())) return e;
            } else if (k == "frame-duration") {
                if (auto e = nums(i, 1, &s.frame_duration)) return e;
            } else if (k == "orientation") {
                if (auto e = nums(i, 9, s.orientation.data())) return e;
            } else if (k == "frame") {
                auto f = parse_frame(v);
                if (!f || *f == Frame::none)
                    return bad(i, "'frame' is '" + v.substr(0, 80) + "', not one of LPS, RAS, LAS, scanner");
                s.frame = *f;
            } else if (k == "rescale") {
                double d[2];
                if (auto e = nums(i, 2, d)) return e;
                s.rescale = Rescale{d[0], d[1]};
            } else if (k == "window") {
                double d[2];
                if (auto e = nums(i, 2, d)) return e;
                s.window = Window{d[0], d[1]};
            } else if (k.rfind("meta.", 0) == 0) {
                s.metadata.emplace_back(k.substr(5), v);
            } else if (indexed(k, "channel.", n, rest) &&
                       (rest == "range" || rest == "mapped" || rest == "name")) {
                if (n >= s.channels.size())
                    return bad(i, "'" + k + "' names channel " + std::to_string(n) + ", the volume has " +
                                      std::to_string(s.channels.size()));
                Channel& c = s.channels[n];
                if (rest == "name") {
                    c.name = v;
                } else {
                    double d[2];
                    if (auto e = nums(i, 2, d)) return e;
                    (rest == "range" ? c.range : c.mapped) = Range{d[0], d[1]};
                }
            } else if (is_tf && (rest == "name" || rest == "table" || rest == "pins" ||
                                 rest == "discrete" || widget_name)) {
                if (n >= s.transfer_functions.size())
                    return bad(i, "'" + k + "' names transfer function " + std::to_string(n) +
                                      ", the file has " + std::to_string(s.transfer_functions.size()));
                TransferFunction& tf = s.transfer_functions[n];
                if (rest == "name") {
                    tf.name = v;
                } else if (rest == "table") {
                    std::vector<std::byte> b;
                    if (!parse_hex(v, b) || b.size() % 4)
                        return bad(i, "'" + k + "' is not hexadecimal RGBA bytes (4 per entry)");
                    tf.table.resize(b.size());
                    for (std::size_t j = 0; j < b.size(); ++j) tf.table[j] = std::to_integer<std::uint8_t>(b[j]);
                } else if (rest == "pins") {
                    std::vector<std::byte> b;
                    if (!parse_hex(v, b)) return bad(i, "'" + k + "' is not hexadecimal");
                    std::size_t off = 0;
                    if (auto e = decode_pins(b, false, tf, off))
                        return bad(i, "'" + k + "', pin list byte " + std::to_string(off) + ": " + *e);
                } else if (rest == "discrete") {
                    std::uint64_t d = 0;
                    if (!parse_uint(v, 0xffffffffu, d))
                        return bad(i, "'" + k + "' is not a whole number 0..4294967295");
                    tf.discrete_colors = static_cast<std::uint32_t>(d);
                } else {
                    std::uint64_t w = 0;
                    std::string_view wrest;
                    if (!indexed(rest, "widget.", w, wrest) || wrest != "name") {
                        if (unknown) unknown->push_back(k);
                        continue;
                    }
                    if (w >= tf.widgets.size())
                        return bad(i, "'" + k + "' names widget " + std::to_string(w) +
                                          ", the transfer function has " + std::to_string(tf.widgets.size()));
                    tf.widgets[w].name = v;
                }
            } else if (unknown) {
                unknown->push_back(k);
            }
        }
    }
    return std::nullopt;
}

Entries trailer_entries(const Spec& spec, const Header& h, const std::vector<std::string>& names,
                        const std::vector<TransferFunction>& tfs) {
    Entries e;
    if (spec.type == SampleType::i8 || spec.type == SampleType::i16)
        e.emplace_back("type", sample_type_name(spec.type));
    Spec base;
    (void)build_spec(h, names, tfs, e, base);

    if (!same(spec.spacing, base.spacing))
        e.emplace_back("spacing", numbers(spec.spacing.begin(), spec.spacing.end()));
    if (!same(spec.position, base.position))
        e.emplace_back("position", numbers(spec.position.begin(), spec.position.end()));
    if (!same(spec.frame_duration, base.frame_duration))
        e.emplace_back("frame-duration", number_text(spec.frame_duration));
    if (!same(spec.orientation, base.orientation))
        e.emplace_back("orientation", numbers(spec.orientation.begin(), spec.orientation.end()));
    if (spec.frame != Frame::none) e.emplace_back("frame", frame_name(spec.frame));
    if (spec.rescale)
        e.emplace_back("rescale", number_text(spec.rescale->slope) + " " + number_text(spec.rescale->intercept));
    if (spec.window)
        e.emplace_back("window", number_text(spec.window->center) + " " + number_text(spec.window->width));
    for (std::size_t c = 0; c < spec.channels.size(); ++c) {
        const Channel& want = spec.channels[c];
        const Channel& got = base.channels[c];
        const std::string p = "channel." + std::to_string(c) + ".";
        if (want.name != got.name) e.emplace_back(p + "name", want.name);
        if (!same(want.range, got.range))
            e.emplace_back(p + "range", number_text(want.range.min) + " " + number_text(want.range.max));
        if (!same(want.mapped, got.mapped))
            e.emplace_back(p + "mapped", number_text(want.mapped.min) + " " + number_text(want.mapped.max));
    }
    for (const auto& [k, v] : spec.metadata) e.emplace_back("meta." + k, v);
    for (std::size_t t = 0; t < spec.transfer_functions.size(); ++t) {
        const TransferFunction& want = spec.transfer_functions[t];
        TransferFunction got = base.transfer_functions[t];
        const std::string p = "tf." + std::to_string(t) + ".";
        if (want.name != got.name) e.emplace_back(p + "name", want.name);
        if (want.table != got.table) {
            std::span<const std::byte> b(reinterpret_cast<const std::byte*>(want.table.data()), want.table.size());
            e.emplace_back(p + "table", hex_text(b));
        }
        if (!same_pins_part(want, got)) {
            std::vector<std::byte> pins;
            encode_pins(want, pins);
            e.emplace_back(p + "pins", hex_text(pins));
            std::size_t off = 0;
            (void)decode_pins(pins, false, got, off);
            if (got.discrete_colors != want.discrete_colors)
                e.emplace_back(p + "discrete", std::to_string(want.discrete_colors));
        }
        for (std::size_t w = 0; w < want.widgets.size(); ++w)
            if (!want.widgets[w].name.empty())
                e.emplace_back(p + "widget." + std::to_string(w) + ".name", want.widgets[w].name);
    }
    if (!e.empty()) {
        const auto at = e.begin() + (e.front().first == "type" ? 1 : 0);
        e.insert(at, {"physical-range", default_physical(spec.type) == PhysicalRange::mapping ? "mapping" : "range"});
    }
    return e;
}

}  // namespace volio::xvf
