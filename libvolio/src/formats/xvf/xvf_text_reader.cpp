// Text XVF reader (Virvo's VERSION 2.0-4.0 keyword header, binary icon and
// frames). spec/XVF-text.md is the normative description.
//
// open() reads the header text in bounded segments (at most
// Limits::max_header_bytes in all, no line over 64 KiB), the icon, and then
// only the frame length prefixes, so that each frame can be read on its own.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "codecs/endian.h"
#include "codecs/rle.h"
#include "formats/xvf/xvf.h"
#include "tf/virvo_widgets.h"
#include "tf/vtf.h"

namespace volio::xvf {

namespace {

constexpr std::size_t kMaxLine = vtf::kMaxLineBytes;
// An icon is a thumbnail: 16384^2 RGBA is 1 GiB already.
constexpr std::uint64_t kMaxIconSide = 16384;
// Virvo's RLE turns 1 + s bytes into at most 129 s bytes.
constexpr std::uint64_t kMaxRleRatio = 129;

std::string upper(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return out;
}

std::string show(std::string_view tok) { return virvo_tf::quoted(tok); }

// A whole number >= 0 written as any real ("32", "32.0", "3.2e1"), as Virvo's
// tokenizer reads every number as a real.
std::optional<std::uint64_t> parse_count(std::string_view t) {
    auto v = virvo_tf::parse_f64(t);
    if (!v || *v < 0 || *v > 9.0e15 || std::floor(*v) != *v) return std::nullopt;
    return static_cast<std::uint64_t>(*v);
}

// Header text from `base`: one read of up to `budget` bytes (or the source's
// memory), split into lines on demand.
class Segment final : public virvo_tf::LineCursor {
public:
    struct Line {
        std::uint64_t offset = 0;  // in the source
        std::size_t size = 0;      // without '\n' (and a '\r' before it)
        std::uint64_t next = 0;    // offset after the line end
        bool terminated = false;   // ended by '\n' (not by the end of the file)
    };
    enum class Stop { none, end_of_file, too_long, over_budget, read_failed };

    Status load(const Source& src, std::uint64_t base, std::uint64_t budget) {
        src_ = &src;
        base_ = base;
        lines_.clear();
        current_ = 0;
        stop_ = Stop::none;
        read_error_.reset();
        const std::uint64_t left = src.size() - std::min(src.size(), base);
        limit_ = std::min(left, budget);
        reaches_eof_ = limit_ == left;
        auto mem = src.memory();
        if (!mem.empty()) {
            text_ = std::string_view(reinterpret_cast<const char*>(mem.data()) + base,
                                     static_cast<std::size_t>(limit_));
            return Status::success();
        }
        own_.clear();
        text_ = {};
        grow();
        if (read_error_) return *read_error_;
        return Status::success();
    }

