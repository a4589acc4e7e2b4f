// PGM/PPM of the shared corpus: every file of real/pnm opens with the facts of
// real/MANIFEST.md, and Virvo's own PGM/PPM slices decode to the bytes Virvo
// decoded (virvo/MANIFEST.md, "decoded SHA-256").
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

using volio::test::corpus_dir;

volio::ReadOptions one_file() {
    volio::ReadOptions o;
    o.options = {{"single-file", "yes"}};
    return o;
}

TEST(PnmCorpus, RealFilesOpenWithManifestFacts) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto rows = volio::test::read_manifest_table(corpus_dir() / "real" / "MANIFEST.md",
                                                 {"path", "format", "x", "y", "z", "t", "c", "dtype", "notes"},
                                                 problem);
    ASSERT_TRUE(problem.empty()) << problem;
    int seen = 0;
    for (auto& r : rows) {
        if (r["format"] != "pnm") continue;
        ++seen;
        SCOPED_TRACE(r["path"]);
        const auto path = corpus_dir() / "real" / r["path"];
        auto ov = volio::open(path.string(), one_file());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(ov->format->name, "pnm");
        const auto& s = ov->spec;
        EXPECT_EQ(s.dims[0], std::stoull(r["x"]));
        EXPECT_EQ(s.dims[1], std::stoull(r["y"]));
        EXPECT_EQ(s.dims[2], std::stoull(r["z"]));
        EXPECT_EQ(s.frames, std::stoull(r["t"]));
        EXPECT_EQ(s.channel_count(), std::stoul(r["c"]));
        EXPECT_STREQ(volio::sample_type_name(s.type), r["dtype"].c_str());
        // "magic=P5 maxval=4095": the maxval is the value range.
        unsigned maxval = 0;
        ASSERT_EQ(std::sscanf(r["notes"].c_str(), "magic=P%*d maxval=%u", &maxval), 1);
        EXPECT_EQ(s.channels[0].range.max, maxval);
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        for (const auto& n : ov->reader->notes()) ADD_FAILURE() << n.code << ": " << n.message;
    }
    EXPECT_EQ(seen, 9);
}

// A member of Virvo's numbered output is one slice; with series-of it brings its siblings.
TEST(PnmCorpus, VirvoSliceSeriesFromOneMember) {
    VOLIO_REQUIRE_CORPUS();
    const std::string member = (corpus_dir() / "virvo" / "slices" / "aniso8-z-1.pgm").string();
    auto alone = volio::open(member);
    ASSERT_TRUE(alone.ok()) << alone.error().to_string();
    EXPECT_EQ(alone->spec.dims, (std::array<std::uint64_t, 3>{48, 40, 1}));
    volio::ReadOptions series_of;
    series_of.options = {{"series-of", "yes"}};
    auto ov = volio::open(member, series_of);
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.dims, (std::array<std::uint64_t, 3>{48, 40, 3}));
    ASSERT_EQ(ov->reader->notes().size(), 1u);
    EXPECT_EQ(ov->reader->notes()[0].code, "series-from-member");
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
}

TEST(PnmCorpus, VirvoSlicesDecodeToVirvosBytes) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto rows = volio::test::read_manifest_table(corpus_dir() / "virvo" / "MANIFEST.md",
                                                 {"file", "vox", "ch", "bpc", "decoded SHA-256"}, problem);
    ASSERT_TRUE(problem.empty()) << problem;
    int seen = 0;
    for (auto& r : rows) {
        const std::string& f = r["file"];
        if (f.size() < 4 || (f.compare(f.size() - 4, 4, ".pgm") != 0 && f.compare(f.size() - 4, 4, ".ppm") != 0))
            continue;
        const std::string sha = volio::test::manifest_sha(r["decoded SHA-256"]);
        if (sha.empty()) continue;
        ++seen;
        SCOPED_TRACE(f);
        auto v = volio::read((corpus_dir() / "virvo" / f).string(), one_file());
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        EXPECT_EQ(v->spec.channel_count(), std::stoul(r["ch"]));
        EXPECT_EQ(volio::sample_size(v->spec.type), std::stoul(r["bpc"]));
        EXPECT_EQ(volio::test::volume_sha256(*v), sha);
    }
    EXPECT_EQ(seen, 5);
}

}  // namespace
