// TIFF pages whose samples are not whole bytes (1-, 4- and 12-bit integers)
// or are 16-bit half floats: written here with libtiff, packed by this test's
// own bit writer, and read back as uint8 / uint16 / float32 with the bit depth
// as the value range. Strips, planes, tiles, LZW, both byte orders, palettes.
#include <gtest/gtest.h>

#include <tiffio.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "codecs/packed_samples.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

using volio::SampleType;
using volio::test::TempDir;

struct Layout {
    std::uint32_t w = 1, h = 1, pages = 1;
    std::uint16_t bits = 8, spp = 1;
    std::uint16_t planar = PLANARCONFIG_CONTIG;
    std::uint16_t photometric = PHOTOMETRIC_MINISBLACK;
    std::uint16_t compression = COMPRESSION_NONE;
    std::uint32_t tile = 0;  // side of square tiles; 0: strips of 2 rows
    const char* mode = "w";  // "wb": big-endian file
};

// The value of sample c of pixel (x, y) on page z, within `bits` bits.
std::uint32_t value(std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t c, unsigned bits) {
    return (x * 7u + y * 3u + z * 5u + c * 11u + x * y) & ((1u << bits) - 1);
}

// Samples packed most significant bit first, each row from a byte boundary.
std::vector<std::uint8_t> pack_row(const std::vector<std::uint32_t>& samples, unsigned bits) {
    std::vector<std::uint8_t> out((samples.size() * bits + 7) / 8, 0);
    std::size_t bit = 0;
    for (std::uint32_t v : samples)
        for (int b = static_cast<int>(bits) - 1; b >= 0; --b, ++bit)
            if ((v >> b) & 1u) out[bit / 8] |= static_cast<std::uint8_t>(0x80u >> (bit % 8));
    return out;
}

void set_fields(TIFF* t, const Layout& l, std::uint32_t page) {
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, l.w);
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, l.h);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, l.bits);
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, l.spp);
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, l.planar);
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, l.photometric);
    TIFFSetField(t, TIFFTAG_COMPRESSION, l.compression);
    TIFFSetField(t, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
    TIFFSetField(t, TIFFTAG_PAGENUMBER, page, l.pages);
    if (l.tile) {
        TIFFSetField(t, TIFFTAG_TILEWIDTH, l.tile);
        TIFFSetField(t, TIFFTAG_TILELENGTH, l.tile);
    } else {
        TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, 2u);
    }
    if (l.photometric == PHOTOMETRIC_PALETTE) {
        const std::size_t n = std::size_t{1} << l.bits;
        std::vector<std::uint16_t> r(n), g(n), b(n);
        for (std::size_t i = 0; i < n; ++i) {
            r[i] = static_cast<std::uint16_t>(i * 4000);
            g[i] = static_cast<std::uint16_t>(65535 - i * 4000);
            b[i] = static_cast<std::uint16_t>(i * 1000);
        }
        TIFFSetField(t, TIFFTAG_COLORMAP, r.data(), g.data(), b.data());
    }
}

// Writes the integer pattern of `l` (value() per sample).
void write_ints(const std::string& path, const Layout& l) {
    TIFF* t = TIFFOpen(path.c_str(), l.mode);
    ASSERT_NE(t, nullptr);
    const bool separate = l.planar == PLANARCONFIG_SEPARATE;
    for (std::uint32_t z = 0; z < l.pages; ++z) {
        set_fields(t, l, z);
        for (std::uint16_t plane = 0; plane < (separate ? l.spp : 1); ++plane) {
            if (!l.tile) {
                for (std::uint32_t y = 0; y < l.h; ++y) {
                    std::vector<std::uint32_t> s;
                    for (std::uint32_t x = 0; x < l.w; ++x)
                        for (std::uint16_t c = 0; c < (separate ? 1 : l.spp); ++c)
                            s.push_back(value(x, y, z, separate ? plane : c, l.bits));
                    auto row = pack_row(s, l.bits);
                    ASSERT_EQ(TIFFWriteScanline(t, row.data(), y, plane), 1);
                }
                continue;
            }
            for (std::uint32_t ty = 0; ty < l.h; ty += l.tile)
                for (std::uint32_t tx = 0; tx < l.w; tx += l.tile) {
                    std::vector<std::uint8_t> tile;
                    for (std::uint32_t y = ty; y < ty + l.tile; ++y) {
                        std::vector<std::uint32_t> s;
                        for (std::uint32_t x = tx; x < tx + l.tile; ++x)
                            for (std::uint16_t c = 0; c < (separate ? 1 : l.spp); ++c)
                                s.push_back(x < l.w && y < l.h ? value(x, y, z, separate ? plane : c, l.bits) : 0);
                        auto row = pack_row(s, l.bits);
                        tile.insert(tile.end(), row.begin(), row.end());
                    }
                    ASSERT_GE(TIFFWriteTile(t, tile.data(), tx, ty, 0, plane), 0);
                }
        }
        ASSERT_EQ(TIFFWriteDirectory(t), 1);
    }
    TIFFClose(t);
}

