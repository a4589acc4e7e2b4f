// Every RVF file of the Virvo corpus decodes to the bytes Virvo decoded
// (corpus/virvo/MANIFEST.md, parsed at run time), and the project's own
// samples/*.rvf read and re-encode exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "formats/rvf/rvf.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::test::corpus_dir;
using volio::test::read_file_bytes;
using volio::test::volume_sha256;

// The rows of MANIFEST.md whose file was written and has a decoded checksum.
struct ManifestRow {
    std::string file;
    std::uint64_t bytes = 0;
    std::array<std::uint64_t, 3> dims{};
    std::uint64_t frames = 0;
    std::uint64_t bpc = 0;
    std::uint64_t channels = 0;
    std::string decoded_sha256;
};

std::vector<ManifestRow> parse_manifest(const fs::path& path, std::string& problem) {
    std::vector<ManifestRow> rows;
    for (auto& cells : volio::test::read_manifest_table(
             path, {"file", "bytes", "vox", "frames", "bpc", "ch", "decoded SHA-256"}, problem)) {
        ManifestRow r;
        r.file = cells["file"];
        const std::string& vox = cells["vox"];
        unsigned long long w = 0, h = 0, d = 0;
        int used = 0;
        if (std::sscanf(vox.c_str(), "%llu x %llu x %llu%n", &w, &h, &d, &used) != 3 ||
            static_cast<std::size_t>(used) != vox.size())
            continue;  // "*not written*", empty
        r.dims = {w, h, d};
        r.decoded_sha256 = volio::test::manifest_sha(cells["decoded SHA-256"]);
        if (r.decoded_sha256.empty()) continue;  // "load failed" ...
        r.bytes = std::stoull(cells["bytes"]);
        r.frames = std::stoull(cells["frames"]);
        r.bpc = std::stoull(cells["bpc"]);
        r.channels = std::stoull(cells["ch"]);
        rows.push_back(r);
    }
    return rows;
}

bool is_rvf_name(const std::string& f) {
    return f.size() > 4 && f.compare(f.size() - 4, 4, ".rvf") == 0;
}

std::vector<ManifestRow> rvf_rows(std::string& problem) {
    std::vector<ManifestRow> out;
    for (auto& r : parse_manifest(corpus_dir() / "virvo" / "MANIFEST.md", problem))
        if (is_rvf_name(r.file)) out.push_back(r);
    return out;
}

TEST(VirvoRvf, ManifestListsTheExpectedFiles) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto rows = rvf_rows(problem);
    ASSERT_TRUE(problem.empty()) << problem;
    std::vector<std::string> names;
    for (const auto& r : rows) names.push_back(r.file);
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"anim4.rvf", "aniso8.rvf", "big8.rvf",
                                               "input/checkercube.rvf", "ramp16.rvf", "rgb8.rvf",
                                               "rt_checkercube_from_xvf.rvf", "softpyramid.rvf",
                                               "sphere8.rvf"}));
    // Every .rvf on disk has a row (nothing in the folder goes untested).
    for (const auto& e : fs::recursive_directory_iterator(corpus_dir() / "virvo")) {
        if (!e.is_regular_file() || !is_rvf_name(e.path().string())) continue;
        std::string rel = fs::relative(e.path(), corpus_dir() / "virvo").generic_string();
        EXPECT_TRUE(std::binary_search(names.begin(), names.end(), rel)) << rel << " not in MANIFEST";
    }
}

TEST(VirvoRvf, EveryFileDecodesToVirvosBytes) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto rows = rvf_rows(problem);
    ASSERT_TRUE(problem.empty()) << problem;
    ASSERT_FALSE(rows.empty());
    for (const auto& r : rows) {
        SCOPED_TRACE(r.file);
        const fs::path p = corpus_dir() / "virvo" / r.file;
        ASSERT_TRUE(fs::exists(p));
        EXPECT_EQ(fs::file_size(p), r.bytes);
        EXPECT_EQ(r.bytes, volio::rvf::kHeaderBytes + r.dims[0] * r.dims[1] * r.dims[2]);

        auto ov = volio::open(p.string());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(ov->format, volio::find_format("rvf"));
        EXPECT_EQ(ov->spec.dims, r.dims);
        EXPECT_EQ(ov->spec.frames, r.frames);
        EXPECT_EQ(ov->spec.frames, 1u);
        EXPECT_EQ(ov->spec.channel_count(), r.channels);
        EXPECT_EQ(ov->spec.channel_count(), 1u);
        EXPECT_EQ(volio::sample_size(ov->spec.type), r.bpc);
        EXPECT_EQ(ov->spec.type, volio::SampleType::u8);
        EXPECT_TRUE(ov->reader->notes().empty());
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        EXPECT_EQ(volume_sha256(*v), r.decoded_sha256);

        // The same through memory, and the writer reproduces the file exactly.
        const auto bytes = read_file_bytes(p);
        auto mem = volio::open(volio::memory_source(bytes, r.file));
        ASSERT_TRUE(mem.ok()) << mem.error().to_string();
        auto mv = mem->read_all();
        ASSERT_TRUE(mv.ok());
        EXPECT_EQ(volume_sha256(*mv), r.decoded_sha256);
        volio::MemorySink sink;
        ASSERT_TRUE(volio::rvf::make_writer()->write(*mv, sink).ok());
        EXPECT_TRUE(sink.data() == bytes) << "re-encoded RVF differs from Virvo's file";
    }
}

TEST(VirvoRvf, SliceReadsMatchTheWholeFrame) {
    VOLIO_REQUIRE_CORPUS();
    const fs::path p = corpus_dir() / "virvo" / "aniso8.rvf";
    if (!fs::exists(p)) GTEST_SKIP() << p << " missing";
    auto ov = volio::open(p.string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok());
    const std::uint64_t slice = ov->spec.bytes_per_slice();
    for (std::uint64_t z = 0; z < ov->spec.dims[2]; ++z) {
        std::vector<std::byte> out(slice);
        ASSERT_TRUE(ov->reader->read_slices(0, z, z + 1, out).ok());
        EXPECT_EQ(std::memcmp(out.data(), v->frames[0].data() + z * slice, slice), 0) << "slice " << z;
    }
}

// samples/ is filled by make_samples.py; each RVF there reads as RVF and the
// writer gives back the same bytes. Skips (and creates nothing) when there are none.
TEST(SamplesRvf, EverySampleReadsAndReencodes) {
    const fs::path dir = volio::test::samples_dir();
    std::vector<fs::path> files;
    std::error_code ec;
    if (fs::is_directory(dir, ec))
        for (const auto& e : fs::directory_iterator(dir))
            if (e.is_regular_file() && is_rvf_name(e.path().string())) files.push_back(e.path());
    if (files.empty()) GTEST_SKIP() << "no samples/*.rvf yet";
    std::sort(files.begin(), files.end());
    for (const auto& p : files) {
        SCOPED_TRACE(p.string());
        const auto bytes = read_file_bytes(p);
        auto ov = volio::open(p.string());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(ov->format, volio::find_format("rvf"));
        EXPECT_TRUE(ov->reader->notes().empty());
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        volio::MemorySink sink;
        ASSERT_TRUE(volio::rvf::make_writer()->write(*v, sink).ok());
        EXPECT_TRUE(sink.data() == bytes) << "re-encoded sample differs";
    }
}

}  // namespace
