// volio thumb, render, compare and validate --against: exit codes, the images
// read back with OpenImageIO, the JSON fields, and compare's numbers on volumes
// whose differences are known.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include <dlfcn.h>

#include "cli_util.h"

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

TEST(CompareCli, KnownVoxelDifferences) {
    TempDir dir;
    Volume a = ball(16), b = ball(16);
    auto pb = b.samples<std::uint8_t>(0);
    pb[0] = 5;                  // 0 -> 5
    pb[100] = 10;               // 0 -> 10
    pb[8 * 256 + 8 * 16 + 8] = 180;  // the centre, 200 -> 180
    const std::string fa = write_volume(dir, "a.rvf", a), fb = write_volume(dir, "b.rvf", b);
    auto r = run_cli({"compare", fa, fb, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["schema"].str, "volio-compare/1");
    const JValue& v = j["voxels"];
    EXPECT_TRUE(v["comparable"].b);
    EXPECT_EQ(v["units"].str, "samples");
    EXPECT_EQ(v["samples"].u64(), 4096u);
    EXPECT_EQ(v["differing"].u64(), 3u);
    EXPECT_EQ(v["max_abs"].num, 20.0);
    EXPECT_DOUBLE_EQ(v["rmse"].num, std::sqrt((25.0 + 100.0 + 400.0) / 4096.0));
    const JValue& im = j["images"];
    EXPECT_EQ(im["width"].u64(), 128u);
    ASSERT_EQ(im["views"].size(), 4u);
    EXPECT_EQ(im["views"][2]["azimuth"].num, 44.0);
    EXPECT_EQ(im["views"][3]["elevation"].num, 30.0);
    EXPECT_FALSE(im["min_psnr_db"].is_null()) << "the images differ";

    // A against itself: nothing differs, the images are identical (PSNR null = infinite).
    auto same = run_cli({"compare", fa, fa, "--json"});
    VOLIO_PARSE_JSON(js, same.out);
    EXPECT_EQ(js["voxels"]["differing"].u64(), 0u);
    EXPECT_EQ(js["voxels"]["max_abs"].num, 0.0);
    EXPECT_TRUE(js["images"]["min_psnr_db"].is_null());
    auto text = run_cli({"compare", fa, fa});
    EXPECT_TRUE(contains(text.out, "min psnr: inf (identical)")) << text.out;

    // Other dimensions: no voxel comparison, the images still are.
    const std::string fc = write_volume(dir, "c.rvf", ball(12));
    auto other = run_cli({"compare", fa, fc, "--json"});
    ASSERT_EQ(other.exit_code, 0) << other.err;
    VOLIO_PARSE_JSON(jo, other.out);
    EXPECT_FALSE(jo["voxels"]["comparable"].b);
    EXPECT_TRUE(contains(jo["voxels"]["reason"].str, "16x16x16 and 12x12x12")) << jo["voxels"]["reason"].str;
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
    pb[0] = static_cast<std::uint16_t>(257 * (pa[0] + 3));  // 3/255 more in mapped units
    auto r = run_cli({"compare", write_volume(dir, "a.rvf", a), write_volume(dir, "b.xvf", b), "--json",
                      "--no-images"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["voxels"]["units"].str, "mapped");
    EXPECT_EQ(j["voxels"]["differing"].u64(), 1u);
    EXPECT_NEAR(j["voxels"]["max_abs"].num, 3.0 / 255.0, 1e-12);
    EXPECT_TRUE(j["images"].is_null());
}

TEST(ValidateAgainst, PassesCopiesFailsDamage) {
    TempDir dir;
    const std::string orig = write_volume(dir, "orig.rvf", ball(16));
    Volume empty = ball(16);
    std::fill(empty.samples<std::uint8_t>(0).begin(), empty.samples<std::uint8_t>(0).end(), 0);
    const std::string copy = write_volume(dir, "copy.rvf", ball(16));
    const std::string damaged = write_volume(dir, "damaged.rvf", empty);
    auto ok = run_cli({"validate", "--against", orig, copy});
    EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
    EXPECT_TRUE(contains(ok.out, "rendered: lowest PSNR inf (identical images)")) << ok.out;
    auto bad = run_cli({"validate", "--against", orig, damaged, "--json"});
    EXPECT_EQ(bad.exit_code, 1) << bad.out << bad.err;
    VOLIO_PARSE_JSON(j, bad.out);
    EXPECT_FALSE(j["ok"].b);
    ASSERT_GE(j["problems"].size(), 1u);
    EXPECT_EQ(j["problems"][0]["code"].str, "render-psnr");
    EXPECT_LT(j["against"]["min_psnr_db"].num, 40.0);
    EXPECT_EQ(j["against"]["views"].size(), 4u);
    // The threshold is the user's: at -1000 dB nothing fails.
    EXPECT_EQ(run_cli({"validate", "--against", orig, damaged, "--min-psnr", "-1000"}).exit_code, 0);
    EXPECT_EQ(run_cli({"validate", copy, "--min-psnr", "30"}).exit_code, 2);
    EXPECT_EQ(run_cli({"validate", "--against", (dir / "missing.rvf").string(), copy}).exit_code, 3);
}

}  // namespace
}  // namespace volio::test::cli