void expect_ints(const std::string& path, const Layout& l, SampleType type) {
    auto v = volio::read(path);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    const auto& s = v->spec;
    ASSERT_EQ(s.type, type);
    ASSERT_EQ(s.dims, (std::array<std::uint64_t, 3>{l.w, l.h, l.pages}));
    ASSERT_EQ(s.channel_count(), l.spp);
    for (const auto& c : s.channels) {
        EXPECT_EQ(c.range.min, 0.0);
        EXPECT_EQ(c.range.max, static_cast<double>((1u << l.bits) - 1));
    }
    std::size_t wrong = 0;
    for (std::uint32_t z = 0; z < l.pages; ++z)
        for (std::uint32_t y = 0; y < l.h; ++y)
            for (std::uint32_t x = 0; x < l.w; ++x)
                for (std::uint16_t c = 0; c < l.spp; ++c) {
                    const std::size_t i = ((std::size_t{z} * l.h + y) * l.w + x) * l.spp + c;
                    const std::uint32_t got = type == SampleType::u8 ? v->samples<std::uint8_t>(0)[i]
                                                                     : v->samples<std::uint16_t>(0)[i];
                    if (got != value(x, y, z, c, l.bits) && wrong++ < 5)
                        ADD_FAILURE() << "x" << x << " y" << y << " z" << z << " c" << c << ": " << got;
                }
    EXPECT_EQ(wrong, 0u);
}

TEST(TiffPacked, OneBitMaskWithRowsThatEndMidByte) {
    TempDir tmp;
    Layout l{.w = 13, .h = 5, .pages = 2, .bits = 1};
    write_ints((tmp / "mask.tif").string(), l);
    expect_ints((tmp / "mask.tif").string(), l, SampleType::u8);
}

TEST(TiffPacked, FourBitsBigEndianAndLzw) {
    TempDir tmp;
    Layout l{.w = 9, .h = 4, .pages = 3, .bits = 4, .compression = COMPRESSION_LZW, .mode = "wb"};
    write_ints((tmp / "four.tif").string(), l);
    expect_ints((tmp / "four.tif").string(), l, SampleType::u8);
}

TEST(TiffPacked, TwelveBitsGreyRgbPlanesAndTiles) {
    TempDir tmp;
    const Layout cases[] = {
        {.w = 7, .h = 3, .pages = 2, .bits = 12},
        {.w = 7, .h = 3, .pages = 2, .bits = 12, .compression = COMPRESSION_LZW, .mode = "wb"},
        {.w = 5, .h = 2, .pages = 2, .bits = 12, .spp = 3, .photometric = PHOTOMETRIC_RGB},
        {.w = 5, .h = 3, .pages = 2, .bits = 12, .spp = 3, .planar = PLANARCONFIG_SEPARATE,
         .photometric = PHOTOMETRIC_RGB},
        {.w = 20, .h = 18, .pages = 2, .bits = 12, .tile = 16},
        {.w = 11, .h = 4, .pages = 1, .bits = 10, .mode = "wb"},
    };
    int n = 0;
    for (const Layout& l : cases) {
        const std::string name = std::to_string(n++) + ".tif";
        SCOPED_TRACE(name);
        const std::string f = (tmp / name).string();
        write_ints(f, l);
        expect_ints(f, l, SampleType::u16);
    }
}

TEST(TiffPacked, FourBitPaletteKeepsIndicesOrExpandsToColours) {
    TempDir tmp;
    Layout l{.w = 6, .h = 3, .pages = 2, .bits = 4, .photometric = PHOTOMETRIC_PALETTE};
    const std::string f = (tmp / "pal.tif").string();
    write_ints(f, l);
    auto v = volio::read(f);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    ASSERT_EQ(v->spec.type, SampleType::u8);
    for (std::uint32_t z = 0; z < l.pages; ++z)
        for (std::uint32_t y = 0; y < l.h; ++y)
            for (std::uint32_t x = 0; x < l.w; ++x)
                EXPECT_EQ(v->samples<std::uint8_t>(0)[(z * l.h + y) * l.w + x], value(x, y, z, 0, 4));
    volio::ReadOptions o;
    o.options = {{"expand-palette", "1"}};
    auto rgb = volio::read(f, o);
    ASSERT_TRUE(rgb.ok()) << rgb.error().to_string();
    ASSERT_EQ(rgb->spec.channel_count(), 3u);
    const auto px = rgb->samples<std::uint8_t>(0);
    for (std::uint32_t i = 0; i < l.w * l.h; ++i) {
        const std::uint32_t k = value(i % l.w, i / l.w, 0, 0, 4);
        EXPECT_EQ(px[3 * i + 0], (k * 4000) >> 8);
        EXPECT_EQ(px[3 * i + 1], (65535 - k * 4000) >> 8);
        EXPECT_EQ(px[3 * i + 2], (k * 1000) >> 8);
    }
}

