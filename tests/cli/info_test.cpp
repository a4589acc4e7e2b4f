// volio info: text and JSON output, per-file errors and their exit codes.
#include <fstream>
#include <map>
#include <sstream>

#include "cli_util.h"

namespace volio::test::cli {
namespace {

namespace fs = std::filesystem;

// "key:   value" lines of one text block (continuation lines are skipped).
std::map<std::string, std::string> text_fields(const std::string& out) {
    std::map<std::string, std::string> m;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == ' ') continue;
        auto colon = line.find(':');
        if (colon == std::string::npos) continue;
        std::string v = line.substr(colon + 1);
        v.erase(0, v.find_first_not_of(' '));
        m.emplace(line.substr(0, colon), v);
    }
    return m;
}

std::string rvf_file(const TempDir& dir, const std::string& name, std::uint64_t x, std::uint64_t y,
                     std::uint64_t z) {
    return write_volume(dir, name, pattern_volume(x, y, z, 1, 1, SampleType::u8));
}

void truncate_to(const std::string& path, std::uintmax_t bytes) { fs::resize_file(path, bytes); }

TEST(InfoCli, TextShowsTheHeader) {
    TempDir dir;
    std::string p = rvf_file(dir, "a.rvf", 32, 16, 8);
    auto r = run_cli({"info", p});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    auto f = text_fields(r.out);
    EXPECT_EQ(f["path"], p);
    EXPECT_EQ(f["format"], "rvf");
    EXPECT_EQ(f["dims"], "32x16x8");
    EXPECT_EQ(f["frames"], "1");
    EXPECT_EQ(f["channels"], "1");
    EXPECT_EQ(f["type"], "uint8");
    EXPECT_EQ(f["spacing"], "1 1 1");
    EXPECT_EQ(f["position"], "0 0 0");
    EXPECT_EQ(f["channel 0"], "range 0 .. 255, mapped 0 .. 1");
    EXPECT_EQ(f["compression"], "none");
    EXPECT_EQ(f["transfer functions"], "0");
    EXPECT_EQ(f["icon"], "none");
    EXPECT_EQ(f["file bytes"], std::to_string(6 + 32 * 16 * 8));
    EXPECT_EQ(f["bytes per frame"], std::to_string(32 * 16 * 8));
    EXPECT_EQ(f.count("notes"), 0u);
}

TEST(InfoCli, JsonHasTheSchemaFields) {
    TempDir dir;
    std::string p = rvf_file(dir, "a.rvf", 32, 16, 8);
    auto r = run_cli({"info", "--json", p});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    ASSERT_TRUE(j.is_object());
    EXPECT_EQ(j["schema"].str, "volio-info/1");
    EXPECT_EQ(j["path"].str, p);
    EXPECT_EQ(j["format"].str, "rvf");
    ASSERT_EQ(j["dims"].size(), 3u);
    EXPECT_EQ(j["dims"][0].u64(), 32u);
    EXPECT_EQ(j["dims"][1].u64(), 16u);
    EXPECT_EQ(j["dims"][2].u64(), 8u);
    EXPECT_EQ(j["frames"].u64(), 1u);
    EXPECT_EQ(j["channels"].u64(), 1u);
    EXPECT_EQ(j["type"].str, "uint8");
    EXPECT_EQ(j["spacing"].size(), 3u);
    EXPECT_EQ(j["position"].size(), 3u);
    ASSERT_EQ(j["orientation"].size(), 9u);
    EXPECT_EQ(j["orientation"][0].num, 1.0);
    EXPECT_EQ(j["orientation"][1].num, 0.0);
    EXPECT_EQ(j["frame_duration"].num, 1.0);
    EXPECT_EQ(j["range"][0].num, 0.0);
    EXPECT_EQ(j["range"][1].num, 255.0);
    ASSERT_EQ(j["ranges"].size(), 1u);
    EXPECT_EQ(j["ranges"][0][1].num, 255.0);
    ASSERT_EQ(j["mapped"].size(), 1u);
    EXPECT_EQ(j["mapped"][0][1].num, 1.0);
    ASSERT_EQ(j["channel_names"].size(), 1u);
    EXPECT_EQ(j["channel_names"][0].str, "");
    EXPECT_EQ(j["compression"].str, "none");
    EXPECT_EQ(j["transfer_functions"].u64(), 0u);
    EXPECT_EQ(j["icon"].u64(), 0u);
    EXPECT_EQ(j["file_bytes"].u64(), 6u + 32 * 16 * 8);
    EXPECT_EQ(j["bytes_per_frame"].u64(), 32u * 16 * 8);
    EXPECT_TRUE(j["metadata"].is_object());
    EXPECT_EQ(j["metadata"].size(), 0u);
    EXPECT_TRUE(j["rescale"].is_null());
    EXPECT_TRUE(j["window"].is_null());
    ASSERT_TRUE(j["notes"].is_array());
    EXPECT_EQ(j["notes"].size(), 0u);
    EXPECT_FALSE(j.has("error"));
}

