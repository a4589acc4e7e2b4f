// volio convert: round trips, frame/channel/type selection, fail-fast writer
// checks, --no-clobber, converting a file onto itself.
#include <cstdlib>
#include <fstream>

#include "cli_util.h"
#include "volio/ops.h"

namespace volio::test::cli {
namespace {

namespace fs = std::filesystem;

std::size_t entries_in(const TempDir& dir) {
    return static_cast<std::size_t>(
        std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()));
}

TEST(ConvertCli, RvfToRvfKeepsTheBytes) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(20, 10, 5, 1, 1, SampleType::u8));
    std::string out = (dir / "out.rvf").string();
    auto r = run_cli({"convert", in, out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");  // silent on success
    EXPECT_EQ(r.err, "");  // no progress when stderr is not a terminal
    EXPECT_EQ(read_file_bytes(out), read_file_bytes(in));
}

TEST(ConvertCli, ProgressOnATerminal) {
    // util-linux `script` gives the command a terminal; skip where it is missing.
    if (!fs::exists("/usr/bin/script")) GTEST_SKIP() << "no /usr/bin/script for a pseudo-terminal";
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    std::string in = write_volume(dir, "in.avf", pattern_volume(4, 4, 4, 3, 1, SampleType::u8));
    std::string out = (dir / "out.avf").string(), log = (dir / "log").string();
    std::string cmd = "/usr/bin/script -qec '" + std::string(VOLIO_CLI) + " convert " + in + " " + out +
                      "' /dev/null > " + log + " 2>&1 < /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    auto bytes = read_file_bytes(log);
    std::string text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    EXPECT_TRUE(contains(text, "\rreading frame 1/3\rreading frame 2/3\rreading frame 3/3\r\n"))
        << text;
    EXPECT_TRUE(fs::exists(out));
}

TEST(ConvertCli, VerboseSaysWhatItWrote) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(4, 5, 6, 1, 1, SampleType::u8));
    std::string out = (dir / "out.rvf").string();
    auto r = run_cli({"convert", "--verbose", in, out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "wrote " + out + " (rvf, 4x5x6, 1 frame, uint8, 126 bytes)\n");
}

TEST(ConvertCli, OntoItself) {
    TempDir dir;
    std::string p = write_volume(dir, "same.rvf", pattern_volume(16, 8, 4, 1, 1, SampleType::u8));
    auto before = read_file_bytes(p);
    auto r = run_cli({"convert", p, p});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(read_file_bytes(p), before);
    EXPECT_EQ(entries_in(dir), 1u);  // no temporary left behind
}

TEST(ConvertCli, OntoItselfWithAChange) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    Volume v = pattern_volume(6, 5, 4, 3, 1, SampleType::u8);
    std::string p = write_volume(dir, "same.avf", v);
    auto r = run_cli({"convert", p, p, "--frame", "1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto expected = select_frames(std::move(v), 1, 1);
    ASSERT_TRUE(expected.ok());
    EXPECT_TRUE(same_voxels(read_back(p), *expected));
    EXPECT_EQ(entries_in(dir), 1u);
}

TEST(ConvertCli, NoClobberLeavesTheOutputAlone) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    std::string out = (dir / "out.rvf").string();
    write_file_bytes(out, {std::byte{'k'}, std::byte{'e'}, std::byte{'e'}, std::byte{'p'}});
    auto r = run_cli({"convert", in, out, "--no-clobber"});
    EXPECT_EQ(r.exit_code, 9) << r.err;
    EXPECT_TRUE(contains(r.err, "--no-clobber")) << r.err;
    EXPECT_EQ(read_file_bytes(out),
              (std::vector<std::byte>{std::byte{'k'}, std::byte{'e'}, std::byte{'e'}, std::byte{'p'}}));
    // Without it the output is replaced.
    ASSERT_EQ(run_cli({"convert", in, out}).exit_code, 0);
    EXPECT_EQ(read_file_bytes(out), read_file_bytes(in));
}

TEST(ConvertCli, FrameOutOfRangeIsAUsageError) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    std::string out = (dir / "out.rvf").string();
    EXPECT_EQ(run_cli({"convert", in, out, "--frame", "0"}).exit_code, 0);
    auto r = run_cli({"convert", in, out, "--frame", "1"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "1 time step (0..0)")) << r.err;
    EXPECT_EQ(run_cli({"convert", in, out, "--frames", "0:1"}).exit_code, 2);
    EXPECT_EQ(run_cli({"convert", in, out, "--frames", "1:0"}).exit_code, 2);
    EXPECT_EQ(run_cli({"convert", in, out, "--frames", "5"}).exit_code, 2);
    EXPECT_EQ(run_cli({"convert", in, out, "--frame", "0", "--frames", "0:0"}).exit_code, 2);
    EXPECT_EQ(run_cli({"convert", in, out, "--channel", "1"}).exit_code, 2);
}