    // Line i of this segment (0 = the first), splitting up to it.
    const Line* line(std::size_t i) {
        while (lines_.size() <= i) {
            if (stop_ != Stop::none) return nullptr;
            const std::size_t pos = lines_.empty() ? 0 : static_cast<std::size_t>(lines_.back().next - base_);
            const void* nl = nullptr;
            std::size_t look = 0;
            for (;;) {
                look = pos < text_.size() ? std::min(text_.size() - pos, kMaxLine + 2) : 0;
                nl = look ? std::memchr(text_.data() + pos, '\n', look) : nullptr;
                if (nl || look >= kMaxLine + 2 || text_.size() >= limit_) break;
                if (!grow()) {
                    stop_ = Stop::read_failed;
                    return nullptr;
                }
            }
            if (pos >= text_.size()) {
                stop_ = reaches_eof_ ? Stop::end_of_file : Stop::over_budget;
                stop_offset_ = base_ + pos;
                return nullptr;
            }
            Line l;
            l.offset = base_ + pos;
            if (nl) {
                const std::size_t end = static_cast<std::size_t>(static_cast<const char*>(nl) - text_.data());
                l.size = end - pos;
                l.next = base_ + end + 1;
                l.terminated = true;
            } else if (look > kMaxLine + 1) {
                stop_ = Stop::too_long;
                stop_offset_ = base_ + pos;
                return nullptr;
            } else if (!reaches_eof_) {
                stop_ = Stop::over_budget;
                stop_offset_ = base_ + pos;
                return nullptr;
            } else {
                l.size = text_.size() - pos;
                l.next = base_ + text_.size();
            }
            if (l.size > 0 && text_[static_cast<std::size_t>(l.offset - base_) + l.size - 1] == '\r') --l.size;
            if (l.size > kMaxLine) {
                stop_ = Stop::too_long;
                stop_offset_ = l.offset;
                return nullptr;
            }
            lines_.push_back(l);
        }
        return &lines_[i];
    }
    std::string_view text(const Line& l) const {
        return text_.substr(static_cast<std::size_t>(l.offset - base_), l.size);
    }
    std::optional<std::string_view> peek(std::size_t k) override {
        const Line* l = line(current_ + k);
        if (!l) return std::nullopt;
        return text(*l);
    }
    void seek(std::size_t i) { current_ = i; }
    Stop stop() const { return stop_; }
    std::uint64_t stop_offset() const { return stop_offset_; }
    const std::optional<Error>& read_error() const { return read_error_; }

private:
    // Reads more of the segment (a file source): the header is read in
    // doubling chunks, so that little beyond its end is read.
    bool grow() {
        const std::size_t have = own_.size();
        const std::size_t want = static_cast<std::size_t>(
            std::min<std::uint64_t>(limit_, std::max<std::uint64_t>(2 * have, kFirstChunk)));
        if (want <= have) return false;
        own_.resize(want);
        Status st = src_->read_exact(base_ + have,
                                     std::as_writable_bytes(std::span<char>(own_.data() + have, want - have)),
                                     "XVF header");
        if (!st.ok()) {
            read_error_ = st.take_error();
            own_.resize(have);
            return false;
        }
        text_ = own_;
        return true;
    }

