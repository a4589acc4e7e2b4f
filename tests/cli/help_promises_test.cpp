// What --help and the documents promise, as the commands do it: render without
// -o prints its times, thumb offers and takes PNG only, and info's file bytes
// of a folder, a pattern or a detached header count every file read.
#include <filesystem>
#include <string>

#include "cli_util.h"

namespace volio::test::cli {
namespace {

namespace fs = std::filesystem;

std::size_t count(const std::string& s, std::string_view what) {
    std::size_t n = 0;
    for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
}

TEST(RenderWithoutOutput, PrintsWhatItDrewAndEachViewsTime) {
    const std::string in = (samples_dir() / "checker32.rvf").string();
    auto r = run_cli({"render", in, "--size", "24x16", "--turntable", "3", "--view", "10,5"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_TRUE(r.out.starts_with(in + ": shearwarp, 24x16, tf auto, read in ")) << r.out;
    EXPECT_TRUE(contains(r.out, "\nview 0 (azimuth 10, elevation 5): ")) << r.out;
    EXPECT_TRUE(contains(r.out, "\nview 1 (azimuth 12, elevation 5): ")) << r.out;
    EXPECT_TRUE(contains(r.out, "\nview 2 (azimuth 14, elevation 5): ")) << r.out;
    EXPECT_TRUE(contains(r.out, "\nmedian: ")) << r.out;
    EXPECT_EQ(count(r.out, "\n"), 5u) << r.out;
    EXPECT_EQ(count(r.out, " ms\n"), 5u) << r.out;  // the read, three views, the median

    // One view, no --turntable: the same, once.
    auto one = run_cli({"render", in, "--size", "16", "--mode", "mip"});
    ASSERT_EQ(one.exit_code, 0) << one.err;
    EXPECT_TRUE(one.out.starts_with(in + ": mip, 16x16, tf auto, read in ")) << one.out;
    EXPECT_TRUE(contains(one.out, "\nview 0 (azimuth 0, elevation 0): ")) << one.out;
    EXPECT_EQ(count(one.out, "\n"), 3u) << one.out;
}

TEST(RenderWithoutOutput, WritesNothingAndJsonStaysJson) {
    TempDir dir;
    const std::string in = (samples_dir() / "checker32.rvf").string();
    auto r = run_cli({"render", in, "--size", "16", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(parse_json(r.out)) << r.out;
    // With -o, nothing on stdout (the image is the result).
    auto o = run_cli({"render", in, "--size", "16", "-o", (dir / "x.png").string()});
    ASSERT_EQ(o.exit_code, 0) << o.err;
    EXPECT_EQ(o.out, "");
    EXPECT_TRUE(fs::exists(dir / "x.png"));
}

TEST(ThumbOutput, OffersOnlyWhatItWrites) {
    TempDir dir;
    const std::string in = (samples_dir() / "checker32.rvf").string();
    for (const char* name : {"o.tif", "o.exr", "o.jpg"}) {
        auto r = run_cli({"thumb", in, "-o", (dir / name).string()});
        EXPECT_EQ(r.exit_code, 2) << name;
        EXPECT_TRUE(contains(r.err, ": thumb writes PNG (-o OUT.png, or -o DIR/ for one each)")) << r.err;
        // The advice names no format that thumb refuses.
        EXPECT_FALSE(contains(r.err, "chosen by the extension")) << r.err;
        EXPECT_FALSE(fs::exists(dir / name));
    }
    auto h = run_cli({"thumb", "--help"});
    EXPECT_FALSE(contains(h.out, ".tif")) << "thumb --help offers TIFF";
    EXPECT_FALSE(contains(h.out, ".exr"));
    auto ok = run_cli({"thumb", in, "-o", (dir / "o.png").string(), "--size", "16"});
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

std::uint64_t info_file_bytes(const std::string& path) {
    auto r = run_cli({"info", path, "--json"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    auto j = parse_json(r.out);
    if (!j) return 0;
    return (*j)["file_bytes"].u64();
}

TEST(InfoFileBytes, CountsEveryFileOfASeries) {
    TempDir dir;
    const std::string in = (samples_dir() / "sphere40x32x24.rvf").string();
    fs::create_directories(dir / "slices");
    ASSERT_EQ(run_cli({"convert", in, (dir / "slices" / "s.pgm").string()}).exit_code, 0);
    std::uint64_t sum = 0;
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir / "slices")) {
        sum += fs::file_size(e.path());
        ++files;
    }
    ASSERT_EQ(files, 24u);
    // Each slice is "P5\n40 32\n255\n" and 1280 bytes.
    EXPECT_EQ(sum, 24u * (13 + 40 * 32));
    EXPECT_EQ(info_file_bytes((dir / "slices").string() + "/"), sum);
    EXPECT_EQ(info_file_bytes((dir / "slices" / "s-%02d.pgm").string()), sum);
    // A single file is its own size.
    EXPECT_EQ(info_file_bytes(in), fs::file_size(in));
    auto text = run_cli({"info", (dir / "slices").string()});
    EXPECT_TRUE(contains(text.out, "\nfile bytes:         " + std::to_string(sum) + "\n")) << text.out;
}

TEST(InfoFileBytes, CountsADetachedHeadersDataFile) {
    TempDir dir;
    const std::string in = (samples_dir() / "checker32.rvf").string();
    const std::string nhdr = (dir / "c.nhdr").string();
    ASSERT_EQ(run_cli({"convert", in, nhdr}).exit_code, 0);
    ASSERT_TRUE(fs::exists(dir / "c.raw"));
    EXPECT_EQ(fs::file_size(dir / "c.raw"), 32768u);
    EXPECT_EQ(info_file_bytes(nhdr), fs::file_size(nhdr) + 32768u);
}

TEST(InfoFileBytes, CountsEveryFileOfADicomSeries) {
    VOLIO_REQUIRE_CORPUS();
    const fs::path folder = corpus_dir() / "real" / "dicom" / "ct_5slices_16x16";
    if (!fs::is_directory(folder)) GTEST_SKIP() << folder << " not in the corpus";
    std::uint64_t sum = 0;
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(folder)) {
        sum += fs::file_size(e.path());
        files.push_back(e.path().string());
    }
    ASSERT_EQ(files.size(), 5u);
    EXPECT_EQ(info_file_bytes(folder.string()), sum);
    // The same files named one by one are the same input.
    std::vector<std::string> args{"info", "--json"};
    args.insert(args.end(), files.begin(), files.end());
    auto r = run_cli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = parse_json(r.out);
    ASSERT_TRUE(j);
    EXPECT_EQ((*j)["file_bytes"].u64(), sum);
}

}  // namespace
}  // namespace volio::test::cli
