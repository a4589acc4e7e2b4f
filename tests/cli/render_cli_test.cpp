// volio thumb, render, compare and validate --against: exit codes, the images
// read back with OpenImageIO, the JSON fields, and compare's numbers on volumes
// whose differences are known.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>
#include <vector>

#include <dlfcn.h>

#include "cli_util.h"
#include "volio/ops.h"
#include "volio/tf_io.h"

namespace volio::test::cli {
namespace {

namespace fs = std::filesystem;

// A ball of value 200 (radius 7 voxels) in an n^3 cube of zeros.
Volume ball(std::uint64_t n = 24) {
    Spec s;
    s.dims = {n, n, n};
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint8_t>(0);
    const double c = (static_cast<double>(n) - 1) / 2;
    for (std::uint64_t z = 0; z < n; ++z)
        for (std::uint64_t y = 0; y < n; ++y)
            for (std::uint64_t x = 0; x < n; ++x) {
                const double r = std::hypot(x - c, y - c, z - c);
                p[(z * n + y) * n + x] = r <= 7 ? 200 : 0;
            }
    return v;
}

struct Picture {
    int width = 0, height = 0, channels = 0;
    bool is_float = false;
    std::vector<float> px;  // as float, whatever the file holds (uint8 scaled to 0..1)
    float at(int c, int r, int ch) const {
        return px[(static_cast<std::size_t>(r) * width + c) * channels + ch];
    }
};

// Through the CLI's own OpenImageIO plugin, loaded here only when a test reads an
// image: linking OIIO into this binary would load ~260 libraries at start and
// slow ctest's test discovery past its timeout.
Picture read_picture(const std::string& path) {
    using ReadFn = int (*)(const char*, float*, std::size_t, int*, int*, int*, int*, char*, std::size_t);
    static ReadFn read = [] {
        void* h = ::dlopen(VOLIO_OIIO_PLUGIN_PATH, RTLD_LAZY | RTLD_LOCAL);
        if (!h) throw std::runtime_error(std::string("cannot load the OIIO plugin: ") + ::dlerror());
        auto fn = reinterpret_cast<ReadFn>(::dlsym(h, "volio_oiio_read"));
        if (!fn) throw std::runtime_error("the OIIO plugin has no volio_oiio_read");
        return fn;
    }();
    Picture p;
    int fl = 0;
    char err[512] = "";
    int rc = read(path.c_str(), nullptr, 0, &p.width, &p.height, &p.channels, &fl, err, sizeof err);
    if (rc == 2) {
        p.px.resize(static_cast<std::size_t>(p.width) * p.height * p.channels);
        rc = read(path.c_str(), p.px.data(), p.px.size(), &p.width, &p.height, &p.channels, &fl, err, sizeof err);
    }
    if (rc != 0) throw std::runtime_error("cannot read " + path + ": " + err);
    p.is_float = fl != 0;
    return p;
}

float brightest(const Picture& p) { return *std::max_element(p.px.begin(), p.px.end()); }

TEST(ThumbCli, PngOfTheAskedSizeBlackCorners) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", ball());
    const std::string out = (dir / "t.png").string();
    auto r = run_cli({"thumb", in, "-o", out, "--size", "64"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");
    const Picture p = read_picture(out);
    EXPECT_EQ(p.width, 64);
    EXPECT_EQ(p.height, 64);
    EXPECT_EQ(p.channels, 3);
    EXPECT_FALSE(p.is_float);
    EXPECT_GT(brightest(p), 0.2f) << "the ball is drawn";
    // The image spans the box's diagonal: its corners are outside every view of the box.
    for (int ch = 0; ch < 3; ++ch) {
        EXPECT_EQ(p.at(0, 0, ch), 0.0f);
        EXPECT_EQ(p.at(63, 63, ch), 0.0f);
    }
}

TEST(ThumbCli, JsonSaysWhereTheTransferFunctionCameFrom) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", ball());
    const std::string out = (dir / "t.png").string();
    auto r = run_cli({"thumb", in, "-o", out, "--size", "32", "--preset", "hot", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["schema"].str, "volio-thumb/1");
    EXPECT_EQ(j["width"].u64(), 32u);
    EXPECT_EQ(j["height"].u64(), 32u);
    EXPECT_EQ(j["mode"].str, "shearwarp");
    ASSERT_EQ(j["inputs"].size(), 1u);
    EXPECT_EQ(j["inputs"][0]["tf"].str, "preset");
    EXPECT_TRUE(j["inputs"][0]["ok"].b);
    EXPECT_GE(j["inputs"][0]["render_ms"].num, 0.0);
    auto a = run_cli({"thumb", in, "-o", out, "--size", "32", "--json"});
    VOLIO_PARSE_JSON(ja, a.out);
    EXPECT_EQ(ja["inputs"][0]["tf"].str, "auto");
}

// Frame 0's channel 0 holds at least 1 % of samples other than its most common
// value: there is something for a picture to show (Virvo's rt_ramp16_from_avf.xvf
// is one voxel of 108 in 30,720 zeros).
bool has_content(const Volume& v) {
    auto d = convert_type(v, SampleType::f64);
    if (!d) return false;
    const auto s = d->samples<double>(0);
    const std::size_t nch = v.spec.channels.size();
    std::map<double, std::size_t> count;
    for (std::size_t i = 0; i < s.size(); i += nch) ++count[s[i]];
    std::size_t most = 0;
    for (const auto& [value, n] : count) most = std::max(most, n);
    return (s.size() / nch - most) * 100 >= s.size() / nch;
}

// Issue 12 item 3: thumbnails of Virvo files were black (their TF has no
// widgets). Every 3-D XVF of corpus/virvo with content gives a thumbnail
// with at least 1 % of its pixels lit (luminance 4/255 above black).
TEST(ThumbCli, VirvoCorpusThumbnailsAreNotBlack) {
    VOLIO_REQUIRE_CORPUS();
    const fs::path virvo = corpus_dir() / "virvo";
    if (!fs::exists(virvo)) GTEST_SKIP() << virvo << " missing";
    int checked = 0, empty_file_tfs = 0;
    for (std::string ext : {".xvf"}) {  // the files with TFs (AVF and RVF ones have the same stems)
        std::vector<std::string> inputs;
        for (const auto& e : fs::directory_iterator(virvo)) {
            if (e.path().extension() != ext) continue;
            auto o = volio::open(e.path().string());
            if (!o || o->spec.dims[0] < 2 || o->spec.dims[1] < 2 || o->spec.dims[2] < 2) continue;
            auto v = o->read_frames(0, 1);
            if (!v || !has_content(*v)) continue;
            inputs.push_back(e.path().string());
        }
        std::sort(inputs.begin(), inputs.end());
        TempDir dir;
        std::vector<std::string> args{"thumb"};
        args.insert(args.end(), inputs.begin(), inputs.end());
        for (const std::string& a : std::vector<std::string>{"-o", (dir.path() / "").string(), "--size", "48", "--json"})
            args.push_back(a);
        auto r = run_cli(args);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        VOLIO_PARSE_JSON(j, r.out);
        ASSERT_EQ(j["inputs"].size(), inputs.size());
        int passed_over = 0;
        for (const JValue& in : j["inputs"].arr) {
            passed_over += in["tf"].str == "auto-file-empty";
            const Picture p = read_picture(in["output"].str);
            std::size_t lit = 0;
            for (std::size_t i = 0; i + 2 < p.px.size(); i += 3)
                lit += 0.2126 * p.px[i] + 0.7152 * p.px[i + 1] + 0.0722 * p.px[i + 2] >= 4.0 / 255;
            EXPECT_GE(static_cast<double>(lit) / (p.width * p.height), 0.01)
                << in["path"].str << " (tf " << in["tf"].str << ")";
            ++checked;
        }
        EXPECT_EQ(passed_over > 0, contains(r.err, "classifies nothing")) << r.err;
        empty_file_tfs += passed_over;
    }
    EXPECT_GE(checked, 40);
    EXPECT_GT(empty_file_tfs, 30) << "most Virvo files carry a TF without widgets";
}

TEST(ThumbCli, ContactSheetGridAndLabels) {
    TempDir dir;
    const std::string a = write_volume(dir, "a.rvf", ball());
    const std::string out = (dir / "s.png").string();
    // One cell: 64 x (64 + a 12-pixel label strip).
    auto one = run_cli({"thumb", "--sheet", a, "-o", out, "--size", "64"});
    ASSERT_EQ(one.exit_code, 0) << one.err;
    Picture p = read_picture(out);
    EXPECT_EQ(p.width, 64);
    EXPECT_EQ(p.height, 76);
    // The label "a.rvf" is drawn as "A.RVF" in the 5x7 font: 18 + 4 + 18 + 13 + 14 lit pixels.
    int lit = 0;
    for (int r = 64; r < 76; ++r)
        for (int c = 0; c < 64; ++c) lit += p.at(c, r, 0) == 1.0f;
    EXPECT_EQ(lit, 67);
    // Three inputs, one missing: a 2 x 2 grid; the failure decides the exit status.
    auto three = run_cli({"thumb", "--sheet", a, a, (dir / "missing.rvf").string(), "-o", out, "--size", "32"});
    EXPECT_EQ(three.exit_code, 3) << three.err;
    EXPECT_TRUE(contains(three.err, "missing.rvf")) << three.err;
    p = read_picture(out);
    EXPECT_EQ(p.width, 64);
    EXPECT_EQ(p.height, 88);
}

// -o DIR/: one PNG per input, named after it, the same bytes as one call each;
// a bad input is reported and the others are still written.
TEST(ThumbCli, OnePngPerInputIntoAFolder) {
    TempDir dir;
    const std::string a = write_volume(dir, "a.rvf", ball());
    const std::string b = write_volume(dir, "b.rvf", ball(16));
    const std::string bad = (dir / "bad.rvf").string();
    std::ofstream(bad) << "junk";
    const std::string single = (dir / "single.png").string();
    ASSERT_EQ(run_cli({"thumb", b, "-o", single, "--size", "40"}).exit_code, 0);
    const std::string folder = (dir / "thumbs").string() + "/";
    auto r = run_cli({"thumb", a, bad, b, "-o", folder, "--size", "40", "--json"});
    EXPECT_EQ(r.exit_code, 5) << r.err;  // the bad input's error (corrupt) decides
    EXPECT_TRUE(contains(r.err, "bad.rvf")) << r.err;
    EXPECT_EQ(read_picture((dir / "thumbs" / "a.png").string()).width, 40);
    EXPECT_EQ(read_file_bytes(dir / "thumbs" / "b.png"), read_file_bytes(single));
    EXPECT_FALSE(fs::exists(dir / "thumbs" / "bad.png"));
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_TRUE(j["folder"].b);
    ASSERT_EQ(j["inputs"].size(), 3u);
    EXPECT_EQ(j["inputs"][0]["output"].str, (dir / "thumbs" / "a.png").string());
    EXPECT_TRUE(j["inputs"][1]["output"].is_null());
    EXPECT_FALSE(j["inputs"][1]["ok"].b);
    // An existing folder needs no slash; --no-clobber per file; name clashes
    // and --sheet into a folder are usage errors before any work.
    EXPECT_EQ(run_cli({"thumb", a, "-o", (dir / "thumbs").string(), "--no-clobber"}).exit_code, 9);
    fs::create_directories(dir / "other");
    const std::string a2 = write_volume(dir, "other/a.rvf", ball());
    EXPECT_EQ(run_cli({"thumb", a, a2, "-o", (dir / "clash").string() + "/"}).exit_code, 2);
    EXPECT_FALSE(fs::exists(dir / "clash"));
    EXPECT_EQ(run_cli({"thumb", "--sheet", a, b, "-o", folder}).exit_code, 2);
}

TEST(ThumbCli, UsageAndInputErrors) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", ball(8));
    const std::string out = (dir / "t.png").string();
    EXPECT_EQ(run_cli({"thumb", in, in, "-o", out}).exit_code, 2) << "several inputs need --sheet";
    EXPECT_EQ(run_cli({"thumb", in}).exit_code, 2) << "no -o";
    EXPECT_EQ(run_cli({"thumb", in, "-o", (dir / "t.jpg").string()}).exit_code, 2);
    EXPECT_EQ(run_cli({"thumb", in, "-o", out, "--preset", "nonesuch"}).exit_code, 2);
    EXPECT_EQ(run_cli({"thumb", in, "-o", out, "--frame", "1"}).exit_code, 2);
    EXPECT_EQ(run_cli({"thumb", in, "-o", out, "--mode", "fast"}).exit_code, 2);
    EXPECT_EQ(run_cli({"thumb", in, "-o", out, "--view", "30"}).exit_code, 2);
    EXPECT_EQ(run_cli({"thumb", in, "-o", out, "--channel", "1"}).exit_code, 2);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(run_cli({"thumb", (dir / "missing.rvf").string(), "-o", out}).exit_code, 3);
    EXPECT_FALSE(fs::exists(out));
    ASSERT_EQ(run_cli({"thumb", in, "-o", out, "--size", "8"}).exit_code, 0);
    EXPECT_EQ(run_cli({"thumb", in, "-o", out, "--no-clobber"}).exit_code, 9);
    EXPECT_EQ(run_cli({"thumb", in, "-o", (dir / "no" / "such" / "t.png").string()}).exit_code, 8);
}

TEST(RenderCli, TurntableJsonTimesAndMedian) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", ball(16));
    auto r = run_cli({"render", in, "--turntable", "5", "--view", "10,5", "--size", "32", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["schema"].str, "volio-render/1");
    EXPECT_EQ(j["mode"].str, "shearwarp");
    EXPECT_EQ(j["width"].u64(), 32u);
    ASSERT_EQ(j["frames"].size(), 5u);
    std::vector<double> ms;
    for (std::size_t i = 0; i < 5; ++i) {
        const JValue& f = j["frames"][i];
        EXPECT_EQ(f["index"].u64(), i);
        EXPECT_EQ(f["azimuth"].num, 10.0 + 2.0 * static_cast<double>(i));
        EXPECT_EQ(f["elevation"].num, 5.0);
        EXPECT_FALSE(f.has("output"));
        ms.push_back(f["ms"].num);
    }
    std::sort(ms.begin(), ms.end());
    EXPECT_EQ(j["median_ms"].num, ms[2]);
}

// The channel is checked once, by the renderer's check (render::check_channel):
// a fifth channel is drawn (the data model allows 256; the CLI once refused
// channels above 3), a channel past the last is a usage error naming the count.
TEST(RenderCli, ChannelsPastTheFourthAreDrawn) {
    TempDir dir;
    Spec s;
    s.dims = {8, 8, 8};
    s.set_channels(5);
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint8_t>(0);
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = i % 5 == 4 ? 220 : 10;
    const std::string in = write_volume(dir, "five.xvf", v);
    const std::string out = (dir / "c4.png").string();
    const auto ok = run_cli({"render", in, "-o", out, "--size", "8", "--channel", "4", "--preset", "bone"});
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
    EXPECT_TRUE(fs::exists(out));
    for (const char* cmd : {"render", "thumb"}) {
        const auto bad = run_cli({cmd, in, "-o", (dir / "c5.png").string(), "--channel", "5"});
        EXPECT_EQ(bad.exit_code, 2) << cmd;
        EXPECT_NE(bad.err.find("--channel 5: the volume has 5 channel(s)"), std::string::npos) << cmd << ": " << bad.err;
    }
}

// --mode takes the mode table's names and aliases (volio/render_modes.h); its
// refusal and its help list the table's names.
TEST(RenderCli, ModesAreTheTablesNames) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", ball(8));
    for (const char* m : {"shearwarp", "preint", "preintegrated", "mip", "reference", "reference-mip"}) {
        const auto r = run_cli({"render", in, "--size", "8", "--mode", m, "--json"});
        EXPECT_EQ(r.exit_code, 0) << m << ": " << r.err;
    }
    const auto bad = run_cli({"render", in, "--mode", "fast"});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("--mode wants shearwarp, preint, mip, reference, reference-mip, texture, texture-preint "
                           "or texture-mip, got 'fast'"),
              std::string::npos)
        << bad.err;
    const auto help = run_cli({"render", "--help"});
    EXPECT_NE(help.out.find("shearwarp, preint (pre-integrated), mip, reference (exact,"), std::string::npos);
}

