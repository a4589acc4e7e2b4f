// The raw reader: stated layouts (type, channels, byte order, skip, time
// steps) read every voxel right; the size guess picks the documented shape.
#include <gtest/gtest.h>

#include <cstring>

#include "formats/raw/raw.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

using volio::raw::guess_layout;
using volio::raw::parse_layout;

volio::Result<volio::Volume> read_mem(const std::vector<std::byte>& b, const std::string& layout) {
    volio::ReadOptions o;
    o.format = "raw";
    if (!layout.empty()) o.options = {{"raw", layout}};
    auto ov = volio::open(volio::memory_source(b), o);
    if (!ov) return ov.take_error();
    return ov->read_all();
}

TEST(RawLayout, ParsesEveryPart) {
    auto l = parse_layout("181x217x1:float32:c4");
    ASSERT_TRUE(l.ok()) << l.error().to_string();
    EXPECT_EQ(l->dims, (std::array<std::uint64_t, 3>{181, 217, 1}));
    EXPECT_EQ(l->type, volio::SampleType::f32);
    EXPECT_EQ(l->channels, 4u);
    auto m = parse_layout("4x3x2x5:int16:skip7:big:c2");
    ASSERT_TRUE(m.ok()) << m.error().to_string();
    EXPECT_EQ(m->frames, 5u);
    EXPECT_TRUE(m->big_endian);
    EXPECT_EQ(m->skip, 7u);
    EXPECT_EQ(m->text(), "4x3x2x5:int16:c2:big:skip7");
    for (const char* bad : {"", "4x4", "4x4x4", "4x4x4:uint9", "4x0x4:uint8", "4x4x4x4x4:uint8", "4x4x4:uint8:c0",
                            "4x4x4:uint8:big:little", "4x4x4:uint8:skipx", "4x4x4:uint8:wat", "-4x4x4:uint8",
                            "99999999999999999999x1x1:uint8"}) {
        auto e = parse_layout(bad);
        ASSERT_FALSE(e.ok()) << bad;
        EXPECT_EQ(e.error().code, volio::Errc::usage) << bad;
    }
}

TEST(RawReader, BigEndianInt16WithSkipAndFrames) {
    // 3x2x1, 2 time steps, 2 channels of int16 big-endian after 5 header bytes.
    std::vector<std::byte> b(5, std::byte{0xee});
    std::vector<std::int16_t> want;
    for (int i = 0; i < 3 * 2 * 2 * 2; ++i) {
        const auto v = static_cast<std::int16_t>(i * 1001 - 9000);
        want.push_back(v);
        const auto u = static_cast<std::uint16_t>(v);
        b.push_back(std::byte(u >> 8));
        b.push_back(std::byte(u & 0xff));
    }
    auto v = read_mem(b, "3x2x1x2:int16:c2:big:skip5");
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    ASSERT_EQ(v->spec.frames, 2u);
    for (int f = 0; f < 2; ++f) {
        auto s = v->samples<std::int16_t>(f);
        ASSERT_EQ(s.size(), 12u);
        for (int i = 0; i < 12; ++i) EXPECT_EQ(s[i], want[f * 12 + i]) << f << " " << i;
    }
}

TEST(RawReader, LittleEndianFloatSlices) {
    std::vector<float> vals;
    for (int i = 0; i < 4 * 4 * 3; ++i) vals.push_back(static_cast<float>(i) * 0.25f - 3.0f);
    std::vector<std::byte> b(vals.size() * 4);
    std::memcpy(b.data(), vals.data(), b.size());
    volio::ReadOptions o;
    o.format = "raw";
    o.options = {{"raw", "4x4x3:float32:little"}};
    auto ov = volio::open(volio::memory_source(b), o);
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    std::vector<std::byte> mid(ov->spec.bytes_per_slice());
    ASSERT_TRUE(ov->reader->read_slices(0, 1, 2, mid).ok());
    float first = 0;
    std::memcpy(&first, mid.data(), 4);
    EXPECT_EQ(first, vals[16]);
}

