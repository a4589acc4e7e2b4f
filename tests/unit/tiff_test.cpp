// TIFF reader on files libtiff writes in every layout volio reads: strips and
// tiles, contiguous and planar, each codec, both byte orders, BigTIFF,
// palettes, ImageJ hyperstacks. Every voxel is checked where the codec is lossless.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "test_support.h"
#include "tiff_test_util.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::Errc;
using volio::SampleType;
using volio::test::TempDir;
using volio::test::tiff::PageSpec;
using volio::test::tiff::write_tiff;

// Deterministic page bytes: every byte differs from its neighbours.
std::vector<std::byte> pattern(std::size_t n, unsigned seed) {
    std::vector<std::byte> b(n);
    std::uint32_t x = 2463534242u ^ seed;
    for (auto& v : b) {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        v = std::byte(x & 0xff);
    }
    return b;
}

// Smooth 8-bit content that JPEG keeps within a few levels.
std::vector<std::byte> smooth(std::uint32_t w, std::uint32_t h, unsigned spp) {
    std::vector<std::byte> b(std::size_t{w} * h * spp);
    for (std::uint32_t y = 0; y < h; ++y)
        for (std::uint32_t x = 0; x < w; ++x)
            for (unsigned c = 0; c < spp; ++c)
                b[(std::size_t{y} * w + x) * spp + c] = std::byte(x * 2 + y + c * 30);  // no wrap, no edges
    return b;
}

std::vector<std::byte> floats(std::size_t n, float base) {
    std::vector<std::byte> b(n * 4);
    for (std::size_t i = 0; i < n; ++i) {
        float f = base + static_cast<float>(i) * 0.37f - static_cast<float>(i % 7) * 1.5e3f;
        std::memcpy(&b[4 * i], &f, 4);
    }
    return b;
}

PageSpec page(std::uint32_t w, std::uint32_t h, std::uint16_t spp, std::uint16_t bits, unsigned seed) {
    PageSpec p;
    p.width = w;
    p.height = h;
    p.spp = spp;
    p.bits = bits;
    p.photometric = spp >= 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK;
    p.samples = pattern(std::size_t{w} * h * spp * (bits / 8), seed);
    return p;
}

// Contiguous page bytes of separate planes, for comparing with the model's interleaved voxels.
std::vector<std::byte> interleave(const PageSpec& p) {
    if (p.planar != PLANARCONFIG_SEPARATE) return p.samples;
    const std::size_t bps = p.bits / 8, px = std::size_t{p.width} * p.height;
    std::vector<std::byte> out(p.samples.size());
    for (std::size_t c = 0; c < p.spp; ++c)
        for (std::size_t i = 0; i < px; ++i)
            std::memcpy(&out[(i * p.spp + c) * bps], &p.samples[(c * px + i) * bps], bps);
    return out;
}

volio::Volume read_ok(const fs::path& f, const volio::ReadOptions& o = {}) {
    auto v = volio::read(f.string(), o);
    EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.error().to_string());
    if (!v.ok()) return {};
    return std::move(*v);
}

// Reads `f` from the file and from memory and checks both against the pages (z order).
void expect_stack(const fs::path& f, const std::vector<PageSpec>& pages, SampleType type,
                  const std::string& compression) {
    volio::Volume v = read_ok(f);
    ASSERT_EQ(v.frames.size(), 1u);
    ASSERT_EQ(v.spec.dims[0], pages[0].width);
    ASSERT_EQ(v.spec.dims[1], pages[0].height);
    ASSERT_EQ(v.spec.dims[2], pages.size());
    ASSERT_EQ(v.spec.type, type);
    ASSERT_EQ(v.spec.channel_count(), pages[0].spp);
    EXPECT_EQ(v.spec.compression, compression);
    const std::size_t slice = v.spec.bytes_per_slice();
    for (std::size_t z = 0; z < pages.size(); ++z) {
        auto expected = interleave(pages[z]);
        ASSERT_EQ(expected.size(), slice);
        EXPECT_EQ(std::memcmp(v.frames[0].data() + z * slice, expected.data(), slice), 0) << "slice " << z;
    }
    // The same bytes from memory, and slice by slice.
    auto bytes = volio::test::read_file_bytes(f);
    auto ov = volio::open(volio::memory_source(bytes));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    auto mv = ov->read_all();
    ASSERT_TRUE(mv.ok()) << mv.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(v, *mv));
    // Random access: every slice alone, last to first, then the first again.
    std::vector<std::byte> one(slice);
    for (std::uint64_t z = pages.size(); z-- > 0;) {
        ASSERT_TRUE(ov->reader->read_slices(0, z, z + 1, one).ok()) << z;
        EXPECT_EQ(std::memcmp(one.data(), v.frames[0].data() + z * slice, slice), 0) << z;
    }
    ASSERT_TRUE(ov->reader->read_slices(0, 0, 1, one).ok());
    EXPECT_EQ(std::memcmp(one.data(), v.frames[0].data(), slice), 0);
}

