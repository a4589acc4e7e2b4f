// The stated layout: WxHxD[xT]:TYPE[:cN][:big|little][:skipN].
#include <charconv>

#include "formats/raw/raw.h"

namespace volio::raw {

namespace {

bool number(std::string_view s, std::uint64_t& v) {
    if (s.empty() || s.size() > 19) return false;
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return r.ec == std::errc{} && r.ptr == s.data() + s.size();
}

Error bad(std::string_view spec, const std::string& why) {
    return make_error(Errc::usage, "", std::nullopt,
                      "raw layout '" + std::string(spec) + "': " + why +
                          " (the form is WxHxD[xT]:TYPE[:cN][:big|little][:skipN], e.g. 128x128x84:uint8:skip62)");
}

}  // namespace

std::string Layout::text() const {
    std::string s = std::to_string(dims[0]);
    for (std::uint64_t v : {dims[1], dims[2]}) {
        s += 'x';
        s += std::to_string(v);
    }
    if (frames != 1) {
        s += 'x';
        s += std::to_string(frames);
    }
    s += ':';
    s += sample_type_name(type);
    if (channels != 1) {
        s += ":c";
        s += std::to_string(channels);
    }
    if (big_endian && sample_size(type) > 1) s += ":big";
    if (skip) {
        s += ":skip";
        s += std::to_string(skip);
    }
    return s;
}

Result<Layout> parse_layout(std::string_view spec) {
    std::vector<std::string_view> parts;
    for (std::size_t start = 0;;) {
        auto colon = spec.find(':', start);
        parts.push_back(spec.substr(start, colon == std::string_view::npos ? colon : colon - start));
        if (colon == std::string_view::npos) break;
        start = colon + 1;
    }
    if (parts.size() < 2) return bad(spec, "no sample type");
    Layout l;
    std::vector<std::uint64_t> sizes;
    for (std::size_t start = 0;;) {
        auto x = parts[0].find('x', start);
        std::uint64_t v = 0;
        if (!number(parts[0].substr(start, x == std::string_view::npos ? x : x - start), v) || v == 0)
            return bad(spec, "the sizes are whole numbers above 0 separated by 'x'");
        sizes.push_back(v);
        if (x == std::string_view::npos) break;
        start = x + 1;
    }
    if (sizes.size() < 3 || sizes.size() > 4) return bad(spec, "give 3 sizes (WxHxD) or 4 (WxHxDxT)");
    l.dims = {sizes[0], sizes[1], sizes[2]};
    if (sizes.size() == 4) l.frames = sizes[3];
    auto t = parse_sample_type(parts[1]);
    if (!t) return bad(spec, "unknown sample type '" + std::string(parts[1]) + "'");
    l.type = *t;
    bool endian_given = false, channels_given = false, skip_given = false;
    for (std::size_t i = 2; i < parts.size(); ++i) {
        std::string_view p = parts[i];
        if (p == "big" || p == "little") {
            if (endian_given) return bad(spec, "the byte order is given twice");
            endian_given = true;
            l.big_endian = p == "big";
        } else if (p.size() > 1 && p[0] == 'c' && !channels_given) {
            channels_given = true;
            if (!number(p.substr(1), l.channels) || l.channels == 0) return bad(spec, "cN wants a channel count above 0");
        } else if (p.size() > 4 && p.substr(0, 4) == "skip" && !skip_given) {
            skip_given = true;
            if (!number(p.substr(4), l.skip)) return bad(spec, "skipN wants a byte count");
        } else {
            return bad(spec, "unknown or repeated part '" + std::string(p) + "'");
        }
    }
    return l;
}

}  // namespace volio::raw