// spec/raw.md "Guessing": a guess of low confidence (several layouts fit the
// size about equally well) is refused, naming --raw with the best guess and
// its rivals; a confident one is used and said in the note raw-guessed.
TEST(RawGuess, LowConfidenceIsRefusedWithTheLayoutToState) {
    // 64x64x35 uint16 reads as well as 64x64x70 uint8: the 256x256x35 dump, smaller.
    const std::vector<std::byte> dump(64 * 64 * 35 * 2, std::byte{7});
    volio::ReadOptions o;
    o.format = "raw";
    auto ov = volio::open(volio::memory_source(dump), o);
    ASSERT_FALSE(ov.ok());
    EXPECT_EQ(ov.error().code, volio::Errc::unknown_format);
    const std::string m = ov.error().message;
    EXPECT_NE(m.find("e.g. --raw 64x64x70:uint8"), std::string::npos) << m;
    EXPECT_NE(m.find("--raw 64x64x35:uint16"), std::string::npos) << m;
    EXPECT_NE(m.find("low (45%)"), std::string::npos) << m;
    // Stated, the same bytes read.
    auto v = read_mem(dump, "64x64x35:uint16");
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(v->spec.dims[2], 35u);

    const std::vector<std::byte> odd(32 * 32 * 33, std::byte{1});  // medium: used, and said
    auto g = volio::open(volio::memory_source(odd), o);
    ASSERT_TRUE(g.ok()) << g.error().to_string();
    EXPECT_EQ(g->spec.dims, (std::array<std::uint64_t, 3>{32, 32, 33}));
    ASSERT_EQ(g->reader->notes().size(), 1u);
    EXPECT_EQ(g->reader->notes()[0].code, "raw-guessed");
    EXPECT_NE(g->reader->notes()[0].message.find("confidence medium (60%)"), std::string::npos)
        << g->reader->notes()[0].message;
}

TEST(RawGuess, ShapesInTheDocumentedOrder) {
    auto cube = guess_layout(64 * 64 * 64, "x");
    ASSERT_TRUE(cube.ok());
    EXPECT_EQ(cube->layout.text(), "64x64x64:uint8");
    EXPECT_DOUBLE_EQ(cube->confidence, 0.9);
    auto cube16 = guess_layout(2 * 100 * 100 * 100, "x");
    ASSERT_TRUE(cube16.ok());
    EXPECT_EQ(cube16->layout.text(), "100x100x100:uint16");
    EXPECT_NEAR(cube16->confidence, 0.72, 1e-9);  // nothing else fits 2,000,000 bytes
    auto f32 = guess_layout(4 * 24 * 24 * 24, "x");
    ASSERT_TRUE(f32.ok());
    EXPECT_EQ(f32->layout.text(), "24x24x24:float32");
    EXPECT_NEAR(f32->confidence, 0.63 * 0.75, 1e-9);  // 32x32x54:uint8 scores 0.6, within 0.8 of it
    auto slices = guess_layout(512 * 512 * 77, "x");  // CT-like: 77 slices of 512^2
    ASSERT_TRUE(slices.ok());
    EXPECT_EQ(slices->layout.text(), "512x512x77:uint8");
    // The same bytes are 256x256x154:uint16 (0.48, exactly 0.8 of 0.6): a tie, low.
    EXPECT_NEAR(slices->confidence, 0.45, 1e-9);
    ASSERT_FALSE(slices->others.empty());
    EXPECT_EQ(slices->others[0], "256x256x154:uint16");
    auto pow2 = guess_layout(2 * 320 * 320 * 7, "x");  // = 350 slices of 64^2: powers of two first
    ASSERT_TRUE(pow2.ok());
    EXPECT_EQ(pow2->layout.text(), "64x64x350:uint8");
    auto scanner = guess_layout(240 * 240 * 3, "x");  // no square of a power-of-two side >= 32 divides it
    ASSERT_TRUE(scanner.ok());
    EXPECT_EQ(scanner->layout.text(), "240x240x3:uint8");
    EXPECT_NEAR(scanner->confidence, 0.45, 1e-9);
    auto odd32 = guess_layout(32 * 32 * 33, "x");  // no 2-byte reading of the same bytes fits
    ASSERT_TRUE(odd32.ok());
    EXPECT_EQ(odd32->layout.text(), "32x32x33:uint8");
    EXPECT_NEAR(odd32->confidence, 0.6, 1e-9);
    auto none = guess_layout(117831, "brain.raw");
    ASSERT_FALSE(none.ok());
    EXPECT_EQ(none.error().code, volio::Errc::unknown_format);
    EXPECT_NE(none.error().message.find("117831 bytes"), std::string::npos);
    EXPECT_FALSE(guess_layout(0, "x").ok());
}

TEST(RawReader, NeverChosenOverARealFormatByContent) {
    // A cube-sized buffer that is a valid PGM is read as PGM when sniffed.
    std::string pgm = "P5\n" + std::string("10 6\n255\n");
    std::vector<std::byte> b(pgm.size() + 60);
    std::memcpy(b.data(), pgm.data(), pgm.size());
    auto ov = volio::open(volio::memory_source(b));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->format->name, "pnm");
}

}  // namespace
