// TIFF writer: every sample type, channel count and time-step count comes
// back bit-exactly, with and without Deflate; the file is laid out as ImageJ
// writes hyperstacks (checked with libtiff itself); palettes survive.
#include <gtest/gtest.h>

#include <tiffio.h>

#include <cstring>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::SampleType;
using volio::test::TempDir;

volio::Volume with_space(volio::Volume v) {
    v.spec.spacing = {0.5, 0.25, 2.5};
    v.spec.frame_duration = 0.75;
    return v;
}

volio::Result<volio::Volume> round_trip(const volio::Volume& v, const fs::path& f, const std::string& compression) {
    volio::WriteOptions w;
    w.options = {{"compression", compression}};
    if (auto st = volio::write(v, f.string(), w); !st) return st.take_error();
    return volio::read(f.string());
}

// Through memory (no fsync per file: the suite stays fast).
volio::Result<volio::Volume> memory_round_trip(const volio::Volume& v, const std::string& compression,
                                               std::vector<std::byte>& keep) {
    auto w = volio::find_format("tiff")->make_writer();
    if (auto st = w->configure({{"compression", compression}}); !st) return st.take_error();
    volio::MemorySink sink;
    if (auto st = w->write(v, sink); !st) return st.take_error();
    keep = sink.data();
    auto ov = volio::open(volio::memory_source(keep));
    if (!ov) return ov.take_error();
    return ov->read_all();
}

TEST(TiffRoundTrip, EveryTypeChannelsAndFramesBitExact) {
    int n = 0;
    std::vector<std::byte> keep;
    for (SampleType t : volio::all_sample_types)
        for (std::uint32_t channels : {1u, 3u, 4u})
            for (std::uint64_t frames : {std::uint64_t{1}, std::uint64_t{3}})
                for (const char* comp : {"none", "deflate"}) {
                    SCOPED_TRACE(std::string(volio::sample_type_name(t)) + " c" + std::to_string(channels) + " t" +
                                 std::to_string(frames) + " " + comp);
                    volio::Volume v = with_space(volio::test::pattern_volume(13, 7, 4, frames, channels, t, ++n));
                    auto back = memory_round_trip(v, comp, keep);
                    ASSERT_TRUE(back.ok()) << back.error().to_string();
                    EXPECT_TRUE(volio::test::same_voxels(v, *back));
                    EXPECT_EQ(back->spec.compression, comp);
                    EXPECT_NEAR(back->spec.spacing[0], 0.5, 1e-6);
                    EXPECT_NEAR(back->spec.spacing[1], 0.25, 1e-6);
                    EXPECT_EQ(back->spec.spacing[2], 2.5);
                    if (frames > 1) {
                        EXPECT_EQ(back->spec.frame_duration, 0.75);
                    }
                }
}

// What Fiji and tifffile look at: page count and layout, and the description.
TEST(TiffRoundTrip, FileIsAnImageJHyperstack) {
    TempDir tmp;
    volio::Volume v = with_space(volio::test::pattern_volume(10, 6, 4, 3, 2, SampleType::u16, 7));
    v.spec.metadata = {{"unit", "micron"}};
    ASSERT_TRUE(volio::write(v, (tmp / "hs.tif").string()).ok());
    TIFF* tif = TIFFOpen((tmp / "hs.tif").c_str(), "r");
    ASSERT_NE(tif, nullptr);
    EXPECT_EQ(TIFFNumberOfDirectories(tif), 2u * 4u * 3u);
    char* d = nullptr;
    ASSERT_TRUE(TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &d));
    EXPECT_EQ(std::string(d),
              "ImageJ=1.11a\nimages=24\nchannels=2\nslices=4\nframes=3\nhyperstack=true\nmode=composite\n"
              "unit=micron\nspacing=2.5\nfinterval=0.75\nloop=false\n");
    std::uint16_t spp = 0, bits = 0, fmt = 0;
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &fmt);
    EXPECT_EQ(spp, 1);
    EXPECT_EQ(bits, 16);
    EXPECT_EQ(fmt, SAMPLEFORMAT_UINT);
    // Page 3 (index 2) is channel 0 of slice 1 of frame 0.
    ASSERT_TRUE(TIFFSetDirectory(tif, 2));
    std::vector<std::uint16_t> page(60);
    ASSERT_EQ(TIFFReadEncodedStrip(tif, 0, page.data(), 120), 120);
    auto s = v.samples<std::uint16_t>(0);
    for (std::size_t i = 0; i < 60; ++i) ASSERT_EQ(page[i], s[(60 + i) * 2]) << i;
    TIFFClose(tif);

    // 8-bit RGB: RGB pages, as ImageJ writes colour stacks.
    volio::Volume rgb = volio::test::pattern_volume(5, 4, 3, 1, 3, SampleType::u8, 3);
    ASSERT_TRUE(volio::write(rgb, (tmp / "rgb.tif").string()).ok());
    tif = TIFFOpen((tmp / "rgb.tif").c_str(), "r");
    ASSERT_NE(tif, nullptr);
    EXPECT_EQ(TIFFNumberOfDirectories(tif), 3u);
    std::uint16_t photometric = 0;
    TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
    EXPECT_EQ(photometric, PHOTOMETRIC_RGB);
    EXPECT_EQ(spp, 3);
    ASSERT_TRUE(TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &d));
    EXPECT_EQ(std::string(d), "ImageJ=1.11a\nimages=3\nslices=3\nunit=mm\nspacing=1\nloop=false\n");
    TIFFClose(tif);
}

