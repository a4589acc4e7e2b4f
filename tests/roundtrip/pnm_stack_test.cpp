// PGM/PPM stacks made in the test: 16-bit series (maxval 4095 and 65535) found
// from a member, a pattern and a folder; P2/P3 text with comments; every voxel
// checked; bit-exact round trips through the writer (files and stream).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::test::TempDir;

std::vector<std::byte> bytes_of(const std::string& s) {
    std::vector<std::byte> b(s.size());
    std::memcpy(b.data(), s.data(), s.size());
    return b;
}

// The value of voxel (x, y, z) in the generated 16-bit stacks.
std::uint16_t value16(std::uint64_t x, std::uint64_t y, std::uint64_t z, std::uint32_t maxval) {
    return static_cast<std::uint16_t>((x * 131 + y * 977 + z * 7919) % (maxval + 1u));
}

// A P5 16-bit slice written byte by byte here (big-endian, as Netpbm says).
std::vector<std::byte> pgm16(std::uint64_t w, std::uint64_t h, std::uint64_t z, std::uint32_t maxval) {
    auto b = bytes_of("P5\n# made by the test\n" + std::to_string(w) + " " + std::to_string(h) + "\n" +
                      std::to_string(maxval) + "\n");
    for (std::uint64_t y = 0; y < h; ++y)
        for (std::uint64_t x = 0; x < w; ++x) {
            std::uint16_t v = value16(x, y, z, maxval);
            b.push_back(std::byte(v >> 8));
            b.push_back(std::byte(v & 0xff));
        }
    return b;
}

void make_stack(const TempDir& d, const std::string& stem, int first, int count, std::uint32_t maxval,
                int width = 3) {
    for (int i = 0; i < count; ++i) {
        char name[64];
        std::snprintf(name, sizeof name, "%s%0*d.pgm", stem.c_str(), width, first + i);
        volio::test::write_file_bytes(d / name, pgm16(17, 11, static_cast<std::uint64_t>(i), maxval));
    }
}

void expect_stack(const volio::Volume& v, int count, std::uint32_t maxval) {
    ASSERT_EQ(v.spec.dims, (std::array<std::uint64_t, 3>{17, 11, static_cast<std::uint64_t>(count)}));
    ASSERT_EQ(v.spec.type, volio::SampleType::u16);
    ASSERT_EQ(v.spec.channel_count(), 1u);
    EXPECT_EQ(v.spec.channels[0].range.max, maxval);
    auto s = v.samples<std::uint16_t>(0);
    std::size_t bad = 0;
    for (std::uint64_t z = 0; z < v.spec.dims[2]; ++z)
        for (std::uint64_t y = 0; y < 11; ++y)
            for (std::uint64_t x = 0; x < 17; ++x)
                bad += s[(z * 11 + y) * 17 + x] != value16(x, y, z, maxval);
    EXPECT_EQ(bad, 0u);
}

volio::ReadOptions series_of() {
    volio::ReadOptions o;
    o.options = {{"series-of", "1"}};
    return o;
}

TEST(PnmStack, Sixteen4095FromMemberPatternAndFolder) {
    TempDir d;
    make_stack(d, "slice", 1, 12, 4095);
    auto m = volio::open((d / "slice007.pgm").string(), series_of());
    ASSERT_TRUE(m.ok()) << m.error().to_string();
    ASSERT_EQ(m->reader->notes().size(), 1u);
    EXPECT_EQ(m->reader->notes()[0].code, "series-from-member");
    auto v = m->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    expect_stack(*v, 12, 4095);

    auto p = volio::read((d / "slice%03d.pgm").string());
    ASSERT_TRUE(p.ok()) << p.error().to_string();
    expect_stack(*p, 12, 4095);

    auto f = volio::open(d.path().string());
    ASSERT_TRUE(f.ok()) << f.error().to_string();
    EXPECT_EQ(f->format->name, "pnm");
    auto fv = f->read_all();
    ASSERT_TRUE(fv.ok());
    expect_stack(*fv, 12, 4095);
    // Slice ranges agree with the whole frame.
    std::vector<std::byte> mid(3 * f->spec.bytes_per_slice());
    ASSERT_TRUE(f->reader->read_slices(0, 4, 7, mid).ok());
    EXPECT_EQ(std::memcmp(mid.data(), fv->frames[0].data() + 4 * f->spec.bytes_per_slice(), mid.size()), 0);
}

