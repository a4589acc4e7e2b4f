// volio convert and info with XVF and transfer functions: --xvf-flavor,
// --no-compress, --tf / --tf-clear, --icon, warnings on what a format does not
// keep, --as-frames (files and folders), info --tf.
#include <algorithm>
#include <array>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cli_util.h"
#include "volio/icon.h"
#include "volio/tf_io.h"

namespace volio::test::cli {
namespace {

namespace fs = std::filesystem;

Spec spec_of(const std::string& path) {
    auto s = volio::read_spec(path);
    if (!s) throw std::runtime_error(s.error().to_string());
    return std::move(*s);
}

std::string text_of(const std::string& path) {
    auto b = read_file_bytes(path);
    return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}

void write_text(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

// uint8 slices of constant value: RLE shrinks them a lot.
Volume slab_volume(std::uint64_t nx, std::uint64_t ny, std::uint64_t nz, std::uint8_t seed) {
    Spec s;
    s.dims = {nx, ny, nz};
    Volume v = Volume::allocate(s);
    auto px = v.samples<std::uint8_t>(0);
    for (std::size_t i = 0; i < px.size(); ++i)
        px[i] = static_cast<std::uint8_t>(seed + 13 * (i / (nx * ny)));
    return v;
}

// The shortest text of a float32, as info writes TF parameters.
std::string f32(float x) {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

// A JSON array of numbers as "a b c" (their texts as written).
std::string nums(const JValue& a) {
    std::string s;
    for (const JValue& v : a.arr) s += (s.empty() ? "" : " ") + v.raw_number;
    return s;
}

// Every Virvo widget kind (spec/TF.md §4).
const char* const kVtf =
    "TF_COLOR c0 0.25 0.5 0.5 0 0.5 1\n"
    "TF_PYRAMID tissue 0.4 0.5 0.5 0.3 1 1 0.1 1 1 1 0.8 0.6 1 0.5\n"
    "TF_BELL bone 0.85 0.5 0.5 0.1 1 1 0.2 0.3 0.4 1 0.9\n"
    "TF_SKIP gap 0.3 0.5 0.5 0.05 1 1\n"
    "TF_CUSTOM free 1 1 1 2\n"
    "0 -0.5 0 0\n"
    "0.7 0.1 0 0\n";

// in.rvf and an XVF of it carrying kVtf's transfer function.
struct WithTf {
    TempDir dir;
    std::string rvf, vtf, xvf;
    WithTf() {
        rvf = write_volume(dir, "in.rvf", slab_volume(12, 10, 8, 3));
        vtf = (dir / "tf.vtf").string();
        write_text(vtf, kVtf);
        xvf = (dir / "tf.xvf").string();
        auto r = run_cli({"convert", rvf, xvf, "--tf", vtf});
        if (r.exit_code != 0) throw std::runtime_error("convert --tf: " + r.err);
    }
};

void expect_vtf_widgets(const JValue& tf) {
    EXPECT_EQ(tf["name"].str, "");
    EXPECT_EQ(tf["kind"].str, "widgets");
    EXPECT_EQ(tf["interpolation"].str, "rgb");
    EXPECT_EQ(tf["discrete_colors"].u64(), 0u);
    EXPECT_EQ(tf["table_entries"].u64(), 0u);
    EXPECT_EQ(tf["table"].size(), 0u);
    const JValue& pins = tf["colors"];
    ASSERT_EQ(pins.size(), 1u);
    EXPECT_EQ(pins[0]["pos"].raw_number, "0.25");
    EXPECT_EQ(nums(pins[0]["rgb"]), "0 0.5 1");
    const JValue& w = tf["widgets"];
    ASSERT_EQ(w.size(), 4u);

    EXPECT_EQ(w[0]["name"].str, "tissue");
    EXPECT_EQ(w[0]["kind"].str, "peak");
    EXPECT_EQ(w[0]["pos"].raw_number, "0.4");
    EXPECT_EQ(w[0]["top"].raw_number, "0.1");
    EXPECT_EQ(w[0]["bottom"].raw_number, "0.3");
    EXPECT_EQ(w[0]["opacity"].raw_number, "0.5");
    EXPECT_EQ(nums(w[0]["color"]), "1 0.8 0.6");

    EXPECT_EQ(w[1]["name"].str, "bone");
    EXPECT_EQ(w[1]["kind"].str, "bell");
    EXPECT_EQ(w[1]["pos"].raw_number, "0.85");
    EXPECT_EQ(w[1]["width"].raw_number, "0.1");
    EXPECT_EQ(w[1]["peak"].raw_number, f32(virvo_bell_peak(0.9f, 0.1f)));
    EXPECT_EQ(std::strtof(w[1]["peak"].raw_number.c_str(), nullptr), virvo_bell_peak(0.9f, 0.1f));
    EXPECT_EQ(nums(w[1]["color"]), "0.2 0.3 0.4");

    EXPECT_EQ(w[2]["name"].str, "gap");
    EXPECT_EQ(w[2]["kind"].str, "blank");
    EXPECT_EQ(w[2]["pos"].raw_number, "0.3");
    EXPECT_EQ(w[2]["width"].raw_number, "0.05");
    EXPECT_FALSE(w[2].has("color"));

    EXPECT_EQ(w[3]["name"].str, "free");
    EXPECT_EQ(w[3]["kind"].str, "custom");
    EXPECT_EQ(w[3]["pos"].raw_number, "0.5");
    EXPECT_EQ(w[3]["width"].raw_number, "1");
    const JValue& pts = w[3]["points"];
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_EQ(pts[0]["x"].raw_number, "-0.5");
    EXPECT_EQ(pts[0]["opacity"].raw_number, "0");
    EXPECT_EQ(pts[1]["x"].raw_number, "0.1");
    EXPECT_EQ(pts[1]["opacity"].raw_number, "0.7");
}

// --- flavours and compression --------------------------------------------------------

TEST(XvfCli, RvfToXvfToRvfIsByteIdentical) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(20, 10, 5, 1, 1, SampleType::u8));
    std::string mid = (dir / "mid.xvf").string(), back = (dir / "back.rvf").string();
    auto r = run_cli({"convert", in, mid});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");  // XVF keeps everything an RVF has: no warning
    EXPECT_EQ(text_of(mid).substr(0, 9), "VIRVO-XVF");
    r = run_cli({"convert", mid, back});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(read_file_bytes(back), read_file_bytes(in));
}

TEST(XvfCli, VirvoFlavorWritesTextXvf) {
    TempDir dir;
    Volume v = pattern_volume(9, 7, 5, 1, 1, SampleType::u8, 4);
    std::string in = write_volume(dir, "in.rvf", v);
    std::string out = (dir / "text.xvf").string();
    auto r = run_cli({"convert", in, out, "--xvf-flavor", "virvo"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(text_of(out).substr(0, 4), "XVF\n");
    EXPECT_TRUE(same_voxels(read_back(out), v));
    // binary is the default, and can be asked for by name.
    std::string bin = (dir / "bin.xvf").string();
    ASSERT_EQ(run_cli({"convert", in, bin, "--xvf-flavor=binary"}).exit_code, 0);
    EXPECT_EQ(text_of(bin).substr(0, 10), std::string("VIRVO-XVF\0", 10));
    EXPECT_TRUE(same_voxels(read_back(bin), v));
}

TEST(XvfCli, NoCompressIsBiggerWithTheSameVoxels) {
    TempDir dir;
    Volume v = slab_volume(32, 32, 16, 5);
    std::string in = write_volume(dir, "in.rvf", v);
    std::string rle = (dir / "rle.xvf").string(), raw = (dir / "raw.xvf").string();
    ASSERT_EQ(run_cli({"convert", in, rle}).exit_code, 0);
    auto r = run_cli({"convert", in, raw, "--no-compress"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_GT(fs::file_size(raw), fs::file_size(rle));
    EXPECT_GT(fs::file_size(raw), 32u * 32 * 16);
    EXPECT_EQ(spec_of(rle).compression, "rle");
    EXPECT_EQ(spec_of(raw).compression, "none");
    EXPECT_TRUE(same_voxels(read_back(raw), v));
    EXPECT_TRUE(same_voxels(read_back(rle), v));
    // The text flavour takes it too.
    std::string text = (dir / "text.xvf").string();
    ASSERT_EQ(run_cli({"convert", in, text, "--xvf-flavor", "virvo", "--no-compress"}).exit_code, 0);
    EXPECT_TRUE(same_voxels(read_back(text), v));
}

TEST(XvfCli, XvfFlavorWithRvfOutputIsAUsageError) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    std::string out = (dir / "out.rvf").string();
    auto r = run_cli({"convert", in, out, "--xvf-flavor", "virvo"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err,
              "volio convert: --xvf-flavor goes with an XVF output; " + out +
                  " is written as rvf\nrun 'volio convert --help' for usage\n");
    EXPECT_FALSE(fs::exists(out));
    // An unknown flavour, even with an XVF output.
    r = run_cli({"convert", in, (dir / "out.xvf").string(), "--xvf-flavor", "ascii"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "--xvf-flavor wants binary")) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.xvf"));
}

TEST(XvfCli, NoCompressWithRvfOutputIsAUsageError) {
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    std::string out = (dir / "out.rvf").string();
    auto r = run_cli({"convert", in, out, "--no-compress"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "volio convert: --no-compress: rvf takes no compression option")) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

// --- transfer functions ----------------------------------------------------------------

TEST(XvfCli, TfFromVtfFileIsAttached) {
    WithTf t;
    auto r = run_cli({"info", "--json", "--tf", t.xvf});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["schema"].str, "volio-info/1");
    EXPECT_EQ(j["transfer_functions"].u64(), 1u);
    const JValue& list = j["transfer_function_details"];
    ASSERT_EQ(list.size(), 1u);
    expect_vtf_widgets(list[0]);
    // The library reads back what read_vtf makes of the file.
    auto expected = read_vtf(t.vtf);
    ASSERT_TRUE(expected.ok());
    EXPECT_EQ(spec_of(t.xvf).transfer_functions, *expected);
    // The voxels are untouched.
    EXPECT_TRUE(same_voxels(read_back(t.xvf), read_back(t.rvf)));
}

TEST(XvfCli, InfoWithoutTfKeepsTheShortForm) {
    WithTf t;
    auto r = run_cli({"info", "--json", t.xvf});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["transfer_functions"].u64(), 1u);
    EXPECT_EQ(j["transfer_function_names"].size(), 1u);
    EXPECT_FALSE(j.has("transfer_function_details"));
    r = run_cli({"info", t.xvf});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "transfer functions: 1\nicon:")) << r.out;
}

TEST(XvfCli, InfoTfTextHasOneLinePerPinAndWidget) {
    WithTf t;
    auto r = run_cli({"info", "--tf", t.xvf});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string expected =
        "transfer functions: 1\n"
        "transfer function 0: \"\", 1 colour pin, 4 widgets, rgb interpolation\n"
        "                      colour pin pos 0.25 rgb 0 0.5 1\n"
        "                      peak \"tissue\": pos 0.4 top 0.1 bottom 0.3 opacity 0.5 color 1 0.8 0.6\n"
        "                      bell \"bone\": pos 0.85 width 0.1 peak " +
        f32(virvo_bell_peak(0.9f, 0.1f)) +
        " color 0.2 0.3 0.4\n"
        "                      blank \"gap\": pos 0.3 width 0.05\n"
        "                      custom \"free\": pos 0.5 width 1 points (-0.5, 0) (0.1, 0.7)\n"
        "icon:               none\n";
    EXPECT_TRUE(contains(r.out, expected)) << r.out;
}

TEST(XvfCli, TfFromAnotherXvf) {
    WithTf t;
    std::string other = write_volume(t.dir, "other.rvf", slab_volume(6, 6, 6, 9));
    std::string out = (t.dir / "other.xvf").string();
    auto r = run_cli({"convert", other, out, "--tf", t.xvf});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(spec_of(out).transfer_functions, spec_of(t.xvf).transfer_functions);
    EXPECT_EQ(spec_of(out).transfer_functions.size(), 1u);
    EXPECT_TRUE(same_voxels(read_back(out), read_back(other)));
    // --tf replaces: the one from the .vtf over an XVF that has one already.
    r = run_cli({"convert", out, out, "--tf", t.vtf});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(spec_of(out).transfer_functions.size(), 1u);
    // A volume without transfer functions is refused, before OUT is written.
    std::string none = (t.dir / "none.xvf").string();
    r = run_cli({"convert", other, none, "--tf", other});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, other + ": has no transfer functions")) << r.err;
    EXPECT_FALSE(fs::exists(none));
}

TEST(XvfCli, TfClearRemoves) {
    WithTf t;
    std::string out = (t.dir / "clear.xvf").string();
    auto r = run_cli({"convert", t.xvf, out, "--tf-clear"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(spec_of(out).transfer_functions.empty());
    r = run_cli({"info", "--json", "--tf", out});
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["transfer_functions"].u64(), 0u);
    EXPECT_EQ(j["transfer_function_details"].size(), 0u);
    // --tf and --tf-clear exclude each other.
    r = run_cli({"convert", t.xvf, out, "--tf-clear", "--tf", t.vtf});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "--tf and --tf-clear exclude each other")) << r.err;
}