TEST(InfoCli, JsonWithTwoFilesIsAnArrayOfTwo) {
    TempDir dir;
    std::string a = rvf_file(dir, "a.rvf", 4, 4, 4), b = rvf_file(dir, "b.rvf", 5, 6, 7);
    auto r = run_cli({"info", a, "--json", b});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    ASSERT_TRUE(j.is_array());
    ASSERT_EQ(j.size(), 2u);
    EXPECT_EQ(j[0]["path"].str, a);
    EXPECT_EQ(j[1]["path"].str, b);
    EXPECT_EQ(j[1]["dims"][2].u64(), 7u);
}

TEST(InfoCli, TextWithTwoFilesHasTwoBlocks) {
    TempDir dir;
    std::string a = rvf_file(dir, "a.rvf", 4, 4, 4), b = rvf_file(dir, "b.rvf", 5, 6, 7);
    auto r = run_cli({"info", a, b});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto blank = r.out.find("\n\n");
    ASSERT_NE(blank, std::string::npos) << r.out;
    EXPECT_EQ(text_fields(r.out.substr(0, blank))["dims"], "4x4x4");
    EXPECT_EQ(text_fields(r.out.substr(blank + 2))["dims"], "5x6x7");
}

TEST(InfoCli, MissingFileIsCannotOpenAndNamesThePath) {
    TempDir dir;
    std::string p = (dir / "does-not-exist.rvf").string();
    auto r = run_cli({"info", p});
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_EQ(r.out, "");
    EXPECT_TRUE(contains(r.err, "volio info: " + p + ": ")) << r.err;
}

TEST(InfoCli, GarbageIsUnknownFormat) {
    TempDir dir;
    std::string p = (dir / "garbage.bin").string();
    write_file_bytes(p, std::vector<std::byte>(300, std::byte{0xFF}));
    auto r = run_cli({"info", p});
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_TRUE(contains(r.err, p)) << r.err;
}

TEST(InfoCli, TruncatedRvfIsCorruptWithAnOffset) {
    TempDir dir;
    std::string p = rvf_file(dir, "t.rvf", 32, 32, 32);
    truncate_to(p, 1000);
    auto r = run_cli({"info", p});
    EXPECT_EQ(r.exit_code, 5) << r.err;
    EXPECT_TRUE(contains(r.err, "offset")) << r.err;
    EXPECT_TRUE(contains(r.err, p)) << r.err;
}

