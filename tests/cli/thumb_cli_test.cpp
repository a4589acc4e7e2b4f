// Issue 21: thumbnails written through libpng and the atomic writer, read at a
// stride when the volume has more voxels than pixels, and the freedesktop
// thumbnailer entry run exactly as a file manager runs it.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_util.h"
#include "png_write.h"

namespace volio::test::cli {
namespace {

namespace fs = std::filesystem;

// A smooth ball: 200 in the middle falling to 0 at radius n/3, in an n^3 cube.
Volume soft_ball(std::uint64_t n) {
    Spec s;
    s.dims = {n, n, n};
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint8_t>(0);
    const double c = (static_cast<double>(n) - 1) / 2, r0 = static_cast<double>(n) / 3;
    for (std::uint64_t z = 0; z < n; ++z)
        for (std::uint64_t y = 0; y < n; ++y)
            for (std::uint64_t x = 0; x < n; ++x) {
                const double r = std::hypot(x - c, y - c, z - c) / r0;
                p[(z * n + y) * n + x] = static_cast<std::uint8_t>(std::lround(200 * std::max(0.0, 1 - r * r)));
            }
    return v;
}

std::string read_text(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

TEST(PngWrite, DecodesToThePixelsGiven) {
    for (int channels : {3, 4}) {
        const int w = 37, h = 23;
        std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h * channels);
        for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>((i * 7919u) >> 3);
        auto bytes = volio::cli::encode_png(w, h, channels, px, "t.png");
        ASSERT_TRUE(bytes) << bytes.error().to_string();
        TempDir dir;
        write_file_bytes(dir / "t.png", *bytes);
        const Png p = read_png((dir / "t.png").string());
        EXPECT_EQ(p.width, w);
        EXPECT_EQ(p.height, h);
        EXPECT_EQ(p.format, channels == 4 ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB);
        EXPECT_EQ(p.px, px);
    }
    EXPECT_FALSE(volio::cli::encode_png(4, 4, 3, std::vector<std::uint8_t>(47), "t.png")) << "one byte short";
    EXPECT_FALSE(volio::cli::encode_png(4, 4, 2, std::vector<std::uint8_t>(32), "t.png")) << "grey+alpha is not offered";
}

// -o through a symbolic link: the link stays, its target gets the PNG; a run
// that fails leaves the target as it was and nothing else in the folder.
TEST(ThumbCli, OutputThroughALinkAndAFailedRun) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", soft_ball(20));
    fs::create_directory(dir / "real");
    write_file_bytes(dir / "real" / "target.png", {std::byte{'o'}, std::byte{'l'}, std::byte{'d'}});
    fs::create_symlink(dir / "real" / "target.png", dir / "link.png");
    auto r = run_cli({"thumb", in, "-o", (dir / "link.png").string(), "--size", "16"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(dir / "link.png"));
    EXPECT_EQ(fs::read_symlink(dir / "link.png"), dir / "real" / "target.png");
    const Png p = read_png((dir / "real" / "target.png").string());
    EXPECT_EQ(p.width, 16);
    EXPECT_EQ(p.height, 16);

    const auto before = read_file_bytes(dir / "real" / "target.png");
    write_file_bytes(dir / "bad.rvf", std::vector<std::byte>(10, std::byte{1}));
    auto bad = run_cli({"thumb", (dir / "bad.rvf").string(), "-o", (dir / "link.png").string()});
    EXPECT_NE(bad.exit_code, 0);
    EXPECT_EQ(read_file_bytes(dir / "real" / "target.png"), before);
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir / "real")) names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"target.png"}) << "no temporary left";
}

// One pixel spans about 6.9 voxels of a 96^3 volume at 24 pixels: every 6th
// voxel is read (the JSON says so), the picture framed and as opaque as the
// whole volume's: each component within 32 of --full-res's (of 255), RMSE 5
// (measured: 26 and 3.5, the same in MIP mode, so sampling and not opacity;
// bench/RESULTS.md "Thumbnails in milliseconds" has larger volumes). A 64^3
// volume at 256 pixels is read whole.
TEST(ThumbCli, LargeVolumeIsReadAtAStride) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", soft_ball(96));
    const std::string fast = (dir / "fast.png").string(), full = (dir / "full.png").string();
    auto a = run_cli({"thumb", in, "-o", fast, "--size", "24", "--json"});
    ASSERT_EQ(a.exit_code, 0) << a.err;
    VOLIO_PARSE_JSON(ja, a.out);
    const JValue& step = ja["inputs"][0]["read_step"];
    ASSERT_EQ(step.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(step[i].u64(), 6u);
    auto b = run_cli({"thumb", in, "-o", full, "--size", "24", "--json", "--full-res"});
    ASSERT_EQ(b.exit_code, 0) << b.err;
    VOLIO_PARSE_JSON(jb, b.out);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(jb["inputs"][0]["read_step"][i].u64(), 1u);
    const Png pf = read_png(fast), pr = read_png(full);
    ASSERT_EQ(pf.px.size(), pr.px.size());
    int worst = 0;
    double sum = 0;
    std::uint8_t brightest = 0;
    for (std::size_t i = 0; i < pf.px.size(); ++i) {
        const int d = std::abs(pf.px[i] - pr.px[i]);
        worst = std::max(worst, d);
        sum += d * d;
        brightest = std::max(brightest, pr.px[i]);
    }
    EXPECT_GT(brightest, 100) << "the ball is drawn";
    EXPECT_LE(worst, 32);
    EXPECT_LE(std::sqrt(sum / static_cast<double>(pf.px.size())), 5.0);

    const std::string small = write_volume(dir, "b64.rvf", soft_ball(64));
    auto c = run_cli({"thumb", small, "-o", (dir / "s.png").string(), "--json"});
    ASSERT_EQ(c.exit_code, 0) << c.err;
    VOLIO_PARSE_JSON(jc, c.out);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(jc["inputs"][0]["read_step"][i].u64(), 1u);
    // Perspective views and the reference modes read every voxel.
    for (std::vector<std::string> extra : {std::vector<std::string>{"--persp", "300,30"}, {"--mode", "reference"}}) {
        std::vector<std::string> args{"thumb", in, "-o", (dir / "p.png").string(), "--size", "24", "--json"};
        args.insert(args.end(), extra.begin(), extra.end());
        auto p = run_cli(args);
        ASSERT_EQ(p.exit_code, 0) << p.err;
        VOLIO_PARSE_JSON(jp, p.out);
        EXPECT_EQ(jp["inputs"][0]["read_step"][0].u64(), 1u) << extra[0];
    }
}

