// The MetaImage header: "Key = Value" lines (keys case-sensitive as MetaIO
// writes them, matched case-insensitively), up to ElementDataFile, which must
// be the last field; with LIST, the lines after it name the data files.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "formats/metaimage/metaimage.h"
#include "io/file_template.h"
#include "io/text_header.h"

namespace volio::metaimage {

namespace {

bool parse_i64(std::string_view s, std::int64_t& out) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_double(std::string_view s, double& out) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

std::optional<bool> parse_bool(std::string_view v) {
    std::string l = lower(trim(v));
    if (l == "true" || l == "1" || l == "yes") return true;
    if (l == "false" || l == "0" || l == "no") return false;
    return std::nullopt;
}

}  // namespace

Result<Header> parse_header(const Source& src, const Limits& limits) {
    auto read = read_header_text(src, limits);
    if (!read) return read.take_error();
    const std::string text = std::move(*read);
    auto fail = [&](std::uint64_t at, std::string msg) -> Error { return src.error(Errc::corrupt, at, std::move(msg)); };

    Header h;
    bool seen_ndims = false, seen_data_file = false, in_list = false;
    std::vector<std::string> seen;
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t eol = text.find('\n', pos);
        if (eol == std::string::npos) {
            if (text.size() > limits.max_header_bytes)
                return src.error(Errc::limit_exceeded, pos, "MetaImage header is longer than the limit of " +
                                                                std::to_string(limits.max_header_bytes) + " bytes");
            eol = text.size();
        }
        const std::uint64_t at = pos;
        std::string_view line(text.data() + pos, eol - pos);
        pos = eol + 1;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (in_list) {
            if (trim(line).empty()) break;
            if (h.data_files.size() >= kMaxDataFiles)
                return src.error(Errc::limit_exceeded, at, "MetaImage ElementDataFile LIST names more than " +
                                                               std::to_string(kMaxDataFiles) + " files");
            h.data_files.emplace_back(trim(line));
            continue;
        }
        if (trim(line).empty()) continue;
        const auto eq = line.find('=');
        if (eq == std::string_view::npos)
            return fail(at, "MetaImage header line is not 'Key = Value': '" + std::string(line.substr(0, 80)) + "'");
        const std::string key = lower(trim(line.substr(0, eq)));
        const std::string_view value = trim(line.substr(eq + 1));
        if (std::find(seen.begin(), seen.end(), key) != seen.end()) return fail(at, "MetaImage field '" + key + "' is given twice");
        seen.push_back(key);
        auto numbers = [&](std::vector<double>& out, std::size_t n, const char* what) -> Status {
            auto w = words(value);
            if (w.size() != n)
                return fail(at, std::string("MetaImage ") + what + " has " + std::to_string(w.size()) + " values for " +
                                    std::to_string(n) + "");
            for (auto s : w) {
                double d = 0;
                if (!parse_double(s, d)) return fail(at, std::string("MetaImage ") + what + " value '" + std::string(s) + "' is not a number");
                out.push_back(d);
            }
            return Status::success();
        };
        auto need_ndims = [&](const char* what) -> Status {
            if (!seen_ndims) return fail(at, std::string("MetaImage ") + what + " comes before NDims");
            return Status::success();
        };
        if (key == "ndims") {
            std::int64_t n = 0;
            if (!parse_i64(value, n) || n < 1 || n > 4)
                return src.error(n > 4 ? Errc::unsupported : Errc::corrupt, at,
                                 "MetaImage NDims '" + std::string(value) + "' (volio reads 1 to 4)");
            h.ndims = static_cast<unsigned>(n);
            seen_ndims = true;
        } else if (key == "dimsize") {
            VOLIO_TRY(need_ndims("DimSize"));
            auto w = words(value);
            if (w.size() != h.ndims) return fail(at, "MetaImage DimSize has " + std::to_string(w.size()) + " values for NDims " + std::to_string(h.ndims));
            for (auto s : w) {
                std::int64_t n = 0;
                if (!parse_i64(s, n) || n < 1) return fail(at, "MetaImage DimSize '" + std::string(s) + "' is not a positive integer");
                h.dim_size.push_back(static_cast<std::uint64_t>(n));
            }
        } else if (key == "elementtype") {
            h.element_type = std::string(value);
        } else if (key == "elementnumberofchannels") {
            std::int64_t n = 0;
            if (!parse_i64(value, n) || n < 1 || n > 65536)
                return fail(at, "MetaImage ElementNumberOfChannels '" + std::string(value) + "' is not 1 .. 65536");
            h.channels = static_cast<std::uint32_t>(n);
        } else if (key == "elementspacing" || (key == "elementsize" && h.spacing.empty())) {
            VOLIO_TRY(need_ndims("ElementSpacing"));
            h.spacing.clear();
            VOLIO_TRY(numbers(h.spacing, h.ndims, "ElementSpacing"));
        } else if (key == "elementsize") {
            // ElementSpacing given first wins.
        } else if (key == "offset" || key == "position" || key == "origin") {
            VOLIO_TRY(need_ndims("Offset"));
            if (!h.offset.empty()) return fail(at, "MetaImage header gives more than one of Offset, Position, Origin");
            VOLIO_TRY(numbers(h.offset, h.ndims, "Offset"));
        } else if (key == "transformmatrix" || key == "rotation" || key == "orientation") {
            VOLIO_TRY(need_ndims("TransformMatrix"));
            if (!h.matrix.empty()) return fail(at, "MetaImage header gives more than one of TransformMatrix, Rotation, Orientation");
            VOLIO_TRY(numbers(h.matrix, std::size_t{h.ndims} * h.ndims, "TransformMatrix"));
        } else if (key == "anatomicalorientation") {
            h.anatomical_orientation = std::string(value);
        } else if (key == "binarydatabyteordermsb" || key == "elementbyteordermsb") {
            auto b = parse_bool(value);
            if (!b) return fail(at, "MetaImage " + key + " '" + std::string(value) + "' is neither True nor False");
            h.msb = *b;
        } else if (key == "compresseddata") {
            auto b = parse_bool(value);
            if (!b) return fail(at, "MetaImage CompressedData '" + std::string(value) + "' is neither True nor False");
            h.compressed = *b;
        } else if (key == "compresseddatasize") {
            std::int64_t n = 0;
            if (!parse_i64(value, n) || n < 0) return fail(at, "MetaImage CompressedDataSize '" + std::string(value) + "' is not a byte count");
            h.compressed_size = static_cast<std::uint64_t>(n);
        } else if (key == "headersize") {
            if (!parse_i64(value, h.header_size) || h.header_size < -1)
                return fail(at, "MetaImage HeaderSize '" + std::string(value) + "' is not a byte count (or -1)");
        } else if (key == "binarydata") {
            auto b = parse_bool(value);
            if (b && !*b) return src.error(Errc::unsupported, at, "MetaImage BinaryData = False (text samples) is not read by volio");
        } else if (key == "elementdatafile") {
            VOLIO_TRY(need_ndims("ElementDataFile"));
            seen_data_file = true;
            h.data_offset = std::min<std::uint64_t>(pos, text.size());
            auto w = words(value);
            if (w.empty()) return fail(at, "MetaImage ElementDataFile names no file");
            if (w.size() == 1 && lower(w[0]) == "local") {
                h.local = true;
            } else if (w[0] == "LIST") {
                if (w.size() > 2) return fail(at, "MetaImage 'ElementDataFile = LIST' takes at most a file dimension (2D)");
                if (w.size() == 2) {
                    std::string d = lower(w[1]);
                    if (d.size() != 2 || d[1] != 'd' || d[0] < '1' || d[0] > '0' + static_cast<int>(h.ndims))
                        return fail(at, "MetaImage LIST file dimension '" + std::string(w[1]) + "' is not 1D .. " + std::to_string(h.ndims) + "D");
                    h.file_dims = static_cast<unsigned>(d[0] - '0');
                }
                in_list = true;
            } else if (w.size() >= 4 && w[0].find('%') != std::string_view::npos) {
                FileTemplate t;
                if (auto why = parse_file_template(w[0], t))
                    return fail(at, "MetaImage ElementDataFile template '" + std::string(w[0]) + "' " + *why);
                std::int64_t first = 0, last = 0, step = 0;
                constexpr std::int64_t kBound = std::int64_t{1} << 40;
                if (!parse_i64(w[1], first) || !parse_i64(w[2], last) || !parse_i64(w[3], step) || step == 0 ||
                    (step > 0 && last < first) || (step < 0 && last > first) || std::abs(first) > kBound || std::abs(last) > kBound)
                    return fail(at, "MetaImage ElementDataFile template needs MIN MAX STEP with STEP != 0 going from MIN to MAX: '" + std::string(value) + "'");
                if (w.size() == 5) {
                    std::int64_t d = 0;
                    if (!parse_i64(w[4], d) || d < 1 || d > static_cast<std::int64_t>(h.ndims))
                        return fail(at, "MetaImage template file dimension '" + std::string(w[4]) + "' is not 1 .. " + std::to_string(h.ndims));
                    h.file_dims = static_cast<unsigned>(d);
                }
                if (w.size() > 5) return fail(at, "MetaImage ElementDataFile template has extra words");
                const std::uint64_t count = static_cast<std::uint64_t>((last - first) / step) + 1;
                if (count > kMaxDataFiles)
                    return src.error(Errc::limit_exceeded, at, "MetaImage ElementDataFile template names " + std::to_string(count) + " files, more than " + std::to_string(kMaxDataFiles));
                for (std::uint64_t i = 0; i < count; ++i) h.data_files.push_back(expand_file_template(t, first + static_cast<std::int64_t>(i) * step));
            } else {
                h.data_files.emplace_back(value);  // one name (spaces allowed)
            }
            if (!in_list) break;
        } else {
            h.other_fields.emplace_back(std::string(trim(line.substr(0, eq))), std::string(value));
        }
    }
    if (!seen_ndims) return fail(0, "MetaImage header has no NDims (not a MetaImage file?)");
    if (h.dim_size.empty()) return fail(0, "MetaImage header has no DimSize");
    if (h.element_type.empty()) return fail(0, "MetaImage header has no ElementType");
    if (!seen_data_file) return fail(text.size(), "MetaImage header has no ElementDataFile (truncated?)");
    if (in_list && h.data_files.empty()) return fail(0, "MetaImage 'ElementDataFile = LIST' is followed by no file names");
    return h;
}

}  // namespace volio::metaimage