TEST(TiffRead, TiledDeflate16BitWithPredictor) {
    TempDir tmp;
    std::vector<PageSpec> pages;
    for (unsigned z = 0; z < 3; ++z) {
        PageSpec p = page(40, 35, 1, 16, z);  // tiles overhang both edges
        p.tile = 16;
        p.compression = COMPRESSION_ADOBE_DEFLATE;
        p.predictor = PREDICTOR_HORIZONTAL;
        pages.push_back(p);
    }
    ASSERT_EQ(write_tiff(tmp / "t.tif", pages), "");
    expect_stack(tmp / "t.tif", pages, SampleType::u16, "deflate");
}

TEST(TiffRead, BigEndianFloat32Strips) {
    TempDir tmp;
    std::vector<PageSpec> pages;
    for (unsigned z = 0; z < 4; ++z) {
        PageSpec p = page(21, 13, 1, 32, z);
        p.sample_format = SAMPLEFORMAT_IEEEFP;
        p.samples = floats(21 * 13, static_cast<float>(z) * 100.0f - 7.25f);
        p.rows_per_strip = 5;  // a short last strip
        pages.push_back(p);
    }
    ASSERT_EQ(write_tiff(tmp / "be.tif", pages, "b"), "");
    auto head = volio::test::read_file_bytes(tmp / "be.tif");
    ASSERT_EQ(head[0], std::byte{'M'});
    expect_stack(tmp / "be.tif", pages, SampleType::f32, "none");
}

TEST(TiffRead, PlanarRgbStripsAndTiles) {
    TempDir tmp;
    std::vector<PageSpec> strips, tiles;
    for (unsigned z = 0; z < 2; ++z) {
        PageSpec p = page(19, 11, 3, 8, 10 + z);
        p.planar = PLANARCONFIG_SEPARATE;
        p.rows_per_strip = 4;
        strips.push_back(p);
        PageSpec t = page(33, 20, 3, 16, 20 + z);
        t.planar = PLANARCONFIG_SEPARATE;
        t.tile = 16;
        t.compression = COMPRESSION_LZW;
        tiles.push_back(t);
    }
    ASSERT_EQ(write_tiff(tmp / "planar.tif", strips), "");
    expect_stack(tmp / "planar.tif", strips, SampleType::u8, "none");
    ASSERT_EQ(write_tiff(tmp / "planar_tiled.tif", tiles, "b"), "");
    expect_stack(tmp / "planar_tiled.tif", tiles, SampleType::u16, "lzw");
}

TEST(TiffRead, LzwPackBitsAndRgba) {
    TempDir tmp;
    std::vector<PageSpec> lzw, packbits, rgba;
    for (unsigned z = 0; z < 3; ++z) {
        PageSpec a = page(30, 17, 1, 8, 30 + z);
        a.compression = COMPRESSION_LZW;
        a.predictor = PREDICTOR_HORIZONTAL;
        a.rows_per_strip = 7;
        lzw.push_back(a);
        PageSpec b = page(25, 9, 1, 16, 40 + z);
        b.compression = COMPRESSION_PACKBITS;
        packbits.push_back(b);
        PageSpec c = page(12, 10, 4, 8, 50 + z);
        c.compression = COMPRESSION_ADOBE_DEFLATE;
        rgba.push_back(c);
    }
    ASSERT_EQ(write_tiff(tmp / "lzw.tif", lzw), "");
    expect_stack(tmp / "lzw.tif", lzw, SampleType::u8, "lzw");
    ASSERT_EQ(write_tiff(tmp / "pb.tif", packbits, "b"), "");
    expect_stack(tmp / "pb.tif", packbits, SampleType::u16, "packbits");
    ASSERT_EQ(write_tiff(tmp / "rgba.tif", rgba), "");
    expect_stack(tmp / "rgba.tif", rgba, SampleType::u8, "deflate");
    auto spec = volio::read_spec((tmp / "rgba.tif").string());
    ASSERT_TRUE(spec.ok());
    EXPECT_EQ(spec->channels[3].name, "A");
}

