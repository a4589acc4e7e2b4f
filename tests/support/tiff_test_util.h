// TIFF test files: made with libtiff itself (valid files of every layout), or
// byte by byte (forged IFDs that libtiff would never write).
#pragma once

#include <tiffio.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace volio::test::tiff {

// One page as libtiff should write it; `samples` are the page's bytes in host
// order, pixels interleaved (planar separate: plane after plane).
struct PageSpec {
    std::uint32_t width = 0, height = 0;
    std::uint16_t spp = 1, bits = 8, sample_format = SAMPLEFORMAT_UINT;
    std::uint16_t photometric = PHOTOMETRIC_MINISBLACK, planar = PLANARCONFIG_CONTIG;
    std::uint16_t compression = COMPRESSION_NONE, predictor = 0;
    std::uint32_t tile = 0;            // tile side (multiple of 16); 0 = strips
    std::uint32_t rows_per_strip = 0;  // 0 = libtiff's default
    std::string description;           // ImageDescription (empty: none)
    float xres = 0, yres = 0;          // 0: no resolution tags
    std::uint16_t res_unit = RESUNIT_NONE;
    std::vector<std::uint16_t> colormap;  // 3 * 2^bits entries (r..., g..., b...)
    int jpeg_quality = 0;
    std::vector<std::byte> samples;
};

// Writes the pages into `path` ("w" plus mode letters: "b" big-endian, "8" BigTIFF).
// Returns an empty string, or what went wrong.
inline std::string write_tiff(const std::filesystem::path& path, const std::vector<PageSpec>& pages,
                              const std::string& mode_letters = "") {
    const std::string mode = "w" + mode_letters;
    TIFF* tif = TIFFOpen(path.c_str(), mode.c_str());
    if (!tif) return "TIFFOpen failed";
    for (const PageSpec& p : pages) {
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, p.width);
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, p.height);
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, p.spp);
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, p.bits);
        TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, p.sample_format);
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, p.photometric);
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, p.planar);
        TIFFSetField(tif, TIFFTAG_COMPRESSION, p.compression);
        if (p.spp == 4 && p.photometric == PHOTOMETRIC_RGB) {
            std::uint16_t extra = EXTRASAMPLE_UNASSALPHA;
            TIFFSetField(tif, TIFFTAG_EXTRASAMPLES, 1, &extra);
        }
        if (p.predictor) TIFFSetField(tif, TIFFTAG_PREDICTOR, p.predictor);
        if (p.jpeg_quality) TIFFSetField(tif, TIFFTAG_JPEGQUALITY, p.jpeg_quality);
        if (p.compression == COMPRESSION_JPEG && p.photometric == PHOTOMETRIC_YCBCR)
            TIFFSetField(tif, TIFFTAG_JPEGCOLORMODE, JPEGCOLORMODE_RGB);  // we hand it RGB
        if (!p.description.empty()) TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, p.description.c_str());
        if (p.xres > 0) {
            TIFFSetField(tif, TIFFTAG_XRESOLUTION, p.xres);
            TIFFSetField(tif, TIFFTAG_YRESOLUTION, p.yres);
            TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, p.res_unit);
        }
        if (!p.colormap.empty()) {
            const std::size_t n = p.colormap.size() / 3;
            TIFFSetField(tif, TIFFTAG_COLORMAP, p.colormap.data(), p.colormap.data() + n, p.colormap.data() + 2 * n);
        }
        const std::size_t bps = p.bits / 8;
        const bool separate = p.planar == PLANARCONFIG_SEPARATE;
        const std::size_t planes = separate ? p.spp : 1;
        const std::size_t unit = separate ? bps : bps * p.spp;
        const std::size_t plane_bytes = unit * p.width * p.height;
        if (p.tile) {
            TIFFSetField(tif, TIFFTAG_TILEWIDTH, p.tile);
            TIFFSetField(tif, TIFFTAG_TILELENGTH, p.tile);
            std::vector<std::byte> t(static_cast<std::size_t>(TIFFTileSize(tif)));
            for (std::size_t plane = 0; plane < planes; ++plane)
                for (std::uint32_t ty = 0; ty < p.height; ty += p.tile)
                    for (std::uint32_t tx = 0; tx < p.width; tx += p.tile) {
                        std::fill(t.begin(), t.end(), std::byte{0});
                        for (std::uint32_t y = ty; y < std::min(p.height, ty + p.tile); ++y)
                            for (std::uint32_t x = tx; x < std::min(p.width, tx + p.tile); ++x)
                                std::memcpy(&t[((y - ty) * p.tile + (x - tx)) * unit],
                                            &p.samples[plane * plane_bytes + (std::size_t{y} * p.width + x) * unit], unit);
                        if (TIFFWriteTile(tif, t.data(), tx, ty, 0, static_cast<std::uint16_t>(plane)) < 0)
                            return "TIFFWriteTile failed";
                    }
        } else {
            const std::uint32_t rps = p.rows_per_strip ? p.rows_per_strip : TIFFDefaultStripSize(tif, 0);
            TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, rps);
            const std::size_t row = unit * p.width;
            std::vector<std::byte> copy;  // libtiff's predictor and swab change the buffer
            std::uint32_t strip = 0;
            for (std::size_t plane = 0; plane < planes; ++plane)
                for (std::uint32_t y = 0; y < p.height; y += rps) {
                    const std::uint32_t rows = std::min(rps, p.height - y);
                    const std::byte* from = &p.samples[plane * plane_bytes + std::size_t{y} * row];
                    copy.assign(from, from + rows * row);
                    if (TIFFWriteEncodedStrip(tif, strip++, copy.data(), static_cast<tmsize_t>(copy.size())) < 0)
                        return "TIFFWriteEncodedStrip failed";
                }
        }
        if (!TIFFWriteDirectory(tif)) return "TIFFWriteDirectory failed";
    }
    TIFFClose(tif);
    return {};
}