TEST(RenderCli, TurntableFilesFromAPattern) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", ball(8));
    const std::string pattern = (dir / "v%02d.png").string();
    auto r = run_cli({"render", in, "--turntable", "3", "--size", "16", "-o", pattern});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* name : {"v00.png", "v01.png", "v02.png"}) EXPECT_TRUE(fs::exists(dir / name)) << name;
    EXPECT_FALSE(fs::exists(dir / "v03.png"));
    EXPECT_EQ(run_cli({"render", in, "--turntable", "3", "-o", (dir / "v.png").string()}).exit_code, 2)
        << "a turntable needs %d in the name";
}

TEST(RenderCli, FloatImagesArePremultipliedRgba) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", ball());
    for (const char* name : {"r.exr", "r.tif"}) {
        const std::string out = (dir / name).string();
        auto r = run_cli({"render", in, "-o", out, "--size", "40x30", "--preset", "hot"});
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const Picture p = read_picture(out);
        EXPECT_EQ(p.width, 40) << name;
        EXPECT_EQ(p.height, 30) << name;
        EXPECT_EQ(p.channels, 4) << name;
        EXPECT_TRUE(p.is_float) << name;
        float max_alpha = 0;
        for (int row = 0; row < p.height; ++row)
            for (int c = 0; c < p.width; ++c) {
                const float a = p.at(c, row, 3);
                max_alpha = std::max(max_alpha, a);
                for (int ch = 0; ch < 3; ++ch) EXPECT_LE(p.at(c, row, ch), a + 1e-6f) << "premultiplied";
            }
        EXPECT_GT(max_alpha, 0.1f);
        EXPECT_EQ(p.at(0, 0, 3), 0.0f);
    }
}

