// Reading NIfTI: the header (from the file, its gzip stream, or the .hdr of a
// pair), the gate, then the samples at vox_offset. Uncompressed data are read
// at any offset; gzipped data decode forward and restart for an earlier frame.
// Extensions (between the header and vox_offset) are skipped unread; in a
// gzip stream the skip is bounded by the header limit.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "codecs/endian.h"
#include "codecs/inflate_stream.h"
#include "formats/nifti/nifti.h"
#include "formats/nifti/nifti_files.h"
#include "io/data_files.h"
#include "model/dispatch.h"

namespace volio::nifti {

namespace {

// The header at the start of a stream (a file, or its decoded gzip content)
// and the 4 bytes after it where there are any (the extension flag).
Result<std::vector<std::byte>> read_head(const Source& src, bool gz) {
    std::vector<std::byte> out(544);
    if (!gz) {
        auto got = src.read_some(0, out);
        if (!got) return got.take_error();
        out.resize(*got);
        return out;
    }
    auto z = codecs::open_inflate(codecs::Compression::gzip, src, 0, out.size());
    if (!z) return z.take_error();
    out.resize(4);
    VOLIO_TRY((*z)->read(out));
    bool big = false;
    const std::size_t n = header_size(out, big);
    if (n == 0) return out;
    out.resize(n + 4);
    VOLIO_TRY((*z)->read(std::span<std::byte>(out.data() + 4, n - 4)));
    if (!(*z)->read(std::span<std::byte>(out.data() + n, 4))) out.resize(n);
    return out;
}

class NiftiReader final : public Reader {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options)
            if (k == "rescale") {
                const auto f = option_flag(v);
                if (!f) return make_error(Errc::usage, "", std::nullopt, "rescale takes 1 or 0, not '" + v + "'");
                rescale_ = *f;
            }
        return Status::success();
    }

