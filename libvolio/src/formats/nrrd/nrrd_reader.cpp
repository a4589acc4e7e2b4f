// Reading Nrrd: header -> Spec (gate first), then the data as one stream of
// decoded bytes over the pieces (the attached data or each data file). Raw
// data are read at any offset; the other encodings decode forward and restart
// when an earlier frame is asked for.
#include <algorithm>
#include <cstring>

#include "codecs/endian.h"
#include "formats/nrrd/nrrd_data.h"

namespace volio::nrrd {

namespace {

struct Piece {
    std::string path;            // empty: the attached data of the header's source
    std::uint64_t size = 0;      // bytes of the file
    std::uint64_t offset = 0;    // where its data (before line skip) start
    std::optional<std::uint64_t> raw_start;  // raw data: the first sample, once known
};

class NrrdReader final : public Reader {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options) {
            if (k == "allow-external-data") {
                auto f = option_flag(v);
                if (!f) return make_error(Errc::usage, "", std::nullopt, "allow-external-data takes 1 or 0, not '" + v + "'");
                allow_external_ = *f;
            } else if (k == "nrrd-endian") {
                if (v == "little") endian_override_ = Endian::little;
                else if (v == "big") endian_override_ = Endian::big;
                else if (v == "header") endian_override_ = Endian::unspecified;
                else return make_error(Errc::usage, "", std::nullopt, "nrrd-endian takes little, big or header, not '" + v + "'");
            }
        }
        return Status::success();
    }

    Result<Spec> open(const Source& src, const Limits& limits) override {
        src_ = &src;
        auto h = parse_header(src, limits);
        if (!h) return h.take_error();
        header_ = std::move(*h);
        auto mapped = to_spec(header_, src.name());
        if (!mapped) return mapped.take_error();
        Spec s = std::move(mapped->first);
        layout_ = mapped->second;
        const Header& hd = header_;
        const std::size_t ss = sample_size(s.type);

        // The pieces and what each holds.
        std::uint64_t elements = 1;
        for (auto n : hd.sizes)
            if (!checked_mul(elements, n, elements))
                return src.error(Errc::limit_exceeded, 0, "Nrrd sizes multiply past 2^64 samples");
        if (hd.data_files.empty()) {
            pieces_.push_back({"", src.size(), hd.data_offset, std::nullopt});
        } else {
            auto files = resolve_data_files(hd.data_files, src, allow_external_, "Nrrd");
            if (!files) return files.take_error();
            std::uint64_t per_file = elements;
            if (hd.data_subdim != 0 || files->size() > 1) {
                const unsigned sub = hd.data_subdim ? hd.data_subdim : hd.dimension - 1;
                per_file = 1;
                for (unsigned a = 0; a < sub; ++a) per_file *= hd.sizes[a];  // a factor of `elements`: no overflow
            }
            if (per_file * files->size() != elements)
                return src.error(Errc::corrupt, 0,
                                 "Nrrd header names " + std::to_string(files->size()) + " data files; its sizes need " +
                                     std::to_string(elements / per_file) + " of " + std::to_string(per_file) + " samples each");
            for (auto& f : *files) pieces_.push_back({f.path, f.size, 0, std::nullopt});
        }
        piece_bytes_ = elements / pieces_.size() * ss;

        // Evidence for the gate: what the pieces can hold.
        Evidence ev;
        ev.compressed = hd.encoding == Encoding::gzip || hd.encoding == Encoding::bzip2;
        ev.data_offset = pieces_.front().offset;
        for (const Piece& p : pieces_) {
            std::uint64_t rem = p.size > p.offset ? p.size - p.offset : 0;
            if (hd.encoding == Encoding::raw && hd.byte_skip > 0)
                rem = rem > static_cast<std::uint64_t>(hd.byte_skip) ? rem - static_cast<std::uint64_t>(hd.byte_skip) : 0;
            if (hd.encoding == Encoding::ascii) rem = (rem + 1) / 2 * ss;  // "v v v": 2 characters a value
            if (hd.encoding == Encoding::hex) rem /= 2;
            ev.available_bytes += rem;
        }
        VOLIO_TRY(check_spec(s, limits, ev, src.name(), 0));
        // Skipping into compressed data means decoding it: bounded like a header, so a
        // huge skip over a bomb cannot keep the decoder busy.
        if (ev.compressed && hd.byte_skip > 0 && static_cast<std::uint64_t>(hd.byte_skip) > limits.max_header_bytes)
            return src.error(Errc::limit_exceeded, 0,
                             "Nrrd byte skip " + std::to_string(hd.byte_skip) + " into " + encoding_name(hd.encoding) +
                                 " data is more than the header limit of " + std::to_string(limits.max_header_bytes) +
                                 " bytes");
        max_prefix_ = limits.max_header_bytes;

        Endian e = endian_override_ != Endian::unspecified ? endian_override_ : hd.endian;
        if (e == Endian::unspecified && ss > 1 && hd.encoding != Encoding::ascii) {
            note("endian-missing", std::nullopt, "Nrrd header has no 'endian' field for " + std::to_string(ss) +
                                                     "-byte samples; read as little-endian");
            e = Endian::little;
        }
        swap_ = ss > 1 && hd.encoding != Encoding::ascii && (e == Endian::big) == endian::host_is_little;

        if (hd.encoding == Encoding::raw && pieces_.size() == 1 && pieces_[0].path.empty()) {
            auto start = raw_start(src, spec_piece(0));
            if (!start) return start.take_error();
            pieces_[0].raw_start = *start;
            const std::uint64_t end = *start + piece_bytes_;
            if (end < src.size())
                note("trailing-bytes", end, std::to_string(src.size() - end) + " bytes after the Nrrd data are ignored");
        }
        spec_ = s;
        frame_bytes_ = s.bytes_per_frame();
        return s;
    }

