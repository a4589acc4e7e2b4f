// TIFF reader: the main IFD chain is walked once at open (capped, loops
// refused by libtiff), every page checked against the first, and the pages
// mapped onto (channel group, z, time) from the ImageJ description. Voxels
// are decoded page by page with libtiff into the caller's buffer: directly
// for contiguous strips, through one strip or tile of scratch otherwise.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "codecs/endian.h"
#include "formats/tiff/tiff.h"
#include "formats/tiff/tiff_client.h"
#include "formats/tiff/tiff_imagej.h"
#include "formats/tiff/tiff_ome.h"
#include "codecs/packed_samples.h"

namespace volio::tiff {

namespace {

// The smallest IFD: an entry count, no entries and the next offset (classic TIFF).
constexpr std::uint64_t kMinIfdBytes = 6;
// One strip or tile of scratch may exceed the page this much before it is absurd.
constexpr std::uint64_t kMinScratchCap = std::uint64_t{16} << 20;
// libtiff's own allocations (strip buffers of compressed data, codec state).
constexpr std::uint64_t kMaxLibtiffAlloc = std::uint64_t{1} << 30;

// One page's layout, as its IFD says.
struct Page {
    tdir_t dir = 0;  // index in the main IFD chain
    std::uint64_t offset = 0;  // of its IFD
    std::uint32_t width = 0, height = 0;
    std::uint16_t spp = 1, bits = 1, sample_format = SAMPLEFORMAT_UINT;
    std::uint16_t planar = PLANARCONFIG_CONTIG, photometric = PHOTOMETRIC_MINISBLACK;
    std::uint16_t compression = COMPRESSION_NONE;
    bool tiled = false;
    std::uint32_t tile_w = 0, tile_h = 0, rows_per_strip = 0;
};

// Samples stored in fewer bits than volio holds them in (tiff_unpack.h).
bool half_floats(const Page& p) { return p.sample_format == SAMPLEFORMAT_IEEEFP && p.bits == 16; }
bool needs_unpacking(const Page& p) { return half_floats(p) || (p.bits < 16 && p.bits % 8 != 0); }
// Bytes of one sample as volio holds it.
std::size_t sample_bytes(const Page& p) { return half_floats(p) ? 4 : (p.bits + 7u) / 8u; }

bool same_samples(const Page& a, const Page& b) {
    return a.width == b.width && a.height == b.height && a.spp == b.spp && a.bits == b.bits &&
           a.sample_format == b.sample_format && (a.photometric == PHOTOMETRIC_PALETTE) == (b.photometric == PHOTOMETRIC_PALETTE);
}

std::string describe(const Page& p) {
    return std::to_string(p.width) + "x" + std::to_string(p.height) + ", " + std::to_string(p.spp) +
           " sample(s) of " + std::to_string(p.bits) + " bits" +
           (p.sample_format == SAMPLEFORMAT_IEEEFP ? " float" : p.sample_format == SAMPLEFORMAT_INT ? " signed" : "");
}

std::string codec_name(std::uint16_t c) {
    switch (c) {
        case COMPRESSION_NONE: return "none";
        case COMPRESSION_LZW: return "lzw";
        case COMPRESSION_ADOBE_DEFLATE:
        case COMPRESSION_DEFLATE: return "deflate";
        case COMPRESSION_PACKBITS: return "packbits";
        case COMPRESSION_JPEG: return "jpeg";
        case COMPRESSION_OJPEG: return "old-jpeg";
        default: break;
    }
    const TIFFCodec* codec = TIFFFindCODEC(c);
    if (!codec || !codec->name) return "compression " + std::to_string(c);
    std::string n = codec->name;
    for (char& ch : n) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return n;
}

bool truthy(const std::string& v) { return v.empty() || v == "1" || v == "true" || v == "yes" || v == "on"; }

// Printable ASCII of a tag's text, at most `max` bytes (metadata must stay displayable).
std::string printable(const char* s, std::size_t max = 4096) {
    std::string out;
    for (; s && *s && out.size() < max; ++s) {
        unsigned char c = static_cast<unsigned char>(*s);
        out += (c >= 0x20 && c < 0x7f) || c == '\n' || c == '\t' ? static_cast<char>(c) : '?';
    }
    return out;
}

class TiffReader final : public Reader {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options)
            if (k == "expand-palette") expand_palette_ = truthy(v);
        return Status::success();
    }