// The Exec line, split at spaces and its %-codes replaced by whole arguments
// (gnome-desktop's and tumbler's rule; no shell), for a file name with spaces
// and non-ASCII characters, a file that is not a volume and a missing one.
std::vector<std::string> exec_line(const std::string& entry, const std::string& in, const std::string& out,
                                   const std::string& size) {
    std::istringstream lines(entry);
    std::string line;
    while (std::getline(lines, line))
        if (line.starts_with("Exec=")) break;
    std::istringstream words(line.substr(5));
    std::vector<std::string> argv;
    for (std::string w; words >> w;) argv.push_back(w == "%i" ? in : w == "%o" ? out : w == "%s" ? size : w);
    return argv;
}

TEST(Thumbnailer, ExecLineAsAFileManagerRunsIt) {
    const std::string entry = read_text(fs::path(VOLIO_DESKTOP_DIR) / "volio.thumbnailer");
    ASSERT_TRUE(entry.starts_with("[Thumbnailer Entry]\n")) << entry;
    EXPECT_TRUE(contains(entry, "\nTryExec=volio\n")) << entry;
    EXPECT_TRUE(contains(entry, "\nExec=volio thumb %i -o %o --size %s\n")) << entry;
    // Every type of the MIME package is thumbnailed.
    const std::string mime = read_text(fs::path(VOLIO_DESKTOP_DIR) / "volio-mime.xml");
    for (const char* type : {"application/x-virvo-rvf", "application/x-virvo-xvf", "application/x-virvo-avf",
                             "application/x-nrrd"}) {
        EXPECT_TRUE(contains(mime, std::string("<mime-type type=\"") + type + "\">")) << type;
        EXPECT_TRUE(contains(entry, std::string(type) + ";")) << type;
    }

    TempDir dir;
    const std::string in = write_volume(dir, "Kopf CT ä 東京 (1).nrrd", soft_ball(24));
    for (const char* size : {"128", "256"}) {
        const std::string out = (dir / "gnome-desktop-thumbnailer.png").string();
        const auto argv = exec_line(entry, in, out, size);
        ASSERT_EQ(argv.size(), 7u);
        ASSERT_EQ(argv[0], "volio");
        auto r = run_cli(std::vector<std::string>(argv.begin() + 1, argv.end()));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_EQ(r.out, "");
        const Png p = read_png(out);
        EXPECT_EQ(p.width, std::stoi(size)) << "the longest side is the size asked";
        EXPECT_EQ(p.height, std::stoi(size));
        EXPECT_EQ(p.format, PNG_FORMAT_RGB);
        fs::remove(out);
    }
    write_file_bytes(dir / "nicht lesbar ö.nrrd", {std::byte{'N'}, std::byte{'R'}, std::byte{'R'}, std::byte{'D'}});
    for (const fs::path& bad : {dir / "nicht lesbar ö.nrrd", dir / "fehlt ü.nrrd"}) {
        const std::string out = (dir / "t.png").string();
        const auto argv = exec_line(entry, bad.string(), out, "128");
        auto r = run_cli(std::vector<std::string>(argv.begin() + 1, argv.end()));
        EXPECT_NE(r.exit_code, 0) << bad;
        EXPECT_FALSE(fs::exists(out)) << bad;
        EXPECT_TRUE(contains(r.err, bad.string())) << r.err;
    }
}

// The MIME package compiles (update-mime-database, where installed) into the
// globs and magic the thumbnailer's types need.
TEST(Thumbnailer, MimePackageCompiles) {
    if (std::system("command -v update-mime-database > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "update-mime-database not installed (Debian: shared-mime-info)";
    TempDir dir;
    fs::create_directories(dir / "mime" / "packages");
    fs::copy_file(fs::path(VOLIO_DESKTOP_DIR) / "volio-mime.xml", dir / "mime" / "packages" / "volio.xml");
    const std::string cmd = "update-mime-database '" + (dir / "mime").string() + "' > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const std::string globs = read_text(dir / "mime" / "globs2");
    for (const char* g : {"application/x-virvo-rvf:*.rvf", "application/x-virvo-xvf:*.xvf",
                          "application/x-virvo-avf:*.avf", "application/x-nrrd:*.nrrd", "application/x-nrrd:*.nhdr"})
        EXPECT_TRUE(contains(globs, g)) << g << "\n" << globs;
    const std::string magic = read_text(dir / "mime" / "magic");
    EXPECT_TRUE(contains(magic, "[60:application/x-nrrd]")) << magic;
    EXPECT_TRUE(contains(magic, "VIRVO-XVF"));
}

}  // namespace
}  // namespace volio::test::cli