TEST(RenderCli, EveryOptionIsAFlag) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", ball(12));
    const std::string out = (dir / "r.png").string();
    auto r = run_cli({"render", in, "-o", out, "--size", "24", "--mode", "shearwarp", "--view", "20,10",
                      "--scale", "12", "--ert", "0.95", "--no-skip", "--clip", "0,0,1,0", "--clip-opaque",
                      "--probe", "-5,-5,-5,5,5,5", "--quality", "2", "--preint-nearest", "--threads", "1",
                      "--channel", "0", "--frame", "0"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(run_cli({"render", in, "-o", out, "--ert", "0"}).exit_code, 2);
    EXPECT_EQ(run_cli({"render", in, "-o", out, "--clip", "0,0,0,1"}).exit_code, 2);
    EXPECT_EQ(run_cli({"render", in, "-o", out, "--clip-opaque"}).exit_code, 2);
    EXPECT_EQ(run_cli({"render", in, "-o", out, "--persp", "0,30"}).exit_code, 2);
    EXPECT_EQ(run_cli({"render", in, "-o", (dir / "r.bmp").string()}).exit_code, 2);
    // No -o, no --json: the times on stdout (help_promises_test.cpp checks the text).
    EXPECT_EQ(run_cli({"render", in, "--size", "16"}).exit_code, 0) << "no -o, no --json";
}

// The mean brightness of a picture's column c.
double column_brightness(const Picture& p, int c) {
    double s = 0;
    for (int r = 0; r < p.height; ++r) s += p.at(c, r, 0);
    return s / p.height;
}

// Brightness-weighted centre of a picture (channel 0).
std::pair<double, double> bright_centre(const Picture& p) {
    double sum = 0, cx = 0, cy = 0;
    for (int r = 0; r < p.height; ++r)
        for (int c = 0; c < p.width; ++c) {
            const double v = p.at(c, r, 0);
            sum += v;
            cx += v * c;
            cy += v * r;
        }
    return sum > 0 ? std::pair{cx / sum, cy / sum} : std::pair{-1.0, -1.0};
}

// A 2-D input (issue 12, item 5) is drawn as the image it is in every mode:
// a PGM ramp fills the thumbnail, brightness rising with the values.
TEST(ThumbCli, TwoDInputsAreTheirImageInEveryMode) {
    TempDir dir;
    const std::string pgm = (dir / "ramp.pgm").string();
    {
        std::ofstream f(pgm, std::ios::binary);
        f << "P5\n32 32\n255\n";
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) f.put(static_cast<char>(x * 8));
    }
    std::vector<std::byte> first;
    for (const char* mode : {"shearwarp", "preint", "mip", "reference", "reference-mip"}) {
        const std::string out = (dir / (std::string(mode) + ".png")).string();
        auto r = run_cli({"thumb", pgm, "-o", out, "--size", "64", "--mode", mode});
        ASSERT_EQ(r.exit_code, 0) << mode << ": " << r.err;
        const Picture p = read_picture(out);
        for (int c = 1; c < 64; ++c)
            EXPECT_GE(column_brightness(p, c), column_brightness(p, c - 1)) << mode << " column " << c;
        EXPECT_GT(column_brightness(p, 63), 0.8) << mode << ": the top values bright";
        EXPECT_LT(column_brightness(p, 0), 0.1 * column_brightness(p, 63)) << mode << ": the low values dark";
        // Face-on and filling the thumbnail: every row alike, to the corners.
        for (int row = 0; row < 64; ++row) EXPECT_EQ(p.at(63, row, 0), p.at(63, 32, 0)) << mode << " row " << row;
        // One picture whatever the mode.
        if (first.empty()) first = read_file_bytes(out);
        else EXPECT_EQ(read_file_bytes(out), first) << mode;
    }
    // Flat along x or y (1 x N x M, N x 1 x M) face the viewer too, in thumb and render.
    for (std::array<std::uint64_t, 3> dims : {std::array<std::uint64_t, 3>{1, 16, 12}, {16, 1, 12}}) {
        Spec s;
        s.dims = dims;
        Volume v = Volume::allocate(s);
        auto px = v.samples<std::uint8_t>(0);
        for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>(i % 16 * 16);
        const std::string in = write_volume(dir, dims[0] == 1 ? "fx.xvf" : "fy.xvf", v);
        const std::string out = (dir / "f.png").string();
        for (const char* cmd : {"thumb", "render"}) {
            ASSERT_EQ(run_cli({cmd, in, "-o", out, "--size", "48"}).exit_code, 0) << cmd;
            EXPECT_GT(brightest(read_picture(out)), 0.8f) << cmd << " " << dims[0] << "x" << dims[1];
        }
        // The first axis left is the thumbnail's columns: brightness rises to the right.
        ASSERT_EQ(run_cli({"thumb", in, "-o", out, "--size", "48"}).exit_code, 0);
        const Picture p = read_picture(out);
        EXPECT_GT(column_brightness(p, 47), column_brightness(p, 24));
        EXPECT_GE(column_brightness(p, 24), column_brightness(p, 0));
    }
}

