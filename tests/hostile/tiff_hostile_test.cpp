// Hostile TIFF input: forged sizes, page counts, IFD loops, truncated strips
// and absurd tiles are refused quickly, with the right code and a reason,
// from files and from memory alike; nothing is allocated for what they claim.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "test_support.h"
#include "tiff_test_util.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::Errc;
using volio::test::TempDir;
using volio::test::tiff::gray_page;
using volio::test::tiff::RawTiff;

struct Outcome {
    bool ok = false;  // opened and read in full
    Errc code = Errc::ok;
    std::string message;
    double seconds = 0;
};

// Opens and reads `bytes` from memory (format forced) and as a file; both must agree.
Outcome attempt(const std::vector<std::byte>& bytes, const volio::Limits& lim = {}) {
    TempDir tmp;
    volio::test::write_file_bytes(tmp / "x.tif", bytes);
    Outcome result[2];
    for (int i = 0; i < 2; ++i) {
        volio::ReadOptions o;
        o.limits = lim;
        const auto t0 = std::chrono::steady_clock::now();
        auto ov = i == 0 ? volio::open((tmp / "x.tif").string(), o)
                         : (o.format = "tiff", volio::open(volio::memory_source(bytes), o));
        Outcome& r = result[i];
        if (ov.ok()) {
            auto v = ov->read_all();
            r.ok = v.ok();
            if (!v.ok()) {
                r.code = v.error().code;
                r.message = v.error().to_string();
            }
        } else {
            r.code = ov.error().code;
            r.message = ov.error().to_string();
        }
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    EXPECT_EQ(result[0].ok, result[1].ok);
    EXPECT_EQ(result[0].code, result[1].code) << result[0].message << " / " << result[1].message;
    if (!result[0].ok) {
        EXPECT_NE(result[0].message.find("x.tif"), std::string::npos) << result[0].message;
        EXPECT_NE(result[1].message.find("<memory>"), std::string::npos) << result[1].message;
    }
    result[0].seconds += result[1].seconds;
    return result[0];
}

std::vector<RawTiff::Entry> with_description(std::vector<RawTiff::Entry> e, std::uint32_t count, std::uint32_t at) {
    e.insert(e.begin() + 5, {TIFFTAG_IMAGEDESCRIPTION, TIFF_ASCII, count, at});  // after Photometric (262 < 270)
    return e;
}

TEST(TiffHostile, PageOf65535SquaredClaimingTwoToTheSixteenPages) {
    const std::string desc = "ImageJ=1.54f\nimages=65536\nslices=65536\n";
    for (std::uint16_t comp : {std::uint16_t{COMPRESSION_NONE}, std::uint16_t{COMPRESSION_ADOBE_DEFLATE}}) {
        RawTiff t;
        t.first_ifd(8);
        const std::uint32_t text = 200, strip = 300;
        t.ifd(8, with_description(gray_page(65535, 65535, 8, strip, 16, comp), static_cast<std::uint32_t>(desc.size() + 1), text), 0);
        t.grow(text + desc.size() + 1);
        std::memcpy(t.bytes.data() + text, desc.data(), desc.size());
        t.grow(strip + 16);
        Outcome r = attempt(t.bytes);
        EXPECT_FALSE(r.ok);
        EXPECT_TRUE(r.code == Errc::corrupt || r.code == Errc::limit_exceeded) << r.message;
        EXPECT_LT(r.seconds, 1.0);
        if (comp == COMPRESSION_NONE) {
            EXPECT_EQ(r.code, Errc::corrupt) << r.message;  // 4 GiB cannot be in 316 bytes
            continue;
        }
        // Compressed, with a small memory limit: it is the limit that refuses.
        volio::Limits small;
        small.max_total_bytes = std::uint64_t{1} << 30;
        r = attempt(t.bytes, small);
        EXPECT_EQ(r.code, Errc::limit_exceeded) << r.message;
        EXPECT_NE(r.message.find("--max-memory"), std::string::npos) << r.message;
    }
}

// More pages than the limits allow: refused before the rest of the chain is walked.
TEST(TiffHostile, PageCountIsCappedByTheLimits) {
    RawTiff t;
    t.first_ifd(8);
    const std::uint32_t strip = 8;  // every page shares one byte of data (the header's)
    std::size_t at = 16;
    const int pages = 4000;
    for (int i = 0; i < pages; ++i) {
        std::size_t next = at + 2 + 9 * 12 + 4;
        at = t.ifd(at, gray_page(1, 1, 8, strip, 1), i + 1 < pages ? static_cast<std::uint32_t>(next) : 0);
    }
    t.put32(4, 16);
    volio::Limits lim;
    lim.max_total_bytes = 1000;
    Outcome r = attempt(t.bytes, lim);
    EXPECT_EQ(r.code, Errc::limit_exceeded) << r.message;
    EXPECT_NE(r.message.find("more than 1000 pages"), std::string::npos) << r.message;
    EXPECT_LT(r.seconds, 1.0);
    // Within the limits the same chain is a valid 1x1x4000 stack.
    r = attempt(t.bytes);
    EXPECT_TRUE(r.ok) << r.message;
}

TEST(TiffHostile, IfdLoopsAreRefused) {
    for (int length : {1, 2, 3}) {
        RawTiff t;
        t.first_ifd(16);
        std::vector<std::uint32_t> at;
        for (int i = 0; i < length; ++i) at.push_back(static_cast<std::uint32_t>(16 + i * 120));
        for (int i = 0; i < length; ++i)
            t.ifd(at[i], gray_page(2, 2, 8, 8, 4), at[(i + 1) % length]);  // the last points back to the first
        Outcome r = attempt(t.bytes);
        EXPECT_FALSE(r.ok);
        EXPECT_EQ(r.code, Errc::corrupt) << r.message;
        EXPECT_NE(r.message.find("loop"), std::string::npos) << r.message;
        EXPECT_LT(r.seconds, 1.0);
    }
}

TEST(TiffHostile, TruncatedStripsAreCorrupt) {
    TempDir tmp;
    for (std::uint16_t comp : {std::uint16_t{COMPRESSION_NONE}, std::uint16_t{COMPRESSION_ADOBE_DEFLATE},
                               std::uint16_t{COMPRESSION_LZW}, std::uint16_t{COMPRESSION_PACKBITS}}) {
        volio::test::tiff::PageSpec p;
        p.width = 64;
        p.height = 64;
        p.bits = 16;
        p.compression = comp;
        p.rows_per_strip = 64;
        p.samples.resize(64 * 64 * 2);
        for (std::size_t i = 0; i < p.samples.size(); ++i) p.samples[i] = std::byte((i * 7919) >> 3 & 0xff);
        ASSERT_EQ(volio::test::tiff::write_tiff(tmp / "ok.tif", {p, p}), "");
        auto whole = volio::test::read_file_bytes(tmp / "ok.tif");
        ASSERT_TRUE(attempt(whole).ok);
        // libtiff writes each page's strip before its IFD: cut inside the second
        // strip (and so before the second IFD), and inside the second IFD.
        for (std::size_t keep : {whole.size() / 2 + 40, whole.size() - 20}) {
            std::vector<std::byte> cut(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(keep));
            Outcome r = attempt(cut);
            EXPECT_FALSE(r.ok) << "compression " << comp << ", " << keep << " of " << whole.size();
            EXPECT_TRUE(r.code == Errc::corrupt) << r.message;
        }
    }
}

// A strip whose byte count runs past the end of the file (the IFD itself intact).
TEST(TiffHostile, StripPastTheEndOfTheFile) {
    for (std::uint16_t comp : {std::uint16_t{COMPRESSION_NONE}, std::uint16_t{COMPRESSION_ADOBE_DEFLATE}}) {
        RawTiff t;
        t.first_ifd(8);
        t.ifd(8, gray_page(32, 32, 8, 200, 1024, comp), 0);
        t.grow(300);  // 100 bytes of the 1024 claimed
        Outcome r = attempt(t.bytes);
        EXPECT_FALSE(r.ok);
        EXPECT_EQ(r.code, Errc::corrupt) << r.message;
    }
}

TEST(TiffHostile, AbsurdTilesAreRefused) {
    RawTiff t;
    t.first_ifd(8);
    std::vector<RawTiff::Entry> e{{TIFFTAG_IMAGEWIDTH, TIFF_LONG, 1, 16},
                                  {TIFFTAG_IMAGELENGTH, TIFF_LONG, 1, 16},
                                  {TIFFTAG_BITSPERSAMPLE, TIFF_SHORT, 1, 16},
                                  {TIFFTAG_COMPRESSION, TIFF_SHORT, 1, COMPRESSION_NONE},
                                  {TIFFTAG_PHOTOMETRIC, TIFF_SHORT, 1, PHOTOMETRIC_MINISBLACK},
                                  {TIFFTAG_SAMPLESPERPIXEL, TIFF_SHORT, 1, 1},
                                  {TIFFTAG_TILEWIDTH, TIFF_LONG, 1, 1u << 20},
                                  {TIFFTAG_TILELENGTH, TIFF_LONG, 1, 1u << 20},
                                  {TIFFTAG_TILEOFFSETS, TIFF_LONG, 1, 8},
                                  {TIFFTAG_TILEBYTECOUNTS, TIFF_LONG, 1, 64}};
    t.ifd(8, e, 0);
    t.grow(400);
    Outcome r = attempt(t.bytes);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.code, Errc::corrupt) << r.message;
    EXPECT_LT(r.seconds, 1.0);
    // A tile side of 0.
    e[6].value = 0;
    RawTiff z;
    z.first_ifd(8);
    z.ifd(8, e, 0);
    z.grow(400);
    r = attempt(z.bytes);
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(r.code == Errc::corrupt) << r.message;
}