TEST(PnmStack, Sixteen65535UnpaddedNumbersInNumericOrder) {
    TempDir d;
    make_stack(d, "img_", 8, 5, 65535, 1);  // img_8 .. img_12: 9 before 10
    auto v = volio::read((d / "img_%d.pgm").string());
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    expect_stack(*v, 5, 65535);
    auto w = volio::read((d / "img_10.pgm").string(), series_of());
    ASSERT_TRUE(w.ok()) << w.error().to_string();
    expect_stack(*w, 5, 65535);
}

// One slice, the named file's own: s001.pgm holds z = 1 of the generated stack.
void expect_only_s001(const volio::Result<volio::OpenedVolume>& ov) {
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.dims, (std::array<std::uint64_t, 3>{17, 11, 1}));
    EXPECT_TRUE(ov->reader->notes().empty());
}

// A named file is that file, as oiiotool, PIL, unu and SimpleITK read it: a
// neighbour of the same size adds no slice, one of another size breaks nothing.
TEST(PnmStack, NamedFileIsThatFileWhateverItsNeighbours) {
    TempDir d;
    make_stack(d, "s", 0, 3, 1000);
    auto same = volio::open((d / "s001.pgm").string());
    expect_only_s001(same);
    auto v = same->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    auto px = v->samples<std::uint16_t>(0);
    std::size_t bad = 0;
    for (std::uint64_t y = 0; y < 11; ++y)
        for (std::uint64_t x = 0; x < 17; ++x) bad += px[y * 17 + x] != value16(x, y, 1, 1000);
    EXPECT_EQ(bad, 0u);

    volio::test::write_file_bytes(d / "s002.pgm", pgm16(5, 5, 2, 1000));  // another size
    expect_only_s001(volio::open((d / "s001.pgm").string()));
    // Asked for, the series refuses the odd slice by name.
    auto series = volio::open((d / "s001.pgm").string(), series_of());
    ASSERT_FALSE(series.ok());
    EXPECT_EQ(series.error().code, volio::Errc::corrupt);
    EXPECT_NE(series.error().to_string().find("s002.pgm"), std::string::npos) << series.error().to_string();
}

// The older option keeps its meaning: single-file=yes is the default now,
// single-file=no is series-of.
TEST(PnmStack, SingleFileOptionStillAccepted) {
    TempDir d;
    make_stack(d, "s", 0, 3, 1000);
    volio::ReadOptions yes, no;
    yes.options = {{"single-file", "yes"}};
    no.options = {{"single-file", "no"}};
    expect_only_s001(volio::open((d / "s001.pgm").string(), yes));
    auto all = volio::read((d / "s001.pgm").string(), no);
    ASSERT_TRUE(all.ok()) << all.error().to_string();
    EXPECT_EQ(all->spec.dims[2], 3u);
    volio::ReadOptions bad;
    bad.options = {{"series-of", "maybe"}};
    auto e = volio::open((d / "s001.pgm").string(), bad);
    ASSERT_FALSE(e.ok());
    EXPECT_EQ(e.error().code, volio::Errc::usage);
}

TEST(PnmText, P2AndP3WithComments) {
    const std::string p2 = "P2\n# a comment\n3 2 # trailing comment\n# another\n15\n"
                           "0 1 2\n 13   14\n15\n";
    auto ov = volio::open(volio::memory_source(std::span(reinterpret_cast<const std::byte*>(p2.data()), p2.size())));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.compression, "text");
    EXPECT_EQ(ov->spec.channels[0].range.max, 15);
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    auto s = v->samples<std::uint8_t>(0);
    EXPECT_EQ(std::vector<std::uint8_t>(s.begin(), s.end()), (std::vector<std::uint8_t>{0, 1, 2, 13, 14, 15}));

    const std::string p3 = "P3 #rgb\n2 1\n#max\n1000\n1 2 3   999 1000 0\n";
    auto ov3 = volio::open(volio::memory_source(std::span(reinterpret_cast<const std::byte*>(p3.data()), p3.size())));
    ASSERT_TRUE(ov3.ok()) << ov3.error().to_string();
    EXPECT_EQ(ov3->spec.channel_count(), 3u);
    EXPECT_EQ(ov3->spec.type, volio::SampleType::u16);
    auto v3 = ov3->read_all();
    ASSERT_TRUE(v3.ok()) << v3.error().to_string();
    auto s3 = v3->samples<std::uint16_t>(0);
    EXPECT_EQ(std::vector<std::uint16_t>(s3.begin(), s3.end()), (std::vector<std::uint16_t>{1, 2, 3, 999, 1000, 0}));
}

