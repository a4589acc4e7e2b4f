// volio validate: verdicts, notes, --strict, --json, exit codes over several files.
#include <cmath>
#include <fstream>
#include <limits>

#include "cli_util.h"

namespace volio::test::cli {
namespace {

namespace fs = std::filesystem;

std::string rvf_file(const TempDir& dir, const std::string& name, std::uint64_t n = 8) {
    return write_volume(dir, name, pattern_volume(n, n, n, 1, 1, SampleType::u8));
}

std::string with_trailing_bytes(const TempDir& dir, const std::string& name) {
    std::string p = rvf_file(dir, name);
    std::ofstream f(p, std::ios::binary | std::ios::app);
    f << "JUNK!!";
    return p;
}

TEST(ValidateCli, GoodFileIsOk) {
    TempDir dir;
    std::string p = rvf_file(dir, "ok.rvf");
    auto r = run_cli({"validate", p});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, p + ": ok (rvf, 8x8x8, 1 frame)\n");
    EXPECT_EQ(r.err, "");
}

TEST(ValidateCli, TruncatedIsCorrupt) {
    TempDir dir;
    std::string p = rvf_file(dir, "t.rvf", 32);
    fs::resize_file(p, 1000);
    auto r = run_cli({"validate", p});
    EXPECT_EQ(r.exit_code, 5);
    EXPECT_TRUE(r.out.starts_with(p + ": FAILED: offset 6: ")) << r.out;
}

TEST(ValidateCli, ErrorCodesOfBrokenFiles) {
    TempDir dir;
    EXPECT_EQ(run_cli({"validate", (dir / "missing.rvf").string()}).exit_code, 3);
    std::string g = (dir / "garbage.dat").string();
    write_file_bytes(g, std::vector<std::byte>(100, std::byte{0xFF}));
    EXPECT_EQ(run_cli({"validate", g}).exit_code, 4);
    std::string big = rvf_file(dir, "big.rvf", 32);
    auto r = run_cli({"validate", big, "--max-memory", "1K"});
    EXPECT_EQ(r.exit_code, 6);
    EXPECT_TRUE(contains(r.out, "--max-memory")) << r.out;
}

TEST(ValidateCli, StrictFailsOnNotes) {
    TempDir dir;
    std::string p = with_trailing_bytes(dir, "tb.rvf");
    auto plain = run_cli({"validate", p});
    EXPECT_EQ(plain.exit_code, 0) << plain.out;
    EXPECT_TRUE(contains(plain.out, p + ": ok (rvf, 8x8x8, 1 frame)\n")) << plain.out;
    EXPECT_TRUE(contains(plain.out, "  warning: trailing-bytes (offset 518): 6 bytes")) << plain.out;
    auto strict = run_cli({"validate", "--strict", p});
    EXPECT_EQ(strict.exit_code, 1) << strict.out;
    EXPECT_TRUE(contains(strict.out, p + ": FAILED: 1 note under --strict")) << strict.out;
    EXPECT_TRUE(contains(strict.out, "  error: trailing-bytes")) << strict.out;
    // A clean file passes --strict.
    EXPECT_EQ(run_cli({"validate", "--strict", rvf_file(dir, "clean.rvf")}).exit_code, 0);
}

TEST(ValidateCli, JsonProblems) {
    TempDir dir;
    std::string p = with_trailing_bytes(dir, "tb.rvf");
    auto r = run_cli({"validate", "--json", p});
    ASSERT_EQ(r.exit_code, 0);
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["schema"].str, "volio-validate/1");
    EXPECT_EQ(j["path"].str, p);
    EXPECT_EQ(j["format"].str, "rvf");
    EXPECT_TRUE(j["ok"].b);
    ASSERT_EQ(j["problems"].size(), 1u);
    EXPECT_EQ(j["problems"][0]["code"].str, "trailing-bytes");
    EXPECT_EQ(j["problems"][0]["severity"].str, "warning");
    EXPECT_EQ(j["problems"][0]["offset"].u64(), 518u);
    EXPECT_TRUE(contains(j["problems"][0]["message"].str, "6 bytes"));

