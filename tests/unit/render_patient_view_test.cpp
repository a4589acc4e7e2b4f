// The patient's view (spec/render.md "Default views", issue 21 §2): one
// asymmetric phantom acquired as DICOM series in the axial, coronal, sagittal
// and an oblique plane looks the same from the patient's front, turned or not;
// a volume with left-handed axes is not drawn mirrored.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <string>

#include "dicom_series_writer.h"
#include "render_test_util.h"
#include "test_support.h"
#include "volio/io.h"
#include "volio/render.h"

namespace {

using volio::Frame;
using V = std::array<double, 3>;
namespace render = volio::render;

constexpr int kN = 24, kSize = 48;
const V kCentre{12.5, -30, 41};  // LPS, mm

// Blobs off the centre to the patient's left, front and head, each its own size:
// any turn or mirror of the patient moves one of them.
double phantom(const V& p) {
    struct Blob {
        V at;
        double sigma, height;
    };
    static const Blob blobs[] = {
        {{0, 0, 0}, 3.0, 0.45}, {{5, 0, 0}, 1.6, 0.8}, {{0, -5, 1}, 1.3, 0.65}, {{1, 1, 6}, 1.9, 0.7}};
    double v = 0;
    for (const Blob& b : blobs) {
        double r2 = 0;
        for (int j = 0; j < 3; ++j) r2 += (p[j] - kCentre[j] - b.at[j]) * (p[j] - kCentre[j] - b.at[j]);
        v += b.height * std::exp(-r2 / (2 * b.sigma * b.sigma));
    }
    return std::min(v, 1.0);
}

V unit(V v) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    return {v[0] / n, v[1] / n, v[2] / n};
}

// Rodrigues: `v` turned `deg` about `axis`.
V turned(V v, V axis, double deg) {
    axis = unit(axis);
    const double a = deg * M_PI / 180, c = std::cos(a), s = std::sin(a);
    const double d = axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2];
    const V x{axis[1] * v[2] - axis[2] * v[1], axis[2] * v[0] - axis[0] * v[2], axis[0] * v[1] - axis[1] * v[0]};
    V out{};
    for (int j = 0; j < 3; ++j) out[j] = v[j] * c + x[j] * s + axis[j] * d * (1 - c);
    return out;
}

volio::Volume acquire(const volio::test::TempDir& dir, const std::string& name, V row, V col) {
    volio::test::SeriesGeometry g;
    g.cols = g.rows = g.slices = kN;
    g.row_dir = row;
    g.col_dir = col;
    g.centre = kCentre;
    EXPECT_TRUE(volio::test::write_dicom_series(dir / name, g, [&](int c, int r, int k) {
        return static_cast<std::uint16_t>(std::lround(65535 * phantom(g.at(c, r, k))));
    }, "1.2.826.0.1.3680043.9.9999.21." + std::to_string(name.size())));
    auto v = volio::read((dir / name).string());
    EXPECT_TRUE(v) << name << ": " << (v ? "" : v.error().to_string());
    return v ? std::move(*v) : volio::Volume{};
}

volio::TransferFunction ramp() {
    volio::TransferFunction tf;
    tf.colors = {{0.2f, {1.0f, 0.4f, 0.1f}}, {0.9f, {0.3f, 0.6f, 1.0f}}};
    tf.widgets = {{"", volio::Ramp{0.45f, 0.7f, true, 0.5f}}};
    return tf;
}

render::Image draw(const volio::Volume& v, const render::Camera& cam) {
    render::Options o = render::test::view(render::Mode::shearwarp, 0, 0, kSize, ramp());
    o.camera = cam;
    o.camera.scale = 15;
    o.threads = 1;
    render::Renderer r(v);
    auto img = r.render(o);
    EXPECT_TRUE(img);
    return img ? std::move(*img) : render::Image{};
}

double mean_abs_diff(const render::Image& a, const render::Image& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) s += std::fabs(double(a.rgba[i]) - b.rgba[i]);
    return s / static_cast<double>(a.rgba.size());
}

render::Image mirror_of(render::Image a) {
    for (int r = 0; r < a.height; ++r)
        for (int c = 0, e = a.width - 1; c < e; ++c, --e) std::swap_ranges(a.pixel(c, r), a.pixel(c, r) + 4, a.pixel(e, r));
    return a;
}

