// The Nrrd header: magic line, "field: value" lines, "key:=value" pairs,
// "# comments", up to a blank line (attached data follows) or the end of a
// detached header. Text only; nothing here touches the data.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>

#include "formats/nrrd/nrrd.h"
#include "io/file_template.h"
#include "io/text_header.h"

namespace volio::nrrd {

const char* encoding_name(Encoding e) {
    switch (e) {
        case Encoding::raw: return "raw";
        case Encoding::gzip: return "gzip";
        case Encoding::bzip2: return "bzip2";
        case Encoding::ascii: return "ascii";
        case Encoding::hex: return "hex";
    }
    return "raw";
}

namespace {

// Key/value text escapes: "\n" and "\\" (the NRRD spec's only two).
std::string unescape(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '\\' && i + 1 < s.size() && (s[i + 1] == 'n' || s[i + 1] == '\\')) {
            out += s[i + 1] == 'n' ? '\n' : '\\';
            ++i;
        } else {
            out += s[i];
        }
    }
    return out;
}

// The number of dimensions of a named space (teem's airEnum nrrdSpace).
unsigned space_dimension_of(const std::string& name) {
    static const std::pair<const char*, unsigned> spaces[] = {
        {"right-anterior-superior", 3}, {"ras", 3}, {"left-anterior-superior", 3}, {"las", 3},
        {"left-posterior-superior", 3}, {"lps", 3}, {"right-anterior-superior-time", 4},
        {"rast", 4}, {"left-anterior-superior-time", 4}, {"last", 4},
        {"left-posterior-superior-time", 4}, {"lpst", 4}, {"scanner-xyz", 3},
        {"scanner-xyz-time", 4}, {"3d-right-handed", 3}, {"3d-left-handed", 3},
        {"3d-right-handed-time", 4}, {"3d-left-handed-time", 4}};
    std::string n = lower(name);
    for (const auto& [s, d] : spaces)
        if (n == s) return d;
    return 0;
}

// "(a,b,c)": a vector of `n` numbers; false when malformed.
bool parse_vector(std::string_view& rest, unsigned n, std::array<double, 3>& out) {
    rest = trim(rest);
    if (rest.empty() || rest.front() != '(') return false;
    auto close = rest.find(')');
    if (close == std::string_view::npos) return false;
    std::string_view inner = rest.substr(1, close - 1);
    rest.remove_prefix(close + 1);
    unsigned count = 0;
    out = {0, 0, 0};
    while (true) {
        auto comma = inner.find(',');
        std::string_view item = trim(inner.substr(0, comma));
        if (count >= 3 || count >= n) return false;
        if (!parse_double(item, out[count])) return false;
        ++count;
        if (comma == std::string_view::npos) break;
        inner.remove_prefix(comma + 1);
    }
    return count == n;
}

}  // namespace

