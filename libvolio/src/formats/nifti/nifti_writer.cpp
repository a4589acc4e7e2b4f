// Writing NIfTI: NIfTI-1 (NIfTI-2 when an axis is past 32767, or with the
// option version=2), little-endian unless endian=big; .nii and .nii.gz as one
// file through the Sink, .hdr/.img pairs (.hdr.gz/.img.gz gzipped) as two
// files, the data committed first, all or nothing. uint8 with 3 or 4 channels
// is RGB24/RGBA32; other channels go to dim 5 (intent vector), after time.
#include <algorithm>

#include "codecs/deflate_stream.h"
#include "codecs/endian.h"
#include "formats/nifti/nifti.h"
#include "formats/nifti/nifti_files.h"
#include "io/atomic_file.h"
#include "io/commit_files.h"

namespace volio::nifti {

namespace {

bool ends_with_gz(const std::string& p) {
    return p.size() > 3 && (p.compare(p.size() - 3, 3, ".gz") == 0 || p.compare(p.size() - 3, 3, ".GZ") == 0);
}

// Writes into a Sink directly, or through a gzip stream.
class Out {
public:
    Out(Sink& sink, bool gz) : sink_(sink) {
        if (gz) z_ = codecs::make_compressor(codecs::Compression::gzip, sink);
    }
    Status write(std::span<const std::byte> d) { return z_ ? z_->write(d) : sink_.write(d); }
    Status finish() { return z_ ? z_->finish() : Status::success(); }

private:
    Sink& sink_;
    std::unique_ptr<codecs::CompressStream> z_;
};

class NiftiWriter final : public Writer {
public:
    Status configure(const FormatOptions& options) override {
        auto bad = [](std::string m) { return Status(make_error(Errc::usage, "", std::nullopt, std::move(m))); };
        for (const auto& [k, v] : options) {
            if (k == "version") {
                if (v == "1") version_ = 1;
                else if (v == "2") version_ = 2;
                else return bad("NIfTI option version takes 1 or 2, not '" + v + "'");
            } else if (k == "endian") {
                if (v == "little") big_ = false;
                else if (v == "big") big_ = true;
                else return bad("NIfTI option endian takes little or big, not '" + v + "'");
            } else {
                return bad("NIfTI takes the options version and endian, not '" + k + "'");
            }
        }
        return Status::success();
    }

    Status accepts(const Spec& s) const override {
        auto h = from_spec(s, version_, big_, false, "");
        if (!h) return h.take_error();
        return Status::success();
    }

    std::vector<std::string> drops(const Spec& s) const override {
        unsigned keeps = keeps_spacing | keeps_position | keeps_orientation | keeps_frame_duration | keeps_rescale;
        if (s.frame != Frame::scanner) keeps |= keeps_frame;  // NIfTI states patient frames only
        if (!s.window || s.window->width > 0) keeps |= keeps_window;
        if (std::all_of(s.metadata.begin(), s.metadata.end(), [](const auto& kv) {
                return kv.first == "nifti:descrip" || kv.first == "nifti:intent_name" || kv.first == "nifti:intent_code" ||
                       kv.first == "nifti:aux_file" || kv.first == "nifti:qform_code" ||
                       kv.first == "nifti:sform_code" || kv.first == "nifti:version";
            }))
            keeps |= keeps_metadata;
        return unkept(s, keeps);
    }

    Status write(const Volume& v, Sink& out) override {
        auto h = from_spec(v.spec, version_, big_, false, out.name());
        if (!h) return h.take_error();
        const std::size_t hsize = h->version == 1 ? 348 : 540;
        h->vox_offset = static_cast<std::int64_t>(hsize + 4);  // no extensions: 4 zero bytes
        Out o(out, ends_with_gz(out.name()));
        std::vector<std::byte> head = encode_header(*h);
        head.resize(hsize + 4, std::byte{0});
        VOLIO_TRY(o.write(head));
        VOLIO_TRY(write_data(v, o));
        return o.finish();
    }

    bool writes_files(const Spec&, const std::string& path) const override {
        bool gz = false;
        return !pair_stem(path, gz).empty();
    }

    // x.hdr + x.img (x.hdr.gz + x.img.gz when the name ends in .gz, as nibabel and
    // nifti1_io name them): the data file first, then the header.
    Status write_files(const Volume& v, const std::string& path, bool no_clobber) override {
        bool gz = false;
        const std::string stem = pair_stem(path, gz);
        auto h = from_spec(v.spec, version_, big_, true, path);
        if (!h) return h.take_error();
        h->vox_offset = 0;
        auto data = AtomicFile::create(stem + (gz ? ".img.gz" : ".img"), no_clobber);
        if (!data) return data.take_error();
        auto head = AtomicFile::create(stem + (gz ? ".hdr.gz" : ".hdr"), no_clobber);
        if (!head) return head.take_error();
        {
            Out o(**data, gz);
            VOLIO_TRY(write_data(v, o));
            VOLIO_TRY(o.finish());
        }
        {
            Out o(**head, gz);
            VOLIO_TRY(o.write(encode_header(*h)));
            VOLIO_TRY(o.finish());
        }
        return commit_files({data->get(), head->get()});
    }

private:
    // Interleaved voxels as the model holds them (RGB24/RGBA32, or one channel),
    // or one dim-5 plane per channel after all the time steps.
    Status write_data(const Volume& v, Out& o) const {
        const Spec& s = v.spec;
        const std::size_t ss = sample_size(s.type), c = s.channel_count();
        const bool rgb = s.type == SampleType::u8 && (c == 3 || c == 4);
        const bool swap = ss > 1 && big_ == endian::host_is_little;
        std::vector<std::byte> chunk;
        const std::size_t step = (std::size_t{1} << 20) / (ss * c) * (ss * c);
        if (c == 1 || rgb) {
            for (const auto& f : v.frames) {
                if (!swap) {
                    VOLIO_TRY(o.write(f.bytes()));
                    continue;
                }
                for (std::size_t at = 0; at < f.size(); at += step) {
                    const std::size_t n = std::min(step, f.size() - at);
                    chunk.assign(f.data() + at, f.data() + at + n);
                    endian::swap_samples(chunk, ss);
                    VOLIO_TRY(o.write(chunk));
                }
            }
            return Status::success();
        }
        for (std::size_t ch = 0; ch < c; ++ch)
            for (const auto& f : v.frames) {
                const std::size_t voxels = f.size() / (ss * c);
                for (std::size_t v0 = 0; v0 < voxels; v0 += step / (ss * c)) {
                    const std::size_t n = std::min(step / (ss * c), voxels - v0);
                    chunk.resize(n * ss);
                    for (std::size_t i = 0; i < n; ++i)
                        std::copy_n(f.data() + ((v0 + i) * c + ch) * ss, ss, chunk.data() + i * ss);
                    if (swap) endian::swap_samples(chunk, ss);
                    VOLIO_TRY(o.write(chunk));
                }
            }
        return Status::success();
    }

    int version_ = 0;  // 0: NIfTI-1 where it fits
    bool big_ = false;
};

}  // namespace

std::unique_ptr<Writer> make_writer() { return std::make_unique<NiftiWriter>(); }

}  // namespace volio::nifti