TEST(TiffRead, EverySampleTypeAndBigTiff) {
    TempDir tmp;
    struct Case {
        std::uint16_t bits, format;
        SampleType type;
    };
    const Case cases[] = {{8, SAMPLEFORMAT_INT, SampleType::i8},     {16, SAMPLEFORMAT_INT, SampleType::i16},
                          {32, SAMPLEFORMAT_INT, SampleType::i32},   {32, SAMPLEFORMAT_UINT, SampleType::u32},
                          {64, SAMPLEFORMAT_IEEEFP, SampleType::f64}};
    unsigned seed = 60;
    for (const Case& c : cases) {
        std::vector<PageSpec> pages;
        for (unsigned z = 0; z < 2; ++z) {
            PageSpec p = page(9, 7, 1, c.bits, seed++);
            p.sample_format = c.format;
            if (c.format == SAMPLEFORMAT_IEEEFP)  // finite doubles
                for (std::size_t i = 0; i < p.samples.size(); i += 8) {
                    double d = static_cast<double>(i) * 0.125 - 3.0;
                    std::memcpy(&p.samples[i], &d, 8);
                }
            pages.push_back(p);
        }
        const std::string name = "t" + std::to_string(c.bits) + "_" + std::to_string(c.format) + ".tif";
        ASSERT_EQ(write_tiff(tmp / name, pages, "b8"), "");  // big-endian BigTIFF
        expect_stack(tmp / name, pages, c.type, "none");
    }
}

TEST(TiffRead, JpegIsCloseToTheOriginal) {
    TempDir tmp;
    PageSpec gray;
    gray.width = 64;
    gray.height = 48;
    gray.compression = COMPRESSION_JPEG;
    gray.jpeg_quality = 95;
    gray.rows_per_strip = 16;
    gray.samples = smooth(64, 48, 1);
    PageSpec rgb = gray;
    rgb.spp = 3;
    rgb.photometric = PHOTOMETRIC_YCBCR;
    rgb.tile = 16;
    rgb.samples = smooth(64, 48, 3);
    for (auto [name, p] : {std::pair{"gray.tif", gray}, std::pair{"rgb.tif", rgb}}) {
        ASSERT_EQ(write_tiff(tmp / name, {p, p}), "") << name;
        volio::Volume v = read_ok(tmp / name);
        ASSERT_EQ(v.spec.dims[2], 2u);
        ASSERT_EQ(v.spec.channel_count(), p.spp);
        EXPECT_EQ(v.spec.compression, "jpeg");
        const std::size_t n = p.samples.size();
        double err = 0;
        int worst = 0;
        for (std::size_t i = 0; i < n; ++i) {
            int d = std::abs(std::to_integer<int>(v.frames[0].data()[n + i]) - std::to_integer<int>(p.samples[i]));
            err += d;
            worst = std::max(worst, d);
        }
        EXPECT_LT(err / static_cast<double>(n), 2.0) << name;
        EXPECT_LE(worst, 24) << name;
    }
}

