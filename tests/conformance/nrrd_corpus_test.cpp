// Real Nrrd files (corpus/real/nrrd) open with the facts of corpus/real/MANIFEST.md
// and decode to the bytes teem's own `unu` gives; the Virvo-written .nrd files
// (corpus/virvo) decode to the MANIFEST's decoded SHA-256.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::test::corpus_dir;
using volio::test::volume_sha256;

std::vector<double> numbers(const std::string& cell) {
    std::istringstream in(cell);
    std::vector<double> out;
    double v = 0;
    while (in >> v) out.push_back(v);
    return out;
}

// The Nrrd `space origin` (centre of the first voxel) back from the model's centre.
std::array<double, 3> first_voxel_centre(const volio::Spec& s) {
    std::array<double, 3> o{};
    for (int j = 0; j < 3; ++j) {
        o[j] = s.position[j];
        for (int i = 0; i < 3; ++i)
            o[j] -= s.orientation[3 * i + j] * s.spacing[i] * (static_cast<double>(s.dims[i]) - 1) / 2;
    }
    return o;
}

std::vector<volio::test::ManifestRow> nrrd_rows(std::string& problem) {
    std::vector<volio::test::ManifestRow> out;
    for (auto& r : volio::test::read_manifest_table(corpus_dir() / "real" / "MANIFEST.md",
                                                    {"path", "format", "x", "y", "z", "t", "c", "dtype",
                                                     "spacing", "origin", "notes"},
                                                    problem))
        if (r["format"] == "nrrd") out.push_back(r);
    return out;
}

bool have_unu() { return std::system("teem-unu about > /dev/null 2>&1") == 0; }

TEST(NrrdCorpus, EveryRealFileOpensWithTheManifestFacts) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto rows = nrrd_rows(problem);
    ASSERT_TRUE(problem.empty()) << problem;
    ASSERT_GE(rows.size(), 19u);
    int refused = 0;
    for (auto& r : rows) {
        SCOPED_TRACE(r["path"]);
        const fs::path p = corpus_dir() / "real" / r["path"];
        ASSERT_TRUE(fs::exists(p));
        auto ov = volio::open(p.string());
        if (r["notes"].find("EXPECT_ERROR") != std::string::npos) {
            ASSERT_FALSE(ov.ok());
            EXPECT_EQ(ov.error().code, volio::Errc::corrupt);
            EXPECT_NE(ov.error().message.find("byte skip"), std::string::npos) << ov.error().message;
            ++refused;
            continue;
        }
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        const volio::Spec& s = ov->spec;
        EXPECT_EQ(ov->format, volio::find_format("nrrd"));
        EXPECT_EQ(s.dims[0], std::stoull(r["x"]));
        EXPECT_EQ(s.dims[1], std::stoull(r["y"]));
        EXPECT_EQ(s.dims[2], std::stoull(r["z"]));
        EXPECT_EQ(s.frames, std::stoull(r["t"]));
        EXPECT_EQ(s.channel_count(), std::stoull(r["c"]));
        EXPECT_STREQ(volio::sample_type_name(s.type), r["dtype"].c_str());
        const auto spacing = numbers(r["spacing"]);
        ASSERT_FALSE(spacing.empty());
        for (std::size_t i = 0; i < spacing.size(); ++i) EXPECT_NEAR(s.spacing[i], spacing[i], 1e-5) << "axis " << i;
        const auto origin = numbers(r["origin"]);
        const auto o = first_voxel_centre(s);
        for (std::size_t i = 0; i < origin.size(); ++i) EXPECT_NEAR(o[i], origin[i], 1e-5) << "axis " << i;
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
    }
    EXPECT_EQ(refused, 1);
}

TEST(NrrdCorpus, BallVariantsAllDecodeToTheSameVoxels) {
    VOLIO_REQUIRE_CORPUS();
    const fs::path dir = corpus_dir() / "real" / "nrrd";
    auto ref = volio::read((dir / "BallBinary30x30x30.nrrd").string());
    ASSERT_TRUE(ref.ok()) << ref.error().to_string();
    // A binary ball: 0 outside, 257 inside (teem-unu minmax: 0, 257), 14328 voxels in.
    auto s = ref->samples<std::int16_t>(0);
    EXPECT_EQ(s[0], 0);
    EXPECT_EQ(s[15 + 30 * (15 + 30 * 15)], 257);
    EXPECT_EQ(std::count(s.begin(), s.end(), 257), 14328);
    EXPECT_EQ(std::count(s.begin(), s.end(), 0), 27000 - 14328);
    const std::string want = volume_sha256(*ref);
    for (const char* name : {"BallBinary30x30x30.nhdr", "BallBinary30x30x30_bz2.nrrd", "BallBinary30x30x30_gz.nrrd",
                             "BallBinary30x30x30_gz_byteskip_minus_one.nrrd", "BallBinary30x30x30_gz_lineskip.nrrd",
                             "BallBinary30x30x30_byteskip_minus_one.nhdr",
                             "BallBinary30x30x30_byteskip_minus_one_nifti.nhdr"}) {
        SCOPED_TRACE(name);
        auto v = volio::read((dir / name).string());
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        EXPECT_EQ(volume_sha256(*v), want);
    }
    // The pynrrd file's "byte skip:= -1" is a key/value pair, not the field.
    auto spec = volio::read_spec((dir / "BallBinary30x30x30_gz_byteskip_minus_one.nrrd").string());
    ASSERT_TRUE(spec.ok());
    bool found = false;
    for (const auto& [k, val] : spec->metadata) found |= k == "byte skip" && val == " -1";
    EXPECT_TRUE(found);
}