    auto s = run_cli({"validate", "--json", "--strict", p});
    EXPECT_EQ(s.exit_code, 1);
    VOLIO_PARSE_JSON(js, s.out);
    EXPECT_FALSE(js["ok"].b);
    EXPECT_EQ(js["exit_code"].u64(), 1u);
    EXPECT_EQ(js["problems"][0]["severity"].str, "error");

    std::string t = rvf_file(dir, "t.rvf", 32);
    fs::resize_file(t, 1000);
    auto c = run_cli({"validate", "--json", t});
    EXPECT_EQ(c.exit_code, 5);
    VOLIO_PARSE_JSON(jc, c.out);
    EXPECT_FALSE(jc["ok"].b);
    EXPECT_TRUE(jc["format"].is_null());  // the library does not say which reader failed
    ASSERT_EQ(jc["problems"].size(), 1u);
    EXPECT_EQ(jc["problems"][0]["code"].str, "corrupt");
    EXPECT_EQ(jc["problems"][0]["severity"].str, "error");
    EXPECT_EQ(jc["problems"][0]["offset"].u64(), 6u);
}

TEST(ValidateCli, SeveralFilesAllReportedFirstFailureDecides) {
    TempDir dir;
    std::string ok = rvf_file(dir, "ok.rvf");
    std::string missing = (dir / "missing.rvf").string();
    std::string t = rvf_file(dir, "t.rvf", 32);
    fs::resize_file(t, 1000);
    auto r = run_cli({"validate", ok, missing, t});
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_TRUE(contains(r.out, ok + ": ok")) << r.out;
    EXPECT_TRUE(contains(r.out, missing + ": FAILED: cannot open")) << r.out;
    EXPECT_TRUE(contains(r.out, t + ": FAILED: offset 6")) << r.out;

    auto j = run_cli({"validate", "--json", t, ok, missing});
    EXPECT_EQ(j.exit_code, 5);
    VOLIO_PARSE_JSON(a, j.out);
    ASSERT_TRUE(a.is_array());
    ASSERT_EQ(a.size(), 3u);
    EXPECT_FALSE(a[0]["ok"].b);
    EXPECT_TRUE(a[1]["ok"].b);
    EXPECT_EQ(a[2]["problems"][0]["code"].str, "cannot_open");
}

TEST(ValidateCli, NanAndInfSamplesAreNotes) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    Volume v = pattern_volume(4, 3, 2, 2, 1, SampleType::f32);
    auto s = v.samples<float>(1);
    s[5] = std::numeric_limits<float>::quiet_NaN();
    s[7] = std::numeric_limits<float>::quiet_NaN();
    s[9] = std::numeric_limits<float>::infinity();
    std::string p = (dir / "f.avf").string();
    if (!volio::write(v, p).ok()) GTEST_SKIP() << "the AVF writer does not take NaN";
    auto back = volio::read(p);
    if (!back.ok() || !std::isnan(back->samples<float>(1)[5]))
        GTEST_SKIP() << "AVF does not keep NaN";

    auto r = run_cli({"validate", "--json", p});
    EXPECT_EQ(r.exit_code, 0) << r.out;
    VOLIO_PARSE_JSON(j, r.out);
    ASSERT_EQ(j["problems"].size(), 2u) << r.out;
    EXPECT_EQ(j["problems"][0]["code"].str, "nan-samples");
    EXPECT_EQ(j["problems"][0]["message"].str,
              "2 of 48 samples are NaN (first in frame 1 at voxel (1, 1, 0))");
    EXPECT_EQ(j["problems"][1]["code"].str, "inf-samples");
    EXPECT_TRUE(contains(j["problems"][1]["message"].str, "1 of 48")) << j["problems"][1]["message"].str;
    EXPECT_EQ(run_cli({"validate", "--strict", p}).exit_code, 1);
}

TEST(ValidateCli, DecodeErrorsInVoxelDataAreFound) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    std::string p = write_volume(dir, "v.avf", pattern_volume(6, 5, 4, 2, 1, SampleType::u8));
    fs::resize_file(p, fs::file_size(p) - 30);
    ASSERT_EQ(run_cli({"info", p}).exit_code, 0);  // the header is fine
    auto r = run_cli({"validate", p});
    EXPECT_EQ(r.exit_code, 5) << r.out;
    EXPECT_TRUE(contains(r.out, ": FAILED: ")) << r.out;
}

}  // namespace
}  // namespace volio::test::cli