// Issue 12, item 14: the file's first row at the top, its first column at the
// left of the default thumbnail, for a volume and for an image.
TEST(ThumbCli, FirstRowAtTheTopFirstColumnAtTheLeft) {
    TempDir dir;
    for (std::uint64_t nz : {std::uint64_t{1}, std::uint64_t{16}}) {
        Spec s;
        s.dims = {16, 16, nz};
        Volume v = Volume::allocate(s);
        auto px = v.samples<std::uint8_t>(0);
        std::fill(px.begin(), px.end(), std::uint8_t{0});
        for (std::uint64_t z = 0; z < std::min<std::uint64_t>(nz, 4); ++z)
            for (int y = 0; y < 4; ++y)
                for (int x = 0; x < 4; ++x) px[(z * 16 + y) * 16 + x] = 250;
        const std::string in = write_volume(dir, nz == 1 ? "image.xvf" : "volume.xvf", v);
        const std::string out = (dir / "m.png").string();
        ASSERT_EQ(run_cli({"thumb", in, "-o", out, "--size", "64", "--preset", "grey"}).exit_code, 0);
        const auto [cx, cy] = bright_centre(read_picture(out));
        ASSERT_GE(cx, 0) << "the marker is drawn, nz " << nz;
        EXPECT_LT(cx, 24) << "left, nz " << nz;
        EXPECT_LT(cy, 24) << "top, nz " << nz;
    }
}

