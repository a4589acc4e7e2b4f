// PNM writer: binary P5 (grey) or P6 (RGB), 8- or 16-bit (big-endian).
// To a path: one file per slice, as Virvo's WriteVolume does (stack.pgm ->
// stack-0.pgm, stack-1.pgm ...) or as a printf pattern names them
// (series::slice_path), the whole set atomically. To a bare sink: the
// slices as one stream of concatenated images (Netpbm allows that).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "codecs/endian.h"
#include "formats/pnm/pnm.h"
#include "io/commit_files.h"
#include "io/numbered_series.h"

namespace volio::pnm {

namespace {

// The maxval to write: the channels' declared range when it is a whole number
// the samples stay within (12-bit data keeps 4095), else the type's maximum.
std::uint32_t choose_maxval(const Volume& v) {
    const std::uint32_t type_max = v.spec.type == SampleType::u8 ? 255 : 65535;
    const std::uint32_t type_min = v.spec.type == SampleType::u8 ? 1 : 256;  // lower would read back as 8-bit
    double want = 0;
    for (const auto& c : v.spec.channels) {
        if (c.range.min != 0) return type_max;
        want = std::max(want, c.range.max);
    }
    if (!(want >= type_min && want < type_max) || want != static_cast<double>(static_cast<std::uint32_t>(want)))
        return type_max;
    const auto m = static_cast<std::uint32_t>(want);
    std::uint32_t top = 0;
    if (v.spec.type == SampleType::u8) {
        for (auto s : v.samples<std::uint8_t>(0)) top = std::max<std::uint32_t>(top, s);
    } else {
        for (auto s : v.samples<std::uint16_t>(0)) top = std::max<std::uint32_t>(top, s);
    }
    return top <= m ? m : type_max;
}

std::string header_text(const Spec& s, std::uint32_t maxval) {
    return std::string(s.channel_count() == 3 ? "P6\n" : "P5\n") + std::to_string(s.dims[0]) + " " +
           std::to_string(s.dims[1]) + "\n" + std::to_string(maxval) + "\n";
}

Status write_slice(const Volume& v, std::uint64_t z, std::uint32_t maxval, Sink& out,
                   std::vector<std::byte>& scratch) {
    VOLIO_TRY(out.write(header_text(v.spec, maxval)));
    const std::uint64_t n = v.spec.bytes_per_slice();
    std::span<const std::byte> src = v.frames[0].bytes().subspan(z * n, n);
    if (v.spec.type == SampleType::u8 || !endian::host_is_little) return out.write(src);
    scratch.assign(src.begin(), src.end());
    endian::host_to_big(scratch, 2);
    return out.write(scratch);
}


class PnmWriter final : public Writer {
public:
    Status accepts(const Spec& s) const override {
        if ((s.type != SampleType::u8 && s.type != SampleType::u16) ||
            (s.channel_count() != 1 && s.channel_count() != 3) || s.frames != 1)
            return make_error(Errc::unsupported, "", std::nullopt,
                              std::string("PGM/PPM holds uint8 or uint16 samples, 1 (PGM) or 3 (PPM) channels "
                                          "and one time step; this volume has ") +
                                  sample_type_name(s.type) + ", " + std::to_string(s.channel_count()) +
                                  " channels, " + std::to_string(s.frames) + " time steps");
        return Status::success();
    }

    std::vector<std::string> drops(const Spec& s) const override {
        auto out = unkept(s, 0);
        // The range's maximum survives as the maxval when it is a whole number.
        std::erase(out, std::string("value ranges and mapping"));
        Spec d = s;
        d.reset_ranges();
        for (std::size_t c = 0; c < s.channels.size(); ++c)
            if (s.channels[c].mapped != d.channels[c].mapped || s.channels[c].range.min != 0) {
                out.push_back("value ranges and mapping");
                break;
            }
        return out;
    }

    Status write(const Volume& v, Sink& out) override {
        const std::uint32_t maxval = choose_maxval(v);
        std::vector<std::byte> scratch;
        for (std::uint64_t z = 0; z < v.spec.dims[2]; ++z) VOLIO_TRY(write_slice(v, z, maxval, out, scratch));
        return Status::success();
    }

    bool writes_files(const Spec& s, const std::string& path) const override {
        return s.dims[2] > 1 || series::is_pattern(path);
    }

    // Every slice to a temporary first; only when all are written are they
    // renamed into place, so a failure leaves no partial series behind.
    Status write_files(const Volume& v, const std::string& path, bool no_clobber) override {
        const std::string ext = series::extension_of(path);
        if (series::is_pattern(path)) VOLIO_TRY(series::parse_pattern(path));  // a bad pattern before any file
        if (v.spec.channel_count() == 3 && ext == "pgm")
            return make_error(Errc::unsupported, path, std::nullopt,
                              "3 channels make PPM images; name the output .ppm (or .pnm)");
        if (v.spec.channel_count() == 1 && ext == "ppm")
            return make_error(Errc::unsupported, path, std::nullopt,
                              "1 channel makes PGM images; name the output .pgm (or .pnm)");
        const std::uint32_t maxval = choose_maxval(v);
        const std::uint64_t nz = v.spec.dims[2];
        std::vector<std::unique_ptr<AtomicFile>> files;
        std::vector<std::byte> scratch;
        for (std::uint64_t z = 0; z < nz; ++z) {
            auto name = series::slice_path(path, z, nz);
            if (!name) return name.take_error();
            auto f = AtomicFile::create(*name, no_clobber, /*one_of_set=*/true);
            if (!f) return f.take_error();
            VOLIO_TRY(write_slice(v, z, maxval, **f, scratch));
            VOLIO_TRY((*f)->finish());  // closed now: a long stack does not hold every slice open
            files.push_back(std::move(*f));
        }
        return commit_files(files);
    }
};

}  // namespace

std::unique_ptr<Writer> make_writer() { return std::make_unique<PnmWriter>(); }

}  // namespace volio::pnm