    // A detached header: itself and its data files.
    std::vector<std::string> input_files() const override {
        std::vector<std::string> files;
        for (const Piece& p : pieces_)
            if (!p.path.empty()) files.push_back(p.path);
        if (!files.empty() && src_ && !src_->path().empty()) files.insert(files.begin(), src_->path());
        return files;
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        if (frame >= spec_.frames || out.size() != frame_bytes_)
            return src_->error(Errc::internal, 0, "Nrrd: bad frame or buffer size");
        if (layout_.planar_channels()) {
            // Channel planes one after the other: read them, then interleave.
            std::vector<std::byte> planes(out.size());
            VOLIO_TRY(read_stream(0, planes));
            fix_order(planes);
            const std::size_t ss = sample_size(spec_.type), c = spec_.channel_count();
            const std::size_t voxels = out.size() / (ss * c);
            for (std::size_t ch = 0; ch < c; ++ch)
                for (std::size_t v = 0; v < voxels; ++v)
                    std::memcpy(out.data() + (v * c + ch) * ss, planes.data() + (ch * voxels + v) * ss, ss);
            return Status::success();
        }
        VOLIO_TRY(read_stream(frame * frame_bytes_, out));
        fix_order(out);
        return Status::success();
    }

    bool random_access_slices(std::uint64_t) const override {
        return header_.encoding == Encoding::raw && !layout_.planar_channels();
    }

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1, std::span<std::byte> out) override {
        const std::uint64_t slice = spec_.bytes_per_slice();
        if (header_.encoding != Encoding::raw || layout_.planar_channels())
            return Reader::read_slices(frame, z0, z1, out);
        if (frame >= spec_.frames || z0 > z1 || z1 > spec_.dims[2] || out.size() != (z1 - z0) * slice)
            return src_->error(Errc::internal, 0, "Nrrd: bad frame or slice range");
        VOLIO_TRY(read_stream(frame * frame_bytes_ + z0 * slice, out));
        fix_order(out);
        return Status::success();
    }

