// PNM reader: one image per slice, from one source (a single image or a stream
// of concatenated binary images) or from the files of a numbered series.
#include <algorithm>
#include <cstring>
#include <optional>
#include <vector>

#include "codecs/endian.h"
#include "formats/pnm/pnm.h"
#include "io/numbered_series.h"

namespace volio::pnm {

namespace {

constexpr std::size_t kTextChunk = std::size_t{1} << 20;

struct Slice {
    std::string file;  // empty: the reader's own source
    Header h;
};

bool is_space(unsigned char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

class PnmReader final : public Reader {
public:
    Status configure(const FormatOptions& options) override {
        return series::series_of_option(options, series_of_);
    }

    Result<Spec> open(const Source& src, const Limits& limits) override {
        src_ = &src;
        slices_.clear();
        auto first = read_header(src, 0);
        if (!first) return first.take_error();
        // A named file is that file; with series-of, a file on disk with a
        // number in its name brings its numbered siblings.
        if (!src.path().empty() && series_of_) {
            auto s = series::from_member(src.path(), limits.max_axis);
            if (!s) return s.take_error();
            if (s->files.size() > 1) {
                note("series-from-member", std::nullopt,
                     "read " + std::to_string(s->files.size()) + " slices, " + s->how +
                         " (--series-of)");
                return open_series(*s, limits);
            }
        }
        return open_stream(src, *first, limits);
    }

    std::vector<std::string> input_files() const override {
        std::vector<std::string> files;
        for (const Slice& s : slices_)
            if (!s.file.empty()) files.push_back(s.file);
        return files;
    }

    Result<Spec> open_path(const std::string& path, const Limits& limits) override {
        src_ = nullptr;
        slices_.clear();
        auto s = series::from_pattern_or_folder(path, takes_extension, limits.max_axis);
        if (!s) return s.take_error();
        return open_series(*s, limits);
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        return read_slices(frame, 0, spec_.dims[2], out);
    }

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                       std::span<std::byte> out) override {
        const std::uint64_t slice = spec_.bytes_per_slice();
        if (slices_.empty() || frame != 0 || z0 > z1 || z1 > slices_.size() || out.size() != (z1 - z0) * slice)
            return make_error(Errc::internal, src_ ? src_->name() : "", std::nullopt,
                              "PNM: bad frame, slice range or buffer size");
        for (std::uint64_t z = z0; z < z1; ++z) {
            std::span<std::byte> dst = out.subspan((z - z0) * slice, slice);
            const Slice& s = slices_[z];
            if (s.file.empty()) {
                VOLIO_TRY(decode(*src_, s.h, dst));
            } else {
                auto f = open_file(s.file);
                if (!f) return f.take_error();
                auto h = read_header(**f, 0);  // the file may have changed since open()
                if (!h) return h.take_error();
                if (!h->same_layout(s.h))
                    return (*f)->error(Errc::corrupt, 0, "changed since it was opened: now " + h->describe() +
                                                             ", was " + s.h.describe());
                VOLIO_TRY(decode(**f, *h, dst));
            }
        }
        return Status::success();
    }

private:
    Spec make_spec(const Header& h, std::uint64_t depth) const {
        Spec s;
        s.dims = {h.width, h.height, depth};
        s.type = h.sample_bytes() == 1 ? SampleType::u8 : SampleType::u16;
        s.set_channels(h.channels());
        s.reset_ranges();
        // Samples are kept as stored; maxval is their declared range (0..4095 for 12-bit data).
        for (auto& c : s.channels) c.range = Range{0, static_cast<double>(h.maxval)};
        s.metadata.emplace_back("pnm.maxval", std::to_string(h.maxval));
        s.compression = h.binary() ? "none" : "text";
        return s;
    }

    // What the image needs of its source after the header: the raster itself
    // (binary) or one byte and a separator per sample (text).
    static std::uint64_t least_bytes(const Header& h) {
        const std::uint64_t samples = h.width * h.height * h.channels();
        return h.binary() ? h.raster_bytes() : 2 * samples - 1;
    }

    static Status check_dims(const Source& src, const Header& h, const Limits& limits) {
        std::uint64_t n = 0;
        if (h.width > limits.max_axis || h.height > limits.max_axis ||
            !checked_mul(h.width, h.height, n) || !checked_mul(n, 3 * 2, n))
            return src.error(Errc::limit_exceeded, 0,
                             "image of " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                                 " pixels, over the limit of " + std::to_string(limits.max_axis) + " per axis");
        return Status::success();
    }

    Result<Spec> open_stream(const Source& src, const Header& first, const Limits& limits) {
        Header h = first;
        std::uint64_t available = 0;
        for (;;) {
            VOLIO_TRY(check_dims(src, h, limits));
            if (!h.same_layout(first))
                return src.error(Errc::corrupt, h.data_offset,
                                 "image " + std::to_string(slices_.size()) + " of the stream is " + h.describe() +
                                     ", the first is " + first.describe() + " (slices must match)");
            const std::uint64_t left = src.size() - h.data_offset;
            if (least_bytes(h) > left)
                return src.error(Errc::corrupt, h.data_offset,
                                 h.describe() + " needs " + std::to_string(least_bytes(h)) + " bytes of " +
                                     (h.binary() ? "raster" : "text") + " but only " + std::to_string(left) +
                                     " follow (truncated file?)");
            slices_.push_back({"", h});
            if (!h.binary()) {  // a text raster's end is known only after decoding it
                available += left;
                break;
            }
            available += h.raster_bytes();
            const std::uint64_t next = h.data_offset + h.raster_bytes();
            if (next >= src.size()) break;
            std::byte b[2];
            auto n = src.read_some(next, b);
            if (!n) return n.take_error();
            if (*n < 2 || b[0] != std::byte{'P'} || (b[1] != std::byte{'5'} && b[1] != std::byte{'6'})) {
                note("trailing-bytes", next, std::to_string(src.size() - next) + " bytes after the raster");
                break;
            }
            if (slices_.size() >= limits.max_axis)
                return src.error(Errc::limit_exceeded, next,
                                 "more than " + std::to_string(limits.max_axis) + " images in one stream");
            auto nh = read_header(src, next);
            if (!nh) return nh.take_error();
            h = *nh;
        }
        Spec s = make_spec(first, slices_.size());
        VOLIO_TRY(check_spec(s, limits, Evidence{available, !first.binary(), first.data_offset}, src.name()));
        spec_ = s;
        return s;
    }

    Result<Spec> open_series(const series::Series& set, const Limits& limits) {
        std::optional<Header> first;
        std::string first_name;
        std::uint64_t available = 0;
        bool text = false;
        for (const std::string& file : set.files) {
            auto f = open_file(file);
            if (!f) return f.take_error();
            auto h = read_header(**f, 0);
            if (!h) return h.take_error();
            VOLIO_TRY(check_dims(**f, *h, limits));
            if (!first) {
                first = *h;
                first_name = file;
            } else if (!h->same_layout(*first)) {
                return (*f)->error(Errc::corrupt, 0,
                                   "slice " + std::to_string(slices_.size()) + " is " + h->describe() +
                                       ", the series' first slice '" + first_name + "' is " + first->describe() +
                                       " (slices must match)");
            }
            const std::uint64_t left = (*f)->size() - h->data_offset;
            if (least_bytes(*h) > left)
                return (*f)->error(Errc::corrupt, h->data_offset,
                                   h->describe() + " needs " + std::to_string(least_bytes(*h)) +
                                       " bytes of raster but only " + std::to_string(left) +
                                       " follow (truncated file?)");
            text |= !h->binary();
            available += h->binary() ? h->raster_bytes() : left;
            slices_.push_back({file, *h});
        }
        Spec s = make_spec(*first, slices_.size());
        s.metadata.emplace_back("series.first", set.files.front());
        s.metadata.emplace_back("series.count", std::to_string(set.files.size()));
        VOLIO_TRY(check_spec(s, limits, Evidence{available, text, first->data_offset}, first_name));
        spec_ = s;
        return s;
    }

    void check_maxval(const Source& src, const Header& h, std::uint32_t top) {
        if (top > h.maxval && !warned_maxval_) {
            warned_maxval_ = true;
            note("value-above-maxval", h.data_offset,
                 src.name() + ": a sample of " + std::to_string(top) + " exceeds maxval " +
                     std::to_string(h.maxval) + " (kept as stored)");
        }
    }

    Status decode(const Source& src, const Header& h, std::span<std::byte> dst) {
        return h.binary() ? decode_binary(src, h, dst) : decode_text(src, h, dst);
    }

    Status decode_binary(const Source& src, const Header& h, std::span<std::byte> dst) {
        VOLIO_TRY(src.read_exact(h.data_offset, dst, "PNM raster"));
        if (h.sample_bytes() == 2) {
            endian::big_to_host(dst, 2);
            if (h.maxval < 65535) {
                std::uint16_t top = 0;
                const std::size_t n = dst.size() / 2;
                for (std::size_t i = 0; i < n; ++i) {
                    std::uint16_t v;
                    std::memcpy(&v, dst.data() + 2 * i, 2);
                    top = std::max(top, v);
                }
                check_maxval(src, h, top);
            }
        } else if (h.maxval < 255) {
            std::uint8_t top = 0;
            for (std::byte b : dst) top = std::max(top, static_cast<std::uint8_t>(b));
            check_maxval(src, h, top);
        }
        return Status::success();
    }

    // Decimal samples separated by white space (and, leniently, '#' comments).
    Status decode_text(const Source& src, const Header& h, std::span<std::byte> dst) {
        const std::uint64_t samples = dst.size() / h.sample_bytes();
        const std::uint32_t type_max = h.sample_bytes() == 1 ? 255 : 65535;
        // No larger than what the file still holds: a small file pays for no megabyte.
        const std::uint64_t left = src.size() > h.data_offset ? src.size() - h.data_offset : 0;
        std::vector<unsigned char> buf(static_cast<std::size_t>(std::clamp<std::uint64_t>(left, 64, kTextChunk)));
        std::uint64_t pos = h.data_offset, got = 0;
        std::size_t len = 0, i = 0;
        std::uint32_t top = 0;
        bool eof = false;
        auto fill = [&]() -> Status {  // keeps buf[i..len) and reads more after it
            std::memmove(buf.data(), buf.data() + i, len - i);
            len -= i;
            i = 0;
            auto n = src.read_some(pos, {reinterpret_cast<std::byte*>(buf.data()) + len, buf.size() - len});
            if (!n) return n.take_error();
            pos += *n;
            len += *n;
            eof = *n == 0;
            return Status::success();
        };
        while (got < samples) {
            // Skip separators and comments.
            bool comment = false;
            for (;;) {
                if (i == len) {
                    if (eof) break;
                    VOLIO_TRY(fill());
                    continue;
                }
                const unsigned char c = buf[i];
                if (comment) {
                    comment = c != '\n' && c != '\r';
                    ++i;
                    continue;
                }
                if (is_space(c)) { ++i; continue; }
                if (c == '#') { comment = true; ++i; continue; }
                break;
            }
            const std::uint64_t at = pos - (len - i);
            if (i == len)
                return src.error(Errc::corrupt, at, "text raster ends after " + std::to_string(got) + " of " +
                                                        std::to_string(samples) + " samples (truncated file?)");
            if (len - i < 16 && !eof) VOLIO_TRY(fill());
            std::uint32_t v = 0;
            std::size_t digits = 0;
            while (i < len && buf[i] >= '0' && buf[i] <= '9') {
                if (++digits > 5 || (v = v * 10 + (buf[i] - '0')) > type_max)
                    return src.error(Errc::corrupt, at, "sample " + std::to_string(got) + " is larger than " +
                                                            std::to_string(type_max) + " (maxval " +
                                                            std::to_string(h.maxval) + ")");
                ++i;
            }
            if (digits == 0 || (i < len && !is_space(buf[i]) && buf[i] != '#'))
                return src.error(Errc::corrupt, at, "sample " + std::to_string(got) + " is not a decimal number");
            top = std::max(top, v);
            if (h.sample_bytes() == 1) {
                dst[got] = static_cast<std::byte>(v);
            } else {
                const std::uint16_t s = static_cast<std::uint16_t>(v);
                std::memcpy(dst.data() + 2 * got, &s, 2);
            }
            ++got;
        }
        check_maxval(src, h, top);
        return Status::success();
    }

    const Source* src_ = nullptr;
    std::vector<Slice> slices_;
    bool series_of_ = false;
    bool warned_maxval_ = false;
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<PnmReader>(); }

}  // namespace volio::pnm
