// 2-D image stacks through OpenImageIO: PNG, TGA and SGI series made here with
// OIIO's writers, read back voxel for voxel; 16-bit and RGBA; differing slices
// refused by name; memory sources by magic number.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/plugin.h"
#include "oiio_plugin.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

using volio::test::TempDir;

std::string numbered(const char* stem, int z, const char* ext) {
    char b[64];
    std::snprintf(b, sizeof b, "%s%d.%s", stem, z, ext);
    return b;
}

template <class T>
std::vector<T> slice_values(int w, int h, int ch, int z) {
    std::vector<T> v(static_cast<std::size_t>(w * h * ch));
    for (std::size_t i = 0; i < v.size(); ++i)
        v[i] = static_cast<T>((i * 37 + static_cast<std::size_t>(z) * 101 + 5) % (sizeof(T) == 1 ? 256 : 65536));
    return v;
}

// Through the plugin the reader uses too (OIIO is not linked into the tests).
template <class T>
void write_image(const std::string& path, int w, int h, int ch, int z) {
    std::string why;
    auto write = reinterpret_cast<decltype(&volio_oiio_write)>(volio::plugin::oiio_symbol("volio_oiio_write", why));
    ASSERT_TRUE(write) << why;
    auto v = slice_values<T>(w, h, ch, z);
    char err[512] = "";
    const int type = (sizeof(T) == 1 ? VOLIO_OIIO_U8 : VOLIO_OIIO_U16) | VOLIO_OIIO_UNASSOCIATED;
    ASSERT_EQ(write(path.c_str(), w, h, ch, type, v.data(), err, sizeof err), 0) << err;
}

template <class T>
void expect_stack(const volio::Volume& v, int w, int h, int ch, int depth) {
    ASSERT_EQ(v.spec.dims, (std::array<std::uint64_t, 3>{std::uint64_t(w), std::uint64_t(h), std::uint64_t(depth)}));
    ASSERT_EQ(v.spec.channel_count(), static_cast<std::uint32_t>(ch));
    ASSERT_EQ(volio::sample_size(v.spec.type), sizeof(T));
    auto s = v.samples<T>(0);
    const std::size_t per = static_cast<std::size_t>(w * h * ch);
    std::size_t bad = 0;
    for (int z = 0; z < depth; ++z) {
        auto want = slice_values<T>(w, h, ch, z);
        for (std::size_t i = 0; i < per; ++i) bad += s[z * per + i] != want[i];
    }
    EXPECT_EQ(bad, 0u);
}

TEST(ImageStack, PngSeries16BitFromPatternFolderAndMember) {
    TempDir d;
    for (int z = 0; z < 6; ++z) {
        char name[32];
        std::snprintf(name, sizeof name, "cut%02d.png", z + 1);
        write_image<std::uint16_t>((d / name).string(), 13, 9, 1, z);
    }
    auto p = volio::read((d / "cut%02d.png").string());
    ASSERT_TRUE(p.ok()) << p.error().to_string();
    expect_stack<std::uint16_t>(*p, 13, 9, 1, 6);
    auto f = volio::open(d.path().string());
    ASSERT_TRUE(f.ok()) << f.error().to_string();
    EXPECT_EQ(f->format->name, "imagestack");
    auto fv = f->read_all();
    ASSERT_TRUE(fv.ok()) << fv.error().to_string();
    expect_stack<std::uint16_t>(*fv, 13, 9, 1, 6);
    volio::ReadOptions series_of;
    series_of.options = {{"series-of", "yes"}};
    auto m = volio::open((d / "cut03.png").string(), series_of);
    ASSERT_TRUE(m.ok()) << m.error().to_string();
    EXPECT_EQ(m->reader->notes().at(0).code, "series-from-member");
    auto mv = m->read_all();
    ASSERT_TRUE(mv.ok());
    expect_stack<std::uint16_t>(*mv, 13, 9, 1, 6);
}

