// TIFF writer: one multi-page file in ImageJ's hyperstack layout (pages in
// channel, slice, frame order with ImageJ's description on the first page),
// so that Fiji and tifffile see the right z, t and c. 8-bit RGB is written as
// RGB pages (as ImageJ does); a single 8/16-bit channel with a 256/65536-entry
// lookup table as a palette image. BigTIFF past 4 GiB.
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "formats/tiff/tiff.h"
#include "formats/tiff/tiff_client.h"
#include "formats/tiff/tiff_imagej.h"

namespace volio::tiff {

namespace {

// Classic TIFF offsets are 32-bit; leave room for the IFDs.
constexpr std::uint64_t kClassicLimit = (std::uint64_t{1} << 32) - (std::uint64_t{64} << 20);
// libtiff's directory chain is capped near this (TIFF_MAX_DIR_COUNT).
constexpr std::uint64_t kMaxPages = std::uint64_t{1} << 20;
constexpr std::uint64_t kDeflateStripBytes = std::uint64_t{256} << 10;

Status unsupported(std::string msg) { return make_error(Errc::unsupported, "", std::nullopt, std::move(msg)); }

std::uint16_t bits_of(SampleType t) { return static_cast<std::uint16_t>(8 * sample_size(t)); }

std::uint16_t format_of(SampleType t) {
    return is_float(t) ? SAMPLEFORMAT_IEEEFP : is_signed(t) ? SAMPLEFORMAT_INT : SAMPLEFORMAT_UINT;
}

// ImageJ's unit text: printable, one line.
std::string clean_unit(const std::string& u) {
    std::string out;
    for (char c : u)
        if (c >= 0x20 && c < 0x7f && c != '=') out += c;
    return out.substr(0, 64);
}

std::string meta(const Spec& s, const std::string& key) {
    for (const auto& [k, v] : s.metadata)
        if (k == key) return v;
    return {};
}

// A lookup table that is exactly a TIFF colour map for this volume.
bool writes_palette(const Spec& s) {
    if (s.channel_count() != 1 || (s.type != SampleType::u8 && s.type != SampleType::u16)) return false;
    if (s.transfer_functions.size() != 1 || !s.transfer_functions[0].is_table()) return false;
    const auto& t = s.transfer_functions[0];
    if (t.table_entries() != (std::size_t{1} << bits_of(s.type))) return false;
    const Spec defaults = [&] {
        Spec d;
        d.type = s.type;
        d.reset_ranges();
        return d;
    }();
    if (s.channels[0].mapped != defaults.channels[0].mapped) return false;
    for (std::size_t i = 0; i < t.table_entries(); ++i)
        if (t.table[4 * i + 3] != 255) return false;
    return true;
}

class TiffWriter final : public Writer {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options) {
            if (k == "compression") {
                if (v == "deflate" || v == "zip") deflate_ = true;
                else if (v == "none") deflate_ = false;
                else
                    return make_error(Errc::usage, "", std::nullopt,
                                      "TIFF: compression '" + v + "' is neither 'deflate' nor 'none'");
            } else {
                return make_error(Errc::usage, "", std::nullopt,
                                  "TIFF takes no option '" + k + "' (options: compression=deflate|none)");
            }
        }
        return Status::success();
    }

    Status accepts(const Spec& s) const override {
        for (int a = 0; a < 2; ++a)
            if (s.dims[a] > 0xffffffffu)
                return unsupported("TIFF pages hold at most 4294967295 pixels per side, the volume is " +
                                   std::to_string(s.dims[0]) + "x" + std::to_string(s.dims[1]));
        std::uint64_t pages = 0;
        if (!checked_mul(s.dims[2], s.frames, pages) || !checked_mul(pages, rgb(s) ? 1 : s.channel_count(), pages) ||
            pages > kMaxPages)
            return unsupported("the volume needs more than " + std::to_string(kMaxPages) +
                               " TIFF pages (slices x time steps x channels): pick frames with --frame");
        return Status::success();
    }

    std::vector<std::string> drops(const Spec& s) const override {
        unsigned keeps = keeps_spacing | keeps_frame_duration;
        if (writes_palette(s)) keeps |= keeps_transfer_functions;
        return unkept(s, keeps);
    }

