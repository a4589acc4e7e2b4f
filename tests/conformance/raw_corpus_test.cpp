// Headerless files of the shared corpus: real/raw opens with the MANIFEST's
// facts when the layout is stated; Virvo's .dat dumps decode to the bytes
// Virvo decoded, with the layout stated and with the guess.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "test_support.h"
#include "volio/io.h"

namespace {

using volio::test::corpus_dir;

volio::ReadOptions stated(const std::string& layout) {
    volio::ReadOptions o;
    o.format = "raw";
    o.options = {{"raw", layout}};
    return o;
}

std::string metadata(const volio::Spec& s, const std::string& key) {
    for (const auto& [k, v] : s.metadata)
        if (k == key) return v;
    return {};
}

TEST(RawCorpus, RealFilesOpenWithManifestFacts) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto rows = volio::test::read_manifest_table(corpus_dir() / "real" / "MANIFEST.md",
                                                 {"path", "x", "y", "z", "t", "c", "dtype", "notes"}, problem);
    ASSERT_TRUE(problem.empty()) << problem;
    int seen = 0;
    for (auto& r : rows) {
        if (r["path"].rfind("raw/", 0) != 0) continue;
        ++seen;
        SCOPED_TRACE(r["path"]);
        // The layout from the MANIFEST's columns; "header 62 bytes" is a skip.
        unsigned skip = 0;
        const auto h = r["notes"].find("header ");
        if (h != std::string::npos) std::sscanf(r["notes"].c_str() + h, "header %u bytes", &skip);
        std::string layout = r["x"] + "x" + r["y"] + "x" + r["z"] + "x" + r["t"] + ":" + r["dtype"] + ":c" + r["c"];
        if (skip) layout += ":skip" + std::to_string(skip);
        auto ov = volio::open((corpus_dir() / "real" / r["path"]).string(), stated(layout));
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(ov->spec.dims[0], std::stoull(r["x"]));
        EXPECT_EQ(ov->spec.dims[2], std::stoull(r["z"]));
        EXPECT_EQ(ov->spec.channel_count(), std::stoul(r["c"]));
        EXPECT_STREQ(volio::sample_type_name(ov->spec.type), r["dtype"].c_str());
        EXPECT_TRUE(ov->reader->notes().empty());  // the layout covers the file exactly
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
    }
    EXPECT_EQ(seen, 3);
}

TEST(RawCorpus, VolpackDensityVoxelsFollowTheHeader) {
    VOLIO_REQUIRE_CORPUS();
    auto v = volio::read((corpus_dir() / "real/raw/volpack_brainsmall.den").string(), stated("128x128x84:uint8:skip62"));
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    auto bytes = volio::test::read_file_bytes(corpus_dir() / "real/raw/volpack_brainsmall.den");
    ASSERT_EQ(bytes.size(), 62u + 128 * 128 * 84);
    EXPECT_EQ(volio::test::volume_sha256(*v), volio::test::sha256_hex(bytes.data() + 62, bytes.size() - 62));
}

TEST(RawCorpus, VirvoDatStatedAndGuessed) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto rows = volio::test::read_manifest_table(corpus_dir() / "virvo" / "MANIFEST.md",
                                                 {"file", "vox", "bpc", "ch", "decoded SHA-256"}, problem);
    ASSERT_TRUE(problem.empty()) << problem;
    int seen = 0, guessed = 0;
    for (auto& r : rows) {
        const std::string& f = r["file"];
        if (f.size() < 4 || f.compare(f.size() - 4, 4, ".dat") != 0) continue;
        const std::string sha = volio::test::manifest_sha(r["decoded SHA-256"]);
        unsigned long long w = 0, h = 0, d = 0;
        if (sha.empty() || std::sscanf(r["vox"].c_str(), "%llu x %llu x %llu", &w, &h, &d) != 3) continue;
        ++seen;
        SCOPED_TRACE(f);
        const char* type = r["bpc"] == "1" ? "uint8" : r["bpc"] == "2" ? "uint16" : "float32";
        const std::string layout = std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(d) + ":" +
                                   type + ":c" + r["ch"];
        const std::string path = (corpus_dir() / "virvo" / f).string();
        auto v = volio::read(path, stated(layout));
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        EXPECT_EQ(volio::test::volume_sha256(*v), sha);
        // The guess sees the same bytes whenever it finds a shape.
        auto g = volio::open(path);
        if (!g.ok()) {  // no shape fits, or several fit about equally well
            EXPECT_EQ(g.error().code, volio::Errc::unknown_format) << g.error().to_string();
            EXPECT_NE(g.error().message.find("--raw"), std::string::npos);
            continue;
        }
        ++guessed;
        EXPECT_EQ(g->format->name, "raw");
        EXPECT_FALSE(metadata(g->spec, "raw.guess").empty());
        auto gv = g->read_all();
        ASSERT_TRUE(gv.ok());
        EXPECT_EQ(volio::test::volume_sha256(*gv), sha);
    }
    EXPECT_EQ(seen, 5);
    // The two 32^3 cubes; rgb8.dat has no shape the guess tries, and ramp16.dat
    // (64x32x30 uint16, guessed 64x64x15 uint8 or 32x32x30 uint16) and float32.dat (24^3 x 4 bytes =
    // 32x32x54 uint8) fit several layouts about equally well: refused, not misread.
    EXPECT_EQ(guessed, 2);
}

TEST(RawCorpus, CheckercubeIsGuessedAsA32Cube) {
    VOLIO_REQUIRE_CORPUS();
    auto g = volio::open((corpus_dir() / "virvo" / "checkercube.dat").string());
    ASSERT_TRUE(g.ok()) << g.error().to_string();
    EXPECT_EQ(g->spec.dims, (std::array<std::uint64_t, 3>{32, 32, 32}));
    EXPECT_EQ(metadata(g->spec, "raw.guess"), "32x32x32:uint8");
    EXPECT_EQ(metadata(g->spec, "raw.confidence"), "high (90%)");
    ASSERT_EQ(g->reader->notes().size(), 1u);
    EXPECT_EQ(g->reader->notes()[0].code, "raw-guessed");
}

}  // namespace