TEST(InfoCli, JsonErrorIsAnObjectPerFile) {
    TempDir dir;
    std::string ok = rvf_file(dir, "ok.rvf", 4, 4, 4);
    std::string t = rvf_file(dir, "t.rvf", 32, 32, 32);
    truncate_to(t, 1000);
    std::string missing = (dir / "missing.rvf").string();
    auto r = run_cli({"info", "--json", ok, t, missing});
    EXPECT_EQ(r.exit_code, 5);  // the first failing file decides
    VOLIO_PARSE_JSON(j, r.out);
    ASSERT_EQ(j.size(), 3u);
    EXPECT_FALSE(j[0].has("error"));
    EXPECT_EQ(j[1]["schema"].str, "volio-info/1");
    EXPECT_EQ(j[1]["path"].str, t);
    EXPECT_EQ(j[1]["error"]["code"].str, "corrupt");
    EXPECT_EQ(j[1]["error"]["offset"].u64(), 6u);
    EXPECT_TRUE(contains(j[1]["error"]["message"].str, "truncated")) << j[1]["error"]["message"].str;
    EXPECT_EQ(j[2]["error"]["code"].str, "cannot_open");
    EXPECT_TRUE(j[2]["error"]["offset"].is_null());
    // Errors also go to stderr, one line per failing file.
    EXPECT_TRUE(contains(r.err, t)) << r.err;
    EXPECT_TRUE(contains(r.err, missing)) << r.err;
}

