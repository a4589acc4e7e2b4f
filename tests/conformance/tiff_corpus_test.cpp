// Real TIFF files (corpus/real/tiff) open with the facts of corpus/real/MANIFEST.md
// (dims, time steps, channels, type, spacing; EXPECT_ERROR rows refused), and
// Virvo's TIFF slices (corpus/virvo/slices) decode to the MANIFEST's SHA-256.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::test::corpus_dir;

bool is_tiff_name(const std::string& f) {
    auto ends = [&](const char* e) {
        const std::size_t n = std::strlen(e);
        return f.size() > n && f.compare(f.size() - n, n, e) == 0;
    };
    return ends(".tif") || ends(".tiff");
}

std::vector<double> numbers(const std::string& cell) {
    std::vector<double> out;
    std::istringstream in(cell);
    double d = 0;
    while (in >> d) out.push_back(d);
    return out;
}

std::vector<volio::test::ManifestRow> real_tiff_rows(std::string& problem) {
    std::vector<volio::test::ManifestRow> out;
    for (auto& r : volio::test::read_manifest_table(corpus_dir() / "real" / "MANIFEST.md",
                                                    {"path", "format", "x", "y", "z", "t", "c", "dtype", "spacing", "notes"},
                                                    problem))
        if (r["format"] == "tiff") out.push_back(r);
    return out;
}

TEST(TiffCorpus, EveryRealTiffOpensWithTheManifestFacts) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto rows = real_tiff_rows(problem);
    ASSERT_TRUE(problem.empty()) << problem;
    ASSERT_EQ(rows.size(), 11u);  // the folder's files, as MANIFEST.md lists them
    for (auto& r : rows) {
        SCOPED_TRACE(r["path"]);
        const fs::path file = corpus_dir() / "real" / r["path"];
        if (r["notes"].find("EXPECT_ERROR") != std::string::npos) {
            auto v = volio::read(file.string());
            EXPECT_FALSE(v.ok());
            if (!v.ok()) {
                EXPECT_FALSE(v.error().message.empty());
            }
            continue;
        }
        auto v = volio::read(file.string());
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        const volio::Spec& s = v->spec;
        EXPECT_EQ(s.dims[0], std::stoull(r["x"]));
        EXPECT_EQ(s.dims[1], std::stoull(r["y"]));
        EXPECT_EQ(s.dims[2], std::stoull(r["z"]));
        EXPECT_EQ(s.frames, std::stoull(r["t"]));
        EXPECT_EQ(s.channel_count(), std::stoull(r["c"]));
        EXPECT_STREQ(volio::sample_type_name(s.type), r["dtype"].c_str());
        // Spacing: the values the file declares (1/resolution); none declared: the default 1.
        auto sp = numbers(r["spacing"]);
        for (std::size_t a = 0; a < 3; ++a) {
            const double want = a < sp.size() ? sp[a] : 1.0;
            EXPECT_NEAR(s.spacing[a], want, 1e-6 * std::max(1.0, want)) << "axis " << a;
        }
    }
}

// libtiff's minisblack-1c-8b.tiff and the PGM made from it (PIL match) hold the same pixels.
TEST(TiffCorpus, MinIsBlackMatchesItsPgm) {
    VOLIO_REQUIRE_CORPUS();
    auto v = volio::read((corpus_dir() / "real/tiff/minisblack-1c-8b.tiff").string());
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    auto pgm = volio::test::read_file_bytes(corpus_dir() / "real/pnm/libtiff-minisblack-1c-8b.pgm");
    const std::string head = "P5\n157 151\n255\n";
    ASSERT_GT(pgm.size(), head.size());
    ASSERT_EQ(std::memcmp(pgm.data(), head.data(), head.size()), 0);
    ASSERT_EQ(pgm.size() - head.size(), v->frames[0].size());
    EXPECT_EQ(std::memcmp(pgm.data() + head.size(), v->frames[0].data(), v->frames[0].size()), 0);
}

// The same chessboard little- and big-endian: the same samples in the model.
TEST(TiffCorpus, ByteOrdersDecodeAlike) {
    VOLIO_REQUIRE_CORPUS();
    auto le = volio::read((corpus_dir() / "real/tiff/chessboard_GRAY_U16.tif").string());
    auto be = volio::read((corpus_dir() / "real/tiff/chessboard_GRAY_U16B.tif").string());
    ASSERT_TRUE(le.ok() && be.ok());
    EXPECT_TRUE(volio::test::same_voxels(*le, *be));
    auto s = le->samples<std::uint16_t>(0);
    std::uint16_t lo = 65535, hi = 0;
    for (auto x : s) lo = std::min(lo, x), hi = std::max(hi, x);
    EXPECT_LT(lo, hi);  // a chessboard, not a flat page
}