    static constexpr std::size_t kFirstChunk = 512;
    const Source* src_ = nullptr;
    std::uint64_t limit_ = 0;
    std::optional<Error> read_error_;
    std::uint64_t base_ = 0;
    std::string_view text_;
    std::string own_;
    bool reaches_eof_ = false;
    std::vector<Line> lines_;
    std::size_t current_ = 0;
    Stop stop_ = Stop::none;
    std::uint64_t stop_offset_ = 0;
};

struct FrameAt {
    std::uint64_t offset = 0;  // of the data (after the length prefix)
    std::uint64_t length = 0;  // RLE bytes; 0 = raw frame
};

class XvfTextReader final : public Reader {
public:
    Result<Spec> open(const Source& src, const Limits& limits) override {
        src_ = &src;
        frames_.clear();
        {
            std::array<std::byte, 3> magic{};
            if (src.size() < 3 || !src.read_exact(0, magic, "XVF magic").ok() ||
                std::memcmp(magic.data(), "XVF", 3) != 0)
                return src.error(Errc::corrupt, 0, "not a text XVF file (it does not start with 'XVF')");
        }
        Header h;
        VOLIO_TRY(parse_header(src, limits, h));
        Spec s;
        VOLIO_TRY(make_spec(src, limits, h, s));
        VOLIO_TRY(check_spec(s, limits, {src.size() - h.data_offset, true, h.data_offset}, src.name()));
        big_endian_file_ = h.big_endian;
        VOLIO_TRY(walk_frames(src, s, h));
        spec_ = s;
        return s;
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        if (!src_ || frame >= frames_.size() || out.size() != spec_.bytes_per_frame())
            return make_error(Errc::internal, src_ ? src_->name() : "", std::nullopt,
                              "XVF: bad frame number or buffer size");
        const FrameAt& fr = frames_[frame];
        const std::string what = "voxel data of frame " + std::to_string(frame);
        if (fr.length == 0) {
            VOLIO_TRY(src_->read_exact(fr.offset, out, what.c_str()));
        } else {
            std::span<const std::byte> in;
            auto mem = src_->memory();
            if (!mem.empty()) {
                in = mem.subspan(static_cast<std::size_t>(fr.offset), static_cast<std::size_t>(fr.length));
            } else {
                buf_.resize(static_cast<std::size_t>(fr.length));
                VOLIO_TRY(src_->read_exact(fr.offset, buf_, what.c_str()));
                in = buf_;
            }
            std::size_t bad = 0;
            if (auto err = rle::decode(in, spec_.bytes_per_voxel(), out, bad))
                return src_->error(Errc::corrupt, fr.offset + bad,
                                   "RLE data of frame " + std::to_string(frame) + ": " + *err);
        }
        to_host(out);
        return Status::success();
    }

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                       std::span<std::byte> out) override {
        const std::uint64_t slice = spec_.bytes_per_slice();
        if (!src_ || frame >= frames_.size() || z0 > z1 || z1 > spec_.dims[2] ||
            out.size() != (z1 - z0) * slice)
            return make_error(Errc::internal, src_ ? src_->name() : "", std::nullopt,
                              "XVF: bad frame or slice range");
        const FrameAt& fr = frames_[frame];
        if (fr.length != 0) return Reader::read_slices(frame, z0, z1, out);
        const std::string what = "voxel data of frame " + std::to_string(frame);
        VOLIO_TRY(src_->read_exact(fr.offset + z0 * slice, out, what.c_str()));
        to_host(out);
        return Status::success();
    }

private:
    struct Header {
        bool io32 = false;
        bool big_endian = true;
        std::optional<std::array<std::uint64_t, 3>> voxels;
        std::uint64_t frames = 1, bpc = 1, channels = 1;
        std::uint64_t bpc_offset = 0, channels_offset = 0;
        std::array<double, 3> dist{1, 1, 1}, pos{0, 0, 0};
        double dtime = 1;
        std::optional<std::array<double, 2>> minmax, range;
        std::vector<std::string> names;
        std::uint64_t names_offset = 0;
        std::vector<TransferFunction> tfs;
        Icon icon;
        std::uint64_t data_offset = 0;
    };

    void to_host(std::span<std::byte> d) const {
        const std::size_t s = sample_size(spec_.type);
        if (s > 1 && big_endian_file_ == endian::host_is_little) endian::swap_samples(d, s);
    }

