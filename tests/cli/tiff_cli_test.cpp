// The CLI on TIFF: convert both ways with writer options, --expand-palette,
// info --json, and libtiff's complaints arriving as one volio error line.
#include <string>
#include <vector>

#include "cli_util.h"
#include "tiff_test_util.h"

namespace {

namespace fs = std::filesystem;
using volio::test::run_cli;
using volio::test::TempDir;

TEST(TiffCli, ConvertToDeflateTiffAndBack) {
    TempDir tmp;
    volio::Volume v = volio::test::pattern_volume(12, 9, 5, 2, 2, volio::SampleType::u16, 3);
    ASSERT_TRUE(volio::write(v, (tmp / "in.xvf").string()).ok());
    auto r = run_cli({"convert", (tmp / "in.xvf").string(), (tmp / "out.tif").string(), "--option",
                      "compression=deflate"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto info = run_cli({"info", "--json", (tmp / "out.tif").string()});
    ASSERT_EQ(info.exit_code, 0) << info.err;
    VOLIO_PARSE_JSON(doc, info.out);
    EXPECT_EQ(doc["format"].str, "tiff");
    EXPECT_EQ(doc["compression"].str, "deflate");
    EXPECT_EQ(doc["frames"].u64(), 2u);
    EXPECT_EQ(doc["channels"].u64(), 2u);
    EXPECT_EQ(doc["dims"][2].u64(), 5u);
    r = run_cli({"convert", (tmp / "out.tif").string(), (tmp / "back.xvf").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto back = volio::read((tmp / "back.xvf").string());
    ASSERT_TRUE(back.ok());
    EXPECT_TRUE(volio::test::same_voxels(v, *back));
    // An unknown compression is a usage error that names the choices.
    r = run_cli({"convert", (tmp / "in.xvf").string(), (tmp / "x.tif").string(), "--option", "compression=lzma"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("deflate"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(tmp / "x.tif"));
}

TEST(TiffCli, ExpandPaletteGivesRgb) {
    TempDir tmp;
    volio::test::tiff::PageSpec p;
    p.width = 6;
    p.height = 4;
    p.photometric = PHOTOMETRIC_PALETTE;
    p.samples.resize(24);
    for (std::size_t i = 0; i < 24; ++i) p.samples[i] = std::byte(i * 10);
    p.colormap.resize(768);
    for (unsigned i = 0; i < 256; ++i) {
        p.colormap[i] = static_cast<std::uint16_t>(i << 8);
        p.colormap[256 + i] = static_cast<std::uint16_t>((i / 2) << 8);
        p.colormap[512 + i] = static_cast<std::uint16_t>(200 << 8);
    }
    ASSERT_EQ(volio::test::tiff::write_tiff(tmp / "pal.tif", {p}), "");
    auto info = run_cli({"info", "--json", (tmp / "pal.tif").string()});
    ASSERT_EQ(info.exit_code, 0) << info.err;
    VOLIO_PARSE_JSON(doc, info.out);
    EXPECT_EQ(doc["channels"].u64(), 1u);
    EXPECT_EQ(doc["transfer_functions"].u64(), 1u);
    auto r = run_cli({"convert", "--expand-palette", (tmp / "pal.tif").string(), (tmp / "rgb.raw").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto raw = volio::test::read_file_bytes(tmp / "rgb.raw");
    ASSERT_EQ(raw.size(), 72u);
    for (std::size_t i = 0; i < 24; ++i) {
        EXPECT_EQ(std::to_integer<unsigned>(raw[3 * i]), (i * 10) & 0xff);
        EXPECT_EQ(std::to_integer<unsigned>(raw[3 * i + 1]), ((i * 10) & 0xff) / 2);
        EXPECT_EQ(std::to_integer<unsigned>(raw[3 * i + 2]), 200u);
    }
}

TEST(TiffCli, LibtiffSaysNothingOnItsOwn) {
    TempDir tmp;
    volio::test::tiff::RawTiff t;
    t.first_ifd(16);
    t.ifd(16, volio::test::tiff::gray_page(2, 2, 8, 8, 4), 136);
    t.ifd(136, volio::test::tiff::gray_page(2, 2, 8, 8, 4), 16);
    volio::test::write_file_bytes(tmp / "loop.tif", t.bytes);
    auto r = run_cli({"info", (tmp / "loop.tif").string()});
    EXPECT_EQ(r.exit_code, 5);
    EXPECT_NE(r.err.find("IFD loop: page 2 links back to the IFD of page 1"), std::string::npos) << r.err;
    // One line: volio's, none of libtiff's own.
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    // A strip that runs past the end: libtiff's reason, inside volio's error.
    volio::test::tiff::RawTiff s;
    s.first_ifd(8);
    s.ifd(8, volio::test::tiff::gray_page(32, 32, 8, 200, 1024, COMPRESSION_ADOBE_DEFLATE), 0);
    s.grow(300);
    volio::test::write_file_bytes(tmp / "short.tif", s.bytes);
    r = run_cli({"convert", (tmp / "short.tif").string(), (tmp / "o.raw").string()});
    EXPECT_EQ(r.exit_code, 5);
    EXPECT_NE(r.err.find("short.tif"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("page 1"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace
