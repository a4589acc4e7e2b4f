// The anatomical frame on the command line: `info` shows it, and `render` and
// `thumb` look at the patient from the front whatever the acquisition plane
// (`--view-frame volume`: the volume's own axes), spec/render.md "Default views".
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <dlfcn.h>

#include "cli_util.h"

namespace volio::test::cli {
namespace {

constexpr int kN = 16;

// An object off-centre towards the patient's left, front and head (LPS mm
// from the volume's centre), each part its own brightness.
std::uint8_t phantom(double x, double y, double z) {
    auto in = [&](double cx, double cy, double cz, double r) {
        return (x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz) <= r * r;
    };
    if (in(4.5, 0, 0, 2.2)) return 250;
    if (in(0, -4.5, 0.5, 2.0)) return 190;
    if (in(0.5, 0.5, 4.5, 2.5)) return 150;
    if (in(0, 0, 0, 3.5)) return 110;
    return 0;
}

// The phantom sampled on axes with these LPS directions (rows), centred at the origin.
Volume acquired(const std::array<double, 9>& axes) {
    Spec s;
    s.dims = {kN, kN, kN};
    s.orientation = axes;
    s.frame = Frame::lps;
    Volume v = Volume::allocate(s);
    auto d = v.samples<std::uint8_t>(0);
    for (int k = 0; k < kN; ++k)
        for (int j = 0; j < kN; ++j)
            for (int i = 0; i < kN; ++i) {
                const double idx[3] = {i - (kN - 1) / 2.0, j - (kN - 1) / 2.0, k - (kN - 1) / 2.0};
                double p[3] = {0, 0, 0};
                for (int a = 0; a < 3; ++a)
                    for (int w = 0; w < 3; ++w) p[w] += axes[3 * a + w] * idx[a];
                d[static_cast<std::size_t>((k * kN + j) * kN + i)] = phantom(p[0], p[1], p[2]);
            }
    return v;
}

const std::array<double, 9> kAxial{1, 0, 0, 0, 1, 0, 0, 0, 1};
const std::array<double, 9> kSagittal{0, 1, 0, 0, 0, -1, -1, 0, 0};  // DICOM's rows, columns, normal

// The PNG's bytes as read back by the CLI's OIIO plugin.
std::vector<float> pixels(const std::string& path) {
    using ReadFn = int (*)(const char*, float*, std::size_t, int*, int*, int*, int*, char*, std::size_t);
    static ReadFn read = [] {
        void* h = ::dlopen(VOLIO_OIIO_PLUGIN_PATH, RTLD_LAZY | RTLD_LOCAL);
        return h ? reinterpret_cast<ReadFn>(::dlsym(h, "volio_oiio_read")) : nullptr;
    }();
    if (!read) return {};
    int w = 0, h = 0, c = 0, fl = 0;
    char err[256] = "";
    if (read(path.c_str(), nullptr, 0, &w, &h, &c, &fl, err, sizeof err) != 2) return {};
    std::vector<float> px(static_cast<std::size_t>(w) * h * c);
    if (read(path.c_str(), px.data(), px.size(), &w, &h, &c, &fl, err, sizeof err) != 0) return {};
    return px;
}

double mean_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
    if (a.size() != b.size() || a.empty()) return 1e9;
    double s = 0;
    for (std::size_t i = 0; i < a.size(); ++i) s += std::fabs(double(a[i]) - b[i]);
    return s / static_cast<double>(a.size());
}

TEST(ViewFrameCli, InfoShowsTheFrame) {
    TempDir dir;
    const std::string in = write_volume(dir, "s.xvf", acquired(kSagittal));
    auto r = run_cli({"info", in, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["frame"].str, "LPS");
    EXPECT_TRUE(contains(run_cli({"info", in}).out, "\nframe:              LPS\n"));
    // No frame: JSON says none (the text shows no line: checker32.rvf's example in the docs).
    Volume plain = acquired(kAxial);
    plain.spec.frame = Frame::none;
    auto rp = run_cli({"info", write_volume(dir, "p.xvf", plain), "--json"});
    VOLIO_PARSE_JSON(jp, rp.out);
    EXPECT_EQ(jp["frame"].str, "none");
}

// A few runs only: each process loads the image writer.
TEST(ViewFrameCli, RenderAndThumbSeeThePatientFromTheFront) {
    TempDir dir;
    const std::string axial = write_volume(dir, "axial.xvf", acquired(kAxial));
    const std::string sagittal = write_volume(dir, "sagittal.xvf", acquired(kSagittal));
    std::string view_frame;
    auto draw = [&](std::vector<std::string> args, const std::string& out) {
        args.insert(args.end(), {"-o", (dir / out).string(), "--preset", "hot", "--size", "48"});
        if (args[0] == "render") args.push_back("--json");
        auto r = run_cli(args);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        if (args[0] == "render") {
            auto j = parse_json(r.out);
            view_frame = j ? (*j)["view_frame"].str : "";
        }
        return pixels((dir / out).string());
    };
    const auto a = draw({"render", axial}, "a.png");
    EXPECT_EQ(view_frame, "patient");
    const auto s = draw({"render", sagittal}, "s.png");
    const auto s_own = draw({"render", sagittal, "--view-frame", "volume"}, "so.png");
    EXPECT_EQ(view_frame, "volume");
    ASSERT_FALSE(a.empty());
    EXPECT_LE(mean_abs_diff(a, s), 0.002);  // from the front the grids' slices line up
    EXPECT_GE(mean_abs_diff(a, s_own), 0.02);
    // --view turns from the patient's front: from the left, both series alike.
    const auto al = draw({"render", axial, "--view", "90,0"}, "al.png");
    const auto sl = draw({"render", sagittal, "--view", "90,0"}, "sl.png");
    EXPECT_LE(mean_abs_diff(al, sl), 0.006);
    EXPECT_GE(mean_abs_diff(al, a), 0.02);
    // thumb: turned and tilted from the front (shear-warp slices the two grids
    // along different axes then: measured mean 0.0038; 0.040 in the volume's own axes).
    const auto ta = draw({"thumb", axial}, "ta.png");
    const auto ts = draw({"thumb", sagittal}, "ts.png");
    EXPECT_LE(mean_abs_diff(ta, ts), 0.006);

    auto bad = run_cli({"render", sagittal, "--view-frame", "sideways"});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_TRUE(contains(bad.err, "--view-frame wants patient or volume, got 'sideways'")) << bad.err;
}

}  // namespace
}  // namespace volio::test::cli