TEST(PnmRoundTrip, FilesPerSliceBitExact) {
    for (auto [type, ch, ext] : {std::tuple{volio::SampleType::u8, 1u, "pgm"},
                                 std::tuple{volio::SampleType::u16, 1u, "pgm"},
                                 std::tuple{volio::SampleType::u8, 3u, "ppm"},
                                 std::tuple{volio::SampleType::u16, 3u, "ppm"}}) {
        SCOPED_TRACE(std::string(volio::sample_type_name(type)) + " " + ext);
        TempDir d;
        volio::Volume v = volio::test::pattern_volume(9, 7, 12, 1, ch, type);
        const std::string out = (d / (std::string("vol.") + ext)).string();
        ASSERT_TRUE(volio::write(v, out).ok());
        EXPECT_FALSE(fs::exists(out));  // the slices are vol-00.pgm .. vol-11.pgm
        ASSERT_TRUE(fs::exists(d / (std::string("vol-00.") + ext)));
        ASSERT_TRUE(fs::exists(d / (std::string("vol-11.") + ext)));
        int files = 0;
        for (auto& e : fs::directory_iterator(d.path())) files += e.is_regular_file();
        EXPECT_EQ(files, 12);  // and no temporaries left
        auto back = volio::read((d / (std::string("vol-05.") + ext)).string(), series_of());
        ASSERT_TRUE(back.ok()) << back.error().to_string();
        EXPECT_TRUE(volio::test::same_voxels(v, *back));
        auto folder = volio::read(d.path().string());
        ASSERT_TRUE(folder.ok()) << folder.error().to_string();
        EXPECT_TRUE(volio::test::same_voxels(v, *folder));
    }
}

TEST(PnmRoundTrip, MaxvalKeptAndOneSliceIsOneFile) {
    TempDir d;
    volio::Volume v = volio::test::pattern_volume(5, 4, 1, 1, 1, volio::SampleType::u16);
    for (auto& s : v.samples<std::uint16_t>(0)) s = static_cast<std::uint16_t>(s % 4096);
    v.spec.channels[0].range = {0, 4095};
    const auto out = d / "one.pgm";
    ASSERT_TRUE(volio::write(v, out.string()).ok());
    auto bytes = volio::test::read_file_bytes(out);
    const std::string head(reinterpret_cast<const char*>(bytes.data()), 12);
    EXPECT_EQ(head, "P5\n5 4\n4095\n");
    auto back = volio::read(out.string());
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(v, *back));
    EXPECT_EQ(back->spec.channels[0].range.max, 4095);
}

// A printf pattern names the slices as it would read them back; a bad one is
// a usage error before any file is made.
TEST(PnmRoundTrip, PatternNamesTheSlices) {
    TempDir d;
    const volio::Volume v = volio::test::pattern_volume(5, 4, 11, 1, 1, volio::SampleType::u8);
    ASSERT_TRUE(volio::write(v, (d / "p%02d.pgm").string()).ok());
    EXPECT_TRUE(fs::exists(d / "p00.pgm"));
    EXPECT_TRUE(fs::exists(d / "p10.pgm"));
    auto back = volio::read((d / "p%02d.pgm").string());
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(v, *back));
    TempDir e;
    auto bad = volio::write(v, (e / "q%s.pgm").string());
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, volio::Errc::usage);
    EXPECT_TRUE(fs::is_empty(e.path()));
}

TEST(PnmRoundTrip, StreamOfImagesThroughASink) {
    volio::Volume v = volio::test::pattern_volume(6, 5, 4, 1, 3, volio::SampleType::u16);
    auto w = volio::find_format("pnm")->make_writer();
    volio::MemorySink sink;
    ASSERT_TRUE(w->write(v, sink).ok());
    auto ov = volio::open(volio::memory_source(sink.data()));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    auto back = ov->read_all();
    ASSERT_TRUE(back.ok());
    EXPECT_TRUE(volio::test::same_voxels(v, *back));
}

TEST(PnmRoundTrip, RefusesWhatPnmCannotHold) {
    auto w = volio::find_format("pnm")->make_writer();
    EXPECT_EQ(w->accepts(volio::test::pattern_volume(2, 2, 2, 1, 1, volio::SampleType::f32).spec).error().code,
              volio::Errc::unsupported);
    EXPECT_EQ(w->accepts(volio::test::pattern_volume(2, 2, 2, 1, 4, volio::SampleType::u8).spec).error().code,
              volio::Errc::unsupported);
    EXPECT_EQ(w->accepts(volio::test::pattern_volume(2, 2, 2, 2, 1, volio::SampleType::u8).spec).error().code,
              volio::Errc::unsupported);
}

}  // namespace