    Status parse_header(const Source& src, const Limits& limits, Header& h) {
        auto corrupt = [&](std::uint64_t off, std::string msg) {
            return Status(src.error(Errc::corrupt, off, std::move(msg)));
        };
        std::uint64_t used = 0;  // header text bytes before the current segment
        Segment seg;
        std::uint64_t base = 0;
        VOLIO_TRY(seg.load(src, base, limits.max_header_bytes));
        std::size_t current_tf = 0;
        auto tf = [&]() -> TransferFunction& {
            if (h.tfs.empty()) h.tfs.emplace_back();
            return h.tfs[current_tf];
        };
        virvo_tf::WidgetParser parser;
        std::vector<virvo_tf::ParseNote> pnotes;
        std::size_t line_no = 0;  // 1-based number of the current line
        for (std::size_t i = 0;;) {
            const Segment::Line* lp = seg.line(i);
            if (!lp) {
                switch (seg.stop()) {
                    case Segment::Stop::too_long:
                        return corrupt(seg.stop_offset(),
                                       "header line " + std::to_string(line_no + 1) + " is longer than " +
                                           std::to_string(kMaxLine) + " bytes: not a text XVF header");
                    case Segment::Stop::read_failed:
                        if (seg.read_error()) return *seg.read_error();
                        return corrupt(seg.stop_offset(), "XVF header could not be read");
                    case Segment::Stop::over_budget:
                        return Status(src.error(
                            Errc::limit_exceeded, seg.stop_offset(),
                            "XVF header is longer than " + std::to_string(limits.max_header_bytes) +
                                " bytes (the header-size limit) without reaching VOXELDATA"));
                    default:
                        return corrupt(src.size(), "XVF header ends at byte " + std::to_string(src.size()) +
                                                       " without a VOXELDATA line");
                }
            }
            const Segment::Line l = *lp;
            ++line_no;
            const std::string_view text = seg.text(l);
            const std::string where = "line " + std::to_string(line_no) + ": ";
            const auto tok = virvo_tf::split_tokens(virvo_tf::strip_comment(text));
            if (tok.empty()) {
                if (virvo_tf::is_volio_comment(text)) {
                    pnotes.clear();
                    parser.comment(text, tf(), pnotes);
                    for (auto& n : pnotes) note(n.code, l.offset, where + n.message);
                }
                ++i;
                continue;
            }
            if (virvo_tf::looks_numeric(tok[0])) {
                parser.other_line();
                note("not-a-keyword", l.offset,
                     where + "starts with the number " + show(tok[0]) + ", not a keyword; skipped");
                ++i;
                continue;
            }
            const std::string kw = upper(tok[0]);
            if (virvo_tf::is_widget_keyword(kw)) {
                seg.seek(i);
                std::string error;
                pnotes.clear();
                const std::size_t n = parser.parse(seg, tf(), pnotes, error);
                for (auto& pn : pnotes) note(pn.code, l.offset, where + pn.message);
                if (n == 0) {
                    if (seg.stop() == Segment::Stop::too_long || seg.stop() == Segment::Stop::over_budget)
                        continue;  // reported by the next seg.line()
                    return corrupt(l.offset, where + error);
                }
                i += n;
                line_no += n - 1;
                continue;
            }
            parser.other_line();
            // Arguments of a keyword: numbers.
            auto reals = [&](std::size_t count, double* out) -> Status {
                if (tok.size() < count + 1)
                    return corrupt(l.offset, where + kw + " needs " + std::to_string(count) +
                                                 (count == 1 ? " number" : " numbers"));
                for (std::size_t k = 0; k < count; ++k) {
                    auto v = virvo_tf::parse_f64(tok[k + 1]);
                    if (!v)
                        return corrupt(l.offset, where + kw + " value " + show(tok[k + 1]) +
                                                     " is not a finite number");
                    out[k] = *v;
                }
                return Status::success();
            };
            auto counts = [&](std::size_t count, std::uint64_t* out) -> Status {
                if (tok.size() < count + 1)
                    return corrupt(l.offset, where + kw + " needs " + std::to_string(count) +
                                                 (count == 1 ? " whole number" : " whole numbers"));
                for (std::size_t k = 0; k < count; ++k) {
                    auto v = parse_count(tok[k + 1]);
                    if (!v)
                        return corrupt(l.offset, where + kw + " value " + show(tok[k + 1]) +
                                                     " is not a whole number >= 0");
                    out[k] = *v;
                }
                return Status::success();
            };
            if (kw == "XVF" || kw == "ZOOMRANGE") {
                // ZOOMRANGE: written by Virvo from the mapping, ignored by its reader.
            } else if (kw == "VERSION") {
                double v = 0;
                VOLIO_TRY(reals(1, &v));
                if (!(v >= 2.0 && v <= 4.0))
                    return Status(src.error(Errc::unsupported, l.offset,
                                            where + "VERSION " + show(tok[1]) +
                                                " is not one volio reads (2.0 to 4.0)"));
                // Virvo compares its float with 2.0: only exactly 2.0 has 32-bit lengths.
                h.io32 = static_cast<float>(v) == 2.0f;
            } else if (kw == "VOXELS") {
                std::array<std::uint64_t, 3> v{};
                VOLIO_TRY(counts(3, v.data()));
                h.voxels = v;
            } else if (kw == "TIMESTEPS") {
                VOLIO_TRY(counts(1, &h.frames));
            } else if (kw == "BPC") {
                VOLIO_TRY(counts(1, &h.bpc));
                h.bpc_offset = l.offset;
            } else if (kw == "CHANNELS") {
                VOLIO_TRY(counts(1, &h.channels));
                h.channels_offset = l.offset;
            } else if (kw == "DIST") {
                VOLIO_TRY(reals(3, h.dist.data()));
            } else if (kw == "POS") {
                VOLIO_TRY(reals(3, h.pos.data()));
            } else if (kw == "DTIME") {
                VOLIO_TRY(reals(1, &h.dtime));
            } else if (kw == "MINMAX" || kw == "RANGE") {
                std::array<double, 2> v{};
                VOLIO_TRY(reals(2, v.data()));
                (kw == "MINMAX" ? h.minmax : h.range) = v;
            } else if (kw == "ENDIAN") {
                if (tok.size() < 2) return corrupt(l.offset, where + "ENDIAN needs LITTLE or BIG");
                const std::string e = upper(tok[1]);
                h.big_endian = e != "LITTLE";
                if (e != "LITTLE" && e != "BIG")
                    note("unknown-endian", l.offset,
                         where + "ENDIAN " + show(tok[1]) + " is neither LITTLE nor BIG; read as BIG, as Virvo does");
            } else if (kw == "CHANNELNAMES") {
                h.names.clear();
                for (std::size_t k = 1; k < tok.size(); ++k)
                    h.names.push_back(tok[k] == "UNNAMED" ? std::string() : std::string(tok[k]));
                h.names_offset = l.offset;
            } else if (kw == "TF") {
                std::uint64_t n = 0;
                VOLIO_TRY(counts(1, &n));
                if (n > h.tfs.size())
                    return corrupt(l.offset, where + "TF " + std::to_string(n) + " follows " +
                                                 std::to_string(h.tfs.size()) +
                                                 " transfer functions: they are numbered 0, 1, 2 ... in order");
                if (n == h.tfs.size()) h.tfs.emplace_back();
                current_tf = static_cast<std::size_t>(n);
            } else if (kw == "ICON") {
                std::uint64_t n = 0;
                VOLIO_TRY(counts(1, &n));
                if (tok.size() >= 3 && tok[2] != tok[1])
                    note("icon-not-square", l.offset,
                         where + "ICON " + std::string(tok[1]) + " " + std::string(tok[2]).substr(0, 20) +
                             ": icons are square, the first number is used");
                if (!l.terminated)
                    return corrupt(l.next, where + "the file ends right after the ICON line");
                if (n > 0) {
                    std::uint64_t end = 0;
                    VOLIO_TRY(read_icon(src, limits, l.next, n, h, end));
                    used += l.next - base;
                    base = end;
                    VOLIO_TRY(seg.load(src, base, limits.max_header_bytes - std::min(used, limits.max_header_bytes)));
                    i = 0;
                    continue;
                }
            } else if (kw == "VOXELDATA") {
                if (!l.terminated)
                    return corrupt(l.next, where + "the file ends right after VOXELDATA (no line end, no frames)");
                h.data_offset = l.next;
                return Status::success();
            } else {
                note("unknown-keyword", l.offset,
                     where + "unknown header entry " + show(tok[0]) + " ignored");
            }
            ++i;
        }
    }