TEST(RenderPatientView, AnteriorSuperiorUpLeftOnTheRight) {
    volio::Spec s;
    s.frame = Frame::lps;
    const auto cam = render::patient_view(s, 0, 0);
    ASSERT_TRUE(cam);
    EXPECT_FALSE(cam->mirror);
    const auto ax = render::camera_axes(*cam);
    const V d{0, -1, 0}, right{1, 0, 0}, up{0, 0, 1};
    for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(ax.d[j], d[j], 1e-12) << j;
        EXPECT_NEAR(ax.right[j], right[j], 1e-12) << j;
        EXPECT_NEAR(ax.up[j], up[j], 1e-12) << j;
    }
    // Turned 90 degrees: seen from the patient's left, the back on the right.
    const auto left = render::camera_axes(*render::patient_view(s, 90, 0));
    const V from_left{1, 0, 0}, posterior{0, 1, 0};
    for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(left.d[j], from_left[j], 1e-12) << j;
        EXPECT_NEAR(left.right[j], posterior[j], 1e-12) << j;
    }
    // RAS numbers of the same axes: the same view.
    volio::Spec r = s;
    volio::convert_frame(r, Frame::ras);
    const auto rc = render::camera_axes(*render::patient_view(r, 0, 0));
    EXPECT_TRUE(render::patient_view(r, 0, 0)->mirror == false);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(rc.d[j], d[j], 1e-12) << j;
    // No patient frame, or a degenerate orientation: no patient view.
    s.frame = Frame::none;
    EXPECT_FALSE(render::patient_view(s, 0, 0));
    s.frame = Frame::scanner;
    EXPECT_FALSE(render::patient_view(s, 0, 0));
    s.frame = Frame::lps;
    s.orientation = {1, 0, 0, 1, 0, 0, 0, 0, 1};
    EXPECT_FALSE(render::patient_view(s, 0, 0));
}

TEST(RenderPatientView, EveryAcquisitionPlaneGivesTheSamePicture) {
    volio::test::TempDir dir;
    const volio::Volume axial = acquire(dir, "axial", {1, 0, 0}, {0, 1, 0});
    const volio::Volume coronal = acquire(dir, "coronal", {1, 0, 0}, {0, 0, -1});
    const volio::Volume sagittal = acquire(dir, "sagittal", {0, 1, 0}, {0, 0, -1});
    const V axis{1, 0.6, 0.3};
    const volio::Volume oblique = acquire(dir, "oblique_plane", turned({1, 0, 0}, axis, 28), turned({0, 1, 0}, axis, 28));
    ASSERT_EQ(axial.spec.frame, Frame::lps);

    for (const auto& [az, el] : {std::pair{0.0, 0.0}, std::pair{30.0, 20.0}}) {
        SCOPED_TRACE("view " + std::to_string(az) + "," + std::to_string(el));
        const render::Image want = draw(axial, *render::patient_view(axial.spec, az, el));
        // The phantom is not left-right symmetric: a mirrored picture would show.
        const double mirrored = mean_abs_diff(want, mirror_of(want));
        EXPECT_GT(mirrored, 0.025);
        for (const auto* v : {&coronal, &sagittal}) {
            const render::Image got = draw(*v, *render::patient_view(v->spec, az, el));
            // Seen straight from the front the grids' slices line up: equal but for rounding.
            // Turned, shear-warp slices each grid along another axis (measured: max 0.033, mean 0.0011).
            EXPECT_LE(render::test::max_abs_diff(want, got), az == 0 ? 1e-6 : 0.06);
            EXPECT_LE(mean_abs_diff(want, got), az == 0 ? 1e-8 : 0.003);
        }
        // Oblique: sampled on another grid, so close rather than equal.
        const render::Image got = draw(oblique, *render::patient_view(oblique.spec, az, el));
        // (measured: max 0.054, mean 0.0017; a mirrored or unturned picture: mean 0.03 and more)
        EXPECT_LE(render::test::max_abs_diff(want, got), 0.08);
        EXPECT_LE(mean_abs_diff(want, got), 0.004);
        // The volume's own axes (--view-frame volume) show the sagittal series otherwise.
        render::Camera own;
        own.azimuth_deg = az;
        own.elevation_deg = el;
        EXPECT_GT(mean_abs_diff(want, draw(sagittal, own)), 0.025);
    }

    // Left-handed axes (x stored right to left): the picture is not mirrored.
    volio::Volume flipped = volio::Volume::allocate(axial.spec);
    {
        auto in = axial.samples<std::uint16_t>(0);
        auto out = flipped.samples<std::uint16_t>(0);
        for (std::size_t i = 0; i < in.size(); ++i) out[i - i % kN + (kN - 1 - i % kN)] = in[i];
        for (int j = 0; j < 3; ++j) flipped.spec.orientation[j] = -axial.spec.orientation[j];
    }
    const auto cam = render::patient_view(flipped.spec, 0, 0);
    ASSERT_TRUE(cam);
    EXPECT_TRUE(cam->mirror);
    const render::Image want = draw(axial, *render::patient_view(axial.spec, 0, 0));
    EXPECT_LE(render::test::max_abs_diff(want, draw(flipped, *cam)), 1e-6);
}

}  // namespace