TEST(RenderCli, ViewTakesARoll) {
    TempDir dir;
    Spec s;
    s.dims = {16, 16, 1};
    Volume v = Volume::allocate(s);
    auto px = v.samples<std::uint8_t>(0);
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = i % 16 >= 12 ? 250 : 0;  // bright at x = max
    const std::string in = write_volume(dir, "bar.xvf", v);
    const std::string out = (dir / "r.png").string();
    ASSERT_EQ(run_cli({"render", in, "-o", out, "--size", "32", "--preset", "grey"}).exit_code, 0);
    auto [cx, cy] = bright_centre(read_picture(out));
    EXPECT_GT(cx, 20);  // render's default: +x right
    ASSERT_EQ(run_cli({"render", in, "-o", out, "--size", "32", "--preset", "grey", "--view", "0,0,90"}).exit_code, 0);
    std::tie(cx, cy) = bright_centre(read_picture(out));
    EXPECT_GT(cy, 20);  // turned clockwise: +x at the bottom
    auto j = run_cli({"render", in, "--json", "--view", "0,0,90", "--size", "8"});
    ASSERT_EQ(j.exit_code, 0) << j.err;
    VOLIO_PARSE_JSON(js, j.out);
    EXPECT_EQ(js["frames"][0]["roll"].num, 90.0);
    EXPECT_EQ(run_cli({"render", in, "-o", out, "--view", "0,0,90,1"}).exit_code, 2);
    EXPECT_EQ(run_cli({"render", in, "-o", out, "--view", "0,x,90"}).exit_code, 2);
}