    Status read_icon(const Source& src, const Limits& limits, std::uint64_t at, std::uint64_t n,
                     Header& h, std::uint64_t& end) {
        const std::uint64_t prefix = h.io32 ? 4 : 8;
        if (n > kMaxIconSide)
            return Status(src.error(Errc::limit_exceeded, at,
                                    "icon of " + std::to_string(n) + " x " + std::to_string(n) +
                                        " pixels, more than the " + std::to_string(kMaxIconSide) +
                                        " x " + std::to_string(kMaxIconSide) + " volio reads"));
        const std::uint64_t bytes = n * n * 4;
        if (bytes > limits.max_total_bytes)
            return Status(src.error(Errc::limit_exceeded, at,
                                    "icon of " + std::to_string(n) + " x " + std::to_string(n) +
                                        " pixels needs more than the memory limit (raise it with --max-memory)"));
        if (src.size() - at < prefix)
            return Status(src.error(Errc::corrupt, at, "file ends inside the length of the icon"));
        std::array<std::byte, 8> p{};
        VOLIO_TRY(src.read_exact(at, std::span<std::byte>(p.data(), prefix), "icon length"));
        const std::uint64_t len = prefix == 4 ? endian::load_be32(p.data()) : endian::load_be64(p.data());
        const std::uint64_t data = at + prefix, left = src.size() - data;
        if (len == 0) {
            if (bytes > left)
                return Status(src.error(Errc::corrupt, data,
                                        "raw icon needs " + std::to_string(bytes) + " bytes, only " +
                                            std::to_string(left) + " follow (truncated file?)"));
            h.icon.size = static_cast<std::uint32_t>(n);
            h.icon.rgba.resize(static_cast<std::size_t>(bytes));
            VOLIO_TRY(src.read_exact(data, std::as_writable_bytes(std::span<std::uint8_t>(h.icon.rgba)), "icon"));
            end = data + bytes;
            return Status::success();
        }
        if (len > bytes)
            return Status(src.error(Errc::corrupt, at,
                                    "RLE icon length " + std::to_string(len) + " is larger than the icon (" +
                                        std::to_string(bytes) + " bytes)"));
        if (len > left)
            return Status(src.error(Errc::corrupt, data,
                                    "RLE icon of " + std::to_string(len) + " bytes, only " +
                                        std::to_string(left) + " follow (truncated file?)"));
        if (bytes / kMaxRleRatio > len)
            return Status(src.error(Errc::corrupt, at,
                                    "RLE icon of " + std::to_string(len) + " bytes cannot expand to " +
                                        std::to_string(bytes) + " bytes"));
        std::vector<std::byte> enc(static_cast<std::size_t>(len));
        VOLIO_TRY(src.read_exact(data, enc, "RLE icon"));
        std::vector<std::uint8_t> rgba(static_cast<std::size_t>(bytes));
        std::size_t bad = 0;
        if (auto err = rle::decode(enc, 4, std::as_writable_bytes(std::span<std::uint8_t>(rgba)), bad))
            return Status(src.error(Errc::corrupt, data + bad, "RLE icon: " + *err));
        h.icon.size = static_cast<std::uint32_t>(n);
        h.icon.rgba = std::move(rgba);
        end = data + len;
        return Status::success();
    }