TEST(TiffRead, PaletteKeepsIndicesAndTheTableOrExpands) {
    TempDir tmp;
    PageSpec p = page(16, 8, 1, 8, 70);
    p.photometric = PHOTOMETRIC_PALETTE;
    p.colormap.resize(3 * 256);
    for (unsigned i = 0; i < 256; ++i) {
        p.colormap[i] = static_cast<std::uint16_t>(i * 257);
        p.colormap[256 + i] = static_cast<std::uint16_t>((255 - i) * 257);
        p.colormap[512 + i] = static_cast<std::uint16_t>(((i * 7) & 0xff) << 8);
    }
    ASSERT_EQ(write_tiff(tmp / "pal.tif", {p}), "");
    volio::Volume v = read_ok(tmp / "pal.tif");
    ASSERT_EQ(v.spec.channel_count(), 1u);
    EXPECT_EQ(std::memcmp(v.frames[0].data(), p.samples.data(), p.samples.size()), 0);
    ASSERT_EQ(v.spec.transfer_functions.size(), 1u);
    const auto& table = v.spec.transfer_functions[0].table;
    ASSERT_EQ(table.size(), 4u * 256);
    for (unsigned i = 0; i < 256; ++i) {
        EXPECT_EQ(table[4 * i], i);
        EXPECT_EQ(table[4 * i + 1], 255 - i);
        EXPECT_EQ(table[4 * i + 2], (i * 7) & 0xff);
        EXPECT_EQ(table[4 * i + 3], 255);
    }
    volio::ReadOptions o;
    o.options = {{"expand-palette", "1"}};
    volio::Volume rgb = read_ok(tmp / "pal.tif", o);
    ASSERT_EQ(rgb.spec.channel_count(), 3u);
    EXPECT_TRUE(rgb.spec.transfer_functions.empty());
    for (std::size_t i = 0; i < p.samples.size(); ++i) {
        unsigned k = std::to_integer<unsigned>(p.samples[i]);
        const std::byte* px = rgb.frames[0].data() + 3 * i;
        ASSERT_EQ(std::to_integer<unsigned>(px[0]), k);
        ASSERT_EQ(std::to_integer<unsigned>(px[1]), 255 - k);
        ASSERT_EQ(std::to_integer<unsigned>(px[2]), (k * 7) & 0xff);
    }
}

TEST(TiffRead, ImageJHyperstackPagesBecomeChannelsSlicesFrames) {
    TempDir tmp;
    const unsigned C = 2, Z = 3, T = 2;
    std::vector<PageSpec> pages;
    for (unsigned i = 0; i < C * Z * T; ++i) {
        PageSpec p = page(6, 5, 1, 16, 100 + i);
        if (i == 0)
            p.description = "ImageJ=1.54f\nimages=12\nchannels=2\nslices=3\nframes=2\nhyperstack=true\n"
                            "mode=composite\nunit=micron\nspacing=2.5\nfinterval=0.75\nloop=false\n";
        p.xres = 4.0f;
        p.yres = 8.0f;
        pages.push_back(p);
    }
    ASSERT_EQ(write_tiff(tmp / "hs.tif", pages), "");
    volio::Volume v = read_ok(tmp / "hs.tif");
    ASSERT_EQ(v.spec.dims[2], Z);
    ASSERT_EQ(v.spec.frames, T);
    ASSERT_EQ(v.spec.channel_count(), C);
    EXPECT_DOUBLE_EQ(v.spec.spacing[0], 0.25);
    EXPECT_DOUBLE_EQ(v.spec.spacing[1], 0.125);
    EXPECT_DOUBLE_EQ(v.spec.spacing[2], 2.5);
    EXPECT_DOUBLE_EQ(v.spec.frame_duration, 0.75);
    bool unit = false;
    for (auto& [k, val] : v.spec.metadata) unit |= k == "unit" && val == "micron";
    EXPECT_TRUE(unit);
    // Page c + C*(z + Z*t) is channel c of slice z of frame t.
    for (unsigned t = 0; t < T; ++t)
        for (unsigned z = 0; z < Z; ++z)
            for (unsigned c = 0; c < C; ++c) {
                const auto& s = pages[c + C * (z + Z * t)].samples;
                for (std::size_t i = 0; i < 30; ++i)
                    ASSERT_EQ(std::memcmp(v.frames[t].data() + ((z * 30 + i) * C + c) * 2, &s[2 * i], 2), 0)
                        << "t " << t << " z " << z << " c " << c << " voxel " << i;
            }
}

TEST(TiffRead, ResolutionGivesSpacingAndUnit) {
    TempDir tmp;
    PageSpec p = page(4, 4, 1, 8, 5);
    p.xres = 2.0f;
    p.yres = 4.0f;
    p.res_unit = RESUNIT_CENTIMETER;
    p.description = "a scanner's words";
    ASSERT_EQ(write_tiff(tmp / "r.tif", {p}), "");
    auto s = volio::read_spec((tmp / "r.tif").string());
    ASSERT_TRUE(s.ok());
    EXPECT_DOUBLE_EQ(s->spacing[0], 0.5);
    EXPECT_DOUBLE_EQ(s->spacing[1], 0.25);
    EXPECT_DOUBLE_EQ(s->spacing[2], 1.0);
    std::map<std::string, std::string> m(s->metadata.begin(), s->metadata.end());
    EXPECT_EQ(m["unit"], "cm");
    EXPECT_EQ(m["description"], "a scanner's words");
}