TEST(TiffRoundTrip, DeflateShrinksSmoothDataAndOptionsAreChecked) {
    TempDir tmp;
    volio::Volume v = volio::test::pattern_volume(64, 64, 8, 1, 1, SampleType::u16, 1);
    auto s = v.samples<std::uint16_t>(0);
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = static_cast<std::uint16_t>(i / 64);
    ASSERT_TRUE(round_trip(v, tmp / "n.tif", "none").ok());
    auto back = round_trip(v, tmp / "d.tif", "deflate");
    ASSERT_TRUE(back.ok());
    EXPECT_TRUE(volio::test::same_voxels(v, *back));
    EXPECT_LT(fs::file_size(tmp / "d.tif") * 10, fs::file_size(tmp / "n.tif"));
    volio::WriteOptions bad;
    bad.options = {{"compression", "lzma"}};
    auto st = volio::write(v, (tmp / "x.tif").string(), bad);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, volio::Errc::usage);
    bad.options = {{"quality", "9"}};
    EXPECT_EQ(volio::write(v, (tmp / "x.tif").string(), bad).error().code, volio::Errc::usage);
}

TEST(TiffRoundTrip, PaletteTableIsWrittenAsAColorMap) {
    TempDir tmp;
    volio::Volume v = volio::test::pattern_volume(9, 8, 2, 1, 1, SampleType::u8, 4);
    volio::TransferFunction tf;
    tf.name = "palette";
    tf.table.resize(4 * 256);
    for (unsigned i = 0; i < 256; ++i) {
        tf.table[4 * i] = static_cast<std::uint8_t>(i);
        tf.table[4 * i + 1] = static_cast<std::uint8_t>(255 - i);
        tf.table[4 * i + 2] = static_cast<std::uint8_t>(i * 3);
        tf.table[4 * i + 3] = 255;
    }
    v.spec.transfer_functions = {tf};
    auto w = volio::find_format("tiff")->make_writer();
    EXPECT_TRUE(w->drops(v.spec).empty());
    auto back = round_trip(v, tmp / "p.tif", "none");
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(v, *back));
    ASSERT_EQ(back->spec.transfer_functions.size(), 1u);
    EXPECT_EQ(back->spec.transfer_functions[0].table, tf.table);
    // A table with opacity is not a colour map: it is reported as dropped.
    v.spec.transfer_functions[0].table[3] = 0;
    auto drops = w->drops(v.spec);
    ASSERT_EQ(drops.size(), 1u);
    EXPECT_EQ(drops[0], "transfer functions (1)");
}

TEST(TiffRoundTrip, CorpusFilesReadWriteReadExactly) {
    VOLIO_REQUIRE_CORPUS();
    TempDir tmp;
    int n = 0;
    for (const auto& e : fs::directory_iterator(volio::test::corpus_dir() / "real" / "tiff")) {
        SCOPED_TRACE(e.path().filename().string());
        auto v = volio::read(e.path().string());
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        ++n;
        auto back = round_trip(*v, tmp / ("c" + std::to_string(n) + ".tif"), n % 2 ? "deflate" : "none");
        ASSERT_TRUE(back.ok()) << back.error().to_string();
        EXPECT_TRUE(volio::test::same_voxels(*v, *back));
        EXPECT_EQ(back->spec.transfer_functions, v->spec.transfer_functions);
    }
    EXPECT_EQ(n, 11);
}

TEST(TiffRoundTrip, WritesToMemoryThroughTheFormat) {
    volio::Volume v = volio::test::pattern_volume(7, 3, 2, 2, 2, SampleType::f32, 9);
    auto w = volio::find_format("tiff")->make_writer();
    volio::MemorySink sink;
    ASSERT_TRUE(w->write(v, sink).ok());
    auto ov = volio::open(volio::memory_source(sink.data()));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->format->name, "tiff");
    auto back = ov->read_all();
    ASSERT_TRUE(back.ok());
    EXPECT_TRUE(volio::test::same_voxels(v, *back));
}

}  // namespace
