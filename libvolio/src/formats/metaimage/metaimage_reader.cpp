// Reading MetaImage: header -> Spec (gate first), then the samples from the
// pieces (the data after a LOCAL header, or each data file, resolved against
// the header's folder as Nrrd's are). Raw data are read at any offset; zlib
// data (one piece) decode forward and restart when an earlier frame is asked for.
#include <algorithm>

#include "codecs/endian.h"
#include "codecs/inflate_stream.h"
#include "formats/metaimage/metaimage.h"
#include "io/data_files.h"

namespace volio::metaimage {

namespace {

struct Piece {
    std::string path;          // empty: the header's own source
    std::uint64_t size = 0;
    std::uint64_t start = 0;   // first sample (raw) or first compressed byte
};

class MetaImageReader final : public Reader {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options)
            if (k == "allow-external-data") {
                const auto f = option_flag(v);
                if (!f) return make_error(Errc::usage, "", std::nullopt, "allow-external-data takes 1 or 0, not '" + v + "'");
                allow_external_ = *f;
            }
        return Status::success();
    }

    Result<Spec> open(const Source& src, const Limits& limits) override {
        src_ = &src;
        auto h = parse_header(src, limits);
        if (!h) return h.take_error();
        h_ = std::move(*h);
        auto spec = to_spec(h_, src.name());
        if (!spec) return spec.take_error();
        Spec s = std::move(*spec);
        std::uint64_t elements = 1;
        for (auto d : h_.dim_size)
            if (!checked_mul(elements, d, elements))
                return src.error(Errc::limit_exceeded, 0, "MetaImage DimSize multiplies past 2^64 samples");
        std::uint64_t bytes = 0;
        if (!checked_mul(elements, s.bytes_per_voxel(), bytes))
            return src.error(Errc::limit_exceeded, 0, "MetaImage DimSize multiplies past 2^64 bytes");

        if (h_.local) {
            pieces_.push_back({"", src.size(), h_.data_offset});
        } else {
            auto files = resolve_data_files(h_.data_files, src, allow_external_, "MetaImage");
            if (!files) return files.take_error();
            for (auto& f : *files) pieces_.push_back({f.path, f.size, 0});
        }
        if (h_.compressed && pieces_.size() > 1)
            return src.error(Errc::unsupported, 0, "MetaImage CompressedData with several data files is not read by volio");
        std::uint64_t per_file = elements;
        if (pieces_.size() > 1 || h_.file_dims) {
            const unsigned sub = h_.file_dims ? h_.file_dims : h_.ndims - 1;
            per_file = 1;
            for (unsigned a = 0; a < sub; ++a) per_file *= h_.dim_size[a];  // a factor of `elements`
        }
        if (per_file * pieces_.size() != elements)
            return src.error(Errc::corrupt, 0, "MetaImage header names " + std::to_string(pieces_.size()) +
                                                   " data files; DimSize needs " + std::to_string(elements / per_file));
        piece_bytes_ = per_file * s.bytes_per_voxel();

        Evidence ev;
        ev.compressed = h_.compressed;
        for (Piece& p : pieces_) {
            if (h_.local) {
                // HeaderSize skips bytes of a data file; LOCAL data follow the header.
            } else if (h_.header_size == -1 && !h_.compressed) {
                if (p.size < piece_bytes_ + p.start)
                    return src.error(Errc::corrupt, p.start, "MetaImage HeaderSize -1: " + (p.path.empty() ? src.name() : p.path) +
                                                                 " holds fewer than the " + std::to_string(piece_bytes_) + " bytes of data");
                p.start = p.size - piece_bytes_;
            } else if (h_.header_size > 0) {
                p.start += static_cast<std::uint64_t>(h_.header_size);
            }
            ev.available_bytes += p.size > p.start ? p.size - p.start : 0;
        }
        if (h_.compressed && h_.compressed_size && *h_.compressed_size > ev.available_bytes)
            return src.error(Errc::corrupt, pieces_[0].start, "MetaImage CompressedDataSize " + std::to_string(*h_.compressed_size) +
                                                                  " is more than the " + std::to_string(ev.available_bytes) + " bytes there");
        ev.data_offset = pieces_[0].start;
        VOLIO_TRY(check_spec(s, limits, ev, src.name(), 0));
        if (!h_.compressed && pieces_.size() == 1 && pieces_[0].path.empty()) {
            const std::uint64_t end = pieces_[0].start + piece_bytes_;
            if (end < src.size()) note("trailing-bytes", end, std::to_string(src.size() - end) + " bytes after the MetaImage data are ignored");
        }
        swap_ = sample_size(s.type) > 1 && h_.msb == endian::host_is_little;
        spec_ = s;
        return s;
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        if (frame >= spec_.frames || out.size() != spec_.bytes_per_frame())
            return src_->error(Errc::internal, 0, "MetaImage: bad frame or buffer size");
        VOLIO_TRY(read_at(frame * out.size(), out));
        if (swap_) endian::swap_samples(out, sample_size(spec_.type));
        return Status::success();
    }

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1, std::span<std::byte> out) override {
        if (h_.compressed) return Reader::read_slices(frame, z0, z1, out);
        const std::uint64_t slice = spec_.bytes_per_slice();
        if (frame >= spec_.frames || z0 > z1 || z1 > spec_.dims[2] || out.size() != (z1 - z0) * slice)
            return src_->error(Errc::internal, 0, "MetaImage: bad frame or slice range");
        VOLIO_TRY(read_at(frame * spec_.bytes_per_frame() + z0 * slice, out));
        if (swap_) endian::swap_samples(out, sample_size(spec_.type));
        return Status::success();
    }

private:
    Result<const Source*> piece_source(std::size_t i) {
        if (pieces_[i].path.empty()) return src_;
        return data_file_.get(i, pieces_[i].path, pieces_[i].size);
    }

    Status read_at(std::uint64_t pos, std::span<std::byte> out) {
        if (h_.compressed) {
            auto s = piece_source(0);
            if (!s) return s.take_error();
            if (!stream_ || pos < stream_pos_) {
                auto z = codecs::open_inflate(codecs::Compression::gzip, **s, pieces_[0].start, piece_bytes_);
                if (!z) return z.take_error();
                stream_ = std::move(*z);
                stream_pos_ = 0;
            }
            VOLIO_TRY(stream_->skip(pos - stream_pos_));
            VOLIO_TRY(stream_->read(out));
            stream_pos_ = pos + out.size();
            return Status::success();
        }
        while (!out.empty()) {
            const std::size_t i = static_cast<std::size_t>(pos / piece_bytes_);
            const std::uint64_t within = pos % piece_bytes_;
            const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(out.size(), piece_bytes_ - within));
            auto s = piece_source(i);
            if (!s) return s.take_error();
            VOLIO_TRY((*s)->read_exact(pieces_[i].start + within, out.first(n), "MetaImage data"));
            out = out.subspan(n);
            pos += n;
        }
        return Status::success();
    }

    const Source* src_ = nullptr;
    Header h_;
    bool allow_external_ = false, swap_ = false;
    std::vector<Piece> pieces_;
    std::uint64_t piece_bytes_ = 0;
    OpenDataFile data_file_{"MetaImage"};
    std::unique_ptr<codecs::InflateStream> stream_;
    std::uint64_t stream_pos_ = 0;
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<MetaImageReader>(); }

}  // namespace volio::metaimage