private:
    PieceSpec spec_piece(std::size_t i) const {
        PieceSpec p;
        p.encoding = header_.encoding;
        p.offset = pieces_[i].offset;
        p.line_skip = header_.line_skip;
        p.byte_skip = header_.byte_skip;
        p.bytes = piece_bytes_;
        p.type = spec_.type;
        p.max_prefix = max_prefix_;
        return p;
    }

    void fix_order(std::span<std::byte> d) const {
        if (swap_) endian::swap_samples(d, sample_size(spec_.type));
    }

    // The Source of piece i (the header's own, or the data file, opened now).
    Result<const Source*> piece_source(std::size_t i) {
        if (pieces_[i].path.empty()) return src_;
        return data_file_.get(i, pieces_[i].path, pieces_[i].size);
    }

    Status read_stream(std::uint64_t pos, std::span<std::byte> out) {
        if (header_.encoding == Encoding::raw) {
            while (!out.empty()) {
                const std::size_t i = static_cast<std::size_t>(pos / piece_bytes_);
                const std::uint64_t within = pos % piece_bytes_;
                const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), piece_bytes_ - within));
                auto s = piece_source(i);
                if (!s) return s.take_error();
                if (!pieces_[i].raw_start) {
                    auto st = raw_start(**s, spec_piece(i));
                    if (!st) return st.take_error();
                    pieces_[i].raw_start = *st;
                }
                VOLIO_TRY((*s)->read_exact(*pieces_[i].raw_start + within, out.first(n), "Nrrd raw data"));
                out = out.subspan(n);
                pos += n;
            }
            return Status::success();
        }
        if (pos < stream_pos_ || !decoder_) {
            decoder_.reset();
            stream_pos_ = 0;
            decoder_piece_ = 0;
        }
        std::vector<std::byte> scratch;
        while (stream_pos_ < pos) {  // forward to `pos`, decoding into scratch
            scratch.resize(static_cast<std::size_t>(std::min<std::uint64_t>(pos - stream_pos_, std::uint64_t{1} << 20)));
            VOLIO_TRY(decode(scratch));
        }
        VOLIO_TRY(decode(out));
        if (stream_pos_ == piece_bytes_ * pieces_.size() && pieces_.size() == 1 && decoder_ && !surplus_checked_) {
            surplus_checked_ = true;
            if (decoder_->has_surplus())
                note("trailing-data", std::nullopt, std::string(encoding_name(header_.encoding)) +
                                                        " data hold more than the declared " +
                                                        std::to_string(piece_bytes_) + " bytes; the rest is ignored");
        }
        return Status::success();
    }

    // The next out.size() bytes of the decoded stream, across pieces.
    Status decode(std::span<std::byte> out) {
        while (!out.empty()) {
            const std::uint64_t within = stream_pos_ % piece_bytes_;
            if (within == 0 && (!decoder_ || stream_pos_ / piece_bytes_ != decoder_piece_)) {
                decoder_piece_ = static_cast<std::size_t>(stream_pos_ / piece_bytes_);
                decoder_.reset();
                auto s = piece_source(decoder_piece_);
                if (!s) return s.take_error();
                auto d = open_piece(**s, spec_piece(decoder_piece_));
                if (!d) return d.take_error();
                decoder_ = std::move(*d);
            }
            const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), piece_bytes_ - within));
            VOLIO_TRY(decoder_->read(out.first(n)));
            out = out.subspan(n);
            stream_pos_ += n;
        }
        return Status::success();
    }

    const Source* src_ = nullptr;
    Header header_;
    Layout layout_;
    bool allow_external_ = false;
    Endian endian_override_ = Endian::unspecified;
    bool swap_ = false;
    std::vector<Piece> pieces_;
    std::uint64_t piece_bytes_ = 0;
    std::uint64_t frame_bytes_ = 0;
    std::uint64_t max_prefix_ = 0;
    OpenDataFile data_file_{"Nrrd"};
    std::unique_ptr<PieceDecoder> decoder_;
    std::size_t decoder_piece_ = 0;
    std::uint64_t stream_pos_ = 0;
    bool surplus_checked_ = false;
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<NrrdReader>(); }

}  // namespace volio::nrrd
