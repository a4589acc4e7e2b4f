// Issue 12, items 4 and 6 on the command line: every reading command prints the
// reader's notes on stderr ("volio COMMAND: FILE: note: CODE: ..."); a raw
// layout guessed with low confidence is refused (exit 4) naming --raw; a named
// slice file is that file, and --series-of asks for its series.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::test::run_cli;
using volio::test::TempDir;

std::string pgm8(unsigned w, unsigned h, unsigned char fill) {
    std::string s = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
    s.append(std::size_t{w} * h, static_cast<char>(fill));
    return s;
}

void write_text(const fs::path& p, const std::string& s) {
    std::vector<std::byte> b(s.size());
    std::memcpy(b.data(), s.data(), s.size());
    volio::test::write_file_bytes(p, b);
}

TEST(ReaderNotesCli, EveryReadingCommandSaysTheRawGuess) {
    TempDir d;
    const std::string in = (d / "v.dat").string();
    std::vector<std::byte> cube(16 * 16 * 16);
    for (std::size_t i = 0; i < cube.size(); ++i) cube[i] = std::byte(i % 200);
    volio::test::write_file_bytes(d / "v.dat", cube);
    const std::string note = ": " + in + ": note: raw-guessed: no header: guessed 16x16x16:uint8";
    struct Case {
        std::string command;
        std::vector<std::string> args;
    };
    const std::vector<Case> cases{
        {"convert", {"convert", in, (d / "o.nrrd").string()}},
        {"thumb", {"thumb", in, "-o", (d / "t.png").string(), "--size", "16"}},
        {"render", {"render", in, "-o", (d / "r.png").string(), "--size", "16"}},
        {"compare", {"compare", in, in, "--no-images"}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.command);
        auto r = run_cli(c.args);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        EXPECT_NE(r.err.find("volio " + c.command + note), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("confidence high (90%)"), std::string::npos) << r.err;
        EXPECT_EQ(r.out.find("raw-guessed"), std::string::npos) << r.out;  // stdout stays clean
    }
    // compare prints each input's notes once.
    auto r = run_cli({"compare", in, in, "--no-images"});
    std::size_t n = 0;
    for (std::size_t at = r.err.find("note: raw-guessed"); at != std::string::npos;
         at = r.err.find("note: raw-guessed", at + 1))
        ++n;
    EXPECT_EQ(n, 2u) << r.err;
    auto v = volio::read((d / "o.nrrd").string());
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(v->spec.dims, (std::array<std::uint64_t, 3>{16, 16, 16}));
}

TEST(ReaderNotesCli, LowConfidenceRawGuessIsRefusedByConvertAndThumb) {
    TempDir d;
    // 64x64x35 uint16 is byte for byte 64x64x70 uint8: the 256x256x35 dump, smaller.
    volio::test::write_file_bytes(d / "dump.raw", std::vector<std::byte>(64 * 64 * 35 * 2, std::byte{9}));
    const std::string in = (d / "dump.raw").string();
    auto c = run_cli({"convert", in, (d / "o.nrrd").string()});
    EXPECT_EQ(c.exit_code, 4) << c.err;
    EXPECT_NE(c.err.find("volio convert: " + in + ": "), std::string::npos) << c.err;
    EXPECT_NE(c.err.find("--raw 64x64x70:uint8"), std::string::npos) << c.err;
    EXPECT_NE(c.err.find("--raw 64x64x35:uint16"), std::string::npos) << c.err;
    EXPECT_FALSE(fs::exists(d / "o.nrrd"));
    auto t = run_cli({"thumb", in, "-o", (d / "t.png").string(), "--size", "16"});
    EXPECT_EQ(t.exit_code, 4) << t.err;
    EXPECT_NE(t.err.find("--raw 64x64x70:uint8"), std::string::npos) << t.err;
    // The advice works as printed.
    auto s = run_cli({"convert", in, (d / "o.nrrd").string(), "--raw", "64x64x35:uint16"});
    EXPECT_EQ(s.exit_code, 0) << s.err;
    EXPECT_EQ(s.err, "");  // a stated layout that fits exactly: nothing to note
    auto v = volio::read((d / "o.nrrd").string());
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(v->spec.dims, (std::array<std::uint64_t, 3>{64, 64, 35}));
    EXPECT_EQ(v->spec.type, volio::SampleType::u16);
}

TEST(ReaderNotesCli, NamedSliceIsThatFileAndSeriesOfReadsTheSeries) {
    TempDir d;
    for (unsigned z = 0; z < 3; ++z) write_text(d / ("s00" + std::to_string(z) + ".pgm"), pgm8(6, 4, static_cast<unsigned char>(10 + z)));
    const std::string member = (d / "s001.pgm").string();
    // Same-size neighbours: one slice, no note.
    auto one = run_cli({"convert", member, (d / "one.nrrd").string()});
    EXPECT_EQ(one.exit_code, 0) << one.err;
    EXPECT_EQ(one.err, "");
    auto v1 = volio::read((d / "one.nrrd").string());
    ASSERT_TRUE(v1.ok());
    EXPECT_EQ(v1->spec.dims, (std::array<std::uint64_t, 3>{6, 4, 1}));
    EXPECT_EQ(v1->samples<std::uint8_t>(0)[0], 11);
    // --series-of: the three, and the note says so.
    auto all = run_cli({"convert", "--series-of", member, (d / "all.nrrd").string()});
    EXPECT_EQ(all.exit_code, 0) << all.err;
    EXPECT_NE(all.err.find("volio convert: " + member + ": note: series-from-member: read 3 slices"),
              std::string::npos) << all.err;
    auto v3 = volio::read((d / "all.nrrd").string());
    ASSERT_TRUE(v3.ok());
    EXPECT_EQ(v3->spec.dims, (std::array<std::uint64_t, 3>{6, 4, 3}));
    // A neighbour of another size: the named file still reads; the series is refused by name.
    write_text(d / "s003.pgm", pgm8(5, 5, 13));
    auto info = run_cli({"info", member});
    EXPECT_EQ(info.exit_code, 0) << info.err;
    EXPECT_NE(info.out.find("6x4x1"), std::string::npos) << info.out;
    auto bad = run_cli({"info", "--series-of", member});
    EXPECT_EQ(bad.exit_code, 5) << bad.err;
    EXPECT_NE(bad.err.find("s003.pgm"), std::string::npos) << bad.err;
    // Folder and pattern read the series as before.
    fs::remove(d / "s003.pgm");
    for (const std::string& in : {d.path().string(), (d / "s%03d.pgm").string()}) {
        auto r = run_cli({"convert", in, (d / "f.nrrd").string()});
        EXPECT_EQ(r.exit_code, 0) << r.err;
        auto f = volio::read((d / "f.nrrd").string());
        ASSERT_TRUE(f.ok());
        EXPECT_EQ(f->spec.dims, (std::array<std::uint64_t, 3>{6, 4, 3})) << in;
        fs::remove(d / "f.nrrd");
    }
}

}  // namespace
