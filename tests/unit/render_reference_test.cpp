// The reference integrator: convergence, the conventions of spec/render.md
// (orientation, extent, opacity correction), perspective.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "render_test_util.h"

namespace {

using namespace volio;
using namespace volio::render;
using namespace volio::render::test;

Volume uniform(std::uint64_t nx, std::uint64_t ny, std::uint64_t nz, std::array<double, 3> spacing, std::uint8_t v) {
    Spec s;
    s.dims = {nx, ny, nz};
    s.spacing = spacing;
    Volume vol = Volume::allocate(s);
    std::memset(vol.frames[0].data(), v, vol.frames[0].size());
    return vol;
}

TransferFunction constant_tf(float opacity) {
    TransferFunction tf;
    Ramp r;
    r.pos = 0.5f;
    r.width = 0.0f;  // a step at 0.5: opacity `opacity` above
    r.opacity = opacity;
    tf.widgets = {{"step", r}};
    tf.colors = {{0.0f, {1.0f, 0.5f, 0.25f}}};
    return tf;
}

TEST(RenderReference, ConvergesWhenTheStepIsHalved) {
    const Volume ml = marschner_lobb(41), blob = gaussian_blob(32);
    struct Case { const Volume* v; TransferFunction tf; double az, el; };
    const Case cases[] = {{&ml, marschner_lobb_tf(), 30, 0}, {&ml, marschner_lobb_tf(), 30, 30},
                          {&blob, blob_tf(), 44, 0}};
    for (const Case& c : cases) {
        Renderer r(*c.v);
        Options o = view(Mode::reference, c.az, c.el, 48, c.tf);
        auto a = r.render(o);
        o.reference_step /= 2;
        auto b = r.render(o);
        ASSERT_TRUE(a.ok() && b.ok());
        EXPECT_LE(max_abs_diff(*a, *b), 1e-4) << "view " << c.az << "," << c.el;
        EXPECT_GT(mean_alpha(*a), 0.05) << "the view shows something";
    }
}

TEST(RenderReference, OpacityCorrectionThroughAUniformBox) {
    // A 5 x 7 x 9 box of spacing 0.5 x 1 x 2: d0 = 0.5; a ray along -z through the
    // centre crosses (9 - 1) * 2 = 16 mm = 32 unit lengths.
    const Volume v = uniform(5, 7, 9, {0.5, 1.0, 2.0}, 255);
    Renderer r(v);
    Options o = view(Mode::reference, 0, 0, 9, constant_tf(0.05f));
    auto img = r.render(o);
    ASSERT_TRUE(img.ok()) << img.error().to_string();
    const double alpha = 1 - std::pow(0.95, 32.0);
    const float* px = img->pixel(4, 4);
    EXPECT_NEAR(px[3], alpha, 1e-6);
    EXPECT_NEAR(px[0], alpha * 1.0, 1e-6);
    EXPECT_NEAR(px[1], alpha * 0.5, 1e-6);
    EXPECT_NEAR(px[2], alpha * 0.25, 1e-6);
    // From the side (az 90, along -x): 4 * 0.5 = 2 mm = 4 unit lengths.
    o.camera.azimuth_deg = 90;
    img = r.render(o);
    EXPECT_NEAR(img->pixel(4, 4)[3], 1 - std::pow(0.95, 4.0), 1e-6);
}

TEST(RenderReference, OrientationAndExtent) {
    // Voxels with x > centre and y < centre are opaque: at az = el = 0 they show
    // on the right (+x) and at the bottom (j = 0 is -y).
    Spec s;
    s.dims = {9, 9, 3};
    Volume v = Volume::allocate(s);
    auto* p = reinterpret_cast<std::uint8_t*>(v.frames[0].data());
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 9; ++i) p[(k * 9 + j) * 9 + i] = (i > 4 && j < 4) ? 255 : 0;
    Renderer r(v);
    Options o = view(Mode::reference, 0, 0, 64, constant_tf(0.9f));
    o.camera.scale = 4;  // exactly the box's half-height: the box fills the image
    auto img = r.render(o);
    ASSERT_TRUE(img.ok());
    EXPECT_GT(img->pixel(60, 60)[3], 0.9f) << "bottom right";
    EXPECT_EQ(img->pixel(3, 3)[3], 0.0f) << "top left";
    EXPECT_EQ(img->pixel(60, 3)[3], 0.0f) << "top right";
    EXPECT_EQ(img->pixel(3, 60)[3], 0.0f) << "bottom left";
    // Seen from behind (az 180) +x is on the left.
    o.camera.azimuth_deg = 180;
    img = r.render(o);
    EXPECT_GT(img->pixel(3, 60)[3], 0.9f);
    EXPECT_EQ(img->pixel(60, 60)[3], 0.0f);
}

TEST(RenderReference, FarPerspectiveApproachesOrthographic) {
    const Volume ml = marschner_lobb(25);
    Renderer r(ml);
    Options o = view(Mode::reference, 30, 20, 48, marschner_lobb_tf());
    o.camera.scale = 20;
    auto ortho = r.render(o);
    o.camera.distance = 20000;
    o.camera.fov_deg = 2 * std::atan(20.0 / 20000) * 180 / M_PI;
    auto persp = r.render(o);
    ASSERT_TRUE(ortho.ok() && persp.ok());
    EXPECT_LT(rmse(*ortho, *persp), 2e-3);
    // Closer, the perspective image differs.
    o.camera.distance = 60;
    o.camera.fov_deg = 2 * std::atan(20.0 / 60) * 180 / M_PI;
    auto near = r.render(o);
    EXPECT_GT(rmse(*ortho, *near), 1e-2);
}

TEST(RenderReference, EyeInsideTheVolumeIsFinite) {
    const Volume ml = marschner_lobb(25);
    Renderer r(ml);
    for (double d : {3.0, 10.0, 20.0}) {
        Options o = view(Mode::reference, 20, 10, 32, marschner_lobb_tf());
        o.camera.distance = d;
        o.camera.fov_deg = 60;
        auto img = r.render(o);
        ASSERT_TRUE(img.ok());
        EXPECT_TRUE(all_finite(*img));
        EXPECT_GT(mean_alpha(*img), 0.01) << "distance " << d;
    }
    // What lies behind the eye is not drawn: an eye at z = 3 inside the box looking
    // down -z sees exactly what it sees with the part z > 3 cut away by a probe.
    Options o = view(Mode::reference, 0, 0, 32, marschner_lobb_tf());
    o.camera.distance = 3;
    o.camera.fov_deg = 90;
    auto all = r.render(o);
    o.probe = Probe{{-100, -100, -100}, {100, 100, 3}};
    auto front = r.render(o);
    o.probe = Probe{{-100, -100, -100}, {100, 100, 1}};
    auto less = r.render(o);
    ASSERT_TRUE(all.ok() && front.ok() && less.ok());
    EXPECT_LT(max_abs_diff(*all, *front), 1e-6);
    EXPECT_GT(max_abs_diff(*all, *less), 1e-2);
}

}  // namespace