// A named PNG is that image alone: a neighbour of the same size adds no slice,
// one of another size or type does not make it "corrupt".
TEST(ImageStack, NamedFileIsThatFileWhateverItsNeighbours) {
#ifdef __SANITIZE_ADDRESS__
    // Run alone, this test ends with LeakSanitizer's own crash, not a leak: the
    // libraries OpenImageIO loads grow glibc's TLS vector (_dl_resize_dtv), and
    // GCC 12's LeakSanitizer then reads a stale DTLS range at exit ("Tracer
    // caught signal 11", "DTLS 14 at 0x334b-..."). The same reads pass under
    // ASan in the other ImageStack tests and in Release.
    GTEST_SKIP() << "LeakSanitizer (GCC 12) crashes scanning the TLS of OpenImageIO's libraries at exit";
#endif
    TempDir d;
    write_image<std::uint8_t>((d / "p0.png").string(), 8, 6, 1, 0);
    write_image<std::uint8_t>((d / "p1.png").string(), 8, 6, 1, 1);
    auto one = volio::read((d / "p1.png").string());
    ASSERT_TRUE(one.ok()) << one.error().to_string();
    ASSERT_EQ(one->spec.dims, (std::array<std::uint64_t, 3>{8, 6, 1}));
    auto want = slice_values<std::uint8_t>(8, 6, 1, 1);
    auto got = one->samples<std::uint8_t>(0);
    EXPECT_TRUE(std::equal(want.begin(), want.end(), got.begin(), got.end()));

    write_image<std::uint16_t>((d / "p2.png").string(), 3, 3, 1, 2);
    auto still = volio::open((d / "p1.png").string());
    ASSERT_TRUE(still.ok()) << still.error().to_string();
    EXPECT_EQ(still->spec.dims, (std::array<std::uint64_t, 3>{8, 6, 1}));
    EXPECT_TRUE(still->reader->notes().empty());
}

TEST(ImageStack, TgaRgbaAndSgiRgbSeries) {
    TempDir d;
    for (int z = 0; z < 4; ++z) write_image<std::uint8_t>((d / numbered("t", z, "tga")).string(), 8, 5, 4, z);
    auto t = volio::read((d / "t%d.tga").string());
    ASSERT_TRUE(t.ok()) << t.error().to_string();
    expect_stack<std::uint8_t>(*t, 8, 5, 4, 4);

    TempDir e;
    for (int z = 0; z < 3; ++z) write_image<std::uint8_t>((e / numbered("s", z, "rgb")).string(), 7, 6, 3, z);
    auto s = volio::read(e.path().string());
    ASSERT_TRUE(s.ok()) << s.error().to_string();
    expect_stack<std::uint8_t>(*s, 7, 6, 3, 3);
}

TEST(ImageStack, PngFromMemoryByMagic) {
    TempDir d;
    write_image<std::uint8_t>((d / "one.png").string(), 10, 4, 3, 0);
    auto bytes = volio::test::read_file_bytes(d / "one.png");
    auto ov = volio::open(volio::memory_source(bytes));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->format->name, "imagestack");
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    expect_stack<std::uint8_t>(*v, 10, 4, 3, 1);
}

TEST(ImageStack, DifferingSlicesRefusedByName) {
    TempDir d;
    write_image<std::uint8_t>((d / "a0.png").string(), 8, 8, 1, 0);
    write_image<std::uint8_t>((d / "a1.png").string(), 8, 8, 1, 1);
    write_image<std::uint8_t>((d / "a2.png").string(), 8, 9, 1, 2);
    auto ov = volio::open((d / "a%d.png").string());
    ASSERT_FALSE(ov.ok());
    EXPECT_EQ(ov.error().code, volio::Errc::corrupt);
    EXPECT_NE(ov.error().to_string().find("a2.png"), std::string::npos);
    EXPECT_NE(ov.error().message.find("slice 2 is png 8x9, 1 channel uint8"), std::string::npos)
        << ov.error().to_string();

    TempDir e;
    write_image<std::uint8_t>((e / "b0.png").string(), 8, 8, 1, 0);
    write_image<std::uint16_t>((e / "b1.png").string(), 8, 8, 1, 1);
    auto t = volio::open((e / "b%d.png").string());
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("slice 1 is png 8x8, 1 channel uint16"), std::string::npos)
        << t.error().to_string();
}