    Status make_spec(const Source& src, const Limits& limits, Header& h, Spec& s) {
        const std::uint64_t at = h.data_offset;
        if (!h.voxels) return Status(src.error(Errc::corrupt, 0, "XVF header has no VOXELS line"));
        if (h.bpc != 1 && h.bpc != 2 && h.bpc != 4)
            return Status(src.error(Errc::corrupt, h.bpc_offset,
                                    "BPC " + std::to_string(h.bpc) +
                                        " is not 1 (uint8), 2 (uint16) or 4 (float32)"));
        if (h.channels == 0)
            return Status(src.error(Errc::corrupt, h.channels_offset, "header declares 0 channels"));
        if (h.channels > limits.max_channels)
            return Status(src.error(Errc::limit_exceeded, h.channels_offset,
                                    "header declares " + std::to_string(h.channels) +
                                        " channels, over the limit of " + std::to_string(limits.max_channels)));
        s.dims = *h.voxels;
        s.frames = h.frames;
        s.type = h.bpc == 1 ? SampleType::u8 : h.bpc == 2 ? SampleType::u16 : SampleType::f32;
        s.channels.clear();
        s.set_channels(static_cast<std::uint32_t>(h.channels));
        s.reset_ranges();
        for (auto& c : s.channels) {
            if (h.minmax) c.mapped = Range{(*h.minmax)[0], (*h.minmax)[1]};
            if (h.range) {
                if (is_float(s.type)) {
                    c.range = Range{(*h.range)[0], (*h.range)[1]};
                } else if (c.mapped.max != c.mapped.min) {
                    // Virvo's RANGE is in mapped units; the model's range is in sample units.
                    const double k = natural_range(s.type).second / (c.mapped.max - c.mapped.min);
                    c.range = Range{((*h.range)[0] - c.mapped.min) * k, ((*h.range)[1] - c.mapped.min) * k};
                }
            }
        }
        if (h.range && !is_float(s.type) && s.channels[0].mapped.max == s.channels[0].mapped.min)
            note("range-ignored", at, "RANGE cannot be converted to sample units with an empty MINMAX; ignored");
        if (!h.names.empty() && h.names.size() != h.channels)
            note("channel-names", h.names_offset,
                 "CHANNELNAMES has " + std::to_string(h.names.size()) + " names for " +
                     std::to_string(h.channels) + " channels");
        for (std::size_t c = 0; c < s.channels.size() && c < h.names.size(); ++c) s.channels[c].name = h.names[c];
        s.spacing = h.dist;
        s.position = h.pos;
        s.frame_duration = h.dtime;
        s.transfer_functions = std::move(h.tfs);
        s.icon = std::move(h.icon);
        return Status::success();
    }