TEST(CompareCli, KnownVoxelDifferences) {
    TempDir dir;
    Volume a = ball(16), b = ball(16);
    auto pb = b.samples<std::uint8_t>(0);
    pb[0] = 5;                  // 0 -> 5
    pb[100] = 10;               // 0 -> 10
    pb[8 * 256 + 8 * 16 + 8] = 180;  // the centre, 200 -> 180
    const std::string fa = write_volume(dir, "a.rvf", a), fb = write_volume(dir, "b.rvf", b);
    // A is a 0/200 mask, which the automatic TF draws as an opaque label
    // (spec/TF.md §5.1): the changed centre is hidden, 5 and 10 are no label.
    // The grey preset shows them.
    auto r = run_cli({"compare", fa, fb, "--json", "--images", "--preset", "grey"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["schema"].str, "volio-compare/1");
    const JValue& v = j["voxels"];
    EXPECT_EQ(v["check"].str, "exact");
    EXPECT_FALSE(v["passed"].b);
    EXPECT_TRUE(v["voxels_compared"].b);
    EXPECT_EQ(v["samples_compared"].u64(), 4096u);
    EXPECT_EQ(v["differing_samples"].u64(), 3u);
    // In physical units: RVF's 0..255 stands for 0..1.
    EXPECT_NEAR(v["max_abs_error"].num, 20.0 / 255, 1e-12);
    EXPECT_NEAR(v["rmse"].num, std::sqrt((25.0 + 100.0 + 400.0) / 4096.0) / 255, 1e-12);
    const JValue& fd = v["first_difference"];
    EXPECT_EQ(fd["frame"].u64(), 0u);
    EXPECT_EQ(fd["voxel"][0].u64(), 0u);
    EXPECT_EQ(fd["original"]["stored"].num, 0.0);
    EXPECT_EQ(fd["converted"]["stored"].num, 5.0);
    const JValue& im = j["images"];
    EXPECT_EQ(im["width"].u64(), 128u);
    ASSERT_EQ(im["views"].size(), 4u);
    EXPECT_EQ(im["views"][2]["azimuth"].num, 44.0);
    EXPECT_EQ(im["views"][3]["elevation"].num, 30.0);
    EXPECT_FALSE(im["min_psnr_db"].is_null()) << "the images differ";
    // Without --images no rendering is made.
    auto plain = run_cli({"compare", fa, fb, "--json"});
    VOLIO_PARSE_JSON(jp, plain.out);
    EXPECT_TRUE(jp["images"].is_null());

    // A against itself: nothing differs, the images are identical (PSNR null = infinite).
    auto same = run_cli({"compare", fa, fa, "--json", "--images"});
    VOLIO_PARSE_JSON(js, same.out);
    EXPECT_TRUE(js["voxels"]["passed"].b);
    EXPECT_EQ(js["voxels"]["differing_samples"].u64(), 0u);
    EXPECT_EQ(js["voxels"]["max_abs_error"].num, 0.0);
    EXPECT_TRUE(js["images"]["min_psnr_db"].is_null());
    auto text = run_cli({"compare", fa, fa, "--images"});
    EXPECT_TRUE(contains(text.out, "compared: exact, every sample equal (4096 samples)")) << text.out;
    EXPECT_TRUE(contains(text.out, "min psnr: inf (identical)")) << text.out;

    // Other dimensions: no voxel comparison, and the report says why.
    const std::string fc = write_volume(dir, "c.rvf", ball(12));
    auto other = run_cli({"compare", fa, fc, "--json"});
    ASSERT_EQ(other.exit_code, 0) << other.err;
    VOLIO_PARSE_JSON(jo, other.out);
    EXPECT_FALSE(jo["voxels"]["voxels_compared"].b);
    EXPECT_TRUE(contains(jo["voxels"]["problems"][0].str, "16x16x16 (original) and 12x12x12 (converted)"))
        << jo["voxels"]["problems"][0].str;
    EXPECT_EQ(run_cli({"compare", fa}).exit_code, 2);
    EXPECT_EQ(run_cli({"compare", fa, (dir / "missing.rvf").string()}).exit_code, 3);
}

TEST(CompareCli, DifferentTypesInMappedUnits) {
    TempDir dir;
    Volume a = ball(8);
    Spec s16 = a.spec;
    s16.type = SampleType::u16;
    s16.reset_ranges();
    Volume b = Volume::allocate(s16);
    auto pa = a.samples<std::uint8_t>(0);
    auto pb = b.samples<std::uint16_t>(0);
    for (std::size_t i = 0; i < pa.size(); ++i) pb[i] = static_cast<std::uint16_t>(pa[i] * 257);  // exact
    pb[0] = static_cast<std::uint16_t>(257 * (pa[0] + 3));  // 3/255 more in mapped units: over one step
    auto r = run_cli({"compare", write_volume(dir, "a.rvf", a), write_volume(dir, "b.xvf", b), "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["voxels"]["check"].str, "values");
    EXPECT_EQ(j["voxels"]["differing_samples"].u64(), 1u);
    EXPECT_NEAR(j["voxels"]["max_abs_error"].num, 3.0 / 255.0, 1e-12);
    EXPECT_NEAR(j["voxels"]["step"].num, 1.0 / 255.0, 1e-12);
    EXPECT_TRUE(j["images"].is_null());
}

TEST(ValidateAgainst, PassesCopiesFailsDamage) {
    TempDir dir;
    const std::string orig = write_volume(dir, "orig.rvf", ball(16));
    Volume empty = ball(16);
    std::fill(empty.samples<std::uint8_t>(0).begin(), empty.samples<std::uint8_t>(0).end(), 0);
    const std::string copy = write_volume(dir, "copy.xvf", ball(16));
    const std::string damaged = write_volume(dir, "damaged.xvf", empty);
    auto ok = run_cli({"validate", "--against", orig, copy});
    EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
    EXPECT_TRUE(contains(ok.out, "compared: exact, every sample equal (4096 samples)")) << ok.out;
    EXPECT_FALSE(contains(ok.out, "rendered:")) << "an exact check renders nothing unless asked";
    auto img = run_cli({"validate", "--against", orig, copy, "--images"});
    EXPECT_EQ(img.exit_code, 0) << img.out << img.err;
    EXPECT_TRUE(contains(img.out, "rendered: lowest PSNR inf (identical images)")) << img.out;

    auto bad = run_cli({"validate", "--against", orig, damaged, "--json"});
    EXPECT_EQ(bad.exit_code, 1) << bad.out << bad.err;
    VOLIO_PARSE_JSON(j, bad.out);
    EXPECT_FALSE(j["ok"].b);
    ASSERT_GE(j["problems"].size(), 1u);
    EXPECT_EQ(j["problems"][0]["code"].str, "against-exact");
    EXPECT_TRUE(contains(j["problems"][0]["message"].str, "first at frame 0, voxel (")) << j["problems"][0]["message"].str;
    const JValue& a = j["against"];
    EXPECT_EQ(a["check"].str, "exact");
    EXPECT_FALSE(a["passed"].b);
    std::uint64_t lit = 0;
    for (std::uint8_t x : ball(16).samples<std::uint8_t>(0)) lit += x != 0;
    EXPECT_EQ(a["differing_samples"].u64(), lit);
    EXPECT_EQ(a["first_difference"]["original"]["stored"].num, 200.0);
    EXPECT_EQ(a["first_difference"]["converted"]["stored"].num, 0.0);
    EXPECT_TRUE(a["images"].is_null());
    // --min-psnr is about renderings: an exact difference fails whatever the threshold.
    EXPECT_EQ(run_cli({"validate", "--against", orig, damaged, "--min-psnr", "-1000"}).exit_code, 1);
    EXPECT_EQ(run_cli({"validate", copy, "--min-psnr", "30"}).exit_code, 2);
    EXPECT_EQ(run_cli({"validate", copy, "--images"}).exit_code, 2);
    EXPECT_EQ(run_cli({"validate", "--against", (dir / "missing.rvf").string(), copy}).exit_code, 3);
}

// Issue 12 item 1: Virvo-written XVFs carry a TF without widgets; taken as "the
// file's own" both renderings were black and unrelated volumes "identical".
TEST(ValidateAgainst, UnrelatedVirvoFilesFail) {
    VOLIO_REQUIRE_CORPUS();
    const fs::path virvo = corpus_dir() / "virvo";
    const std::string sphere = (virvo / "sphere8_rle.xvf").string(), aniso = (virvo / "aniso8_rle.xvf").string();
    if (!fs::exists(sphere) || !fs::exists(aniso)) GTEST_SKIP() << "corpus/virvo files missing";
    auto r = run_cli({"validate", "--against", sphere, aniso, "--json"});
    EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["problems"][0]["code"].str, "against-exact");
    EXPECT_TRUE(contains(j["problems"][0]["message"].str, "dims: 32x32x32 (original) and 48x40x24 (converted)"))
        << j["problems"][0]["message"].str;

    // The same data in another container still passes.
    auto same = run_cli({"validate", "--against", sphere, (virvo / "sphere8.avf").string()});
    EXPECT_EQ(same.exit_code, 0) << same.out << same.err;

    // The images: the empty TF is passed over, and a note says so.
    auto c = run_cli({"compare", sphere, aniso, "--json", "--images"});
    EXPECT_EQ(c.exit_code, 0) << c.err;
    VOLIO_PARSE_JSON(jc, c.out);
    EXPECT_EQ(jc["images"]["tf"].str, "auto-file-empty");
    EXPECT_FALSE(jc["images"]["min_psnr_db"].is_null());
    EXPECT_LT(jc["images"]["min_psnr_db"].num, 40.0);
    EXPECT_TRUE(jc["images"]["reference_shows"].b);
    EXPECT_TRUE(contains(c.err, "note: the file's transfer function classifies nothing")) << c.err;
}

// A reference that shows nothing decides nothing: validate --images fails the
// file (render-empty), compare --images exits 1.
TEST(ValidateAgainst, BlankReferenceFails) {
    TempDir dir;
    Volume zeros = ball(16);
    std::fill(zeros.samples<std::uint8_t>(0).begin(), zeros.samples<std::uint8_t>(0).end(), 0);
    const std::string blank = write_volume(dir, "blank.rvf", zeros);
    const std::string other = write_volume(dir, "ball.rvf", ball(16));
    // A TF that draws everything but is transparent on the data's only value, 0.
    TransferFunction tf;
    tf.widgets.push_back({"ramp", Ramp{.pos = 0.5f, .width = 0.2f, .ascending = true, .opacity = 1.0f}});
    const std::string vtf = (dir / "ramp.vtf").string();
    ASSERT_TRUE(write_vtf(tf, vtf).ok());

    EXPECT_EQ(run_cli({"validate", "--against", blank, blank, "--tf", vtf}).exit_code, 0) << "exact: equal";
    auto self = run_cli({"validate", "--against", blank, blank, "--tf", vtf, "--images", "--json"});
    EXPECT_EQ(self.exit_code, 1) << self.out << self.err;
    VOLIO_PARSE_JSON(j, self.out);
    ASSERT_GE(j["problems"].size(), 1u);
    EXPECT_EQ(j["problems"][0]["code"].str, "render-empty");
    EXPECT_FALSE(j["against"]["images"]["reference_shows"].b);
    EXPECT_EQ(j["against"]["images"]["views"][0]["reference_lit"].num, 0.0);

    auto c = run_cli({"compare", blank, other, "--tf", vtf, "--images"});
    EXPECT_EQ(c.exit_code, 1) << c.out << c.err;
    EXPECT_TRUE(contains(c.out, "(does not count: A shows nothing)")) << c.out;
    EXPECT_TRUE(contains(c.err, "the reference's renderings show nothing")) << c.err;
    // Without images there is nothing to fail.
    EXPECT_EQ(run_cli({"compare", blank, other}).exit_code, 0);
    // The other way round the reference shows the ball: a real comparison.
    auto rev = run_cli({"compare", other, blank, "--tf", vtf, "--json", "--images"});
    EXPECT_EQ(rev.exit_code, 0) << rev.err;
    VOLIO_PARSE_JSON(jr, rev.out);
    EXPECT_TRUE(jr["images"]["reference_shows"].b);
    EXPECT_GT(jr["images"]["views"][0]["reference_lit"].num, 0.05);
}

// Issue 12 item 10: an 8-bit quantisation keeps the physical values (the mapped
// range follows the data) and passes validate --against at the default 40 dB.
void expect_quantisation_passes(const std::string& original, const std::string& out, const Range& expected_mapped) {
    auto conv = run_cli({"convert", original, out, "--type", "uint8"});
    ASSERT_EQ(conv.exit_code, 0) << conv.err;
    auto o = volio::open(out);
    ASSERT_TRUE(o.ok()) << o.error().to_string();
    EXPECT_EQ(o->spec.channels[0].range, (Range{0, 255}));
    EXPECT_EQ(o->spec.channels[0].mapped, expected_mapped) << o->spec.channels[0].mapped.min << ".."
                                                            << o->spec.channels[0].mapped.max;
    auto v = run_cli({"validate", "--against", original, out, "--json"});
    EXPECT_EQ(v.exit_code, 0) << original << ": " << v.out << v.err;
    VOLIO_PARSE_JSON(j, v.out);
    EXPECT_EQ(j["against"]["check"].str, "values");
    EXPECT_TRUE(j["against"]["passed"].b);
    EXPECT_LE(j["against"]["max_abs_error"].num, j["against"]["step"].num);
    // A values check renders too, in the original's units.
    EXPECT_TRUE(j["against"]["images"]["reference_shows"].b);
    EXPECT_GE(j["against"]["images"]["min_psnr_db"].num, 40.0);
}

TEST(ValidateAgainst, EightBitQuantisationPasses) {
    TempDir dir;
    // samples/ramp16.avf: uint16 (mapping 0..1) whose data do not span the type.
    const std::string sample = (samples_dir() / "ramp16.avf").string();
    auto in = volio::open(sample);
    ASSERT_TRUE(in.ok()) << in.error().to_string();
    auto sv = in->read_frames(0, in->spec.frames);
    ASSERT_TRUE(sv.ok());
    const Range dr = *data_range(*sv, 0);
    expect_quantisation_passes(sample, (dir / "ramp16_8.xvf").string(), Range{dr.min / 65535, dr.max / 65535});
    expect_quantisation_passes(sample, (dir / "ramp16_8.avf").string(), Range{dr.min / 65535, dr.max / 65535});
    // RVF holds no mapping (its advice for 16-bit input is --type uint8): read back
    // as convert --type wrote it, the quantisation passes too (issue 12 item 10).
    {
        const std::string rvf = (dir / "ramp16_8.rvf").string();
        ASSERT_EQ(run_cli({"convert", sample, rvf, "--type", "uint8", "--quiet"}).exit_code, 0);
        auto v = run_cli({"validate", "--against", sample, rvf, "--json"});
        EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
        VOLIO_PARSE_JSON(j, v.out);
        EXPECT_EQ(j["against"]["check"].str, "values");
        EXPECT_GE(j["against"]["images"]["min_psnr_db"].num, 40.0);
        // The same file with one slice zeroed fails, naming the voxel.
        auto o = volio::open(rvf);
        ASSERT_TRUE(o.ok());
        auto vol = o->read_frames(0, 1);
        ASSERT_TRUE(vol.ok());
        const std::size_t slice = vol->spec.bytes_per_slice();
        std::fill_n(vol->frames[0].data() + 2 * slice, slice, std::byte{0});
        const std::string cut = (dir / "ramp16_8_cut.rvf").string();
        ASSERT_TRUE(volio::write(*vol, cut).ok());
        auto bad = run_cli({"validate", "--against", sample, cut, "--json"});
        EXPECT_EQ(bad.exit_code, 1) << bad.out;
        VOLIO_PARSE_JSON(jb, bad.out);
        EXPECT_EQ(jb["problems"][0]["code"].str, "against-values");
        EXPECT_EQ(jb["against"]["first_difference"]["voxel"][2].u64(), 2u);
    }

    // 12-bit MR in uint16 (corpus): samples 0..max of 4095, mapping 0..1 over 0..65535.
    if (corpus_dir().empty()) GTEST_SKIP() << "shared corpus not found; the sample alone was checked";
    const std::string mr = (corpus_dir() / "real" / "dicom" / "mr_sag_t1_35slices").string();
    if (!fs::exists(mr)) GTEST_SKIP() << mr << " missing";
    auto m = volio::open(mr);
    ASSERT_TRUE(m.ok()) << m.error().to_string();
    auto mv = m->read_frames(0, 1);
    ASSERT_TRUE(mv.ok());
    const Range mr_range = *data_range(*mv, 0);
    EXPECT_LE(mr_range.max, 4095.0);
    expect_quantisation_passes(mr, (dir / "mr8.xvf").string(), Range{mr_range.min / 65535, mr_range.max / 65535});
}

// render -o OUT.png (libpng) is the float image render -o OUT.tif writes,
// over black, each component round(255 * clamp(c, 0, 1)): exactly.
TEST(RenderCli, PngIsTheFloatImageRounded) {
    TempDir dir;
    const std::string in = write_volume(dir, "ball.rvf", ball());
    const std::string png = (dir / "r.png").string(), tif = (dir / "r.tif").string();
    for (const std::string& out : {png, tif})
        ASSERT_EQ(run_cli({"render", in, "-o", out, "--size", "40x28", "--view", "35,20", "--preset", "hot"}).exit_code, 0);
    const Png p = read_png(png);
    const Picture f = read_picture(tif);
    ASSERT_EQ(p.width, 40);
    ASSERT_EQ(p.height, 28);
    ASSERT_EQ(p.format, PNG_FORMAT_RGB);
    ASSERT_EQ(f.channels, 4);
    int lit = 0;
    for (int r = 0; r < 28; ++r)
        for (int c = 0; c < 40; ++c)
            for (int ch = 0; ch < 3; ++ch) {
                const float v = std::clamp(f.at(c, r, ch), 0.0f, 1.0f);
                const auto want = static_cast<std::uint8_t>(std::lround(v * 255.0f));
                const std::uint8_t got = p.px[(static_cast<std::size_t>(r) * 40 + c) * 3 + ch];
                ASSERT_EQ(got, want) << c << "," << r << " channel " << ch;
                lit += got > 0;
            }
    EXPECT_GT(lit, 100) << "the ball is drawn";
}

}  // namespace
}  // namespace volio::test::cli