TEST(ImageStack, BrokenAndMisnamedFiles) {
    TempDir d;
    write_image<std::uint8_t>((d / "ok.png").string(), 8, 8, 1, 0);
#ifndef VOLIO_TEST_ASAN
    // (Not under ASan: on a truncated PNG, OIIO 2.4's PngReadCallback leaks
    // the error string it holds when libpng longjmps out of it.)
    auto bytes = volio::test::read_file_bytes(d / "ok.png");
    bytes.resize(bytes.size() / 2);
    volio::test::write_file_bytes(d / "half.png", bytes);
    auto h = volio::read((d / "half.png").string());
    ASSERT_FALSE(h.ok());
    EXPECT_EQ(h.error().code, volio::Errc::corrupt) << h.error().to_string();
#endif
    volio::test::write_file_bytes(d / "text.png", std::vector<std::byte>(100, std::byte{'x'}));
    auto t = volio::open((d / "text.png").string());
    ASSERT_FALSE(t.ok());
    EXPECT_EQ(t.error().code, volio::Errc::corrupt) << t.error().to_string();
    EXPECT_NE(t.error().message.find("not a readable png image"), std::string::npos) << t.error().to_string();
}

}  // namespace

// --- Writing: one PNG per slice ---

namespace {

namespace fs = std::filesystem;
using volio::test::TempDir;

std::vector<std::string> files_in(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
}

// Every sample type and channel count a PNG holds comes back voxel for voxel
// (alpha as stored, not premultiplied), named stack-0.png ... by default.
TEST(ImageStackWrite, PngStacksRoundTripExactly) {
    struct Case {
        volio::SampleType type;
        std::uint32_t channels;
    };
    for (Case c : {Case{volio::SampleType::u8, 1}, Case{volio::SampleType::u8, 2}, Case{volio::SampleType::u16, 3},
                   Case{volio::SampleType::u8, 4}, Case{volio::SampleType::u16, 4}}) {
        TempDir tmp;
        const volio::Volume v = volio::test::pattern_volume(9, 7, 12, 1, c.channels, c.type, 3);
        const std::string path = (tmp / "stack.png").string();
        ASSERT_TRUE(volio::write(v, path).ok()) << c.channels;
        std::vector<std::string> want;
        for (int z = 0; z < 12; ++z) want.push_back("stack-" + std::string(z < 10 ? "0" : "") + std::to_string(z) + ".png");
        EXPECT_EQ(files_in(tmp.path()), want);
        auto back = volio::read(tmp.path().string());  // the folder of slices
        ASSERT_TRUE(back.ok()) << back.error().to_string();
        EXPECT_TRUE(volio::test::same_voxels(v, *back)) << c.channels << " channels";
    }
}

// A printf pattern names the slices; one slice is the path itself.
TEST(ImageStackWrite, PatternNamesAndASingleSlice) {
    TempDir tmp;
    const volio::Volume v = volio::test::pattern_volume(5, 4, 3, 1, 1, volio::SampleType::u8, 1);
    ASSERT_TRUE(volio::write(v, (tmp / "cut%03d.png").string()).ok());
    EXPECT_EQ(files_in(tmp.path()), (std::vector<std::string>{"cut000.png", "cut001.png", "cut002.png"}));
    auto back = volio::read((tmp / "cut%03d.png").string());
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(v, *back));
    TempDir one;
    const volio::Volume flat = volio::test::pattern_volume(5, 4, 1, 1, 3, volio::SampleType::u16, 2);
    ASSERT_TRUE(volio::write(flat, (one / "flat.png").string()).ok());
    EXPECT_EQ(files_in(one.path()), (std::vector<std::string>{"flat.png"}));
}