TEST(TiffPacked, HalfFloatsWidenExactlyWithTheirSpecialValues) {
    // Bit patterns and the floats they are (IEEE 754 binary16).
    const std::uint16_t halves[] = {0x0000, 0x8000, 0x3c00, 0xc100, 0x7bff, 0x7c00,
                                    0xfc00, 0x0001, 0x0200, 0x0400, 0x3555, 0x7e00};
    const float floats[] = {0.0f, -0.0f, 1.0f, -2.5f, 65504.0f, std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(), std::ldexp(1.0f, -24), std::ldexp(1.0f, -15),
                            std::ldexp(1.0f, -14), 0.333251953125f, std::numeric_limits<float>::quiet_NaN()};
    for (std::size_t i = 0; i < std::size(halves); ++i) {
        const float f = volio::packed::half_to_float(halves[i]);
        if (std::isnan(floats[i])) {
            EXPECT_TRUE(std::isnan(f));
        } else {
            EXPECT_EQ(std::bit_cast<std::uint32_t>(f), std::bit_cast<std::uint32_t>(floats[i])) << i;
        }
    }
    // Every finite half: widening then rounding back to half (via double) is the identity.
    for (std::uint32_t h = 0; h < 0x10000; ++h) {
        if ((h & 0x7c00) == 0x7c00) continue;
        const double d = volio::packed::half_to_float(static_cast<std::uint16_t>(h));
        const int e = d == 0 ? 0 : std::ilogb(d);
        const double ulp = std::ldexp(1.0, std::max(e, -14) - 10);
        ASSERT_EQ(std::fmod(d, ulp), 0.0) << h;
        ASSERT_LE(std::fabs(d), 65504.0) << h;
    }
    for (const char* mode : {"w", "wb"}) {
        SCOPED_TRACE(mode);
        TempDir tmp;
        const std::string f = (tmp / "half.tif").string();
        TIFF* t = TIFFOpen(f.c_str(), mode);
        ASSERT_NE(t, nullptr);
        TIFFSetField(t, TIFFTAG_IMAGEWIDTH, 6u);
        TIFFSetField(t, TIFFTAG_IMAGELENGTH, 2u);
        TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 16);
        TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
        TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_IEEEFP);
        TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
        TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, 2u);
        std::uint16_t rows[12];
        std::memcpy(rows, halves, sizeof rows);
        ASSERT_EQ(TIFFWriteScanline(t, rows, 0, 0), 1);
        ASSERT_EQ(TIFFWriteScanline(t, rows + 6, 1, 0), 1);
        TIFFClose(t);
        auto v = volio::read(f);
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        ASSERT_EQ(v->spec.type, SampleType::f32);
        const auto s = v->samples<float>(0);
        for (std::size_t i = 0; i < 12; ++i) {
            if (std::isnan(floats[i])) {
                EXPECT_TRUE(std::isnan(s[i]));
            } else {
                EXPECT_EQ(std::bit_cast<std::uint32_t>(s[i]), std::bit_cast<std::uint32_t>(floats[i])) << i;
            }
        }
    }
}

TEST(TiffPacked, SignedPackedSamplesAreRefusedByName) {
    TempDir tmp;
    const std::string f = (tmp / "s12.tif").string();
    TIFF* t = TIFFOpen(f.c_str(), "w");
    ASSERT_NE(t, nullptr);
    Layout l{.w = 4, .h = 2, .bits = 12};
    set_fields(t, l, 0);
    TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_INT);
    std::vector<std::uint8_t> row(6, 0);
    ASSERT_EQ(TIFFWriteScanline(t, row.data(), 0, 0), 1);
    ASSERT_EQ(TIFFWriteScanline(t, row.data(), 1, 0), 1);
    TIFFClose(t);
    auto v = volio::read(f);
    ASSERT_FALSE(v.ok());
    EXPECT_EQ(v.error().code, volio::Errc::unsupported);
    EXPECT_NE(v.error().message.find("signed 12-bit samples are not read"), std::string::npos) << v.error().message;
}

}  // namespace
