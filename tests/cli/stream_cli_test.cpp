// Destinations and the standard streams: "-" as stdin and stdout (read and
// written through real pipes), FIFOs, character devices and symbolic links as
// OUT, and what is refused (spec/output.md).
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include "cli_util.h"
#include "volio/ops.h"

namespace volio::test::cli {
namespace {

namespace fs = std::filesystem;

std::vector<std::byte> bytes_of(const std::string& s) {
    return {reinterpret_cast<const std::byte*>(s.data()), reinterpret_cast<const std::byte*>(s.data()) + s.size()};
}

Volume volume_from(const std::string& bytes) {
    auto data = bytes_of(bytes);
    auto ov = volio::open(memory_source(data, "stdout"));
    if (!ov) throw std::runtime_error(ov.error().to_string());
    auto v = ov->read_all();
    if (!v) throw std::runtime_error(v.error().to_string());
    return std::move(*v);
}

std::vector<std::string> names_in(const TempDir& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir.path())) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

Volume sample() { return pattern_volume(9, 7, 5, 1, 1, SampleType::u16, 3); }
Volume sample_u8() { return pattern_volume(9, 7, 5, 1, 1, SampleType::u8, 4); }

// --- stdout -------------------------------------------------------------------

TEST(StreamCli, ConvertToStdoutThroughAPipe) {
    TempDir dir;
    write_volume(dir, "in.xvf", sample());
    auto r = run_shell(dir, "\"$VOLIO\" convert in.xvf - --format nrrd | cat > piped.nrrd");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_TRUE(same_voxels(read_back((dir / "piped.nrrd").string()), sample()));
    // Redirected to a file: the same bytes, and nothing else on stdout.
    r = run_shell(dir, "\"$VOLIO\" convert in.xvf - --format nrrd");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(bytes_of(r.out), read_file_bytes(dir / "piped.nrrd"));
    EXPECT_TRUE(same_voxels(volume_from(r.out), sample()));
    EXPECT_EQ(names_in(dir), (std::vector<std::string>{"in.xvf", "piped.nrrd"}));  // no temporary
}

TEST(StreamCli, StdoutCarriesOnlyTheDataVerboseAndWarningsGoToStderr) {
    TempDir dir;
    Volume v = sample();
    v.spec.metadata.push_back({"note", "kept by XVF, not by RVF"});
    std::string in = write_volume(dir, "in.xvf", v);
    auto r = run_shell(dir, "\"$VOLIO\" convert --verbose in.xvf - --format rvf --type uint8");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.err, "volio convert: warning: -: rvf does not keep:")) << r.err;
    EXPECT_TRUE(contains(r.err, "wrote - (rvf, 9x7x5, 1 frame, uint8)\n")) << r.err;
    ASSERT_EQ(r.out.size(), 6u + 9 * 7 * 5);  // an RVF: 3 big-endian dims, then the voxels
    EXPECT_EQ(r.out.substr(0, 6), std::string("\0\x09\0\x07\0\x05", 6));
    Volume back = volume_from(r.out);
    EXPECT_EQ(back.spec.dims, (std::array<std::uint64_t, 3>{9, 7, 5}));
    EXPECT_EQ(back.spec.type, SampleType::u8);
}

TEST(StreamCli, StdoutNeedsFormat) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", sample_u8());
    auto r = run_cli({"convert", in, "-"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "needs --format")) << r.err;
    EXPECT_EQ(r.out, "");
}

