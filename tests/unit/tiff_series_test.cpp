// Numbered TIFF series: a folder or printf pattern of one-page TIFFs written
// here with libtiff is one volume, slice z from file z in numeric order, every
// voxel checked; gaps, odd sizes and multi-page members refused by name; a
// named file alone unless --series-of.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "test_support.h"
#include "tiff_test_util.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::Errc;
using volio::test::TempDir;
using volio::test::tiff::PageSpec;
using volio::test::tiff::write_tiff;

constexpr std::uint32_t kW = 9, kH = 7;

// 16-bit page z: every sample differs from its neighbours and from other slices.
PageSpec page16(std::uint32_t w, std::uint32_t h, unsigned z, std::uint16_t compression = COMPRESSION_NONE) {
    PageSpec p;
    p.width = w;
    p.height = h;
    p.bits = 16;
    p.compression = compression;
    p.samples.resize(std::size_t{w} * h * 2);
    for (std::size_t i = 0; i < std::size_t{w} * h; ++i) {
        const auto v = static_cast<std::uint16_t>(i * 257 + z * 4099 + 11);
        std::memcpy(&p.samples[2 * i], &v, 2);
    }
    return p;
}

std::string name_of(const char* format, unsigned n) {
    char b[64];
    std::snprintf(b, sizeof b, format, n);
    return b;
}

// Files first .. first+count-1 named by `format`, compression cycling through three codecs.
void make_series(const TempDir& d, const char* format, unsigned first, unsigned count) {
    const std::uint16_t codecs[] = {COMPRESSION_NONE, COMPRESSION_ADOBE_DEFLATE, COMPRESSION_LZW};
    for (unsigned i = 0; i < count; ++i)
        ASSERT_EQ(write_tiff(d / name_of(format, first + i), {page16(kW, kH, i, codecs[i % 3])}), "");
}

// Slice z holds page16(.., z0 + z).
void expect_slices(const volio::Volume& v, unsigned depth, unsigned z0 = 0) {
    ASSERT_EQ(v.spec.dims, (std::array<std::uint64_t, 3>{kW, kH, depth}));
    ASSERT_EQ(v.spec.type, volio::SampleType::u16);
    ASSERT_EQ(v.spec.frames, 1u);
    const std::size_t slice = std::size_t{kW} * kH * 2;
    std::size_t bad = 0;
    for (unsigned z = 0; z < depth; ++z) {
        const PageSpec want = page16(kW, kH, z0 + z);
        bad += std::memcmp(v.frames[0].data() + z * slice, want.samples.data(), slice) != 0;
    }
    EXPECT_EQ(bad, 0u);
}

TEST(TiffSeries, FolderAndPatternReadOnePagePerFile) {
    TempDir d;
    make_series(d, "cut%03d.tif", 1, 5);
    auto f = volio::open(d.path().string());
    ASSERT_TRUE(f.ok()) << f.error().to_string();
    EXPECT_EQ(f->format->name, "tiff");
    auto fv = f->read_all();
    ASSERT_TRUE(fv.ok()) << fv.error().to_string();
    expect_slices(*fv, 5);
    // Slice ranges agree with the whole frame.
    std::vector<std::byte> mid(2 * f->spec.bytes_per_slice());
    ASSERT_TRUE(f->reader->read_slices(0, 2, 4, mid).ok());
    EXPECT_EQ(std::memcmp(mid.data(), fv->frames[0].data() + 2 * f->spec.bytes_per_slice(), mid.size()), 0);

    auto p = volio::read((d / "cut%03d.tif").string());
    ASSERT_TRUE(p.ok()) << p.error().to_string();
    expect_slices(*p, 5);
    std::string count;
    for (const auto& [k, v] : p->spec.metadata)
        if (k == "series.count") count = v;
    EXPECT_EQ(count, "5");
}

TEST(TiffSeries, NumericOrderNamedFileAloneAndSeriesOf) {
    TempDir d;
    make_series(d, "a%u.tiff", 8, 4);  // a8 .. a11: 9 before 10
    auto v = volio::read(d.path().string());
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    expect_slices(*v, 4);

    auto one = volio::read((d / "a10.tiff").string());
    ASSERT_TRUE(one.ok()) << one.error().to_string();
    expect_slices(*one, 1, 2);  // a10 holds page 2

    volio::ReadOptions o;
    o.options = {{"series-of", "yes"}};
    auto m = volio::open((d / "a10.tiff").string(), o);
    ASSERT_TRUE(m.ok()) << m.error().to_string();
    ASSERT_EQ(m->reader->notes().size(), 1u);
    EXPECT_EQ(m->reader->notes()[0].code, "series-from-member");
    auto mv = m->read_all();
    ASSERT_TRUE(mv.ok()) << mv.error().to_string();
    expect_slices(*mv, 4);
}

TEST(TiffSeries, GapsOddSlicesAndMultiPageMembersRefusedByName) {
    TempDir gap;
    make_series(gap, "g%02d.tif", 0, 2);
    ASSERT_EQ(write_tiff(gap / "g03.tif", {page16(kW, kH, 3)}), "");
    auto g = volio::open(gap.path().string());
    ASSERT_FALSE(g.ok());
    EXPECT_EQ(g.error().code, Errc::corrupt);
    EXPECT_NE(g.error().to_string().find("missing slice 'g02.tif'"), std::string::npos) << g.error().to_string();

    TempDir odd;
    make_series(odd, "o%d.tif", 0, 2);
    ASSERT_EQ(write_tiff(odd / "o2.tif", {page16(kW, kH + 1, 2)}), "");
    auto o = volio::open((odd / "o%d.tif").string());
    ASSERT_FALSE(o.ok());
    EXPECT_EQ(o.error().code, Errc::corrupt);
    EXPECT_NE(o.error().to_string().find("o2.tif"), std::string::npos) << o.error().to_string();
    EXPECT_NE(o.error().message.find("slice 2 is 9x8, 1 channel uint16"), std::string::npos) << o.error().to_string();

    TempDir multi;
    make_series(multi, "m%d.tif", 0, 1);
    ASSERT_EQ(write_tiff(multi / "m1.tif", {page16(kW, kH, 1), page16(kW, kH, 2)}), "");
    auto m = volio::open(multi.path().string());
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.error().code, Errc::unsupported);
    EXPECT_NE(m.error().to_string().find("m1.tif"), std::string::npos) << m.error().to_string();
    EXPECT_NE(m.error().message.find("holds 2 pages"), std::string::npos) << m.error().to_string();
    // Named alone, the multi-page file is its own stack.
    auto alone = volio::read((multi / "m1.tif").string());
    ASSERT_TRUE(alone.ok()) << alone.error().to_string();
    expect_slices(*alone, 2, 1);
}

}  // namespace