    Result<Spec> open(const Source& src, const Limits& limits) override {
        std::array<std::byte, 4> magic{};
        auto m = src.read_some(0, magic);
        if (!m) return m.take_error();
        bool gz = gzip_magic(std::span<const std::byte>(magic.data(), *m));
        bool stem_gz = false;
        const std::string stem = src.path().empty() ? std::string() : pair_stem(src.path(), stem_gz);
        const Source* head_src = &src;
        bool opened_img = false;
        auto bytes = read_head(src, gz);
        if (!bytes) return bytes.take_error();
        bool big = false;
        if (header_size(*bytes, big) == 0 && !stem.empty()) {
            // An .img given: its header is the .hdr beside it.
            for (const char* ext : {".hdr", ".hdr.gz"}) {
                auto files = resolve_data_files({base(stem) + ext}, src, false, "NIfTI");
                if (!files) continue;
                auto f = open_file((*files)[0].path);
                if (!f) return f.take_error();
                header_file_ = std::move(*f);
                break;
            }
            if (!header_file_)
                return src.error(Errc::cannot_open, 0, "NIfTI image file without a header: no " + base(stem) +
                                                           ".hdr beside it");
            head_src = header_file_.get();
            opened_img = true;
            auto m2 = head_src->read_some(0, magic);
            if (!m2) return m2.take_error();
            bytes = read_head(*head_src, gzip_magic(std::span<const std::byte>(magic.data(), *m2)));
            if (!bytes) return bytes.take_error();
        }
        auto parsed = parse_header(*bytes, *head_src);
        if (!parsed) return parsed.take_error();
        h_ = *parsed;
        const std::size_t hsize = h_.version == 1 ? 348 : 540;

        // The data's source.
        if (h_.pair) {
            if (opened_img) {
                data_src_ = &src;
            } else {
                bool unused = false;
                const std::string hstem = head_src->path().empty() ? "" : pair_stem(head_src->path(), unused);
                if (hstem.empty())
                    return head_src->error(Errc::cannot_open, 0,
                                           "a NIfTI header of a pair (magic \"ni" + std::to_string(h_.version) +
                                               "\") must be opened by its path, named .hdr");
                std::optional<Error> first;  // the .img's, when neither is there
                for (const char* ext : {".img", ".img.gz"}) {
                    auto files = resolve_data_files({base(hstem) + ext}, *head_src, false, "NIfTI");
                    if (!files) {
                        if (!first) first = files.take_error();
                        continue;
                    }
                    auto f = open_file((*files)[0].path);
                    if (!f) return f.take_error();
                    data_file_ = std::move(*f);
                    break;
                }
                if (!data_file_) return *first;
                data_src_ = data_file_.get();
            }
            auto dm = data_src_->read_some(0, magic);
            if (!dm) return dm.take_error();
            data_gz_ = gzip_magic(std::span<const std::byte>(magic.data(), *dm));
        } else {
            if (opened_img)
                return src.error(Errc::corrupt, 0, "the .hdr beside this .img is a one-file NIfTI (magic \"n+\")");
            data_src_ = &src;
            data_gz_ = gz;
            if (static_cast<std::uint64_t>(h_.vox_offset) < hsize)
                return src.error(Errc::corrupt, h_.version == 1 ? 108 : 168,
                                 "NIfTI vox_offset " + std::to_string(h_.vox_offset) + " lies inside the " +
                                     std::to_string(hsize) + "-byte header");
            if (bytes->size() >= hsize + 4 && std::to_integer<int>((*bytes)[hsize]) != 0)
                note("extensions-skipped", hsize, "NIfTI header extensions (up to vox_offset " +
                                                      std::to_string(h_.vox_offset) + ") are skipped");
        }
        offset_ = static_cast<std::uint64_t>(h_.vox_offset);

        std::vector<Note> found;
        auto mapped = to_spec(h_, head_src->name(), found);
        if (!mapped) return mapped.take_error();
        for (auto& n : found) note(n.code, n.offset, n.message);
        Spec s = std::move(mapped->first);
        layout_ = mapped->second;
        s.compression = data_gz_ ? "gzip" : "none";

        Evidence ev;
        ev.compressed = data_gz_;
        ev.data_offset = offset_;
        ev.available_bytes = data_src_->size() > offset_ ? data_src_->size() - offset_ : 0;
        VOLIO_TRY(check_spec(s, limits, ev, data_src_->name(), offset_));
        if (data_gz_ && offset_ > limits.max_header_bytes)
            return data_src_->error(Errc::limit_exceeded, h_.version == 1 ? 108 : 168,
                                    "NIfTI vox_offset " + std::to_string(offset_) +
                                        " in gzipped data: the extensions skipped would be more than the header "
                                        "limit of " + std::to_string(limits.max_header_bytes) + " bytes");
        plane_bytes_ = s.voxels_per_frame() * sample_size(s.type) * layout_.file_channels;
        if (!data_gz_) {
            const std::uint64_t end = offset_ + plane_bytes_ * s.frames * layout_.planes;
            if (end < data_src_->size())
                note("trailing-bytes", end, std::to_string(data_src_->size() - end) + " bytes after the NIfTI data are ignored");
        }
        swap_ = sample_size(s.type) > 1 && h_.big_endian == endian::host_is_little;
        stored_ = s.type;
        if (rescale_ && s.rescale) {
            // Applied (--rescale): int16 when slope and intercept are integral and the
            // stored type's range lands in int16, else float32 (float64 stays float64).
            const Rescale r = *s.rescale;
            const auto [lo, hi] = natural_range(s.type);
            const double a = r.slope * lo + r.intercept, b = r.slope * hi + r.intercept;
            const bool integral = !is_float(s.type) && r.slope == std::round(r.slope) && r.intercept == std::round(r.intercept);
            s.type = integral && std::min(a, b) >= -32768.0 && std::max(a, b) <= 32767.0 ? SampleType::i16
                     : s.type == SampleType::f64                                        ? SampleType::f64
                                                                                        : SampleType::f32;
            s.rescale.reset();
            s.reset_ranges();
            apply_ = r;
            VOLIO_TRY(check_spec(s, limits, ev, data_src_->name(), offset_));
        }
        spec_ = s;
        return s;
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        if (frame >= spec_.frames || out.size() != spec_.bytes_per_frame())
            return data_src_->error(Errc::internal, 0, "NIfTI: bad frame or buffer size");
        if (apply_) {
            std::vector<std::byte> stored(out.size() / sample_size(spec_.type) * sample_size(stored_));
            VOLIO_TRY(read_stored(frame, stored));
            const Rescale r = *apply_;
            visit_sample_type(stored_, [&](auto in_tag) {
                using In = decltype(in_tag);
                visit_sample_type(spec_.type, [&](auto out_tag) {
                    using Out = decltype(out_tag);
                    const std::size_t n = stored.size() / sizeof(In);
                    for (std::size_t i = 0; i < n; ++i) {
                        In v;
                        std::memcpy(&v, stored.data() + i * sizeof(In), sizeof(In));
                        const Out o = static_cast<Out>(r.slope * static_cast<double>(v) + r.intercept);
                        std::memcpy(out.data() + i * sizeof(Out), &o, sizeof(Out));
                    }
                });
            });
            return Status::success();
        }
        return read_stored(frame, out);
    }