TEST(StreamCli, SeveralFilesCannotGoToStdout) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", sample_u8());
    auto r = run_cli({"convert", in, "-", "--format", "nrrd", "--option", "detached=1"});
    EXPECT_EQ(r.exit_code, 7) << r.err;
    EXPECT_TRUE(contains(r.err, "volio convert: -: a detached Nrrd is two files")) << r.err;
    EXPECT_EQ(r.out, "");
    r = run_cli({"convert", in, "-", "--format", "imagestack"});
    EXPECT_EQ(r.exit_code, 7) << r.err;
    EXPECT_TRUE(contains(r.err, "image stack of 5 slices is one file per slice")) << r.err;
    EXPECT_EQ(r.out, "");
    // PGM: several slices are one stream of images, which reads back as the volume.
    r = run_cli({"convert", in, "-", "--format", "pnm"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(same_voxels(volume_from(r.out), sample_u8()));
}

TEST(StreamCli, StdoutOnATerminalIsRefused) {
    if (!fs::exists("/usr/bin/script")) GTEST_SKIP() << "no /usr/bin/script for a pseudo-terminal";
    TempDir dir;
    write_volume(dir, "in.rvf", sample_u8());
    auto r = run_shell(dir, "/usr/bin/script -qec '\"$VOLIO\" convert in.rvf - --format rvf; echo \"rc=$?\"' /dev/null");
    EXPECT_TRUE(contains(r.out, "stdout is a terminal")) << r.out;
    EXPECT_TRUE(contains(r.out, "rc=2")) << r.out;
}

// --- stdin --------------------------------------------------------------------

TEST(StreamCli, InfoAndValidateReadStdin) {
    TempDir dir;
    write_volume(dir, "in.nrrd", sample());
    auto r = run_shell(dir, "cat in.nrrd | \"$VOLIO\" info --json -");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["path"].str, "-");
    EXPECT_EQ(j["format"].str, "nrrd");
    EXPECT_EQ(j["dims"][0].u64(), 9u);
    EXPECT_EQ(j["dims"][2].u64(), 5u);
    EXPECT_EQ(j["type"].str, "uint16");
    EXPECT_EQ(j["file_bytes"].u64(), fs::file_size(dir / "in.nrrd"));

    r = run_shell(dir, "cat in.nrrd | \"$VOLIO\" validate -");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.starts_with("-: ok (nrrd, 9x7x5")) << r.out;
    // Validated against itself, read from stdin twice over (the bytes are kept).
    r = run_shell(dir, "cat in.nrrd | \"$VOLIO\" validate - --against in.nrrd");
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_TRUE(r.out.starts_with("-: ok (nrrd")) << r.out;
}

TEST(StreamCli, ConvertFromStdinToAFileAndToStdout) {
    TempDir dir;
    write_volume(dir, "in.xvf", sample());
    auto r = run_shell(dir, "cat in.xvf | \"$VOLIO\" convert - out.rvf --type uint8");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    Volume expect = read_back((dir / "in.xvf").string());
    auto u8 = convert_type(expect, SampleType::u8, std::nullopt);
    ASSERT_TRUE(u8.ok());
    EXPECT_TRUE(same_voxels(read_back((dir / "out.rvf").string()), *u8));
    // Stdin to stdout, format by content and by --format.
    r = run_shell(dir, "\"$VOLIO\" convert - - --format nrrd < in.xvf | \"$VOLIO\" convert - back.xvf");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(same_voxels(read_back((dir / "back.xvf").string()), sample()));
}

TEST(StreamCli, StdinOverTheMemoryLimitIsRefused) {
    TempDir dir;
    write_volume(dir, "in.rvf", sample_u8());  // 6 + 315 bytes
    auto r = run_shell(dir, "cat in.rvf | \"$VOLIO\" info --max-memory 320 -");
    EXPECT_EQ(r.exit_code, 6) << r.err;
    EXPECT_TRUE(contains(r.err, "volio info: -: the input holds more than 320 bytes")) << r.err;
    EXPECT_TRUE(contains(r.err, "--max-memory")) << r.err;
    EXPECT_EQ(r.out, "");
    r = run_shell(dir, "cat in.rvf | \"$VOLIO\" info --max-memory 321 -");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    r = run_shell(dir, "cat in.rvf | \"$VOLIO\" convert --max-memory 300 - out.rvf");
    EXPECT_EQ(r.exit_code, 6) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.rvf"));
}

TEST(StreamCli, ADetachedNrrdHeaderFromStdinFailsClearly) {
    TempDir dir;
    write_volume(dir, "vol.nhdr", sample_u8());
    auto r = run_shell(dir, "\"$VOLIO\" info - < vol.nhdr");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(r.err.starts_with("volio info: -: ")) << r.err;
    EXPECT_TRUE(contains(r.err, "vol.raw")) << r.err;
    EXPECT_EQ(r.out, "");
}

TEST(StreamCli, DashIsAlwaysAStreamAndDotSlashDashIsAFile) {
    TempDir dir;
    write_volume(dir, "small.rvf", pattern_volume(3, 2, 1, 1, 1, SampleType::u8));
    fs::rename(dir / "small.rvf", dir / "-");  // a file named "-"
    write_volume(dir, "other.rvf", sample_u8());
    auto r = run_shell(dir, "\"$VOLIO\" info --json ./-");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(a, r.out);
    EXPECT_EQ(a["dims"][0].u64(), 3u);
    r = run_shell(dir, "cat other.rvf | \"$VOLIO\" info --json -- -");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(b, r.out);
    EXPECT_EQ(b["dims"][0].u64(), 9u);  // stdin, not the file "-"
}