    Status walk_frames(const Source& src, Spec& s, const Header& h) {
        const std::uint64_t prefix = h.io32 ? 4 : 8;
        const std::uint64_t frame_bytes = s.bytes_per_frame(), size = src.size();
        frames_.reserve(static_cast<std::size_t>(s.frames));
        std::uint64_t pos = h.data_offset;
        bool any_rle = false;
        for (std::uint64_t f = 0; f < s.frames; ++f) {
            const std::string fn = "frame " + std::to_string(f);
            if (size - pos < prefix)
                return Status(src.error(Errc::corrupt, pos,
                                        "file ends at byte " + std::to_string(size) + " before the length of " + fn +
                                            " of " + std::to_string(s.frames) + " (truncated file?)"));
            std::array<std::byte, 8> p{};
            VOLIO_TRY(src.read_exact(pos, std::span<std::byte>(p.data(), prefix), "frame length"));
            const std::uint64_t len = prefix == 4 ? endian::load_be32(p.data()) : endian::load_be64(p.data());
            const std::uint64_t data = pos + prefix, left = size - data;
            if (len == 0) {
                if (frame_bytes > left)
                    return Status(src.error(Errc::corrupt, data,
                                            "raw " + fn + " needs " + std::to_string(frame_bytes) +
                                                " bytes, only " + std::to_string(left) +
                                                " follow (truncated file?)"));
                frames_.push_back({data, 0});
                pos = data + frame_bytes;
                continue;
            }
            if (len > frame_bytes)
                return Status(src.error(Errc::corrupt, pos,
                                        fn + ": RLE length " + std::to_string(len) +
                                            " is larger than the frame (" + std::to_string(frame_bytes) +
                                            " bytes)"));
            if (len > left)
                return Status(src.error(Errc::corrupt, data,
                                        fn + ": " + std::to_string(len) + " bytes of RLE data, only " +
                                            std::to_string(left) + " follow (truncated file?)"));
            if (frame_bytes / kMaxRleRatio > len)
                return Status(src.error(Errc::corrupt, pos,
                                        fn + ": " + std::to_string(len) + " bytes of RLE data cannot expand to " +
                                            std::to_string(frame_bytes) + " bytes"));
            frames_.push_back({data, len});
            any_rle = true;
            pos = data + len;
        }
        if (pos < size)
            note("trailing-bytes", pos, std::to_string(size - pos) + " bytes after the last frame are ignored");
        s.compression = any_rle ? "rle" : "none";
        return Status::success();
    }

    const Source* src_ = nullptr;
    std::vector<FrameAt> frames_;
    bool big_endian_file_ = true;
    std::vector<std::byte> buf_;
};

}  // namespace

std::unique_ptr<Reader> make_text_reader() { return std::make_unique<XvfTextReader>(); }

}  // namespace volio::xvf