// A classic little-endian TIFF assembled by hand: IFDs of (tag, type, count,
// value-or-offset) entries, placed where the caller says.
class RawTiff {
public:
    std::vector<std::byte> bytes;

    RawTiff() { put32(0, 0); bytes[0] = std::byte{'I'}; bytes[1] = std::byte{'I'}; put16(2, 42); }
    void put16(std::size_t at, std::uint16_t v) {
        grow(at + 2);
        bytes[at] = std::byte(v & 0xff);
        bytes[at + 1] = std::byte(v >> 8);
    }
    void put32(std::size_t at, std::uint32_t v) {
        grow(at + 4);
        for (int i = 0; i < 4; ++i) bytes[at + i] = std::byte((v >> (8 * i)) & 0xff);
    }
    void first_ifd(std::uint32_t at) { put32(4, at); }
    struct Entry {
        std::uint16_t tag, type;
        std::uint32_t count, value;
    };
    // Writes an IFD at `at` (entries must be sorted by tag); returns the end.
    std::size_t ifd(std::size_t at, const std::vector<Entry>& entries, std::uint32_t next) {
        put16(at, static_cast<std::uint16_t>(entries.size()));
        std::size_t p = at + 2;
        for (const Entry& e : entries) {
            put16(p, e.tag);
            put16(p + 2, e.type);
            put32(p + 4, e.count);
            if (e.type == TIFF_SHORT && e.count == 1) {
                put32(p + 8, 0);
                put16(p + 8, static_cast<std::uint16_t>(e.value));
            } else {
                put32(p + 8, e.value);
            }
            p += 12;
        }
        put32(p, next);
        return p + 4;
    }
    void grow(std::size_t n) {
        if (bytes.size() < n) bytes.resize(n, std::byte{0});
    }
};

// The usual entries of a one-strip grayscale page.
inline std::vector<RawTiff::Entry> gray_page(std::uint32_t w, std::uint32_t h, std::uint16_t bits,
                                             std::uint32_t strip_offset, std::uint32_t strip_bytes,
                                             std::uint16_t compression = COMPRESSION_NONE) {
    return {{TIFFTAG_IMAGEWIDTH, TIFF_LONG, 1, w},
            {TIFFTAG_IMAGELENGTH, TIFF_LONG, 1, h},
            {TIFFTAG_BITSPERSAMPLE, TIFF_SHORT, 1, bits},
            {TIFFTAG_COMPRESSION, TIFF_SHORT, 1, compression},
            {TIFFTAG_PHOTOMETRIC, TIFF_SHORT, 1, PHOTOMETRIC_MINISBLACK},
            {TIFFTAG_STRIPOFFSETS, TIFF_LONG, 1, strip_offset},
            {TIFFTAG_SAMPLESPERPIXEL, TIFF_SHORT, 1, 1},
            {TIFFTAG_ROWSPERSTRIP, TIFF_LONG, 1, h},
            {TIFFTAG_STRIPBYTECOUNTS, TIFF_LONG, 1, strip_bytes}};
}

}  // namespace volio::test::tiff
