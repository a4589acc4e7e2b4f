#include "tf/vtf.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "io/atomic_file.h"
#include "volio/source.h"
#include "volio/tf_io.h"

namespace volio {

namespace vtf {

std::optional<std::size_t> TextLines::split(std::string_view text) {
    text_ = text;
    lines_.clear();
    current_ = 0;
    std::size_t pos = 0;
    while (pos < text.size()) {
        // Look no further than one line may reach (a huge line fails fast).
        std::size_t nl = text.substr(pos, kMaxLineBytes + 2).find('\n');
        if (nl != std::string_view::npos) nl += pos;
        std::size_t end = nl == std::string_view::npos ? std::min(text.size(), pos + kMaxLineBytes + 2) : nl;
        std::size_t len = end - pos;
        if (len > 0 && text[end - 1] == '\r') --len;
        lines_.push_back({pos, len});
        if (len > kMaxLineBytes) return lines_.size() - 1;
        if (nl == std::string_view::npos) break;
        pos = nl + 1;
    }
    return std::nullopt;
}

std::optional<std::string_view> TextLines::peek(std::size_t k) {
    if (k >= lines_.size() - std::min(lines_.size(), current_)) return std::nullopt;
    return text(current_ + k);
}

}  // namespace vtf

namespace {

bool iequals(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::toupper(static_cast<unsigned char>(a[i])) != std::toupper(static_cast<unsigned char>(b[i])))
            return false;
    return true;
}

}  // namespace

Result<std::vector<TransferFunction>> parse_vtf(std::string_view text, const std::string& name) {
    vtf::TextLines lines;
    if (auto bad = lines.split(text)) {
        return make_error(Errc::corrupt, name, lines.line(*bad).offset,
                          "line " + std::to_string(*bad + 1) + " is longer than " +
                              std::to_string(vtf::kMaxLineBytes) + " bytes: not a transfer-function file");
    }
    std::vector<TransferFunction> tfs;
    std::size_t current = 0;
    auto tf = [&]() -> TransferFunction& {
        if (tfs.empty()) tfs.emplace_back();
        return tfs[current];
    };
    virvo_tf::WidgetParser parser;
    std::vector<virvo_tf::ParseNote> notes;  // a .vtf has no one to tell
    for (std::size_t i = 0; i < lines.size();) {
        const std::string_view line = lines.text(i);
        const std::uint64_t off = lines.line(i).offset;
        auto fail = [&](const std::string& msg) {
            return make_error(Errc::corrupt, name, off, "line " + std::to_string(i + 1) + ": " + msg);
        };
        const auto tok = virvo_tf::split_tokens(virvo_tf::strip_comment(line));
        if (tok.empty()) {
            if (virvo_tf::is_volio_comment(line)) parser.comment(line, tf(), notes);
            ++i;
            continue;
        }
        if (iequals(tok[0], "TF")) {
            parser.other_line();
            std::optional<double> n = tok.size() >= 2 ? virvo_tf::parse_f64(tok[1]) : std::nullopt;
            // Bounded before the cast: a double beyond size_t does not convert.
            if (!n || !(*n >= 0 && *n < 4294967296.0) || *n != static_cast<double>(static_cast<std::size_t>(*n)))
                return fail("TF needs the number of the transfer function (TF 0, TF 1 ...)");
            const auto idx = static_cast<std::size_t>(*n);
            if (idx > tfs.size())
                return fail("TF " + std::to_string(idx) + " follows " + std::to_string(tfs.size()) +
                            " transfer functions: they are numbered 0, 1, 2 ... in order");
            if (idx == tfs.size()) tfs.emplace_back();
            current = idx;
            ++i;
            continue;
        }
        if (!virvo_tf::is_widget_keyword(tok[0]))
            return fail(virvo_tf::quoted(tok[0]) + " is not a Virvo widget line");
        lines.seek(i);
        std::string error;
        std::size_t used = parser.parse(lines, tf(), notes, error);
        if (used == 0) return fail(error);
        i += used;
    }
    if (tfs.empty()) tfs.emplace_back();
    return tfs;
}

Result<std::vector<TransferFunction>> read_vtf(const std::string& path) {
    auto src = open_file(path);
    if (!src) return src.take_error();
    const Source& s = **src;
    if (s.size() > vtf::kMaxFileBytes)
        return s.error(Errc::limit_exceeded, 0,
                       "transfer-function file has " + std::to_string(s.size()) +
                           " bytes, more than the " + std::to_string(vtf::kMaxFileBytes) +
                           " a .vtf may have");
    std::string text(static_cast<std::size_t>(s.size()), '\0');
    VOLIO_TRY(s.read_exact(0, std::as_writable_bytes(std::span<char>(text.data(), text.size())),
                           "transfer-function text"));
    return parse_vtf(text, path);
}

std::string format_vtf(const TransferFunction& tf) {
    if (tf.is_table()) return {};
    return virvo_tf::format_widgets(tf);
}

Status write_vtf(const TransferFunction& tf, const std::string& path) {
    if (tf.is_table())
        return make_error(Errc::unsupported, path, std::nullopt,
                          "a lookup-table transfer function has no widget lines, and a .vtf holds "
                          "widgets only");
    auto f = AtomicFile::create(path, false);
    if (!f) return f.take_error();
    VOLIO_TRY((*f)->write(format_vtf(tf)));
    return (*f)->commit();
}

}  // namespace volio