TEST(TiffRead, PagesThatDisagreeAreRefusedByNumber) {
    TempDir tmp;
    std::vector<PageSpec> pages{page(8, 8, 1, 8, 1), page(8, 8, 1, 8, 2), page(9, 8, 1, 8, 3)};
    ASSERT_EQ(write_tiff(tmp / "bad.tif", pages), "");
    auto r = volio::open((tmp / "bad.tif").string());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::unsupported);
    EXPECT_NE(r.error().message.find("page 3 is 9x8"), std::string::npos) << r.error().message;
    pages[2] = page(8, 8, 1, 16, 3);
    ASSERT_EQ(write_tiff(tmp / "bad16.tif", pages), "");
    r = volio::open((tmp / "bad16.tif").string());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("page 3"), std::string::npos) << r.error().message;
}

TEST(TiffRead, SniffsWithoutAnExtension) {
    TempDir tmp;
    ASSERT_EQ(write_tiff(tmp / "noext", {page(3, 2, 1, 8, 9)}), "");
    auto r = volio::open((tmp / "noext").string());
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    EXPECT_EQ(r->format->name, "tiff");
}

}  // namespace

namespace {

// ImageJ's layout for stacks over 4 GiB: one IFD, images= in the description,
// all images' data in one run after the first page's (here small, and big-endian).
TEST(TiffRead, ImageJSingleIfdContiguousStack) {
    TempDir tmp;
    const unsigned C = 2, Z = 3, W = 7, H = 5;
    PageSpec p = page(W, H, 1, 16, 200);
    p.rows_per_strip = 2;  // several strips, still one run of bytes
    p.description = "ImageJ=1.54f\nimages=6\nchannels=2\nslices=3\nhyperstack=true\n";
    ASSERT_EQ(write_tiff(tmp / "one.tif", {p}, "b"), "");
    // Append the other five images in the file's (big-endian) order right after the
    // first page's strips. libtiff writes the strips before the IFD, so move the
    // IFD: rebuild the file as header + strips + more data + IFD copy.
    auto bytes = volio::test::read_file_bytes(tmp / "one.tif");
    TIFF* tif = TIFFOpen((tmp / "one.tif").c_str(), "r");
    ASSERT_NE(tif, nullptr);
    const std::uint64_t data = TIFFGetStrileOffset(tif, 0);
    const std::uint64_t ifd = TIFFCurrentDirOffset(tif);
    TIFFClose(tif);
    const std::size_t page_bytes = W * H * 2;
    ASSERT_EQ(data + page_bytes, ifd);  // strips, then the IFD (and its values after it)
    std::vector<PageSpec> all{p};
    std::vector<std::byte> more;
    for (unsigned i = 1; i < C * Z; ++i) {
        all.push_back(page(W, H, 1, 16, 200 + i));
        for (std::size_t k = 0; k < page_bytes; k += 2) {  // host (little) to big-endian
            more.push_back(all.back().samples[k + 1]);
            more.push_back(all.back().samples[k]);
        }
    }
    // Insert the extra data between the strips and the IFD; every offset at or after
    // the IFD moves by more.size(): simplest is to keep the IFD where it is and put the
    // data there instead, moving the IFD block to the end.
    std::vector<std::byte> out(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(ifd));
    out.insert(out.end(), more.begin(), more.end());
    const std::uint64_t shift = more.size();
    std::vector<std::byte> tail(bytes.begin() + static_cast<std::ptrdiff_t>(ifd), bytes.end());
    // Fix the IFD's own offsets (entry values pointing into the tail) and the header.
    auto be16 = [&](const std::byte* q) { return (std::to_integer<unsigned>(q[0]) << 8) | std::to_integer<unsigned>(q[1]); };
    auto be32 = [&](const std::byte* q) { return (std::uint32_t{be16(q)} << 16) | be16(q + 2); };
    auto put32 = [&](std::byte* q, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) q[i] = std::byte((v >> (24 - 8 * i)) & 0xff);
    };
    const unsigned entries = be16(tail.data());
    for (unsigned e = 0; e < entries; ++e) {
        std::byte* ent = tail.data() + 2 + 12 * e;
        const unsigned type = be16(ent + 2);
        const std::uint32_t count = be32(ent + 4);
        const unsigned size = type == TIFF_SHORT ? 2 : type == TIFF_LONG ? 4 : type == TIFF_RATIONAL ? 8 : 1;
        if (std::uint64_t{count} * size > 4 && be32(ent + 8) >= ifd) put32(ent + 8, static_cast<std::uint32_t>(be32(ent + 8) + shift));
    }
    out.insert(out.end(), tail.begin(), tail.end());
    put32(out.data() + 4, static_cast<std::uint32_t>(ifd + shift));
    volio::test::write_file_bytes(tmp / "stack.tif", out);