    // Frame `frame` as stored (in the host's byte order).
    Status read_stored(std::uint64_t frame, std::span<std::byte> out) {
        if (layout_.planes == 1) {
            VOLIO_TRY(read_at(offset_ + frame * plane_bytes_, out));
        } else {
            // Components in dim 5 lie after all time steps: gather one plane each, then interleave.
            std::vector<std::byte> plane(plane_bytes_);
            const std::size_t ss = sample_size(stored_), c = layout_.planes;
            const std::size_t voxels = plane_bytes_ / ss;
            for (std::size_t ch = 0; ch < c; ++ch) {
                VOLIO_TRY(read_at(offset_ + (ch * spec_.frames + frame) * plane_bytes_, plane));
                for (std::size_t v = 0; v < voxels; ++v)
                    std::memcpy(out.data() + (v * c + ch) * ss, plane.data() + v * ss, ss);
            }
        }
        if (swap_) endian::swap_samples(out, sample_size(stored_));
        return Status::success();
    }

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1, std::span<std::byte> out) override {
        const std::uint64_t slice = spec_.bytes_per_slice();
        if (data_gz_ || layout_.planes > 1 || apply_) return Reader::read_slices(frame, z0, z1, out);
        if (frame >= spec_.frames || z0 > z1 || z1 > spec_.dims[2] || out.size() != (z1 - z0) * slice)
            return data_src_->error(Errc::internal, 0, "NIfTI: bad frame or slice range");
        VOLIO_TRY(read_at(offset_ + frame * plane_bytes_ + z0 * slice, out));
        if (swap_) endian::swap_samples(out, sample_size(spec_.type));
        return Status::success();
    }

private:
    static std::string base(const std::string& p) {
        auto s = p.find_last_of('/');
        return s == std::string::npos ? p : p.substr(s + 1);
    }

    // `out.size()` bytes of the (decoded) data stream at `pos`.
    Status read_at(std::uint64_t pos, std::span<std::byte> out) {
        if (!data_gz_) return data_src_->read_exact(pos, out, "NIfTI voxel data");
        if (!stream_ || pos < stream_pos_) {
            auto z = codecs::open_inflate(codecs::Compression::gzip, *data_src_, 0, pos + out.size());
            if (!z) return z.take_error();
            stream_ = std::move(*z);
            stream_pos_ = 0;
        }
        VOLIO_TRY(stream_->skip(pos - stream_pos_));
        VOLIO_TRY(stream_->read(out));
        stream_pos_ = pos + out.size();
        return Status::success();
    }

    Header h_;
    Layout layout_;
    std::unique_ptr<Source> header_file_, data_file_;
    const Source* data_src_ = nullptr;
    bool data_gz_ = false, swap_ = false, rescale_ = false;
    SampleType stored_ = SampleType::u8;
    std::optional<Rescale> apply_;
    std::uint64_t offset_ = 0, plane_bytes_ = 0;
    std::unique_ptr<codecs::InflateStream> stream_;
    std::uint64_t stream_pos_ = 0;
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<NiftiReader>(); }

}  // namespace volio::nifti