TEST(StreamCli, StdinOnATerminalIsRefused) {
    if (!fs::exists("/usr/bin/script")) GTEST_SKIP() << "no /usr/bin/script for a pseudo-terminal";
    TempDir dir;
    auto r = run_shell(dir, "/usr/bin/script -qec '\"$VOLIO\" info -; echo \"rc=$?\"' /dev/null");
    EXPECT_TRUE(contains(r.out, "the standard input) is a terminal")) << r.out;
    EXPECT_TRUE(contains(r.out, "rc=2")) << r.out;
}

// --- FIFOs, devices, symbolic links -------------------------------------------

TEST(StreamCli, ConvertIntoAFifoWithAReader) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", sample_u8());
    ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0) << std::strerror(errno);
    auto r = run_shell(dir, "cat fifo > got & \"$VOLIO\" convert in.rvf fifo --format rvf; rc=$?; wait; exit $rc");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(read_file_bytes(dir / "got"), read_file_bytes(in));
    EXPECT_TRUE(fs::is_fifo(fs::symlink_status(dir / "fifo")));
    EXPECT_EQ(names_in(dir), (std::vector<std::string>{"fifo", "got", "in.rvf"}));
}

TEST(StreamCli, ConvertOntoACharacterDeviceKeepsTheDevice) {
    TempDir dir;
    std::string in = write_volume(dir, "in.xvf", sample());
    if (::mknod((dir / "n").c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0)
        GTEST_SKIP() << "cannot mknod a character device (1,3) (" << std::strerror(errno)
                     << "): run as root to test writing onto a device; skipping";
    auto r = run_cli({"convert", in, (dir / "n").string(), "--format", "raw", "--no-clobber"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_character_file(fs::symlink_status(dir / "n")));
    EXPECT_EQ(names_in(dir), (std::vector<std::string>{"in.xvf", "n"}));
}

TEST(StreamCli, ConvertThroughSymlinks) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", sample_u8());
    fs::create_directory(dir / "store");
    write_file_bytes(dir / "store" / "real.rvf", {std::byte{'o'}, std::byte{'l'}, std::byte{'d'}});
    fs::create_symlink("store/real.rvf", dir / "link.rvf");
    fs::create_symlink("link.rvf", dir / "chain.rvf");
    auto r = run_cli({"convert", in, (dir / "chain.rvf").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(dir / "chain.rvf"));
    EXPECT_TRUE(fs::is_symlink(dir / "link.rvf"));
    EXPECT_EQ(read_file_bytes(dir / "store" / "real.rvf"), read_file_bytes(in));
    EXPECT_EQ(names_in(dir), (std::vector<std::string>{"chain.rvf", "in.rvf", "link.rvf", "store"}));

    // A dangling link is refused before any voxel is read, and left as it is.
    fs::create_symlink("store/missing.rvf", dir / "dangling.rvf");
    r = run_cli({"convert", in, (dir / "dangling.rvf").string()});
    EXPECT_EQ(r.exit_code, 8) << r.err;
    EXPECT_TRUE(contains(r.err, "dangling symbolic link")) << r.err;
    EXPECT_TRUE(fs::is_symlink(dir / "dangling.rvf"));
    EXPECT_FALSE(fs::exists(dir / "store" / "missing.rvf"));
    // --no-clobber sees through the link: the target exists.
    r = run_cli({"convert", in, (dir / "link.rvf").string(), "--no-clobber"});
    EXPECT_EQ(r.exit_code, 9) << r.err;
}

TEST(StreamCli, AFolderOutIsRefusedBeforeTheRead) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", sample_u8());
    fs::create_directory(dir / "out.rvf");
    auto r = run_cli({"convert", in, (dir / "out.rvf").string()});
    EXPECT_EQ(r.exit_code, 8) << r.err;
    EXPECT_TRUE(contains(r.err, "is a directory")) << r.err;
    EXPECT_TRUE(fs::is_empty(dir / "out.rvf"));
}

}  // namespace
}  // namespace volio::test::cli