    volio::Volume v = read_ok(tmp / "stack.tif");
    ASSERT_EQ(v.spec.dims[2], Z);
    ASSERT_EQ(v.spec.channel_count(), C);
    for (unsigned z = 0; z < Z; ++z)
        for (unsigned c = 0; c < C; ++c)
            for (std::size_t i = 0; i < W * H; ++i)
                ASSERT_EQ(std::memcmp(v.frames[0].data() + ((z * W * H + i) * C + c) * 2, &all[c + C * z].samples[2 * i], 2), 0)
                    << "z " << z << " c " << c << " voxel " << i;
    // Claiming more images than the file holds is a truncated file.
    auto bad = out;
    auto pos = std::search(bad.begin(), bad.end(), reinterpret_cast<const std::byte*>("images=6"),
                           reinterpret_cast<const std::byte*>("images=6") + 8);
    ASSERT_NE(pos, bad.end());
    pos[7] = std::byte{'9'};
    volio::test::write_file_bytes(tmp / "short.tif", bad);
    auto r = volio::open((tmp / "short.tif").string());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::corrupt) << r.error().to_string();
}

}  // namespace

namespace {

TEST(TiffRead, SixteenBitPaletteAndMinIsWhite) {
    TempDir tmp;
    PageSpec p = page(5, 3, 1, 16, 300);
    p.photometric = PHOTOMETRIC_PALETTE;
    p.colormap.resize(3 * 65536);
    for (std::size_t i = 0; i < 65536; ++i) {
        p.colormap[i] = static_cast<std::uint16_t>(i);
        p.colormap[65536 + i] = static_cast<std::uint16_t>(65535 - i);
        p.colormap[131072 + i] = 0x8000;
    }
    ASSERT_EQ(write_tiff(tmp / "pal16.tif", {p}), "");
    volio::Volume v = read_ok(tmp / "pal16.tif");
    ASSERT_EQ(v.spec.type, SampleType::u16);
    ASSERT_EQ(v.spec.transfer_functions.size(), 1u);
    EXPECT_EQ(v.spec.transfer_functions[0].table_entries(), 65536u);
    EXPECT_EQ(std::memcmp(v.frames[0].data(), p.samples.data(), p.samples.size()), 0);
    volio::ReadOptions o;
    o.options = {{"expand-palette", "true"}};
    volio::Volume rgb = read_ok(tmp / "pal16.tif", o);
    ASSERT_EQ(rgb.spec.type, SampleType::u8);
    ASSERT_EQ(rgb.spec.channel_count(), 3u);
    for (std::size_t i = 0; i < 15; ++i) {
        std::uint16_t k = 0;
        std::memcpy(&k, &p.samples[2 * i], 2);
        EXPECT_EQ(std::to_integer<unsigned>(rgb.frames[0].data()[3 * i]), k >> 8u);
        EXPECT_EQ(std::to_integer<unsigned>(rgb.frames[0].data()[3 * i + 1]), (65535u - k) >> 8u);
        EXPECT_EQ(std::to_integer<unsigned>(rgb.frames[0].data()[3 * i + 2]), 0x80u);
    }

    PageSpec w = page(4, 4, 1, 8, 301);
    w.photometric = PHOTOMETRIC_MINISWHITE;
    ASSERT_EQ(write_tiff(tmp / "white.tif", {w}), "");
    auto ov = volio::open((tmp / "white.tif").string());
    ASSERT_TRUE(ov.ok());
    bool noted = false;
    for (const auto& n : ov->reader->notes()) noted |= n.code == "miniswhite";
    EXPECT_TRUE(noted);
    auto wv = ov->read_all();
    ASSERT_TRUE(wv.ok());
    EXPECT_EQ(std::memcmp(wv->frames[0].data(), w.samples.data(), 16), 0);  // stored values kept
}

}  // namespace
