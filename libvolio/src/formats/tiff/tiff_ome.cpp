#include "formats/tiff/tiff_ome.h"

#include <charconv>
#include <cmath>

namespace volio::tiff {

namespace {

bool space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// The start tag of the first element named `name` (any namespace prefix):
// the text between its name and its closing '>'.
std::optional<std::string_view> start_tag(std::string_view doc, std::string_view name) {
    for (std::size_t at = doc.find(name); at != std::string_view::npos; at = doc.find(name, at + 1)) {
        if (at == 0 || (doc[at - 1] != '<' && doc[at - 1] != ':')) continue;
        const std::size_t after = at + name.size();
        if (after >= doc.size() || !(space(doc[after]) || doc[after] == '>' || doc[after] == '/')) continue;
        const std::size_t end = doc.find('>', after);
        if (end == std::string_view::npos) return std::nullopt;
        return doc.substr(after, end - after);
    }
    return std::nullopt;
}

// Attribute `name` of a start tag, with the five predefined entities and
// numeric character references below 128 decoded (µ arrives as UTF-8 or &#181;).
std::optional<std::string> attribute(std::string_view tag, std::string_view name) {
    for (std::size_t at = tag.find(name); at != std::string_view::npos; at = tag.find(name, at + 1)) {
        if (at > 0 && !space(tag[at - 1])) continue;
        std::size_t i = at + name.size();
        while (i < tag.size() && space(tag[i])) ++i;
        if (i >= tag.size() || tag[i] != '=') continue;
        ++i;
        while (i < tag.size() && space(tag[i])) ++i;
        if (i >= tag.size() || (tag[i] != '"' && tag[i] != '\'')) return std::nullopt;
        const char quote = tag[i++];
        const std::size_t end = tag.find(quote, i);
        if (end == std::string_view::npos) return std::nullopt;
        std::string v;
        for (std::string_view raw = tag.substr(i, end - i); !raw.empty();) {
            if (raw.front() != '&') {
                v += raw.front();
                raw.remove_prefix(1);
                continue;
            }
            const std::size_t semi = raw.find(';');
            if (semi == std::string_view::npos) return std::nullopt;
            const std::string_view ent = raw.substr(1, semi - 1);
            if (ent == "amp") v += '&';
            else if (ent == "lt") v += '<';
            else if (ent == "gt") v += '>';
            else if (ent == "quot") v += '"';
            else if (ent == "apos") v += '\'';
            else if (ent == "#181" || ent == "#xB5" || ent == "#xb5") v += "\u00b5";
            else return std::nullopt;
            raw.remove_prefix(semi + 1);
        }
        return v;
    }
    return std::nullopt;
}

std::optional<std::uint64_t> size(std::string_view tag, std::string_view name, bool required) {
    auto v = attribute(tag, name);
    if (!v) return required ? std::nullopt : std::optional<std::uint64_t>{1};
    std::uint64_t n = 0;
    auto r = std::from_chars(v->data(), v->data() + v->size(), n);
    if (r.ec != std::errc{} || r.ptr != v->data() + v->size() || n == 0 || n > (std::uint64_t{1} << 32))
        return std::nullopt;
    return n;
}

std::optional<double> positive(const std::optional<std::string>& v) {
    if (!v) return std::nullopt;
    double d = 0;
    auto r = std::from_chars(v->data(), v->data() + v->size(), d);
    if (r.ec != std::errc{} || r.ptr != v->data() + v->size() || !std::isfinite(d) || d <= 0) return std::nullopt;
    return d;
}

// Micrometres per unit of OME's UnitsLength that microscopes use; 0: unknown.
double um_per(const std::string& unit) {
    if (unit == "\u00b5m" || unit == "um" || unit == "\u03bcm") return 1;
    if (unit == "nm") return 1e-3;
    if (unit == "pm") return 1e-6;
    if (unit == "\u00c5") return 1e-4;
    if (unit == "mm") return 1e3;
    if (unit == "cm") return 1e4;
    if (unit == "m") return 1e6;
    return 0;
}

double seconds_per(const std::string& unit) {
    if (unit == "s") return 1;
    if (unit == "ms") return 1e-3;
    if (unit == "\u00b5s" || unit == "us") return 1e-6;
    if (unit == "ns") return 1e-9;
    if (unit == "min") return 60;
    if (unit == "h") return 3600;
    return 0;
}

std::optional<double> length(std::string_view tag, std::string_view name) {
    auto v = positive(attribute(tag, name));
    if (!v) return std::nullopt;
    const double k = um_per(attribute(tag, std::string(name) + "Unit").value_or("\u00b5m"));
    if (k == 0) return std::nullopt;
    return *v * k;
}

}  // namespace

std::optional<OmePixels> parse_ome(std::string_view text) {
    if (!start_tag(text, "OME")) return std::nullopt;
    auto tag = start_tag(text, "Pixels");
    if (!tag) return std::nullopt;
    OmePixels p;
    auto order = attribute(*tag, "DimensionOrder");
    if (!order) return std::nullopt;
    static constexpr std::string_view kOrders[] = {"XYZCT", "XYZTC", "XYCZT", "XYCTZ", "XYTZC", "XYTCZ"};
    bool known = false;
    for (auto o : kOrders) known |= *order == o;
    if (!known) return std::nullopt;
    p.order = *order;
    auto x = size(*tag, "SizeX", true), y = size(*tag, "SizeY", true);
    auto z = size(*tag, "SizeZ", false), c = size(*tag, "SizeC", false), t = size(*tag, "SizeT", false);
    if (!x || !y || !z || !c || !t) return std::nullopt;
    p.size_x = *x;
    p.size_y = *y;
    p.size_z = *z;
    p.size_c = *c;
    p.size_t = *t;
    p.um_x = length(*tag, "PhysicalSizeX");
    p.um_y = length(*tag, "PhysicalSizeY");
    p.um_z = length(*tag, "PhysicalSizeZ");
    if (auto dt = positive(attribute(*tag, "TimeIncrement"))) {
        const double k = seconds_per(attribute(*tag, "TimeIncrementUnit").value_or("s"));
        if (k > 0) p.seconds_per_t = *dt * k;
    }
    // <UUID FileName="..."> in the TiffData elements names the file each plane
    // is in: more than one name, and this file holds only part of the image.
    std::optional<std::string> first_file;
    for (std::size_t at = text.find("FileName"); at != std::string_view::npos; at = text.find("FileName", at + 1)) {
        if (at == 0 || !space(text[at - 1])) continue;
        auto name = attribute(text.substr(at - 1, 4096), "FileName");
        if (!name) continue;
        if (!first_file) first_file = *name;
        else if (*name != *first_file) p.multi_file = true;
    }
    return p;
}

std::uint64_t ome_page(const OmePixels& p, std::uint64_t c, std::uint64_t z, std::uint64_t t) {
    std::uint64_t index = 0, stride = 1;
    for (char axis : std::string_view(p.order).substr(2)) {
        const std::uint64_t at = axis == 'Z' ? z : axis == 'C' ? c : t;
        const std::uint64_t n = axis == 'Z' ? p.size_z : axis == 'C' ? p.size_c : p.size_t;
        index += at * stride;
        stride *= n;
    }
    return index;
}

}  // namespace volio::tiff