    Result<Spec> open(const Source& src, const Limits& limits) override {
        src_ = &src;
        auto t = SourceTiff::open(src, kMaxLibtiffAlloc);
        if (!t) return t.take_error();
        tiff_ = std::move(*t);
        TIFF* tif = tiff_->get();

        // The first page decides the shape; it goes through the gate alone
        // before anything else is walked.
        Page first;
        VOLIO_TRY(read_page_layout(0, first));
        VOLIO_TRY(check_supported(first, 1));
        Spec s;
        s.dims = {first.width, first.height, 1};
        VOLIO_TRY(set_type(first, s));
        const std::uint16_t page_channels = output_channels(first);
        s.set_channels(page_channels);
        s.reset_ranges();
        bit_depth_range(first, s);
        bool compressed = first.compression != COMPRESSION_NONE;
        // Expanded palette voxels are up to 3 times the stored indices.
        std::uint64_t available = src.size();
        if (first.photometric == PHOTOMETRIC_PALETTE && expand_palette_ && !checked_mul(available, 3, available))
            available = ~std::uint64_t{0};
        // Unpacked samples are up to 8 times the stored bits (1-bit to uint8).
        if (needs_unpacking(first) && !checked_mul(available, 8, available)) available = ~std::uint64_t{0};
        VOLIO_TRY(check_spec(s, limits, {available, compressed, 0}, src.name()));

        // At most this many pages can be real: each needs an IFD of its own, and
        // all of them together must fit the memory limit (unless only the header
        // is wanted: then the IFDs the file holds bound the walk).
        const std::uint64_t page_bytes = s.bytes_per_slice();
        std::uint64_t cap = std::max<std::uint64_t>(1, src.size() / kMinIfdBytes);
        if (!limits.header_only) cap = std::min(cap, std::max<std::uint64_t>(1, limits.max_total_bytes / page_bytes));
        std::uint64_t axis_frames = 0;
        if (checked_mul(limits.max_axis, limits.max_frames, axis_frames)) cap = std::min(cap, axis_frames);

        std::string description;
        std::optional<OmePixels> ome;
        if (char* d = nullptr; TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &d) && d) {
            description = printable(d, 1 << 16);
            // OME-XML as written (UTF-8 units), however long: libtiff has it in memory already.
            ome = parse_ome(d);
        }
        std::string software;
        if (char* d = nullptr; TIFFGetField(tif, TIFFTAG_SOFTWARE, &d) && d) software = printable(d, 256);
        read_spacing(s);
        if (first.photometric == PHOTOMETRIC_PALETTE) VOLIO_TRY(read_palette(first, s));

        pages_.push_back(first);
        tdir_t dir = 0;
        // IFD offset -> page number, to name both ends of a loop.
        std::unordered_map<std::uint64_t, std::uint64_t> seen{{first.offset, 1}};
        while (!TIFFLastDirectory(tif)) {
            if (dir + 1 >= cap)
                return src.error(Errc::limit_exceeded, 0,
                                 "more than " + std::to_string(cap) + " pages of " + describe(first) +
                                     ": over what the limits allow (raise --max-memory) or the file can hold");
            auto next = next_ifd_offset();
            if (!next) return next.take_error();
            if (auto it = seen.find(*next); it != seen.end())
                return src.error(Errc::corrupt, *next,
                                 "IFD loop: page " + std::to_string(dir + 1) + " links back to the IFD of page " +
                                     std::to_string(it->second));
            ++dir;
            seen.emplace(*next, dir + 1);
            if (!TIFFReadDirectory(tif))
                return libtiff_error("page " + std::to_string(dir + 1) + ": cannot read its IFD");
            Page p;
            VOLIO_TRY(read_page_layout(dir, p, false));
            std::uint32_t subfile = 0;
            if (TIFFGetField(tif, TIFFTAG_SUBFILETYPE, &subfile) && (subfile & FILETYPE_REDUCEDIMAGE)) {
                note("reduced-page", std::nullopt,
                     "page " + std::to_string(dir + 1) + " is a reduced-resolution copy and is skipped");
                continue;
            }
            if (!same_samples(first, p))
                return src.error(Errc::unsupported, 0,
                                 "page " + std::to_string(dir + 1) + " is " + describe(p) + " but page 1 is " +
                                     describe(first) + ": all pages of a stack must agree");
            VOLIO_TRY(check_supported(p, dir + 1));
            compressed |= p.compression != COMPRESSION_NONE;
            pages_.push_back(p);
        }
        for (const auto& w : tiff_->messages().warnings) note("libtiff", std::nullopt, w);
        tiff_->messages().warnings.clear();