// All or nothing: a slice that may not be replaced (--no-clobber) stops the
// whole stack before any file is renamed into place; types a PNG cannot hold
// and other extensions are refused up front.
TEST(ImageStackWrite, NoClobberLeavesNothingAndRefusals) {
    TempDir tmp;
    const volio::Volume v = volio::test::pattern_volume(5, 4, 3, 1, 1, volio::SampleType::u8, 1);
    { std::ofstream(tmp / "s-2.png") << "precious"; }
    volio::WriteOptions keep;
    keep.no_clobber = true;
    auto st = volio::write(v, (tmp / "s.png").string(), keep);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, volio::Errc::output_exists);
    EXPECT_EQ(files_in(tmp.path()), (std::vector<std::string>{"s-2.png"}));
    auto jpg = volio::write(v, (tmp / "s.jpg").string());
    ASSERT_FALSE(jpg.ok());
    EXPECT_EQ(jpg.error().code, volio::Errc::unsupported);
    const volio::Volume f = volio::test::pattern_volume(5, 4, 3, 1, 1, volio::SampleType::f32, 1);
    auto fl = volio::write(f, (tmp / "f.png").string());
    ASSERT_FALSE(fl.ok());
    EXPECT_EQ(fl.error().code, volio::Errc::unsupported);
    EXPECT_EQ(files_in(tmp.path()), (std::vector<std::string>{"s-2.png"}));
}

}  // namespace

// A 13-byte GIF whose logical screen claims 65535 x 65535: OpenImageIO would
// make a 16 GiB canvas as it opens, so the screen is checked first, from memory
// and from a file alike.
TEST(ImageStack, GifScreenBeyondTheLimitsIsRefusedBeforeTheDecoderOpens) {
    const unsigned char gif[] = {'G', 'I', 'F', '8', '9', 'a', 0xff, 0xff, 0xff, 0xff, 0x00, 0x00, 0x00, ';'};
    std::vector<std::byte> b(sizeof gif);
    std::memcpy(b.data(), gif, sizeof gif);
    volio::ReadOptions o;
    o.format = "imagestack";
    auto mem = volio::open(volio::memory_source(b), o);
    ASSERT_FALSE(mem.ok());
    EXPECT_EQ(mem.error().code, volio::Errc::limit_exceeded) << mem.error().to_string();
    EXPECT_NE(mem.error().message.find("GIF logical screen of 65535x65535"), std::string::npos)
        << mem.error().to_string();

    TempDir d;
    const std::string path = (d.path() / "huge.gif").string();
    {
        std::ofstream f(path, std::ios::binary);
        f.write(reinterpret_cast<const char*>(gif), sizeof gif);
    }
    auto file = volio::open(path, o);
    ASSERT_FALSE(file.ok());
    EXPECT_EQ(file.error().code, volio::Errc::limit_exceeded) << file.error().to_string();
}

// 41 bytes of PNG whose tEXt chunk claims 1.8 GB: libpng would allocate that
// before reading it (fuzz_imagestack), so chunk lengths are checked against the
// bytes after them first, from memory and from a file; a valid PNG passes.
TEST(ImageStack, PngChunkLongerThanTheFileIsCorruptBeforeLibpngAllocates) {
    const unsigned char png[] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                                 0, 0, 0, 4, 0, 0, 0, 4, 0x10, 0x02, 0, 0, 0, 0x76, 0x03, 0xd5, 0x6a,
                                 0x6a, 0x70, 0x65, 0x7b, 't', 'E', 'X', 't'};
    std::vector<std::byte> b(sizeof png);
    std::memcpy(b.data(), png, sizeof png);
    volio::ReadOptions o;
    o.format = "imagestack";
    auto mem = volio::open(volio::memory_source(b), o);
    ASSERT_FALSE(mem.ok());
    EXPECT_EQ(mem.error().code, volio::Errc::corrupt) << mem.error().to_string();
    EXPECT_EQ(mem.error().offset, 33u);
    EXPECT_NE(mem.error().message.find("PNG chunk 'tEXt' claims 1785750907 bytes"), std::string::npos)
        << mem.error().to_string();
    TempDir d;
    const std::string path = (d.path() / "long.png").string();
    {
        std::ofstream f(path, std::ios::binary);
        f.write(reinterpret_cast<const char*>(png), sizeof png);
    }
    auto file = volio::open(path, o);
    ASSERT_FALSE(file.ok());
    EXPECT_EQ(file.error().code, volio::Errc::corrupt) << file.error().to_string();
    EXPECT_EQ(file.error().offset, 33u);
}