TEST(XvfCli, TransferFunctionsAreKeptThroughXvf) {
    WithTf t;
    std::string copy = (t.dir / "copy.xvf").string();
    auto r = run_cli({"convert", t.xvf, copy});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(spec_of(copy).transfer_functions, spec_of(t.xvf).transfer_functions);
}

// --- what a format does not keep -------------------------------------------------------

TEST(XvfCli, ToAvfWarnsAboutTheTransferFunction) {
    VOLIO_REQUIRE_AVF();
    WithTf t;
    std::string out = (t.dir / "out.avf").string();
    auto r = run_cli({"convert", t.xvf, out});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err, "volio convert: warning: " + out + ": avf does not keep: transfer functions (1)\n");
    EXPECT_TRUE(same_voxels(read_back(out), read_back(t.xvf)));
    // --quiet silences it.
    r = run_cli({"convert", t.xvf, out, "--quiet"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_TRUE(fs::exists(out));
}

TEST(XvfCli, ToRvfWarnsAboutEverythingItDrops) {
    TempDir dir;
    Volume v = pattern_volume(6, 5, 4, 1, 1, SampleType::u8);
    v.spec.spacing = {0.5, 1, 2};
    std::string in = write_volume(dir, "in.xvf", v);
    std::string out = (dir / "out.rvf").string();
    auto r = run_cli({"convert", in, out, "--icon", "8"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "volio convert: warning: " + out + ": rvf does not keep: spacing, icon\n");
}

// --- icons -------------------------------------------------------------------------------

TEST(XvfCli, IconIsMadeKeptAndRemoved) {
    TempDir dir;
    Volume v = pattern_volume(20, 12, 6, 1, 1, SampleType::u8, 2);
    std::string in = write_volume(dir, "in.rvf", v);
    std::string out = (dir / "icon.xvf").string();
    auto r = run_cli({"convert", in, out, "--icon", "16"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_cli({"info", "--json", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    {
        VOLIO_PARSE_JSON(j, r.out);
        EXPECT_EQ(j["icon"].u64(), 16u);
    }
    r = run_cli({"info", out});
    EXPECT_TRUE(contains(r.out, "icon:               16x16\n")) << r.out;
    // The icon is make_icon's maximum-intensity projection.
    auto expected = make_icon(read_back(in), 16);
    ASSERT_TRUE(expected.ok());
    EXPECT_EQ(spec_of(out).icon, *expected);

    // Kept through a conversion (binary to text XVF and back) ...
    std::string text = (dir / "text.xvf").string(), again = (dir / "again.xvf").string();
    ASSERT_EQ(run_cli({"convert", out, text, "--xvf-flavor", "virvo"}).exit_code, 0);
    ASSERT_EQ(run_cli({"convert", text, again}).exit_code, 0);
    EXPECT_EQ(spec_of(again).icon, *expected);
    // ... and removed with --icon 0.
    std::string none = (dir / "none.xvf").string();
    ASSERT_EQ(run_cli({"convert", out, none, "--icon", "0"}).exit_code, 0);
    EXPECT_EQ(spec_of(none).icon.size, 0u);
    EXPECT_TRUE(same_voxels(read_back(none), v));
    // Too large: refused before anything is read or written.
    r = run_cli({"convert", in, none, "--icon", "4097"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "--icon 4097")) << r.err;
}

// --- several inputs as time steps --------------------------------------------------------

TEST(XvfCli, AsFramesJoinsThreeFiles) {
    TempDir dir;
    std::vector<Volume> parts;
    std::vector<std::string> args{"convert"};
    for (std::uint32_t i = 0; i < 3; ++i) {
        parts.push_back(pattern_volume(10, 8, 6, 1, 1, SampleType::u8, 20 + i));
        args.push_back(write_volume(dir, "part" + std::to_string(i) + ".rvf", parts.back()));
    }
    std::string out = (dir / "joined.xvf").string();
    args.push_back(out);
    args.push_back("--as-frames");
    auto r = run_cli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    Volume v = read_back(out);
    ASSERT_EQ(v.spec.frames, 3u);
    EXPECT_EQ(v.spec.dims, (std::array<std::uint64_t, 3>{10, 8, 6}));
    for (std::size_t f = 0; f < 3; ++f) {
        auto got = v.frames[f].bytes();
        auto want = parts[f].frames[0].bytes();
        ASSERT_EQ(got.size(), want.size());
        EXPECT_TRUE(std::equal(got.begin(), got.end(), want.begin())) << "frame " << f;
    }
    // --frames counts over all inputs together.
    std::string two = (dir / "two.xvf").string();
    r = run_cli({"convert", args[1], args[2], args[3], two, "--as-frames", "--frames", "1:2"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    Volume w = read_back(two);
    ASSERT_EQ(w.spec.frames, 2u);
    EXPECT_TRUE(std::equal(w.frames[0].bytes().begin(), w.frames[0].bytes().end(),
                           parts[1].frames[0].bytes().begin()));
    EXPECT_TRUE(std::equal(w.frames[1].bytes().begin(), w.frames[1].bytes().end(),
                           parts[2].frames[0].bytes().begin()));
    r = run_cli({"convert", args[1], args[2], args[3], two, "--as-frames", "--frame", "3"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "--frame 3: the 3 inputs have 3 time steps (0..2)")) << r.err;
}

TEST(XvfCli, AsFramesAppendsEveryFrameOfEachInput) {
    TempDir dir;
    Volume a = pattern_volume(5, 4, 3, 2, 1, SampleType::u16, 1);
    Volume b = pattern_volume(5, 4, 3, 1, 1, SampleType::u16, 2);
    a.spec.spacing = {0.5, 0.25, 2};
    std::string pa = write_volume(dir, "a.xvf", a), pb = write_volume(dir, "b.xvf", b);
    std::string out = (dir / "ab.xvf").string();
    auto r = run_cli({"convert", "--as-frames", pa, pb, out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    Volume v = read_back(out);
    ASSERT_EQ(v.spec.frames, 3u);
    EXPECT_EQ(v.spec.spacing, a.spec.spacing);  // the header comes from the first input
    const Volume* src[3] = {&a, &a, &b};
    const std::size_t idx[3] = {0, 1, 0};
    for (std::size_t f = 0; f < 3; ++f) {
        auto got = v.frames[f].bytes();
        auto want = src[f]->frames[idx[f]].bytes();
        EXPECT_TRUE(std::equal(got.begin(), got.end(), want.begin(), want.end())) << "frame " << f;
    }
}

TEST(XvfCli, AsFramesMismatchNamesTheFile) {
    TempDir dir;
    std::string a = write_volume(dir, "a.rvf", pattern_volume(8, 8, 4, 1, 1, SampleType::u8, 1));
    std::string b = write_volume(dir, "b.rvf", pattern_volume(8, 8, 4, 1, 1, SampleType::u8, 2));
    std::string c = write_volume(dir, "c.rvf", pattern_volume(8, 8, 5, 1, 1, SampleType::u8, 3));
    std::string out = (dir / "out.xvf").string();
    auto r = run_cli({"convert", a, b, c, out, "--as-frames"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "volio convert: " + c + ": dims 8x8x5 differ from the first input's 8x8x4")) << r.err;
    EXPECT_FALSE(contains(r.err, b + ":")) << r.err;
    EXPECT_FALSE(fs::exists(out));

    // Sample type and channel count count too.
    std::string t16 = write_volume(dir, "t16.xvf", pattern_volume(8, 8, 4, 1, 1, SampleType::u16));
    r = run_cli({"convert", a, t16, out, "--as-frames"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, t16 + ": sample type uint16 differs from the first input's uint8")) << r.err;
    std::string rgb = write_volume(dir, "rgb.xvf", pattern_volume(8, 8, 4, 1, 3, SampleType::u8));
    r = run_cli({"convert", a, rgb, out, "--as-frames"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, rgb + ": 3 channels differ from the first input's 1")) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

TEST(XvfCli, AsFramesFolderInNaturalOrder) {
    TempDir dir;
    fs::create_directory(dir / "slices");
    const int numbers[3] = {2, 10, 1};
    std::map<int, Volume> by_number;
    for (int n : numbers) {
        Volume v = pattern_volume(6, 6, 3, 1, 1, SampleType::u8, static_cast<std::uint32_t>(n));
        write_volume(dir, "slices/slice" + std::to_string(n) + ".rvf", v);
        by_number.emplace(n, std::move(v));
    }
    write_text((dir / "slices" / ".DS_Store").string(), "hidden files are skipped");
    fs::create_directory(dir / "slices" / "sub");  // so are folders
    std::string out = (dir / "stack.xvf").string();
    auto r = run_cli({"convert", (dir / "slices").string(), out, "--as-frames"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    Volume v = read_back(out);
    ASSERT_EQ(v.spec.frames, 3u);
    const int order[3] = {1, 2, 10};
    for (std::size_t f = 0; f < 3; ++f) {
        auto got = v.frames[f].bytes();
        auto want = by_number.at(order[f]).frames[0].bytes();
        EXPECT_TRUE(std::equal(got.begin(), got.end(), want.begin(), want.end())) << "frame " << f;
    }
}

TEST(XvfCli, AsFramesFolderWithUnnumberedOrUnreadableFiles) {
    TempDir dir;
    fs::create_directory(dir / "s");
    write_volume(dir, "s/s1.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    write_text((dir / "s" / "README").string(), "notes");
    std::string out = (dir / "out.xvf").string();
    auto r = run_cli({"convert", (dir / "s").string(), out, "--as-frames"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "this one has none: README")) << r.err;
    fs::remove(dir / "s" / "README");
    write_text((dir / "s" / "s2.txt").string(), "not a volume");
    r = run_cli({"convert", (dir / "s").string(), out, "--as-frames"});
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_TRUE(contains(r.err, (dir / "s" / "s2.txt").string() + ": ")) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

TEST(XvfCli, MoreThanTwoArgumentsNeedAsFrames) {
    TempDir dir;
    std::string a = write_volume(dir, "a.rvf", pattern_volume(4, 4, 4, 1, 1, SampleType::u8));
    std::string out = (dir / "out.xvf").string();
    auto r = run_cli({"convert", a, a, out});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "volio convert: unexpected argument '" + out + "'\nrun 'volio convert --help' for usage\n");
    EXPECT_FALSE(fs::exists(out));
}

// --- the shared corpus -----------------------------------------------------------------

TEST(XvfCli, CorpusSoftpyramidHasATableTf) {
    VOLIO_REQUIRE_CORPUS();
    const std::string path = (corpus_dir() / "virvo" / "input" / "softpyramid.xvf").string();
    if (!fs::exists(path)) GTEST_SKIP() << path << " missing";
    auto r = run_cli({"info", "--json", "--tf", path});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    const JValue& list = j["transfer_function_details"];
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(list[0]["kind"].str, "table");
    EXPECT_EQ(list[0]["table_entries"].u64(), 256u);
    ASSERT_EQ(list[0]["table"].size(), 256u);
    EXPECT_EQ(list[0]["table"][13][3].u64(), 10u);  // the one dent in the alpha ramp
    EXPECT_EQ(list[0]["table"][12][3].u64(), 12u);
    EXPECT_EQ(list[0]["widgets"].size(), 0u);
    r = run_cli({"info", "--tf", path});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "lookup table of 256 entries")) << r.out;
    EXPECT_TRUE(contains(r.out, "    8: 001fff08 0023ff09 0027ff0a 002bff0b 002fff0c 0033ff0a")) << r.out;
}

TEST(XvfCli, CorpusSphereTfWidgets) {
    VOLIO_REQUIRE_CORPUS();
    const std::string path = (corpus_dir() / "virvo" / "sphere8_tf.xvf").string();
    if (!fs::exists(path)) GTEST_SKIP() << path << " missing";
    auto r = run_cli({"info", "--json", "--tf", path});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    const JValue& list = j["transfer_function_details"];
    ASSERT_EQ(list.size(), 2u);
    EXPECT_EQ(list[0]["kind"].str, "widgets");
    ASSERT_EQ(list[0]["colors"].size(), 3u);
    EXPECT_EQ(list[0]["colors"][1]["pos"].raw_number, "0.5");
    EXPECT_EQ(nums(list[0]["colors"][1]["rgb"]), "0 1 0");
    const JValue& w = list[0]["widgets"];
    ASSERT_EQ(w.size(), 2u);
    EXPECT_EQ(w[0]["kind"].str, "peak");
    EXPECT_EQ(w[0]["name"].str, "tissue");
    EXPECT_EQ(w[0]["pos"].raw_number, "0.4");
    EXPECT_EQ(w[0]["top"].raw_number, "0.1");
    EXPECT_EQ(w[0]["bottom"].raw_number, "0.3");
    EXPECT_EQ(w[0]["opacity"].raw_number, "0.5");
    EXPECT_EQ(nums(w[0]["color"]), "1 0.8 0.6");
    EXPECT_EQ(w[1]["kind"].str, "bell");
    EXPECT_EQ(w[1]["name"].str, "bone");
    EXPECT_EQ(w[1]["pos"].raw_number, "0.85");
    EXPECT_EQ(w[1]["width"].raw_number, "0.1");
    EXPECT_FALSE(w[1].has("color"));
    ASSERT_EQ(list[1]["widgets"].size(), 1u);
    EXPECT_EQ(list[1]["widgets"][0]["kind"].str, "peak");
    EXPECT_EQ(list[1]["widgets"][0]["name"].str, "ramp");
    EXPECT_EQ(list[1]["widgets"][0]["bottom"].raw_number, "1");
}

TEST(XvfCli, CorpusTfFromSphereOntoAnRvf) {
    VOLIO_REQUIRE_CORPUS();
    const std::string tf = (corpus_dir() / "virvo" / "sphere8_tf.xvf").string();
    if (!fs::exists(tf)) GTEST_SKIP() << tf << " missing";
    TempDir dir;
    std::string in = write_volume(dir, "in.rvf", slab_volume(8, 8, 8, 1));
    std::string out = (dir / "out.xvf").string();
    auto r = run_cli({"convert", in, out, "--tf", tf});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(spec_of(out).transfer_functions, spec_of(tf).transfer_functions);
}

}  // namespace
}  // namespace volio::test::cli
