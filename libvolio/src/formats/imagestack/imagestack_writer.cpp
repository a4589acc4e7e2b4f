// Writing image stacks: one PNG per slice (8- or 16-bit, grey, grey+alpha,
// RGB, RGBA), encoded in memory by OpenImageIO (plugin) and written through
// AtomicFile, the whole set all or nothing. Names as series::slice_path says:
// a printf pattern, or stack.png -> stack-000.png ... PNG only: the other
// image types OIIO writes are lossy (JPEG, WebP) or 8-bit only.
#include <cstdio>
#include <memory>
#include <vector>

#include "formats/imagestack/imagestack.h"
#include "io/commit_files.h"
#include "io/numbered_series.h"
#include "io/plugin.h"
#include "oiio_plugin.h"

namespace volio::imagestack {

namespace {

using EncodeFn = decltype(&volio_oiio_encode);
using FreeFn = decltype(&volio_oiio_free);

class StackWriter final : public Writer {
public:
    Status accepts(const Spec& s) const override {
        if ((s.type != SampleType::u8 && s.type != SampleType::u16) || s.channel_count() < 1 ||
            s.channel_count() > 4 || s.frames != 1)
            return make_error(Errc::unsupported, "", std::nullopt,
                              std::string("a PNG stack holds uint8 or uint16 samples, 1 to 4 channels and one "
                                          "time step; this volume has ") +
                                  sample_type_name(s.type) + ", " + std::to_string(s.channel_count()) +
                                  " channels, " + std::to_string(s.frames) + " time steps (--type, --channel, "
                                                                             "--frame convert it)");
        if (s.dims[0] > 0x7fffffffu || s.dims[1] > 0x7fffffffu)
            return make_error(Errc::unsupported, "", std::nullopt, "a PNG side holds at most 2^31 - 1 pixels");
        return Status::success();
    }

    std::vector<std::string> drops(const Spec& s) const override { return unkept(s, 0); }

    // To a bare sink: a one-slice volume is one PNG; a stack needs a path.
    Status write(const Volume& v, Sink& out) override {
        if (v.spec.dims[2] != 1)
            return make_error(Errc::unsupported, out.name(), std::nullopt,
                              "an image stack is one file per slice: write it to a path");
        std::vector<unsigned char> png;
        VOLIO_TRY(encode(v, 0, out.name(), png));
        return out.write(std::span(reinterpret_cast<const std::byte*>(png.data()), png.size()));
    }

    bool writes_files(const Spec&, const std::string&) const override { return true; }

    Status accepts_stream(const Spec& s, const std::string& name) const override {
        if (s.dims[2] == 1) return Status::success();
        return make_error(Errc::unsupported, name, std::nullopt,
                          "an image stack of " + std::to_string(s.dims[2]) +
                              " slices is one file per slice, not one stream: write it to a path");
    }

    Status accepts_path(const std::string& path) const override {
        const std::string ext = series::extension_of(path);
        if (ext == "png") return Status::success();
        return make_error(Errc::unsupported, path, std::nullopt,
                          "image stacks are written as PNG (lossless, 8 or 16 bits); name the output .png "
                          "(a ." + ext + " stack is read, not written)");
    }

    Status write_files(const Volume& v, const std::string& path, bool no_clobber) override {
        VOLIO_TRY(accepts_path(path));
        const std::uint64_t nz = v.spec.dims[2];
        // Every name first: a bad pattern or two slices of one name fail before any file.
        std::vector<std::string> names;
        for (std::uint64_t z = 0; z < nz; ++z) {
            auto name = series::slice_path(path, z, nz);
            if (!name) return name.take_error();
            names.push_back(std::move(*name));
        }
        std::vector<std::unique_ptr<AtomicFile>> files;
        std::vector<unsigned char> png;
        for (std::uint64_t z = 0; z < nz; ++z) {
            auto f = AtomicFile::create(names[z], no_clobber, /*one_of_set=*/true);
            if (!f) return f.take_error();
            VOLIO_TRY(encode(v, z, names[z], png));
            VOLIO_TRY((*f)->write(std::span(reinterpret_cast<const std::byte*>(png.data()), png.size())));
            VOLIO_TRY((*f)->finish());  // closed now: a long stack does not hold every slice open
            files.push_back(std::move(*f));
        }
        return commit_files(files);
    }

private:
    // Slice z as a PNG (values as stored: alpha is not premultiplied).
    Status encode(const Volume& v, std::uint64_t z, const std::string& name, std::vector<unsigned char>& png) {
        std::string why;
        if (!encode_) encode_ = reinterpret_cast<EncodeFn>(plugin::oiio_symbol("volio_oiio_encode", why));
        if (encode_ && !free_) free_ = reinterpret_cast<FreeFn>(plugin::oiio_symbol("volio_oiio_free", why));
        if (!encode_ || !free_) return make_error(Errc::unsupported, name, std::nullopt, why);
        const Spec& s = v.spec;
        const std::uint64_t n = s.bytes_per_slice();
        const std::byte* slice = v.frames[0].bytes().data() + z * n;
        const int type = (s.type == SampleType::u16 ? VOLIO_OIIO_U16 : VOLIO_OIIO_U8) | VOLIO_OIIO_UNASSOCIATED;
        unsigned char* bytes = nullptr;
        std::size_t len = 0;
        char err[512] = "";
        if (encode_("png", static_cast<int>(s.dims[0]), static_cast<int>(s.dims[1]),
                    static_cast<int>(s.channel_count()), type, slice, &bytes, &len, err, sizeof err) != 0)
            return make_error(Errc::output_failed, name, std::nullopt, err);
        png.assign(bytes, bytes + len);
        free_(bytes);
        return Status::success();
    }

    EncodeFn encode_ = nullptr;
    FreeFn free_ = nullptr;
};

}  // namespace

std::unique_ptr<Writer> make_writer() { return std::make_unique<StackWriter>(); }

}  // namespace volio::imagestack