    Status write(const Volume& v, Sink& out) override {
        const Spec& s = v.spec;
        VOLIO_TRY(accepts(s));
        const bool as_rgb = rgb(s);
        const bool palette = writes_palette(s);
        const std::uint64_t C = as_rgb ? 1 : s.channel_count(), Z = s.dims[2], T = s.frames;
        const std::uint32_t W = static_cast<std::uint32_t>(s.dims[0]), H = static_cast<std::uint32_t>(s.dims[1]);
        const std::uint16_t spp = as_rgb ? 3 : 1;
        const std::size_t bps = sample_size(s.type);
        const std::size_t pixel = bps * spp;
        const std::size_t row = pixel * W;
        const std::size_t voxel = s.bytes_per_voxel();

        const std::uint64_t voxel_bytes = s.bytes_per_frame() * s.frames;
        const bool big = voxel_bytes > kClassicLimit;
        // Uncompressed: the voxels, a few hundred bytes of IFD per page, the description.
        const std::uint64_t pages = C * Z * T;
        const std::uint64_t expected = deflate_ ? voxel_bytes / 2 : voxel_bytes + pages * 512 + (64u << 10);
        auto mt = MemoryTiff::create(out.name(), big ? "w8" : "w", expected);
        if (!mt) return mt.take_error();
        TIFF* tif = (*mt)->get();
        auto failed = [&](const std::string& what) {
            return make_error(Errc::output_failed, out.name(), std::nullopt,
                              what + " (libtiff: " + (*mt)->messages().last_error("no reason given") + ")");
        };

        std::string unit = clean_unit(meta(s, "unit"));
        if (unit.empty()) unit = "mm";  // the model's unit
        const std::uint16_t res_unit = unit == "inch" ? RESUNIT_INCH : unit == "cm" ? RESUNIT_CENTIMETER : RESUNIT_NONE;
        const std::string description = imagej_description(C, Z, T, s.spacing[2], unit, s.frame_duration);

        std::uint32_t rows_per_strip = H;
        if (deflate_) rows_per_strip = static_cast<std::uint32_t>(std::clamp<std::uint64_t>(kDeflateStripBytes / row, 1, H));
        std::vector<std::byte> strip;
        std::vector<std::uint16_t> cmap;
        if (palette) {
            const auto& t = s.transfer_functions[0];
            const std::size_t n = t.table_entries();
            cmap.resize(3 * n);
            for (std::size_t i = 0; i < n; ++i)
                for (int k = 0; k < 3; ++k) cmap[k * n + i] = static_cast<std::uint16_t>(t.table[4 * i + k] * 257u);
        }

        for (std::uint64_t t = 0; t < T; ++t)
            for (std::uint64_t z = 0; z < Z; ++z)
                for (std::uint64_t c = 0; c < C; ++c) {
                    TIFFSetField(tif, TIFFTAG_SUBFILETYPE, 0);
                    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, W);
                    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, H);
                    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, bits_of(s.type));
                    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, spp);
                    TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, format_of(s.type));
                    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
                    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC,
                                 as_rgb ? PHOTOMETRIC_RGB : palette ? PHOTOMETRIC_PALETTE : PHOTOMETRIC_MINISBLACK);
                    if (palette) {
                        const std::size_t n = cmap.size() / 3;
                        TIFFSetField(tif, TIFFTAG_COLORMAP, cmap.data(), cmap.data() + n, cmap.data() + 2 * n);
                    }
                    TIFFSetField(tif, TIFFTAG_COMPRESSION, deflate_ ? COMPRESSION_ADOBE_DEFLATE : COMPRESSION_NONE);
                    if (deflate_ && !is_float(s.type) && bps <= 2) TIFFSetField(tif, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
                    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, rows_per_strip);
                    TIFFSetField(tif, TIFFTAG_XRESOLUTION, 1.0 / s.spacing[0]);
                    TIFFSetField(tif, TIFFTAG_YRESOLUTION, 1.0 / s.spacing[1]);
                    TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, res_unit);
                    if (t == 0 && z == 0 && c == 0) {
                        TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, description.c_str());
                        TIFFSetField(tif, TIFFTAG_SOFTWARE, "volio");
                    }
                    const std::byte* slice = v.frames[t].data() + z * s.bytes_per_slice();
                    for (std::uint32_t y0 = 0, k = 0; y0 < H; y0 += rows_per_strip, ++k) {
                        const std::uint32_t rows = std::min(rows_per_strip, H - y0);
                        const std::size_t n = std::size_t{rows} * row;
                        const std::byte* from = slice + std::size_t{y0} * W * voxel;
                        if (voxel != pixel) {  // one channel out of the interleaved voxels
                            strip.resize(n);
                            const std::size_t px = std::size_t{rows} * W;
                            for (std::size_t i = 0; i < px; ++i)
                                std::memcpy(strip.data() + i * bps, from + i * voxel + c * bps, bps);
                            from = strip.data();
                        } else if (deflate_) {
                            // libtiff's predictor works in place: hand it a copy.
                            strip.assign(from, from + n);
                            from = strip.data();
                        }
                        if (TIFFWriteEncodedStrip(tif, k, const_cast<std::byte*>(from), static_cast<tmsize_t>(n)) < 0)
                            return failed("cannot write page " + std::to_string(1 + c + C * (z + Z * t)));
                    }
                    if (!TIFFWriteDirectory(tif)) return failed("cannot finish page " + std::to_string(1 + c + C * (z + Z * t)));
                }
        if (!(*mt)->close()) return failed("cannot finish the file");
        return out.write((*mt)->bytes());
    }

private:
    static bool rgb(const Spec& s) { return s.type == SampleType::u8 && s.channel_count() == 3; }
    bool deflate_ = false;
};

}  // namespace

std::unique_ptr<Writer> make_writer() { return std::make_unique<TiffWriter>(); }

}  // namespace volio::tiff
