// RVF (spec/RVF.md): bit-exact round trips through files and memory, the exact
// header bytes, slice-range reads, writer refusals and reader notes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "formats/rvf/rvf.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::Errc;
using volio::SampleType;
using volio::Volume;
using volio::test::pattern_volume;
using volio::test::read_file_bytes;
using volio::test::same_voxels;
using volio::test::TempDir;
using volio::test::write_file_bytes;

using Dims = std::array<std::uint64_t, 3>;

std::vector<std::byte> encode(const Volume& v) {
    auto w = volio::rvf::make_writer();
    volio::MemorySink sink;
    volio::Status st = w->write(v, sink);
    EXPECT_TRUE(st.ok()) << st.error().to_string();
    return sink.data();
}

std::vector<std::byte> header(std::uint16_t w, std::uint16_t h, std::uint16_t s) {
    return {std::byte(w >> 8), std::byte(w & 0xff), std::byte(h >> 8), std::byte(h & 0xff),
            std::byte(s >> 8), std::byte(s & 0xff)};
}

void expect_rvf_spec(const volio::Spec& s, const Dims& dims) {
    EXPECT_EQ(s.dims, dims);
    EXPECT_EQ(s.frames, 1u);
    EXPECT_EQ(s.type, SampleType::u8);
    ASSERT_EQ(s.channels.size(), 1u);
    EXPECT_EQ(s.channels[0].range, (volio::Range{0, 255}));
    EXPECT_EQ(s.channels[0].mapped, (volio::Range{0, 1}));
    EXPECT_EQ(s.spacing, (std::array<double, 3>{1, 1, 1}));
    EXPECT_EQ(s.position, (std::array<double, 3>{0, 0, 0}));
    EXPECT_EQ(s.orientation, (std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
    EXPECT_EQ(s.compression, "none");
}

class RvfShapes : public ::testing::TestWithParam<Dims> {};

TEST_P(RvfShapes, FileRoundTripIsBitExact) {
    const Dims d = GetParam();
    Volume v = pattern_volume(d[0], d[1], d[2], 1, 1, SampleType::u8, 11);
    TempDir tmp;
    const fs::path p = tmp / "v.rvf";
    ASSERT_TRUE(volio::write(v, p.string()).ok());
    const auto file = read_file_bytes(p);
    ASSERT_EQ(file.size(), 6 + d[0] * d[1] * d[2]);
    EXPECT_EQ(std::vector<std::byte>(file.begin(), file.begin() + 6),
              header(static_cast<std::uint16_t>(d[0]), static_cast<std::uint16_t>(d[1]),
                     static_cast<std::uint16_t>(d[2])));
    EXPECT_EQ(std::memcmp(file.data() + 6, v.frames[0].data(), v.frames[0].size()), 0);

    auto spec = volio::read_spec(p.string());
    ASSERT_TRUE(spec.ok()) << spec.error().to_string();
    expect_rvf_spec(*spec, d);
    auto back = volio::read(p.string());
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(same_voxels(*back, v));
    expect_rvf_spec(back->spec, d);

    // And again: writing what was read gives the same file.
    const fs::path p2 = tmp / "v2.rvf";
    ASSERT_TRUE(volio::write(*back, p2.string()).ok());
    EXPECT_EQ(read_file_bytes(p2), file);
}

TEST_P(RvfShapes, MemoryRoundTripIsBitExact) {
    const Dims d = GetParam();
    Volume v = pattern_volume(d[0], d[1], d[2], 1, 1, SampleType::u8, 12);
    const auto bytes = encode(v);
    ASSERT_EQ(bytes.size(), 6 + d[0] * d[1] * d[2]);
    auto ov = volio::open(volio::memory_source(bytes));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->format, volio::find_format("rvf"));
    expect_rvf_spec(ov->spec, d);
    EXPECT_TRUE(ov->reader->notes().empty());
    auto back = ov->read_all();
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(same_voxels(*back, v));
}

INSTANTIATE_TEST_SUITE_P(Rvf, RvfShapes,
                         ::testing::Values(Dims{1, 1, 1}, Dims{65535, 1, 1}, Dims{1, 65535, 1},
                                           Dims{1, 1, 65535}, Dims{2, 3, 5}, Dims{32, 32, 32},
                                           Dims{255, 256, 3}, Dims{257, 1, 2}, Dims{1, 300, 200}),
                         [](const auto& tp) {
                             return std::to_string(tp.param[0]) + "x" + std::to_string(tp.param[1]) +
                                    "x" + std::to_string(tp.param[2]);
                         });

TEST(RvfFormat, HeaderIsBigEndian) {
    // 258 = 0x0102, 772 = 0x0304, 3 = 0x0003
    Volume v = pattern_volume(258, 772, 3, 1, 1, SampleType::u8, 2);
    const auto b = encode(v);
    ASSERT_GE(b.size(), 6u);
    EXPECT_EQ(std::vector<std::byte>(b.begin(), b.begin() + 6), header(0x0102, 0x0304, 0x0003));
    EXPECT_EQ(b.size(), 6u + 258 * 772 * 3);

    Volume m = pattern_volume(65535, 1, 1, 1, 1, SampleType::u8, 2);
    const auto mb = encode(m);
    EXPECT_EQ(std::vector<std::byte>(mb.begin(), mb.begin() + 6),
              (std::vector<std::byte>{std::byte{0xff}, std::byte{0xff}, std::byte{0}, std::byte{1},
                                      std::byte{0}, std::byte{1}}));
}

TEST(RvfFormat, HandMadeFileReadsAsSpecified) {
    // The example of spec/RVF.md in small: voxel (x, y, z) at 6 + x + w*(y + h*z).
    std::vector<std::byte> f = header(3, 2, 2);
    for (int i = 0; i < 12; ++i) f.push_back(std::byte(10 * i));
    auto ov = volio::open(volio::memory_source(f));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok());
    auto s = v->samples<std::uint8_t>(0);
    ASSERT_EQ(s.size(), 12u);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(s[i], 10 * i);
    // (x=2, y=1, z=1) -> index 2 + 3 * (1 + 2 * 1) = 11
    EXPECT_EQ(s[2 + 3 * (1 + 2 * 1)], 110);
}