        // Pages onto channel groups, slices and frames.
        std::uint64_t n = pages_.size();
        groups_ = 1;
        std::uint64_t slices = n, frames = 1;
        Evidence evidence{available, compressed, 0};
        auto ij = parse_imagej(description);
        // ImageJ's files over 4 GiB: one IFD, the other images' data right after the first's.
        if (ij && n == 1 && ij->images_given && ij->images > 1) {
            if (auto at = contiguous_data(first)) {
                n = ij->images;
                slices = n;
                contiguous_ = true;
                data_offset_ = *at;
                // The run ends at the end of the file, or at the IFD when that follows it.
                const std::uint64_t end = first.offset > *at ? first.offset : src.size();
                evidence = {end - std::min(end, *at), false, *at};
            }
        }
        if (ij) {
            std::uint64_t c = ij->channels, z = ij->slices, f = ij->frames, czf = 0;
            if (!ij->slices_given && !ij->frames_given) z = n / std::max<std::uint64_t>(c, 1);
            bool fits = checked_mul(c, z, czf) && checked_mul(czf, f, czf) && czf == n;
            // RGB pages: ImageJ's "channels=3" then means the samples, not pages.
            if (!fits && c == first.spp && checked_mul(z, f, czf) && czf == n) {
                c = 1;
                fits = true;
            }
            if (fits) {
                groups_ = c;
                slices = z;
                frames = f;
            } else {
                note("imagej-shape", std::nullopt,
                     "the ImageJ description's channels x slices x frames (" + std::to_string(ij->channels) +
                         " x " + std::to_string(ij->slices) + " x " + std::to_string(ij->frames) +
                         ") does not match the " + std::to_string(n) + " pages; reading them as slices");
            }
            if (ij->spacing) s.spacing[2] = *ij->spacing;
            if (ij->finterval) s.frame_duration = *ij->finterval;
            if (!ij->unit.empty()) set_meta(s, "unit", ij->unit);
            s.metadata.emplace_back("imagej", ij->version);
        } else if (ome) {
            // SizeC counts the samples of RGB pages: the channel pages are what is left.
            std::uint64_t groups = ome->size_c, zt = 0, all = 0;
            if (first.spp > 1 && groups % first.spp == 0) groups /= first.spp;
            const bool fits = !ome->multi_file && ome->size_x == first.width && ome->size_y == first.height &&
                              checked_mul(ome->size_z, ome->size_t, zt) && checked_mul(zt, groups, all) && all == n;
            if (fits) {
                groups_ = groups;
                slices = ome->size_z;
                frames = ome->size_t;
                ome->size_c = groups;  // the page index counts channel pages
                ome_ = ome;
                if (ome->um_x) s.spacing[0] = *ome->um_x;
                if (ome->um_y) s.spacing[1] = *ome->um_y;
                if (ome->um_z) s.spacing[2] = *ome->um_z;
                if (ome->um_x || ome->um_y || ome->um_z) set_meta(s, "unit", "micron");
                if (ome->seconds_per_t) s.frame_duration = *ome->seconds_per_t;
                s.metadata.emplace_back("ome.dimension_order", ome->order);
            } else {
                note("ome-shape", std::nullopt,
                     ome->multi_file
                         ? "the OME-XML spreads the image over several files; reading this file's " +
                               std::to_string(n) + " pages as slices"
                         : "the OME-XML's SizeX x SizeY x SizeZ x SizeC x SizeT (" + std::to_string(ome->size_x) +
                               " x " + std::to_string(ome->size_y) + " x " + std::to_string(ome->size_z) + " x " +
                               std::to_string(ome->size_c) + " x " + std::to_string(ome->size_t) +
                               ") does not match the " + std::to_string(n) + " pages; reading them as slices");
            }
        } else if (!description.empty()) {
            s.metadata.emplace_back("description", description);
        }
        if (!software.empty()) s.metadata.emplace_back("software", software);

        s.dims[2] = slices;
        s.frames = frames;
        if (groups_ > 1) {
            std::uint64_t all = 0;
            if (!checked_mul(groups_, page_channels, all) || all > limits.max_channels)
                return src.error(Errc::limit_exceeded, 0,
                                 std::string(ome_ ? "the OME-XML" : "the ImageJ description") + " declares " + std::to_string(groups_) +
                                     " channel pages per slice, over the limit of " +
                                     std::to_string(limits.max_channels) + " channels");
            std::vector<Channel> keep = s.channels;
            s.set_channels(static_cast<std::uint32_t>(groups_ * page_channels));
            s.reset_ranges();
            bit_depth_range(first, s);
            if (!keep.front().name.empty())
                for (std::uint64_t i = 0; i < s.channels.size(); ++i) s.channels[i].name = keep[i % page_channels].name;
        }
        s.compression = codec_name(first.compression);
        if (first.photometric == PHOTOMETRIC_MINISWHITE)
            note("miniswhite", std::nullopt, "photometric MinIsWhite: stored values are kept (0 is white)");
        VOLIO_TRY(check_spec(s, limits, evidence, src.name()));
        spec_ = s;
        return s;
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        return read_slices(frame, 0, spec_.dims[2], out);
    }

    bool random_access_slices(std::uint64_t) const override { return true; }  // a page per slice

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                       std::span<std::byte> out) override {
        const std::uint64_t slice = spec_.bytes_per_slice();
        if (frame >= spec_.frames || z0 > z1 || z1 > spec_.dims[2] || out.size() != (z1 - z0) * slice)
            return src_->error(Errc::internal, 0, "TIFF: bad frame or slice range");
        for (std::uint64_t z = z0; z < z1; ++z)
            for (std::uint64_t g = 0; g < groups_; ++g) {
                const std::uint64_t index =
                    ome_ ? ome_page(*ome_, g, z, frame) : g + groups_ * (z + spec_.dims[2] * frame);
                VOLIO_TRY(read_page(index, out.data() + (z - z0) * slice, static_cast<std::size_t>(g)));
            }
        return Status::success();
    }