// quad-tile.jpg.tiff is JPEG (YCbCr, tiled) of the picture quad-lzw-compat.tiff holds losslessly.
TEST(TiffCorpus, JpegTilesAreCloseToTheLzwStrips) {
    VOLIO_REQUIRE_CORPUS();
    auto jpg = volio::read((corpus_dir() / "real/tiff/quad-tile.jpg.tiff").string());
    auto lzw = volio::read((corpus_dir() / "real/tiff/quad-lzw-compat.tiff").string());
    ASSERT_TRUE(jpg.ok()) << jpg.error().to_string();
    ASSERT_TRUE(lzw.ok()) << lzw.error().to_string();
    ASSERT_EQ(jpg->frames[0].size(), lzw->frames[0].size());
    double err = 0;
    const std::size_t n = jpg->frames[0].size();
    for (std::size_t i = 0; i < n; ++i)
        err += std::abs(std::to_integer<int>(jpg->frames[0].data()[i]) - std::to_integer<int>(lzw->frames[0].data()[i]));
    EXPECT_LT(err / static_cast<double>(n), 6.0);
}

TEST(TiffCorpus, BlobsImageJStackAndPaletteTable) {
    VOLIO_REQUIRE_CORPUS();
    auto s = volio::read_spec((corpus_dir() / "real/tiff/blobs_3d_fiji_skeleton.tif").string());
    ASSERT_TRUE(s.ok());
    bool imagej = false;
    for (auto& kv : s->metadata) imagej |= kv.first == "imagej";
    EXPECT_TRUE(imagej);
    auto p = volio::read_spec((corpus_dir() / "real/tiff/palette-1c-8b.tiff").string());
    ASSERT_TRUE(p.ok());
    ASSERT_EQ(p->transfer_functions.size(), 1u);
    EXPECT_EQ(p->transfer_functions[0].table_entries(), 256u);
    volio::ReadOptions o;
    o.options = {{"expand-palette", "1"}};
    auto rgb = volio::read((corpus_dir() / "real/tiff/palette-1c-8b.tiff").string(), o);
    auto idx = volio::read((corpus_dir() / "real/tiff/palette-1c-8b.tiff").string());
    ASSERT_TRUE(rgb.ok() && idx.ok());
    ASSERT_EQ(rgb->spec.channel_count(), 3u);
    const auto& table = idx->spec.transfer_functions[0].table;
    for (std::size_t i = 0; i < idx->frames[0].size(); ++i) {
        const std::size_t k = std::to_integer<std::size_t>(idx->frames[0].data()[i]);
        for (int c = 0; c < 3; ++c)
            ASSERT_EQ(std::to_integer<unsigned>(rgb->frames[0].data()[3 * i + c]), table[4 * k + c]) << i;
    }
}

TEST(TiffCorpus, VirvoSlicesDecodeToTheManifestSha) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto rows = volio::test::read_manifest_table(corpus_dir() / "virvo" / "MANIFEST.md",
                                                 {"file", "vox", "ch", "decoded SHA-256"}, problem);
    ASSERT_TRUE(problem.empty()) << problem;
    int checked = 0;
    for (auto& r : rows) {
        if (!is_tiff_name(r["file"])) continue;
        const std::string sha = volio::test::manifest_sha(r["decoded SHA-256"]);
        if (sha.empty()) continue;
        SCOPED_TRACE(r["file"]);
        auto v = volio::read((corpus_dir() / "virvo" / r["file"]).string());
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        unsigned long long w = 0, h = 0, d = 0;
        ASSERT_EQ(std::sscanf(r["vox"].c_str(), "%llu x %llu x %llu", &w, &h, &d), 3);
        EXPECT_EQ(v->spec.dims, (std::array<std::uint64_t, 3>{w, h, d}));
        EXPECT_EQ(v->spec.channel_count(), std::stoull(r["ch"]));
        EXPECT_EQ(volio::test::volume_sha256(*v), sha);
        // Virvo writes 72 dpi: 1/72 inch per pixel, as its own reader reports (0.000353 m).
        EXPECT_NEAR(v->spec.spacing[0] * 0.0254, 0.000353, 1e-6);
        ++checked;
    }
    EXPECT_EQ(checked, 5);
}

}  // namespace