TEST(RvfFormat, ReadSlicesReturnsExactlyThoseSlices) {
    Volume v = pattern_volume(7, 5, 9, 1, 1, SampleType::u8, 3);
    const auto bytes = encode(v);
    for (bool from_file : {false, true}) {
        TempDir tmp;
        std::unique_ptr<volio::Source> src;
        if (from_file) {
            write_file_bytes(tmp / "s.rvf", bytes);
            auto s = volio::open_file((tmp / "s.rvf").string());
            ASSERT_TRUE(s.ok());
            src = std::move(*s);
        } else {
            src = volio::memory_source(bytes);
        }
        auto ov = volio::open(std::move(src));
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        const std::uint64_t slice = 7 * 5;
        for (auto [z0, z1] : {std::pair<std::uint64_t, std::uint64_t>{0, 1}, {0, 9}, {8, 9}, {3, 6},
                              {4, 4}, {1, 8}}) {
            std::vector<std::byte> out((z1 - z0) * slice, std::byte{0xcd});
            volio::Status st = ov->reader->read_slices(0, z0, z1, out);
            ASSERT_TRUE(st.ok()) << z0 << ".." << z1 << ": " << st.error().to_string();
            EXPECT_TRUE(std::equal(out.begin(), out.end(), v.frames[0].data() + z0 * slice))
                << z0 << ".." << z1;
        }
        // Bad ranges and frames are refused, never read out of bounds.
        std::vector<std::byte> one(slice);
        EXPECT_FALSE(ov->reader->read_slices(0, 9, 10, one).ok());
        EXPECT_FALSE(ov->reader->read_slices(0, 5, 4, one).ok());
        EXPECT_FALSE(ov->reader->read_slices(1, 0, 1, one).ok());
        std::vector<std::byte> wrong(slice + 1);
        EXPECT_FALSE(ov->reader->read_slices(0, 0, 1, wrong).ok());
        std::vector<std::byte> frame(v.frames[0].size());
        volio::Status f1 = ov->read_frame(1, frame);
        ASSERT_FALSE(f1.ok());
        EXPECT_EQ(f1.error().code, Errc::internal);
        ASSERT_TRUE(ov->read_frame(0, frame).ok());
        EXPECT_EQ(std::memcmp(frame.data(), v.frames[0].data(), frame.size()), 0);
    }
}