private:
    // --- layout and checks ---------------------------------------------------

    Status read_page_layout(tdir_t dir, Page& p, bool first = true) {
        TIFF* tif = tiff_->get();
        p.dir = dir;
        p.offset = TIFFCurrentDirOffset(tif);
        const std::string page = "page " + std::to_string(dir + 1);
        if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &p.width) || !TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &p.height))
            return src_->error(Errc::corrupt, 0, page + " has no ImageWidth or ImageLength");
        TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &p.spp);
        TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &p.bits);
        TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &p.sample_format);
        TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &p.planar);
        TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &p.compression);
        if (!TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &p.photometric)) {
            p.photometric = p.spp >= 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK;
            if (first) note("no-photometric", std::nullopt, page + " has no PhotometricInterpretation; assumed " +
                                                                 (p.spp >= 3 ? "RGB" : "MinIsBlack"));
        }
        // JPEG-compressed YCbCr: libtiff's codec converts to RGB (also after each directory change).
        if (p.compression == COMPRESSION_JPEG && p.photometric == PHOTOMETRIC_YCBCR) {
            TIFFSetField(tif, TIFFTAG_JPEGCOLORMODE, JPEGCOLORMODE_RGB);
            p.photometric = PHOTOMETRIC_RGB;
        }
        p.tiled = TIFFIsTiled(tif) != 0;
        if (p.tiled) {
            TIFFGetField(tif, TIFFTAG_TILEWIDTH, &p.tile_w);
            TIFFGetField(tif, TIFFTAG_TILELENGTH, &p.tile_h);
        } else {
            TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &p.rows_per_strip);
            if (p.rows_per_strip == 0 || p.rows_per_strip > p.height) p.rows_per_strip = p.height;
        }
        return Status::success();
    }

    Status check_supported(const Page& p, std::uint64_t number) {
        const std::string page = "page " + std::to_string(number);
        auto no = [&](std::string why) { return src_->error(Errc::unsupported, 0, page + ": " + why); };
        if (p.width == 0 || p.height == 0) return src_->error(Errc::corrupt, 0, page + " has a side of 0");
        if (p.spp == 0) return src_->error(Errc::corrupt, 0, page + " has 0 samples per pixel");
        if (!TIFFIsCODECConfigured(p.compression))
            return no(codec_name(p.compression) + " compression is not decodable by this libtiff");
        if (p.photometric == PHOTOMETRIC_YCBCR)
            return no("YCbCr without JPEG compression is not read (convert it with tiffcp or an image editor)");
        if (p.photometric == PHOTOMETRIC_LOGL || p.photometric == PHOTOMETRIC_LOGLUV)
            return no("LogL/LogLuv images are not read");
        if (p.photometric == PHOTOMETRIC_PALETTE && (p.spp != 1 || p.bits > 16 || (p.bits > 8 && p.bits < 16) ||
                                                     p.sample_format == SAMPLEFORMAT_IEEEFP))
            return no("palette images must have one sample of 1 to 8 or 16 bits per pixel");
        if (p.tiled) {
            if (p.tile_w == 0 || p.tile_h == 0) return src_->error(Errc::corrupt, 0, page + " has a tile side of 0");
            // A tile may overhang the page, but not absurdly: it is decoded whole.
            const std::uint64_t tile = TIFFTileSize64(tiff_->get());
            std::uint64_t page_bytes = 0;
            checked_mul(std::uint64_t{p.width} * p.height, std::uint64_t{p.spp} * sample_bytes(p), page_bytes);
            if (tile == 0 || tile > std::max(4 * page_bytes, kMinScratchCap))
                return src_->error(Errc::corrupt, 0,
                                   page + " has tiles of " + std::to_string(p.tile_w) + "x" + std::to_string(p.tile_h) +
                                       " for a page of " + std::to_string(p.width) + "x" + std::to_string(p.height) +
                                       " (absurd tile size)");
        }
        return Status::success();
    }

    Status set_type(const Page& p, Spec& s) {
        auto no = [&](std::string why) { return src_->error(Errc::unsupported, 0, "page 1: " + why); };
        const bool sign = p.sample_format == SAMPLEFORMAT_INT;
        if (p.sample_format == SAMPLEFORMAT_COMPLEXINT || p.sample_format == SAMPLEFORMAT_COMPLEXIEEEFP)
            return no("complex samples are not read");
        if (p.sample_format == SAMPLEFORMAT_VOID) note("void-samples", std::nullopt, "SampleFormat void: read as unsigned");
        if (p.sample_format == SAMPLEFORMAT_IEEEFP) {
            if (p.bits == 16 || p.bits == 32) s.type = SampleType::f32;  // halves widened
            else if (p.bits == 64) s.type = SampleType::f64;
            else return no(std::to_string(p.bits) + "-bit floating-point samples are not read (16, 32 and 64 are)");
        } else if (needs_unpacking(p)) {
            if (sign) return no("signed " + std::to_string(p.bits) + "-bit samples are not read (unsigned ones are)");
            s.type = p.bits < 8 ? SampleType::u8 : SampleType::u16;
        } else if (p.bits == 8) {
            s.type = sign ? SampleType::i8 : SampleType::u8;
        } else if (p.bits == 16) {
            s.type = sign ? SampleType::i16 : SampleType::u16;
        } else if (p.bits == 32) {
            s.type = sign ? SampleType::i32 : SampleType::u32;
        } else {
            return no(std::to_string(p.bits) + "-bit integer samples are not read (1 to 16 and 32 are)");
        }
        if (p.photometric == PHOTOMETRIC_PALETTE && expand_palette_) s.type = SampleType::u8;
        return Status::success();
    }

    // Integers of fewer bits than their type: the bit depth is the value range
    // (a 12-bit camera's 0..4095, a mask's 0..1), what the data can hold.
    void bit_depth_range(const Page& p, Spec& s) const {
        if (!needs_unpacking(p) || half_floats(p) || (p.photometric == PHOTOMETRIC_PALETTE && expand_palette_)) return;
        for (auto& c : s.channels) c.range = Range{0, static_cast<double>((1u << p.bits) - 1)};
    }

    std::uint16_t output_channels(const Page& p) const {
        return p.photometric == PHOTOMETRIC_PALETTE && expand_palette_ ? 3 : p.spp;
    }

    void read_spacing(Spec& s) {
        TIFF* tif = tiff_->get();
        float xr = 0, yr = 0;
        std::uint16_t unit = RESUNIT_NONE;
        const bool has_x = TIFFGetField(tif, TIFFTAG_XRESOLUTION, &xr) && std::isfinite(xr) && xr > 0;
        const bool has_y = TIFFGetField(tif, TIFFTAG_YRESOLUTION, &yr) && std::isfinite(yr) && yr > 0;
        if (has_x) s.spacing[0] = 1.0 / static_cast<double>(xr);
        if (has_y) s.spacing[1] = 1.0 / static_cast<double>(yr);
        if ((has_x || has_y) && TIFFGetFieldDefaulted(tif, TIFFTAG_RESOLUTIONUNIT, &unit)) {
            if (unit == RESUNIT_INCH) set_meta(s, "unit", "inch");
            else if (unit == RESUNIT_CENTIMETER) set_meta(s, "unit", "cm");
        }
        // Channel names where the photometric interpretation gives them.
        std::uint16_t photometric = 0;
        TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric);
        const char* names = nullptr;
        if (photometric == PHOTOMETRIC_RGB || photometric == PHOTOMETRIC_YCBCR ||
            (photometric == PHOTOMETRIC_PALETTE && expand_palette_))
            names = "RGBA";
        else if (photometric == PHOTOMETRIC_SEPARATED)
            names = "CMYK";
        if (names)
            for (std::size_t c = 0; c < s.channels.size() && c < 4; ++c) s.channels[c].name = std::string(1, names[c]);
    }

    static void set_meta(Spec& s, const std::string& key, const std::string& value) {
        for (auto& kv : s.metadata)
            if (kv.first == key) {
                kv.second = value;
                return;
            }
        s.metadata.emplace_back(key, value);
    }

    // The colour map as 8-bit RGB per index; kept as a lookup-table transfer
    // function, or used to expand the indices.
    Status read_palette(const Page& p, Spec& s) {
        std::uint16_t *r = nullptr, *g = nullptr, *b = nullptr;
        if (!TIFFGetField(tiff_->get(), TIFFTAG_COLORMAP, &r, &g, &b) || !r || !g || !b)
            return src_->error(Errc::corrupt, 0, "page 1 is a palette image without a ColorMap");
        const std::size_t n = std::size_t{1} << p.bits;
        // Some writers store 8-bit values in the 16-bit map: then there is nothing to shift.
        bool eight = true;
        for (std::size_t i = 0; i < n && eight; ++i) eight = r[i] < 256 && g[i] < 256 && b[i] < 256;
        if (eight) note("palette-8bit", std::nullopt, "ColorMap holds 8-bit values; read as such");
        palette_.resize(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            const unsigned shift = eight ? 0 : 8;
            palette_[3 * i] = static_cast<std::uint8_t>(r[i] >> shift);
            palette_[3 * i + 1] = static_cast<std::uint8_t>(g[i] >> shift);
            palette_[3 * i + 2] = static_cast<std::uint8_t>(b[i] >> shift);
        }
        palette_bits_ = p.bits;
        if (!expand_palette_) {
            TransferFunction tf;
            tf.name = "palette";
            tf.table.resize(4 * n);
            for (std::size_t i = 0; i < n; ++i) {
                std::copy_n(&palette_[3 * i], 3, &tf.table[4 * i]);
                tf.table[4 * i + 3] = 255;
            }
            s.transfer_functions.push_back(std::move(tf));
        }
        return Status::success();
    }

    // The offset of the first page's data when it is uncompressed, contiguous
    // strips, one plane, stored as one run of bytes (ImageJ's layout); else nullopt.
    std::optional<std::uint64_t> contiguous_data(const Page& p) {
        TIFF* tif = tiff_->get();
        if (p.compression != COMPRESSION_NONE || p.tiled || (p.planar == PLANARCONFIG_SEPARATE && p.spp > 1))
            return std::nullopt;
        const std::uint32_t strips = TIFFNumberOfStrips(tif);
        if (strips == 0 || strips > (1u << 20)) return std::nullopt;
        int err = 0;
        const std::uint64_t start = TIFFGetStrileOffsetWithErr(tif, 0, &err);
        std::uint64_t at = start;
        for (std::uint32_t i = 0; i < strips && !err; ++i) {
            if (TIFFGetStrileOffsetWithErr(tif, i, &err) != at) return std::nullopt;
            if (!checked_add(at, TIFFGetStrileByteCountWithErr(tif, i, &err), at)) return std::nullopt;
        }
        const std::uint64_t page = std::uint64_t{p.width} * p.height * p.spp * sample_bytes(p);
        if (err || needs_unpacking(p) || at - start != page) return std::nullopt;
        return start;
    }

    // Where the current IFD says the next one is (libtiff does not tell): after
    // its entry count and entries.
    Result<std::uint64_t> next_ifd_offset() {
        TIFF* tif = tiff_->get();
        const bool big = TIFFIsBigTIFF(tif), be = TIFFIsBigEndian(tif);
        const std::uint64_t at = TIFFCurrentDirOffset(tif);
        auto load = [&](std::uint64_t off, unsigned n) -> Result<std::uint64_t> {
            std::byte b[8];
            auto got = tiff_->read_at(off, {b, n});
            if (!got) return got.take_error();
            if (*got != n)
                return src_->error(Errc::corrupt, off + *got,
                                   "file ends inside the IFD (needs " + std::to_string(n) + " bytes at offset " +
                                       std::to_string(off) + ", has " + std::to_string(*got) + ")");
            std::uint64_t v = 0;
            for (unsigned i = 0; i < n; ++i) v |= std::to_integer<std::uint64_t>(b[be ? n - 1 - i : i]) << (8 * i);
            return v;
        };
        auto count = load(at, big ? 8 : 2);
        if (!count) return count.take_error();
        std::uint64_t link = 0;
        if (*count > (std::uint64_t{1} << 32) ||
            !checked_add(at + (big ? 8 : 2), *count * (big ? 20 : 12), link))
            return src_->error(Errc::corrupt, at, "IFD with " + std::to_string(*count) + " entries");
        return load(link, big ? 8 : 4);
    }

    Error libtiff_error(const std::string& what) {
        if (tiff_->io_error()) return *tiff_->io_error();
        return src_->error(Errc::corrupt, 0, what + " (libtiff: " + tiff_->messages().last_error("no reason given") + ")");
    }

    // --- decoding ------------------------------------------------------------

    // Makes page `index` the current directory and checks it is still what open() saw.
    Status go_to(const Page& p, std::uint64_t index) {
        TIFF* tif = tiff_->get();
        // The next page: one step along the chain; any other: straight to its IFD
        // (TIFFSetDirectory would walk the chain from the start each time).
        // Offsets, not directory numbers, say where libtiff is: its numbering
        // after TIFFSetSubDirectory is not the chain's.
        const std::uint64_t cur = TIFFCurrentDirOffset(tif);
        if (cur != p.offset) {
            const bool ok = index > 0 && pages_[index - 1].offset == cur && pages_[index - 1].dir + 1 == p.dir
                                ? TIFFReadDirectory(tif) != 0
                                : TIFFSetSubDirectory(tif, p.offset) != 0;
            if (!ok || TIFFCurrentDirOffset(tif) != p.offset)
                return libtiff_error("page " + std::to_string(p.dir + 1) + ": cannot read its IFD");
        }
        Page now;
        VOLIO_TRY(read_page_layout(p.dir, now, false));
        if (!same_samples(now, p) || now.tiled != p.tiled || now.planar != p.planar)
            return src_->error(Errc::corrupt, 0, "page " + std::to_string(index + 1) + " changed since the file was opened");
        return Status::success();
    }

    // Decodes page `index` into a slice at `dst` whose voxels hold all channels;
    // this page's samples go to channel group `group`.
    Status read_page(std::uint64_t index, std::byte* dst, std::size_t group) {
        Status st = read_page_samples(index, dst, group);
        // What libtiff warned about while decoding (a damaged JPEG stream ...).
        auto& warnings = tiff_->messages().warnings;
        for (const auto& w : warnings)
            if (read_notes_++ < kMaxReadNotes) note("libtiff", std::nullopt, "page " + std::to_string(index + 1) + ": " + w);
        warnings.clear();
        return st;
    }

    Status read_page_samples(std::uint64_t index, std::byte* dst, std::size_t group) {
        const Page& p = pages_[contiguous_ ? 0 : index];
        VOLIO_TRY(go_to(p, contiguous_ ? 0 : index));
        const std::size_t bps = sample_bytes(p);
        const std::size_t out_bpv = spec_.bytes_per_voxel();
        const bool palette = p.photometric == PHOTOMETRIC_PALETTE && expand_palette_;
        if (palette) {
            // Indices first (one sample per pixel), then the colours.
            const std::size_t px = std::size_t{p.width} * p.height;
            scratch_page_.resize(px * bps);
            VOLIO_TRY(decode(p, index, scratch_page_.data(), bps, 0));
            const std::size_t n = std::size_t{1} << palette_bits_;
            for (std::size_t i = 0; i < px; ++i) {
                std::size_t k = bps == 1 ? std::to_integer<std::size_t>(scratch_page_[i])
                                         : *reinterpret_cast<const std::uint16_t*>(&scratch_page_[2 * i]);
                k = std::min(k, n - 1);
                std::memcpy(dst + i * out_bpv + group * 3, &palette_[3 * k], 3);
            }
            return Status::success();
        }
        return decode(p, index, dst, out_bpv, group * p.spp * bps);
    }

    // The page's samples into dst: voxel i at dst + i * stride + offset, samples
    // of one pixel contiguous there.
    Status decode(const Page& p, std::uint64_t index, std::byte* dst, std::size_t stride, std::size_t offset) {
        TIFF* tif = tiff_->get();
        const std::size_t bps = sample_bytes(p);
        const bool separate = p.planar == PLANARCONFIG_SEPARATE && p.spp > 1;
        const std::size_t planes = separate ? p.spp : 1;
        const std::size_t unit = separate ? bps : bps * p.spp;  // bytes per pixel in one plane
        const std::size_t row = unit * p.width;
        const std::string page = "page " + std::to_string(index + 1);
        const bool pk = needs_unpacking(p);
        // Direct: the page's rows are the output rows.
        const bool direct = !pk && !separate && stride == unit && offset == 0;

        auto place = [&](const std::byte* src, std::size_t n_px, std::size_t x0, std::size_t y, std::size_t plane) {
            std::byte* d = dst + (y * p.width + x0) * stride + offset + plane * bps;
            if (stride == unit) {
                std::memcpy(d, src, n_px * unit);
                return;
            }
            for (std::size_t i = 0; i < n_px; ++i) std::memcpy(d + i * stride, src + i * unit, unit);
        };
        // One stored row of n_px pixels to its place; packed samples unpacked first.
        auto emit = [&](const std::byte* src, std::size_t n_px, std::size_t x0, std::size_t y, std::size_t plane) {
            if (!pk) return place(src, n_px, x0, y, plane);
            const std::size_t n = n_px * (separate ? 1 : p.spp);
            unpacked_row_.resize(n * bps);
            if (half_floats(p)) packed::halves_to_floats(src, n, unpacked_row_.data());
            else packed::unpack_bits(src, n, p.bits, unpacked_row_.data());
            place(unpacked_row_.data(), n_px, x0, y, plane);
        };

        if (contiguous_) {
            // Page `index` of ImageJ's single run of data, in the file's byte order.
            const std::uint64_t page_bytes = std::uint64_t{row} * p.height;
            std::uint64_t at = 0;
            if (!checked_mul(index, page_bytes, at) || !checked_add(at, data_offset_, at))
                return src_->error(Errc::corrupt, data_offset_, page + " lies beyond any file");
            std::byte* into = dst;
            if (!direct) {
                scratch_.resize(page_bytes);
                into = scratch_.data();
            }
            VOLIO_TRY(src_->read_exact(at, {into, static_cast<std::size_t>(page_bytes)}, "ImageJ image data"));
            if (TIFFIsByteSwapped(tif) && bps > 1) endian::swap_samples({into, static_cast<std::size_t>(page_bytes)}, bps);
            if (!direct)
                for (std::uint32_t y = 0; y < p.height; ++y) place(into + std::size_t{y} * row, p.width, 0, y, 0);
            return Status::success();
        }

        if (!p.tiled) {
            const std::uint32_t per_plane = TIFFNumberOfStrips(tif) / static_cast<std::uint32_t>(planes);
            const std::uint64_t rps = p.rows_per_strip;
            // Bytes of a stored row (packed rows end on a byte boundary).
            const std::uint64_t srow = pk ? TIFFScanlineSize64(tif) : row;
            if (std::uint64_t{per_plane} * rps < p.height)
                return src_->error(Errc::corrupt, 0, page + " has too few strips for its height");
            for (std::size_t plane = 0; plane < planes; ++plane)
                for (std::uint32_t s = 0; s < per_plane; ++s) {
                    const std::uint64_t y0 = s * rps;
                    if (y0 >= p.height) break;
                    const std::uint64_t rows = std::min<std::uint64_t>(rps, p.height - y0);
                    const std::uint64_t want = rows * srow;
                    const std::uint32_t strip = static_cast<std::uint32_t>(plane * per_plane + s);
                    std::byte* into = dst + y0 * row;
                    if (!direct) {
                        scratch_.resize(want);
                        into = scratch_.data();
                    }
                    // A damaged stream may "succeed" without writing every row (libjpeg
                    // does): start from zeros so that the result is defined.
                    if (p.compression != COMPRESSION_NONE) std::memset(into, 0, want);
                    tmsize_t got = TIFFReadEncodedStrip(tif, strip, into, static_cast<tmsize_t>(want));
                    if (got != static_cast<tmsize_t>(want))
                        return libtiff_error(page + ", strip " + std::to_string(strip) + ": " +
                                             (got < 0 ? "cannot be decoded" : "decodes to " + std::to_string(got) +
                                                                                  " of " + std::to_string(want) + " bytes"));
                    if (!direct)
                        for (std::uint64_t r = 0; r < rows; ++r) emit(into + r * srow, p.width, 0, y0 + r, plane);
                }
            return Status::success();
        }

        const std::uint64_t tile_bytes = TIFFTileSize64(tif);
        const std::uint64_t tile_row = pk ? TIFFTileRowSize64(tif) : std::uint64_t{p.tile_w} * unit;
        if (tile_bytes < tile_row * p.tile_h)
            return src_->error(Errc::corrupt, 0, page + ": tile size does not match its layout");
        scratch_.resize(tile_bytes);
        for (std::size_t plane = 0; plane < planes; ++plane)
            for (std::uint32_t ty = 0; ty < p.height; ty += p.tile_h)
                for (std::uint32_t tx = 0; tx < p.width; tx += p.tile_w) {
                    const std::uint32_t tile = TIFFComputeTile(tif, tx, ty, 0, static_cast<std::uint16_t>(plane));
                    if (p.compression != COMPRESSION_NONE) std::memset(scratch_.data(), 0, tile_bytes);
                    tmsize_t got = TIFFReadEncodedTile(tif, tile, scratch_.data(), static_cast<tmsize_t>(tile_bytes));
                    if (got != static_cast<tmsize_t>(tile_bytes))
                        return libtiff_error(page + ", tile " + std::to_string(tile) + ": " +
                                             (got < 0 ? "cannot be decoded" : "decodes short"));
                    const std::size_t w = std::min<std::uint32_t>(p.tile_w, p.width - tx);
                    const std::size_t h = std::min<std::uint32_t>(p.tile_h, p.height - ty);
                    for (std::size_t r = 0; r < h; ++r) emit(scratch_.data() + r * tile_row, w, tx, ty + r, plane);
                }
        return Status::success();
    }

    const Source* src_ = nullptr;
    std::unique_ptr<SourceTiff> tiff_;
    std::vector<Page> pages_;
    std::uint64_t groups_ = 1;  // ImageJ or OME channel pages per slice
    std::optional<OmePixels> ome_;  // set: pages in OME's DimensionOrder (else ImageJ's CZT)
    static constexpr unsigned kMaxReadNotes = 16;
    unsigned read_notes_ = 0;
    bool contiguous_ = false;   // ImageJ's one-IFD layout: page k at data_offset_ + k * page bytes
    std::uint64_t data_offset_ = 0;
    bool expand_palette_ = false;
    std::vector<std::uint8_t> palette_;  // 3 bytes per index
    unsigned palette_bits_ = 8;
    std::vector<std::byte> scratch_, scratch_page_, unpacked_row_;
};

}  // namespace

std::unique_ptr<Reader> make_file_reader() { return std::make_unique<TiffReader>(); }

}  // namespace volio::tiff