TEST(ConvertCli, FrameFromAMultiFrameFile) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    auto pattern = [] { return pattern_volume(6, 5, 4, 3, 1, SampleType::u8, 7); };
    std::string in = write_volume(dir, "in.avf", pattern());
    std::string out = (dir / "f2.rvf").string();
    auto r = run_cli({"convert", in, out, "--frame", "2"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto f2 = select_frames(pattern(), 2, 1);
    ASSERT_TRUE(f2.ok());
    EXPECT_TRUE(same_voxels(read_back(out), *f2));

    std::string out2 = (dir / "f12.avf").string();
    r = run_cli({"convert", "--frames", "1:2", in, out2});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto f12 = select_frames(pattern(), 1, 2);
    ASSERT_TRUE(f12.ok());
    EXPECT_TRUE(same_voxels(read_back(out2), *f12));

    std::string out3 = (dir / "f1end.avf").string();
    ASSERT_EQ(run_cli({"convert", "--frames", "1:", in, out3}).exit_code, 0);
    EXPECT_EQ(read_back(out3).spec.frames, 2u);
}

TEST(ConvertCli, MultiFrameToRvfSaysUseFrame) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    std::string in = write_volume(dir, "in.avf", pattern_volume(4, 4, 4, 2, 1, SampleType::u8));
    std::string out = (dir / "out.rvf").string();
    auto r = run_cli({"convert", in, out});
    EXPECT_EQ(r.exit_code, 7) << r.err;
    EXPECT_TRUE(contains(r.err, "--frame")) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

TEST(ConvertCli, ChannelSelection) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    Volume v = pattern_volume(5, 4, 3, 1, 3, SampleType::u8, 3);
    std::string in = write_volume(dir, "rgb.avf", v);
    std::string out = (dir / "g.rvf").string();
    auto r = run_cli({"convert", in, out, "--channel", "1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto g = select_channel(v, 1);
    ASSERT_TRUE(g.ok());
    EXPECT_TRUE(same_voxels(read_back(out), *g));
    r = run_cli({"convert", in, out, "--channel", "3"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "3 channels (0..2)")) << r.err;
}

TEST(ConvertCli, Uint16ToRvfNeedsType) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    std::string in = write_volume(dir, "in16.avf", pattern_volume(8, 6, 4, 1, 1, SampleType::u16));
    std::string out = (dir / "out.rvf").string();
    auto r = run_cli({"convert", in, out});
    EXPECT_EQ(r.exit_code, 7) << r.err;
    EXPECT_TRUE(contains(r.err, "--type")) << r.err;
    EXPECT_TRUE(contains(r.err, out)) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

TEST(ConvertCli, Uint16ToRvfWithTypeUint8MatchesConvertType) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    Volume v = pattern_volume(8, 6, 4, 1, 1, SampleType::u16, 11);
    std::string in = write_volume(dir, "in16.avf", v);
    std::string out = (dir / "out.rvf").string();
    auto r = run_cli({"convert", in, out, "--type", "uint8"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto expected = convert_type(read_back(in), SampleType::u8);
    ASSERT_TRUE(expected.ok());
    EXPECT_TRUE(same_voxels(read_back(out), *expected));

    // With --range the given interval is mapped, not the data's.
    r = run_cli({"convert", in, out, "--type", "u8", "--range", "0", "65535"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto ranged = convert_type(read_back(in), SampleType::u8, Range{0, 65535});
    ASSERT_TRUE(ranged.ok());
    EXPECT_TRUE(same_voxels(read_back(out), *ranged));
    EXPECT_FALSE(same_voxels(*ranged, *expected));  // the two really differ
}

TEST(ConvertCli, WriterRefusalComesBeforeReadingVoxels) {
    VOLIO_REQUIRE_AVF();
    TempDir dir;
    std::string in = write_volume(dir, "bad16.avf", pattern_volume(8, 6, 4, 1, 1, SampleType::u16));
    // Chop the end off the voxel text: the header still opens, decoding fails.
    fs::resize_file(in, fs::file_size(in) - 40);
    ASSERT_EQ(run_cli({"info", in}).exit_code, 0);
    ASSERT_EQ(run_cli({"validate", in}).exit_code, 5);
    auto r = run_cli({"convert", in, (dir / "out.rvf").string()});
    EXPECT_EQ(r.exit_code, 7) << r.err;  // not 5: the refusal needs no voxel
    r = run_cli({"convert", in, (dir / "out.jpg").string()});
    EXPECT_EQ(r.exit_code, 7) << r.err;  // image stacks are written as PNG: said from the path alone
    EXPECT_TRUE(contains(r.err, "PNG")) << r.err;
    r = run_cli({"convert", in, (dir / "out.avf").string()});
    EXPECT_EQ(r.exit_code, 5) << r.err;  // a writer that accepts: the read then fails
    EXPECT_FALSE(fs::exists(dir / "out.avf"));
}

TEST(ConvertCli, TypeTheWriterCannotHoldFailsFast) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    std::string out = (dir / "out.rvf").string();
    auto r = run_cli({"convert", in, out, "--type", "uint16"});
    EXPECT_EQ(r.exit_code, 7) << r.err;
    EXPECT_TRUE(contains(r.err, "--type uint8")) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

TEST(ConvertCli, SameTypeWithoutRangeChangesNothing) {
    TempDir dir;
    // A narrow data range: convert_type would stretch it, --type uint8 must not.
    Volume v = pattern_volume(4, 4, 4, 1, 1, SampleType::u8);
    for (auto& s : v.samples<std::uint8_t>(0)) s = static_cast<std::uint8_t>(100 + s % 10);
    std::string in = write_volume(dir, "in.rvf", v);
    std::string out = (dir / "out.rvf").string();
    ASSERT_EQ(run_cli({"convert", in, out, "--type", "uint8"}).exit_code, 0);
    EXPECT_EQ(read_file_bytes(out), read_file_bytes(in));
    ASSERT_EQ(run_cli({"convert", in, out, "--type", "uint8", "--range", "100", "110"}).exit_code, 0);
    auto expected = convert_type(v, SampleType::u8, Range{100, 110});
    ASSERT_TRUE(expected.ok());
    EXPECT_TRUE(same_voxels(read_back(out), *expected));
}

TEST(ConvertCli, RangeWithoutTypeIsAUsageError) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    auto r = run_cli({"convert", in, (dir / "out.rvf").string(), "--range", "0", "1"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "--type")) << r.err;
    EXPECT_TRUE(contains(r.err, "volio convert --help")) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.rvf"));
    EXPECT_EQ(run_cli({"convert", in, (dir / "o.rvf").string(), "--type", "uint8", "--range", "5", "5"})
                  .exit_code,
              2);
    EXPECT_EQ(run_cli({"convert", in, (dir / "o.rvf").string(), "--type", "uint8", "--range", "0", "x"})
                  .exit_code,
              2);
    EXPECT_EQ(run_cli({"convert", in, (dir / "o.rvf").string(), "--type", "uint7"}).exit_code, 2);
}

TEST(ConvertCli, OutputFormatFromExtensionOrOption) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    auto r = run_cli({"convert", in, (dir / "out.xyz").string()});
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_TRUE(contains(r.err, "--format")) << r.err;
    r = run_cli({"convert", in, (dir / "out.xyz").string(), "--format", "rvf"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(read_file_bytes(dir / "out.xyz"), read_file_bytes(in));
    r = run_cli({"convert", in, (dir / "out.raw").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(fs::file_size(dir / "out.raw"), 64u);
    EXPECT_EQ(run_cli({"convert", in, (dir / "o.rvf").string(), "--format", "nosuch"}).exit_code, 2);
}

TEST(ConvertCli, WriterOptionsReachTheWriter) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    std::string out = (dir / "out.rvf").string();
    // RVF takes no options: the writer's own refusal comes back, before reading.
    auto r = run_cli({"convert", in, out, "--option", "flavor=virvo"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "flavor")) << r.err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(run_cli({"convert", in, out, "--option", "novalue"}).exit_code, 2);
}

TEST(ConvertCli, MissingInputAndBadOutputFolder) {
    TempDir dir;
    auto r = run_cli({"convert", (dir / "nope.rvf").string(), (dir / "out.rvf").string()});
    EXPECT_EQ(r.exit_code, 3);
    std::string in = write_volume(dir, "in.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    r = run_cli({"convert", in, (dir / "no-such-dir" / "out.rvf").string()});
    EXPECT_EQ(r.exit_code, 8) << r.err;
    EXPECT_EQ(run_cli({"convert", in}).exit_code, 2);
    EXPECT_EQ(run_cli({"convert", in, "a.rvf", "b.rvf"}).exit_code, 2);
}

}  // namespace
}  // namespace volio::test::cli