// The writer refuses what RVF cannot hold, naming the option that converts it.
TEST(RvfFormat, WriterRefusals) {
    struct Case {
        Volume v;
        const char* option;
    };
    std::vector<Case> cases;
    cases.push_back({pattern_volume(2, 2, 2, 1, 1, SampleType::u16), "--type uint8"});
    cases.push_back({pattern_volume(2, 2, 2, 1, 1, SampleType::f32), "--type uint8"});
    cases.push_back({pattern_volume(2, 2, 2, 1, 1, SampleType::i8), "--type uint8"});
    cases.push_back({pattern_volume(2, 2, 2, 1, 2, SampleType::u8), "--channel"});
    cases.push_back({pattern_volume(2, 2, 2, 2, 1, SampleType::u8), "--frame"});
    cases.push_back({pattern_volume(65536, 1, 1, 1, 1, SampleType::u8), "65535"});
    cases.push_back({pattern_volume(1, 65536, 1, 1, 1, SampleType::u8), "65535"});
    cases.push_back({pattern_volume(1, 1, 65536, 1, 1, SampleType::u8), "65535"});
    TempDir tmp;
    auto writer = volio::rvf::make_writer();
    for (const Case& c : cases) {
        volio::Status acc = writer->accepts(c.v.spec);
        ASSERT_FALSE(acc.ok()) << c.option;
        EXPECT_EQ(acc.error().code, Errc::unsupported);
        EXPECT_NE(acc.error().message.find(c.option), std::string::npos) << acc.error().message;

        volio::MemorySink sink;
        volio::Status direct = writer->write(c.v, sink);
        ASSERT_FALSE(direct.ok());
        EXPECT_EQ(direct.error().code, Errc::unsupported);
        EXPECT_EQ(sink.written(), 0u);

        const fs::path p = tmp / "refused.rvf";
        volio::Status st = volio::write(c.v, p.string());
        ASSERT_FALSE(st.ok());
        EXPECT_EQ(st.error().code, Errc::unsupported);
        EXPECT_EQ(st.error().file, p.string());
        EXPECT_NE(st.error().message.find(c.option), std::string::npos) << st.error().message;
        EXPECT_FALSE(fs::exists(p));
    }
    // The side limit names the formats without it.
    volio::Status side = writer->accepts(pattern_volume(65536, 1, 1, 1, 1, SampleType::u8).spec);
    ASSERT_FALSE(side.ok());
    EXPECT_NE(side.error().message.find(".avf"), std::string::npos) << side.error().message;
    EXPECT_NE(side.error().message.find("65536x1x1"), std::string::npos) << side.error().message;
    // The type refusal also mentions --range.
    volio::Status type = writer->accepts(pattern_volume(1, 1, 1, 1, 1, SampleType::u16).spec);
    ASSERT_FALSE(type.ok());
    EXPECT_NE(type.error().message.find("--range"), std::string::npos) << type.error().message;
    EXPECT_NE(type.error().message.find("uint16"), std::string::npos) << type.error().message;
}

TEST(RvfFormat, TrailingBytesAreANote) {
    Volume v = pattern_volume(4, 3, 2, 1, 1, SampleType::u8, 5);
    auto bytes = encode(v);
    for (int i = 0; i < 7; ++i) bytes.push_back(std::byte{0xaa});
    TempDir tmp;
    write_file_bytes(tmp / "t.rvf", bytes);
    auto from_file = volio::open((tmp / "t.rvf").string());
    auto from_mem = volio::open(volio::memory_source(bytes));
    for (auto* ov : {&from_file, &from_mem}) {
        ASSERT_TRUE(ov->ok()) << ov->error().to_string();
        EXPECT_EQ((*ov)->format, volio::find_format("rvf"));
        const auto& notes = (*ov)->reader->notes();
        ASSERT_EQ(notes.size(), 1u);
        EXPECT_EQ(notes[0].code, "trailing-bytes");
        EXPECT_EQ(notes[0].offset, std::optional<std::uint64_t>(6 + 24));
        EXPECT_NE(notes[0].message.find("7 bytes"), std::string::npos) << notes[0].message;
        auto back = (*ov)->read_all();
        ASSERT_TRUE(back.ok());
        EXPECT_TRUE(same_voxels(*back, v));
    }
}

TEST(RvfFormat, TruncatedFileIsCorrupt) {
    Volume v = pattern_volume(4, 3, 2, 1, 1, SampleType::u8, 5);
    auto bytes = encode(v);
    TempDir tmp;
    for (std::size_t cut : {std::size_t{1}, std::size_t{12}, std::size_t{23}}) {
        std::vector<std::byte> b(bytes.begin(), bytes.end() - static_cast<std::ptrdiff_t>(cut));
        write_file_bytes(tmp / "cut.rvf", b);
        auto f = volio::open((tmp / "cut.rvf").string());
        ASSERT_FALSE(f.ok()) << cut;
        EXPECT_EQ(f.error().code, Errc::corrupt);
        EXPECT_EQ(f.error().file, (tmp / "cut.rvf").string());
        EXPECT_EQ(f.error().offset, std::optional<std::uint64_t>(6));
        EXPECT_NE(f.error().message.find("header declares 24 bytes of voxel data but only " +
                                         std::to_string(24 - cut) + " bytes follow"),
                  std::string::npos)
            << f.error().message;

        volio::ReadOptions o;
        o.format = "rvf";
        auto m = volio::open(volio::memory_source(b), o);
        ASSERT_FALSE(m.ok());
        EXPECT_EQ(m.error().code, Errc::corrupt);
        EXPECT_EQ(m.error().offset, std::optional<std::uint64_t>(6));
    }
}

}  // namespace