// info reads no voxel: the memory limit is reported, not enforced (validate keeps it).
TEST(InfoCli, MaxMemoryIsReportedNotEnforced) {
    TempDir dir;
    std::string p = rvf_file(dir, "c.rvf", 32, 32, 32);  // 32 KiB of voxels
    auto r = run_cli({"info", p, "--max-memory", "1K"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    auto f = text_fields(r.out);
    EXPECT_EQ(f["dims"], "32x32x32");
    EXPECT_EQ(f["memory"], "volume needs 32.0 KiB, over the memory limit of 1.0 KiB (raise it with "
                           "--max-memory); validate and convert refuse it");
    // Exactly the size is within it, one byte less is not.
    for (const char* at : {"32K", "32768", "64G"}) {
        auto ok = run_cli({"info", p, "--max-memory", at});
        EXPECT_EQ(ok.exit_code, 0) << at;
        EXPECT_EQ(text_fields(ok.out).count("memory"), 0u) << at << "\n" << ok.out;
        EXPECT_EQ(run_cli({"validate", p, "--max-memory", at}).exit_code, 0) << at;
    }
    auto under = run_cli({"info", p, "--max-memory", "32767"});
    EXPECT_EQ(under.exit_code, 0);
    EXPECT_EQ(text_fields(under.out)["memory"], "volume needs 32.0 KiB, over the memory limit of 32.0 KiB (raise it "
                                                "with --max-memory); validate and convert refuse it");
    auto v = run_cli({"validate", p, "--max-memory", "32767"});
    EXPECT_EQ(v.exit_code, 6) << v.out;
    EXPECT_TRUE(contains(v.out, "--max-memory")) << v.out;
    auto j = run_cli({"info", "--json", p, "--max-memory", "1K"});
    ASSERT_EQ(j.exit_code, 0) << j.err;
    VOLIO_PARSE_JSON(doc, j.out);
    EXPECT_EQ(doc["bytes_per_frame"].u64(), 32768u);
    EXPECT_TRUE(doc["over_memory_limit"].b);
    auto jok = run_cli({"info", "--json", p});
    VOLIO_PARSE_JSON(dok, jok.out);
    EXPECT_EQ(dok["over_memory_limit"].kind, JValue::Kind::boolean);
    EXPECT_FALSE(dok["over_memory_limit"].b);
}

// Every reader's header passes for info over the memory limit; validate refuses it.
TEST(InfoCli, EveryFormatsHeaderIsShownOverTheMemoryLimit) {
    TempDir dir;
    std::vector<std::string> names{"v.rvf", "v.xvf", "v.nrrd", "v.tif"};
    if (avf_available()) names.push_back("v.avf");
    for (const std::string& name : names) {
        const std::string p = write_volume(dir, name, pattern_volume(16, 16, 16, 1, 1, SampleType::u8));
        auto r = run_cli({"info", p, "--max-memory", "1K"});
        EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
        EXPECT_EQ(text_fields(r.out)["dims"], "16x16x16") << name;
        EXPECT_TRUE(contains(text_fields(r.out)["memory"], "volume needs 4.0 KiB, over the memory limit of 1.0 KiB"))
            << name << "\n" << r.out;
        EXPECT_EQ(run_cli({"validate", p, "--max-memory", "1K"}).exit_code, 6) << name;
        EXPECT_EQ(run_cli({"convert", p, (dir / ("o-" + name + ".nrrd")).string(), "--max-memory", "1K"}).exit_code, 6)
            << name;
        EXPECT_FALSE(fs::exists(dir / ("o-" + name + ".nrrd"))) << name;
    }
}

// A 40 GiB dataset (sparse here: the bytes exist but take no disk) is over the
// default memory limit (at most 32 GiB): info shows it, validate and convert refuse it.
TEST(InfoCli, AFortyGibDatasetIsShownNotRefused) {
    TempDir dir;
    const std::uint64_t voxels = std::uint64_t{4096} * 4096 * 2560;  // 40 GiB of uint8
    const std::string rvf = (dir / "big.rvf").string();
    write_file_bytes(rvf, {std::byte{0x10}, std::byte{0x00}, std::byte{0x10}, std::byte{0x00}, std::byte{0x0A},
                           std::byte{0x00}});
    fs::resize_file(rvf, 6 + voxels);
    const std::string nrrd = (dir / "big.nrrd").string();
    const std::string header = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4096 4096 2560\nencoding: raw\n\n";
    {
        std::ofstream f(nrrd, std::ios::binary);
        f << header;
    }
    fs::resize_file(nrrd, header.size() + voxels);
    for (const std::string& p : {rvf, nrrd}) {
        auto r = run_cli({"info", p});
        ASSERT_EQ(r.exit_code, 0) << p << ": " << r.err;
        auto f = text_fields(r.out);
        EXPECT_EQ(f["dims"], "4096x4096x2560") << p;
        EXPECT_EQ(f["bytes per frame"], "42949672960") << p;
        EXPECT_TRUE(f["memory"].starts_with("volume needs 40.0 GiB, over the memory limit of ")) << r.out;
        EXPECT_TRUE(f["memory"].ends_with("; validate and convert refuse it")) << r.out;
        auto j = run_cli({"info", "--json", p});
        ASSERT_EQ(j.exit_code, 0) << j.err;
        VOLIO_PARSE_JSON(doc, j.out);
        EXPECT_EQ(doc["bytes_per_frame"].u64(), voxels);
        EXPECT_TRUE(doc["over_memory_limit"].b);
        auto v = run_cli({"validate", p});
        EXPECT_EQ(v.exit_code, 6) << v.out;
        EXPECT_TRUE(contains(v.out, "volume needs 40.0 GiB, over the memory limit")) << v.out;
        const std::string out = (dir / "out.xvf").string();
        auto c = run_cli({"convert", p, out});
        EXPECT_EQ(c.exit_code, 6) << c.err;
        EXPECT_FALSE(fs::exists(out));
    }
    // The header's own sanity still holds for info: the per-axis limit, a file
    // too short for what it declares.
    const std::string wide = (dir / "wide.nrrd").string();
    {
        std::ofstream f(wide, std::ios::binary);
        f << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2000000 1 1\nencoding: raw\n\n";
    }
    auto w = run_cli({"info", wide});
    EXPECT_EQ(w.exit_code, 6) << w.err;
    EXPECT_TRUE(contains(w.err, "over the limit of 1048576 per axis")) << w.err;
    fs::resize_file(rvf, 6 + voxels - 1);
    auto cut = run_cli({"info", rvf});
    EXPECT_EQ(cut.exit_code, 5) << cut.err;
    EXPECT_TRUE(contains(cut.err, "truncated")) << cut.err;
}

TEST(InfoCli, TrailingBytesAreANote) {
    TempDir dir;
    std::string p = rvf_file(dir, "tb.rvf", 8, 8, 8);
    {
        std::ofstream f(p, std::ios::binary | std::ios::app);
        f << "extra";
    }
    auto r = run_cli({"info", "--json", p});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    ASSERT_EQ(j["notes"].size(), 1u);
    EXPECT_EQ(j["notes"][0]["code"].str, "trailing-bytes");
    EXPECT_EQ(j["notes"][0]["offset"].u64(), 6u + 512);
    EXPECT_EQ(j["file_bytes"].u64(), 6u + 512 + 5);

    auto t = run_cli({"info", p});
    EXPECT_TRUE(contains(text_fields(t.out)["notes"], "trailing-bytes (offset 518)")) << t.out;
}

TEST(InfoCli, OddFileNamesStayValidJsonAndOneLineOfText) {
    TempDir dir;
    const std::string name = std::string("we\"ird\\ name\t\x01\xff") + ".rvf";
    std::string p = rvf_file(dir, name, 2, 2, 2);
    auto r = run_cli({"info", "--json", p});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    // The invalid byte 0xFF reads back as U+FFFD; everything else as it was.
    std::string expected = (dir / "").string() + "we\"ird\\ name\t\x01\xEF\xBF\xBD.rvf";
    EXPECT_EQ(j["path"].str, expected);

    auto t = run_cli({"info", p});
    ASSERT_EQ(t.exit_code, 0) << t.err;
    std::string first_line = t.out.substr(0, t.out.find('\n'));
    EXPECT_TRUE(contains(first_line, "name\\t\\x01\\xff.rvf")) << first_line;
    for (char c : t.out) EXPECT_TRUE(c == '\n' || static_cast<unsigned char>(c) >= 0x20) << t.out;
}

TEST(InfoCli, FormatOptionPicksTheReader) {
    TempDir dir;
    std::string p = (dir / "noext").string();
    fs::rename(rvf_file(dir, "a.rvf", 3, 4, 5), p);
    auto r = run_cli({"info", "--format", "rvf", "--json", p});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["format"].str, "rvf");
    EXPECT_EQ(j["dims"][1].u64(), 4u);

    auto bad = run_cli({"info", "--format", "nosuch", p});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_TRUE(contains(bad.err, "nosuch")) << bad.err;
    EXPECT_EQ(run_cli({"info", "--format", "raw", p}).exit_code, 4);  // 66 bytes: no layout to guess

    if (!avf_available()) return;
    // An RVF with trailing bytes only weakly looks like one; named .avf it is
    // read as AVF and fails, unless --format says otherwise.
    std::string q = (dir / "really-rvf.avf").string();
    fs::rename(rvf_file(dir, "b.rvf", 3, 4, 5), q);
    {
        std::ofstream f(q, std::ios::binary | std::ios::app);
        f << "xx";
    }
    EXPECT_NE(run_cli({"info", q}).exit_code, 0);
    auto forced = run_cli({"info", "--format", "rvf", q});
    EXPECT_EQ(forced.exit_code, 0) << forced.err;
    EXPECT_EQ(text_fields(forced.out)["format"], "rvf");
}

TEST(InfoCli, ReadsNoVoxelData) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    // AVF voxels are text after the header: cut into them and only decoding fails.
    std::string p = write_volume(dir, "cut.avf", pattern_volume(6, 5, 4, 2, 1, SampleType::u8));
    fs::resize_file(p, fs::file_size(p) - 30);
    ASSERT_EQ(run_cli({"validate", p}).exit_code, 5);
    auto r = run_cli({"info", p});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(text_fields(r.out)["dims"], "6x5x4");
}

TEST(InfoCli, NumbersAreShortestRoundTrip) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    Volume v = pattern_volume(3, 3, 3, 1, 1, SampleType::u8);
    v.spec.spacing = {0.1, 0.25, 3.0};
    v.spec.frame_duration = 0.3;
    std::string p = write_volume(dir, "s.avf", v);
    auto r = run_cli({"info", "--json", p});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["spacing"][0].raw_number, "0.1");
    EXPECT_EQ(j["spacing"][1].raw_number, "0.25");
    EXPECT_EQ(j["spacing"][2].raw_number, "3");
    EXPECT_EQ(j["frame_duration"].raw_number, "0.3");
}

}  // namespace
}  // namespace volio::test::cli