bool parse_u64(std::string_view s, std::uint64_t& out) {
    s = trim(s);
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_i64(std::string_view s, std::int64_t& out) {
    s = trim(s);
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_double(std::string_view s, double& out) {
    s = trim(s);
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    std::string l = lower(s);
    if (l == "nan" || l == "-nan") { out = std::numeric_limits<double>::quiet_NaN(); return true; }
    if (l == "inf" || l == "infinity") { out = std::numeric_limits<double>::infinity(); return true; }
    if (l == "-inf" || l == "-infinity") { out = -std::numeric_limits<double>::infinity(); return true; }
    auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

Result<Header> parse_header(const Source& src, const Limits& limits) {
    // Read up to the header limit (plus one byte, to tell "too long" from "ends here").
    auto read = read_header_text(src, limits);
    if (!read) return read.take_error();
    std::string text = std::move(*read);

    Header h;
    auto fail = [&](std::uint64_t offset, std::string msg) -> Error {
        return src.error(Errc::corrupt, offset, std::move(msg));
    };
    if (text.size() < 8 || text.compare(0, 7, "NRRD000") != 0 || !std::isdigit(static_cast<unsigned char>(text[7])))
        return fail(0, "not a Nrrd file (the first line must be NRRD0001 ... NRRD0005)");
    h.version = text[7] - '0';
    if (h.version < 1 || h.version > 5)
        return src.error(Errc::unsupported, 0, "Nrrd version " + text.substr(0, 8) + " (volio reads NRRD0001 to NRRD0005)");

    bool seen_dimension = false, seen_type = false, in_list = false;
    std::vector<std::string> seen;  // fields given so far, to refuse repeats
    std::size_t pos = text.find('\n');
    if (pos == std::string::npos) pos = text.size();
    ++pos;
    while (pos < text.size()) {
        std::size_t eol = text.find('\n', pos);
        if (eol == std::string::npos) {
            if (text.size() > limits.max_header_bytes)
                return src.error(Errc::limit_exceeded, pos,
                                 "Nrrd header is longer than the limit of " +
                                     std::to_string(limits.max_header_bytes) + " bytes");
            eol = text.size();  // a detached header may end without a newline
        }
        const std::uint64_t line_offset = pos;
        std::string_view line(text.data() + pos, eol - pos);
        pos = eol + 1;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (line.empty()) {
            h.ended_by_blank_line = true;
            h.data_offset = std::min<std::uint64_t>(pos, text.size());
            break;
        }
        if (in_list) {  // "data file: LIST": every further line names a file
            if (h.data_files.size() >= kMaxDataFiles)
                return src.error(Errc::limit_exceeded, line_offset,
                                 "Nrrd data file LIST names more than " + std::to_string(kMaxDataFiles) + " files");
            h.data_files.emplace_back(trim(line));
            continue;
        }
        if (line.front() == '#') {
            h.comments.emplace_back(trim(line.substr(1)));
            continue;
        }
        if (auto kv = line.find(":="); kv != std::string_view::npos) {
            h.key_values.emplace_back(unescape(line.substr(0, kv)), unescape(line.substr(kv + 2)));
            continue;
        }
        auto colon = line.find(": ");
        if (colon == std::string_view::npos) {
            if (!line.empty() && line.back() == ':') colon = line.size() - 1;  // "field:" with no value
            else return fail(line_offset, "Nrrd header line is neither 'field: value', 'key:=value' nor a comment: '" +
                                              std::string(line.substr(0, 80)) + "'");
        }
        std::string field = lower(trim(line.substr(0, colon)));
        std::string_view value = trim(line.substr(std::min(colon + 2, line.size())));
        // Teem's aliases.
        if (field == "datafile") field = "data file";
        if (field == "lineskip") field = "line skip";
        if (field == "byteskip") field = "byte skip";
        if (field == "centerings") field = "centers";
        if (field == "oldmin") field = "old min";
        if (field == "oldmax") field = "old max";
        if (field == "axismins") field = "axis mins";
        if (field == "axismaxs") field = "axis maxs";
        if (std::find(seen.begin(), seen.end(), field) != seen.end())
            return fail(line_offset, "Nrrd field '" + field + "' is given twice");
        seen.push_back(field);

        auto per_axis = [&](const char* what) -> Result<std::vector<std::string_view>> {
            if (!seen_dimension)
                return fail(line_offset, std::string("Nrrd field '") + what + "' comes before 'dimension'");
            auto w = words(value);
            if (w.size() != h.dimension)
                return fail(line_offset, std::string("Nrrd field '") + what + "' has " + std::to_string(w.size()) +
                                             " values for " + std::to_string(h.dimension) + " axes");
            return w;
        };

        if (field == "type") {
            h.type_text = lower(std::string(value));
            seen_type = true;
        } else if (field == "dimension") {
            std::uint64_t d = 0;
            if (!parse_u64(value, d) || d == 0)
                return fail(line_offset, "Nrrd dimension '" + std::string(value) + "' is not a positive integer");
            if (d > kMaxDimension)
                return fail(line_offset, "Nrrd dimension " + std::to_string(d) + " is over teem's maximum of 16");
            h.dimension = static_cast<unsigned>(d);
            seen_dimension = true;
        } else if (field == "sizes") {
            auto w = per_axis("sizes");
            if (!w) return w.take_error();
            for (auto s : *w) {
                std::uint64_t n = 0;
                if (!parse_u64(s, n) || n == 0)
                    return fail(line_offset, "Nrrd size '" + std::string(s) + "' is not a positive integer");
                h.sizes.push_back(n);
            }
        } else if (field == "spacings") {
            auto w = per_axis("spacings");
            if (!w) return w.take_error();
            for (auto s : *w) {
                double v = 0;
                if (!parse_double(s, v)) return fail(line_offset, "Nrrd spacing '" + std::string(s) + "' is not a number");
                h.spacings.push_back(v);
            }
        } else if (field == "kinds") {
            auto w = per_axis("kinds");
            if (!w) return w.take_error();
            for (auto s : *w) h.kinds.push_back(lower(s));
        } else if (field == "space" || field == "space dimension") {
            if (std::find(seen.begin(), seen.end(), field == "space" ? "space dimension" : "space") != seen.end())
                return fail(line_offset, "Nrrd header gives both 'space' and 'space dimension'");
            std::uint64_t d = 0;
            if (field == "space") {
                h.space = std::string(value);
                d = space_dimension_of(h.space);
                if (d == 0) return fail(line_offset, "Nrrd space '" + h.space + "' is not one teem knows");
            } else if (!parse_u64(value, d) || d == 0 || d > 3) {
                return src.error(Errc::unsupported, line_offset,
                                 "Nrrd space dimension '" + std::string(value) + "' (volio maps 1 to 3)");
            }
            if (d > 3)  // the "-time" spaces: time is not a direction volio can hold
                return src.error(Errc::unsupported, line_offset,
                                 "Nrrd space '" + h.space + "' has a time dimension; volio maps 3-D spaces only");
            h.space_dimension = static_cast<unsigned>(d);
        } else if (field == "space directions") {
            if (!seen_dimension || h.space_dimension == 0)
                return fail(line_offset, "Nrrd 'space directions' comes before 'dimension' and 'space'");
            std::string_view rest = value;
            for (unsigned a = 0; a < h.dimension; ++a) {
                rest = trim(rest);
                if (rest.substr(0, 4) == "none") {
                    h.space_directions.emplace_back(std::nullopt);
                    rest.remove_prefix(4);
                    continue;
                }
                std::array<double, 3> v{};
                if (!parse_vector(rest, h.space_dimension, v))
                    return fail(line_offset, "Nrrd 'space directions' needs " + std::to_string(h.dimension) +
                                                 " vectors of " + std::to_string(h.space_dimension) +
                                                 " numbers or 'none': '" + std::string(value.substr(0, 120)) + "'");
                h.space_directions.emplace_back(v);
            }
            if (!trim(rest).empty())
                return fail(line_offset, "Nrrd 'space directions' has more entries than the " +
                                             std::to_string(h.dimension) + " axes");
        } else if (field == "space origin") {
            if (h.space_dimension == 0) return fail(line_offset, "Nrrd 'space origin' comes before 'space'");
            std::string_view rest = value;
            std::array<double, 3> v{};
            if (!parse_vector(rest, h.space_dimension, v) || !trim(rest).empty())
                return fail(line_offset, "Nrrd 'space origin' is not a vector of " +
                                             std::to_string(h.space_dimension) + " numbers");
            h.space_origin = v;
        } else if (field == "encoding") {
            std::string e = lower(value);
            if (e == "raw") h.encoding = Encoding::raw;
            else if (e == "gz" || e == "gzip") h.encoding = Encoding::gzip;
            else if (e == "bz2" || e == "bzip2") h.encoding = Encoding::bzip2;
            else if (e == "txt" || e == "text" || e == "ascii") h.encoding = Encoding::ascii;
            else if (e == "hex") h.encoding = Encoding::hex;
            else return src.error(Errc::unsupported, line_offset,
                                  "Nrrd encoding '" + std::string(value) + "' (volio reads raw, gzip, bzip2, ascii, hex)");
            h.has_encoding = true;
        } else if (field == "endian") {
            std::string e = lower(value);
            if (e == "little") h.endian = Endian::little;
            else if (e == "big") h.endian = Endian::big;
            else return fail(line_offset, "Nrrd endian '" + std::string(value) + "' is neither little nor big");
        } else if (field == "byte skip") {
            if (!parse_i64(value, h.byte_skip) || h.byte_skip < -1)
                return fail(line_offset, "Nrrd byte skip '" + std::string(value) +
                                             "' is not a byte count (or -1, for 'the data end the file')");
        } else if (field == "line skip") {
            if (!parse_u64(value, h.line_skip))
                return fail(line_offset, "Nrrd line skip '" + std::string(value) + "' is not a line count");
        } else if (field == "data file") {
            if (!seen_dimension) return fail(line_offset, "Nrrd 'data file' comes before 'dimension'");
            h.data_file_text = std::string(value);
            auto w = words(value);
            if (w.empty()) return fail(line_offset, "Nrrd 'data file' names no file");
            auto subdim = [&](std::string_view s) -> Status {
                std::uint64_t d = 0;
                if (!parse_u64(s, d) || d == 0 || d > h.dimension)
                    return fail(line_offset, "Nrrd data file sub-dimension '" + std::string(s) +
                                                 "' is not 1 .. " + std::to_string(h.dimension));
                h.data_subdim = static_cast<unsigned>(d);
                return Status::success();
            };
            if (w[0] == "LIST") {
                if (w.size() > 2) return fail(line_offset, "Nrrd 'data file: LIST' takes at most a sub-dimension");
                if (w.size() == 2) VOLIO_TRY(subdim(w[1]));
                in_list = true;
            } else if (w.size() >= 4 && value.find('%') != std::string_view::npos) {
                FileTemplate t;
                if (auto why = parse_file_template(w[0], t))
                    return fail(line_offset, "Nrrd data file template '" + std::string(w[0]) + "' " + *why);
                std::int64_t first = 0, last = 0, step = 0;
                constexpr std::int64_t kBound = std::int64_t{1} << 40;  // keeps the arithmetic below exact
                if (!parse_i64(w[1], first) || !parse_i64(w[2], last) || !parse_i64(w[3], step) || step == 0 ||
                    (step > 0 && last < first) || (step < 0 && last > first) ||
                    first < -kBound || first > kBound || last < -kBound || last > kBound)
                    return fail(line_offset, "Nrrd data file template needs MIN MAX STEP with STEP != 0 "
                                             "going from MIN to MAX: '" + std::string(value) + "'");
                if (w.size() == 5) VOLIO_TRY(subdim(w[4]));
                if (w.size() > 5) return fail(line_offset, "Nrrd data file template has extra words");
                std::uint64_t count = static_cast<std::uint64_t>((last - first) / step) + 1;
                if (count > kMaxDataFiles)
                    return src.error(Errc::limit_exceeded, line_offset,
                                     "Nrrd data file template names " + std::to_string(count) +
                                         " files, more than " + std::to_string(kMaxDataFiles));
                for (std::uint64_t i = 0; i < count; ++i)
                    h.data_files.push_back(expand_file_template(t, first + static_cast<std::int64_t>(i) * step));
            } else {
                if (w.size() != 1 && value.find('%') == std::string_view::npos)
                    h.data_files.emplace_back(value);  // a single name with spaces
                else if (w.size() != 1)
                    return fail(line_offset, "Nrrd data file template needs MIN MAX STEP: '" + std::string(value) + "'");
                else
                    h.data_files.emplace_back(w[0]);
            }
        } else {
            // content, centers, labels, units, min, max, measurement frame ...: kept as they are.
            h.other_fields.emplace_back(field, std::string(value));
        }
    }
    if (!h.ended_by_blank_line) h.data_offset = text.size();
    if (!seen_type) return fail(0, "Nrrd header has no 'type' field");
    if (!seen_dimension) return fail(0, "Nrrd header has no 'dimension' field");
    if (h.sizes.empty()) return fail(0, "Nrrd header has no 'sizes' field");
    if (!h.has_encoding) return fail(0, "Nrrd header has no 'encoding' field");
    if (!h.spacings.empty() && !h.space_directions.empty())
        for (unsigned a = 0; a < h.dimension; ++a)
            if (!std::isnan(h.spacings[a]) && h.space_directions[a])
                return fail(0, "Nrrd axis " + std::to_string(a) + " has both a spacing and a space direction");
    if (in_list && h.data_files.empty()) return fail(0, "Nrrd 'data file: LIST' is followed by no file names");
    if (h.data_files.empty() && !h.ended_by_blank_line)
        return fail(text.size(), "Nrrd header is not ended by a blank line and names no data file (truncated?)");
    return h;
}

}  // namespace volio::nrrd
