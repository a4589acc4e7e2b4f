// Hostile PGM/PPM input and series: each refused quickly with a clear error
// (code and words), before anything sized by the header is allocated.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

using volio::Errc;
using volio::test::TempDir;

std::vector<std::byte> bytes_of(const std::string& s) {
    std::vector<std::byte> b(s.size());
    std::memcpy(b.data(), s.data(), s.size());
    return b;
}

volio::Error open_error(const std::string& content) {
    auto b = bytes_of(content);
    volio::ReadOptions o;
    o.format = "pnm";
    auto ov = volio::open(volio::memory_source(b), o);
    if (ov.ok()) {
        auto v = ov->read_all();
        if (v.ok()) return volio::make_error(Errc::ok, "", std::nullopt, "opened and read");
        return v.take_error();
    }
    return ov.take_error();
}

void expect_refused(const std::string& content, Errc code, const std::string& words) {
    auto t0 = std::chrono::steady_clock::now();
    volio::Error e = open_error(content);
    EXPECT_EQ(e.code, code) << e.to_string();
    EXPECT_NE(e.to_string().find(words), std::string::npos) << e.to_string();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
}

TEST(PnmHostile, TruncatedRaster) {
    expect_refused("P5\n4 4\n255\n" + std::string(15, 'x'), Errc::corrupt, "needs 16 bytes of raster but only 15");
    expect_refused("P6\n4 4\n65535\n" + std::string(95, 'x'), Errc::corrupt, "truncated");
    expect_refused("P2\n3 3\n9\n1 2 3 4\n", Errc::corrupt, "needs 17 bytes");
    expect_refused("P2\n3 1\n9\n1 2   \n\n\n", Errc::corrupt, "ends after 2 of 3 samples");
    expect_refused("P5\n4 4", Errc::corrupt, "ends");
    expect_refused("P5\n", Errc::corrupt, "before the width");
}

TEST(PnmHostile, MaxvalZeroOrPast65535) {
    expect_refused("P5\n2 2\n0\nabcd", Errc::corrupt, "maxval 0 (Netpbm allows 1 to 65535)");
    expect_refused("P5\n2 2\n65536\nabcdefgh", Errc::corrupt, "maxval 65536");
    expect_refused("P2\n1 1\n9999999999\n1\n", Errc::corrupt, "maxval 9999999999");
    expect_refused("P5\n1 1\n99999999999\n1\n", Errc::limit_exceeded, "more than 10 digits");
}

TEST(PnmHostile, HugeDimsRefusedBeforeAllocation) {
    expect_refused("P5\n4000000000 4000000000\n255\nxx", Errc::limit_exceeded, "over the limit");
    expect_refused("P6\n100000 100000\n65535\nxx", Errc::corrupt, "needs 60000000000 bytes");
    expect_refused("P5\n0 5\n255\nxx", Errc::corrupt, "0x5 pixels");
}

TEST(PnmHostile, BadTextAndMagic) {
    expect_refused("P2\n2 1\n9\n1 x\n", Errc::corrupt, "sample 1 is not a decimal number");
    expect_refused("P2\n2 1\n255\n1 256\n", Errc::corrupt, "larger than 255");
    expect_refused("P4\n8 1\n\xff", Errc::unsupported, "P4 (a Netpbm bitmap)");
    expect_refused("P7\nWIDTH 1\n", Errc::unsupported, "PAM");
    expect_refused("P5 -3 2 255\n", Errc::corrupt, "width is not a decimal number");
}

TEST(PnmHostile, StreamWithADifferingImage) {
    std::string s = "P5\n2 2\n255\nabcd" + std::string("P5\n2 3\n255\nabcdef");
    expect_refused(s, Errc::corrupt, "image 1 of the stream is P5 2x3 maxval 255, the first is P5 2x2 maxval 255");
}

void write_pgm(const TempDir& d, const std::string& name, int w, int h, int maxval = 255) {
    std::string s = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n" + std::to_string(maxval) + "\n" +
                    std::string(static_cast<std::size_t>(w * h * (maxval > 255 ? 2 : 1)), '\x07');
    volio::test::write_file_bytes(d / name, bytes_of(s));
}

TEST(PnmHostile, SeriesWithAGapIsRefusedByName) {
    TempDir d;
    for (const char* n : {"s001.pgm", "s002.pgm", "s004.pgm"}) write_pgm(d, n, 3, 3);
    volio::ReadOptions series_of;
    series_of.options = {{"series-of", "yes"}};
    for (std::string path : {(d / "s001.pgm").string(), (d / "s%03d.pgm").string(), d.path().string()}) {
        auto ov = volio::open(path, series_of);
        ASSERT_FALSE(ov.ok()) << path;
        EXPECT_EQ(ov.error().code, Errc::corrupt);
        EXPECT_NE(ov.error().message.find("missing slice 's003.pgm' between 's002.pgm' and 's004.pgm'"),
                  std::string::npos)
            << ov.error().to_string();
    }
}

TEST(PnmHostile, SeriesWithADifferingSliceIsRefusedByName) {
    TempDir d;
    write_pgm(d, "a0.pgm", 3, 3);
    write_pgm(d, "a1.pgm", 3, 3);
    write_pgm(d, "a2.pgm", 3, 4);
    write_pgm(d, "b0.pgm", 3, 3, 4095);
    write_pgm(d, "b1.pgm", 3, 3);
    auto ov = volio::open((d / "a%d.pgm").string());
    ASSERT_FALSE(ov.ok());
    EXPECT_EQ(ov.error().code, Errc::corrupt);
    EXPECT_NE(ov.error().to_string().find("a2.pgm"), std::string::npos) << ov.error().to_string();
    EXPECT_NE(ov.error().message.find("slice 2 is P5 3x4 maxval 255"), std::string::npos) << ov.error().to_string();
    auto b = volio::open((d / "b%d.pgm").string());
    ASSERT_FALSE(b.ok());
    EXPECT_NE(b.error().message.find("maxval 4095"), std::string::npos) << b.error().to_string();
    // A folder with two series says so.
    auto f = volio::open(d.path().string());
    ASSERT_FALSE(f.ok());
    EXPECT_NE(f.error().message.find("more than one series"), std::string::npos) << f.error().to_string();
}

TEST(PnmHostile, PatternsOtherThanOneIntegerAreRefused) {
    TempDir d;
    write_pgm(d, "x1.pgm", 2, 2);
    for (const char* p : {"x%s.pgm", "x%n.pgm", "x%d%d.pgm", "x%3d.pgm", "x%ld.pgm"}) {
        auto ov = volio::open((d / p).string());
        ASSERT_FALSE(ov.ok()) << p;
        EXPECT_EQ(ov.error().code, Errc::usage) << p << ": " << ov.error().to_string();
    }
    auto none = volio::open((d / "y%d.pgm").string());
    ASSERT_FALSE(none.ok());
    EXPECT_EQ(none.error().code, Errc::cannot_open);
}

TEST(PnmHostile, SameNumberTwiceIsRefused) {
    TempDir d;
    write_pgm(d, "q1.pgm", 2, 2);
    write_pgm(d, "q001.pgm", 2, 2);
    volio::ReadOptions series_of;
    series_of.options = {{"series-of", "yes"}};
    auto ov = volio::open((d / "q1.pgm").string(), series_of);
    ASSERT_FALSE(ov.ok());
    EXPECT_NE(ov.error().message.find("the same number 1"), std::string::npos) << ov.error().to_string();
}

}  // namespace