TEST(NrrdCorpus, KeyValuePairsAndCommentsAreKept) {
    VOLIO_REQUIRE_CORPUS();
    auto spec = volio::read_spec((corpus_dir() / "real" / "nrrd" / "test_customFields.nrrd").string());
    ASSERT_TRUE(spec.ok()) << spec.error().to_string();
    auto get = [&](const std::string& k) {
        for (const auto& [mk, mv] : spec->metadata)
            if (mk == k) return mv;
        return std::string("<missing>");
    };
    EXPECT_EQ(get("int"), " 24");
    EXPECT_EQ(get("string"), " This is a long string of information that is important.");
    EXPECT_EQ(get("double matrix"), " (1.2,0.3,0) (0,1.5,0) (0,-0.55,1.6)");
    EXPECT_EQ(get("nrrd:comment"), "Complete NRRD file format specification at:");
    EXPECT_EQ(spec->compression, "text");
}

// Every readable real file decodes to exactly the bytes `teem-unu save -e raw` writes.
TEST(NrrdCorpus, DecodedBytesEqualTeemUnu) {
    VOLIO_REQUIRE_CORPUS();
    if (!have_unu()) GTEST_SKIP() << "teem-unu not installed (Debian package teem-apps); skipping";
    std::string problem;
    auto rows = nrrd_rows(problem);
    ASSERT_TRUE(problem.empty()) << problem;
    volio::test::TempDir tmp;
    for (auto& r : rows) {
        if (r["notes"].find("EXPECT_ERROR") != std::string::npos) continue;
        SCOPED_TRACE(r["path"]);
        const fs::path p = corpus_dir() / "real" / r["path"];
        const fs::path out = tmp / "unu.raw";
        // -e raw with little endian: the same layout as volio's host-order samples here.
        const std::string cmd = "teem-unu save -i '" + p.string() + "' -f nrrd -e raw -en little -o '" +
                                (tmp / "unu.nhdr").string() + "' > /dev/null 2>&1";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        auto unu = volio::read((tmp / "unu.nhdr").string());
        ASSERT_TRUE(unu.ok()) << unu.error().to_string();
        auto v = volio::read(p.string());
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        EXPECT_TRUE(volio::test::same_voxels(*v, *unu));
    }
}

// Virvo's .nrd files: the MANIFEST's decoded SHA-256 is what Teem reads, i.e.
// the header taken at its word (`endian: big`). Virvo writes native little-endian
// bytes under that label; the reader option nrrd-endian=little gets Virvo's data back.
TEST(NrrdCorpus, VirvoNrdFilesDecodeToTheManifestChecksums) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto table = volio::test::read_manifest_table(corpus_dir() / "virvo" / "MANIFEST.md",
                                                  {"file", "vox", "frames", "bpc", "ch", "decoded SHA-256", "file SHA-256"},
                                                  problem);
    ASSERT_TRUE(problem.empty()) << problem;
    std::map<std::string, std::string> file_sha;
    for (auto& r : table) file_sha[r["file"]] = volio::test::manifest_sha(r["file SHA-256"]);
    int checked = 0;
    for (auto& r : table) {
        const std::string& f = r["file"];
        if (f.size() < 4 || f.compare(f.size() - 4, 4, ".nrd") != 0) continue;
        const std::string sha = volio::test::manifest_sha(r["decoded SHA-256"]);
        if (sha.empty()) continue;  // not written
        SCOPED_TRACE(f);
        auto ov = volio::open((corpus_dir() / "virvo" / f).string());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(volio::sample_size(ov->spec.type), std::stoull(r["bpc"]));
        EXPECT_EQ(ov->spec.channel_count(), std::stoull(r["ch"]));
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        EXPECT_EQ(volume_sha256(*v), sha);
        ++checked;
    }
    EXPECT_EQ(checked, 5);

    // ramp16.nrd through the override equals Virvo's input (the raw ramp it converted).
    volio::ReadOptions o;
    o.options = {{"nrrd-endian", "little"}};
    auto ramp = volio::read((corpus_dir() / "virvo" / "ramp16.nrd").string(), o);
    ASSERT_TRUE(ramp.ok()) << ramp.error().to_string();
    EXPECT_EQ(volume_sha256(*ramp), file_sha["input/ramp16_40x32x24.bin"]);
    // rgb8.nrd holds 3x the declared bytes: the first third is read, the rest noted.
    auto rgb = volio::open((corpus_dir() / "virvo" / "rgb8.nrd").string());
    ASSERT_TRUE(rgb.ok());
    ASSERT_EQ(rgb->reader->notes().size(), 1u);
    EXPECT_EQ(rgb->reader->notes()[0].code, "trailing-bytes");
    // sphere8.nrd's spacings land on the model.
    auto sphere = volio::read_spec((corpus_dir() / "virvo" / "sphere8.nrd").string());
    ASSERT_TRUE(sphere.ok());
    EXPECT_EQ(sphere->spacing, (std::array<double, 3>{0.5, 1.0, 2.0}));
}

}  // namespace