TEST(TiffHostile, UnreadableSampleLayoutsAreUnsupported) {
    auto make = [](std::uint16_t bits, std::uint16_t format) {
        RawTiff t;
        t.first_ifd(8);
        auto e = gray_page(4, 4, bits, 8, 64);
        e.push_back({TIFFTAG_SAMPLEFORMAT, TIFF_SHORT, 1, format});
        t.ifd(8, e, 0);
        t.grow(300);
        return t.bytes;
    };
    // (1-15-bit unsigned integers and 16-bit floats are read: tiff_packed_test.cpp.)
    for (auto [bits, format] : {std::pair{12, SAMPLEFORMAT_INT}, std::pair{24, SAMPLEFORMAT_UINT},
                                std::pair{8, SAMPLEFORMAT_IEEEFP}, std::pair{32, SAMPLEFORMAT_COMPLEXINT},
                                std::pair{64, SAMPLEFORMAT_UINT}}) {
        Outcome r = attempt(make(static_cast<std::uint16_t>(bits), static_cast<std::uint16_t>(format)));
        EXPECT_FALSE(r.ok);
        EXPECT_EQ(r.code, Errc::unsupported) << bits << "/" << format << ": " << r.message;
    }
}

TEST(TiffHostile, GarbageAfterTheMagicIsCorrupt) {
    std::vector<std::byte> b{std::byte{'I'}, std::byte{'I'}, std::byte{42}, std::byte{0},
                             std::byte{0xff}, std::byte{0xff}, std::byte{0xff}, std::byte{0x7f}};
    Outcome r = attempt(b);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.code, Errc::corrupt) << r.message;
    b.resize(4);
    r = attempt(b);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.code, Errc::corrupt) << r.message;
}

}  // namespace
