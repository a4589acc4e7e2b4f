// Perspective shear-warp: the geometry of the factorisation, the slice
// resampling weights, compositing on volumes with a known answer, and the
// whole mode against the reference integrator.
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>

#include <gtest/gtest.h>

#include "shearwarp/persp_composite.h"
#include "shearwarp/persp_geometry.h"
#include "shearwarp/persp_render.h"
#include "shearwarp/persp_resample.h"
#include "render_test_util.h"
#include "volio/render.h"
#include "volio/test_volumes.h"

namespace volio::render::persp {
namespace {

Spec cube_spec(std::uint64_t n, std::array<double, 3> spacing = {1, 1, 1}) {
    Spec s;
    s.dims = {n, n, n};
    s.spacing = spacing;
    return s;
}

Camera persp_camera(double az, double el, double distance, double fov = 40) {
    Camera c;
    c.azimuth_deg = az;
    c.elevation_deg = el;
    c.distance = distance;
    c.fov_deg = fov;
    return c;
}

// The ray of output pixel (c, r) straight from spec/render.md's wording.
Vec3 pixel_ray(const Camera& cam, int c, int r, int w, int h) {
    const double az = cam.azimuth_deg * std::numbers::pi / 180,
                 el = cam.elevation_deg * std::numbers::pi / 180;
    const Vec3 d{std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el)};
    const Vec3 right{std::cos(az), 0, -std::sin(az)};
    const Vec3 up{-std::sin(el) * std::sin(az), std::cos(el), -std::sin(el) * std::cos(az)};
    const double t = std::tan(cam.fov_deg * std::numbers::pi / 360);
    const double x = ((c + 0.5) / w * 2 - 1) * t * w / h, y = (1 - (r + 0.5) / h * 2) * t;
    return {-d[0] + x * right[0] + y * up[0], -d[1] + x * right[1] + y * up[1],
            -d[2] + x * right[2] + y * up[2]};
}

TEST(PerspGeometry, CameraFrameFollowsTheConventions) {
    const CameraFrame f = camera_frame(persp_camera(0, 0, 100));
    EXPECT_DOUBLE_EQ(f.eye[2], 100.0);
    EXPECT_DOUBLE_EQ(f.right[0], 1.0);
    EXPECT_DOUBLE_EQ(f.up[1], 1.0);
    const CameraFrame g = camera_frame(persp_camera(30, 20, 50));
    EXPECT_NEAR(g.eye[0], 50 * std::sin(std::numbers::pi / 6) * std::cos(std::numbers::pi / 9), 1e-12);
    EXPECT_NEAR(g.eye[1], 50 * std::sin(std::numbers::pi / 9), 1e-12);
    // right, up and d are orthonormal.
    const auto dot = [](const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    EXPECT_NEAR(dot(g.right, g.up), 0, 1e-15);
    EXPECT_NEAR(dot(g.right, g.d), 0, 1e-15);
    EXPECT_NEAR(dot(g.up, g.d), 0, 1e-15);
    EXPECT_NEAR(dot(g.up, g.up), 1, 1e-15);
}

TEST(PerspGeometry, EyeInObjectSpaceAndPrincipalAxis) {
    const Spec s = cube_spec(41);
    const Factorization f = factorize(s, persp_camera(0, 0, 100));
    EXPECT_EQ(f.principal, 2);
    EXPECT_EQ(f.sigma, -1);  // rays travel towards -z
    EXPECT_DOUBLE_EQ(f.eye[0], 20.0);
    EXPECT_DOUBLE_EQ(f.eye[1], 20.0);
    EXPECT_DOUBLE_EQ(f.eye[2], 120.0);

    // The switch sits at 45 degrees, as in the orthographic factorisation.
    EXPECT_EQ(factorize(s, persp_camera(44.9, 0, 60)).principal, 2);
    const Factorization x = factorize(s, persp_camera(45.1, 0, 60));
    EXPECT_EQ(x.principal, 0);
    EXPECT_EQ((x.perm), (std::array<int, 3>{1, 2, 0}));
    EXPECT_EQ(x.sigma, -1);
    EXPECT_NEAR(x.eye[2], 20 + 60 * std::sin(45.1 * std::numbers::pi / 180), 1e-12);
    // Looking from -x (az = -90): rays travel towards +x.
    EXPECT_EQ(factorize(s, persp_camera(-90, 0, 60)).sigma, 1);
    // Looking down from above: y.
    const Factorization y = factorize(s, persp_camera(10, 70, 60));
    EXPECT_EQ(y.principal, 1);
    EXPECT_EQ((y.perm), (std::array<int, 3>{2, 0, 1}));

    // Anisotropic spacing: 4 mm slices along z make z the shortest in voxels.
    const Spec aniso = cube_spec(41, {0.3, 1, 4});
    EXPECT_EQ(factorize(aniso, persp_camera(30, 0, 100)).principal, 0);
    // x wins once tan(az) > 0.3 / 4.
    EXPECT_EQ(factorize(aniso, persp_camera(5, 0, 100)).principal, 0);
    EXPECT_EQ(factorize(aniso, persp_camera(4, 0, 100)).principal, 2);
}

TEST(PerspGeometry, SlicesInFrontOfTheEye) {
    const Spec s = cube_spec(41);
    Factorization f = factorize(s, persp_camera(0, 0, 100));
    SliceRange all = visible_slices(f, 0.0);
    EXPECT_EQ(all.first, 40);
    EXPECT_EQ(all.step, -1);
    EXPECT_EQ(all.count, 41);
    EXPECT_DOUBLE_EQ(slice_depth(f, 40), 80.0);

    // The eye inside the volume at z index 20.3: slices 20 .. 0 remain.
    f.eye[2] = 20.3;
    SliceRange in = visible_slices(f, 0.0);
    EXPECT_EQ(in.first, 20);
    EXPECT_EQ(in.count, 21);
    // A near plane 0.5 deep cuts slice 20 (depth 0.3) as well.
    EXPECT_EQ(visible_slices(f, 0.5).first, 19);
    EXPECT_EQ(visible_slices(f, 0.5).count, 20);
    // Looking the other way from the same point: slices 21 .. 40.
    f.sigma = 1;
    in = visible_slices(f, 0.0);
    EXPECT_EQ(in.first, 21);
    EXPECT_EQ(in.step, 1);
    EXPECT_EQ(in.count, 20);
    // The volume behind the eye.
    f.eye[2] = 45;
    EXPECT_EQ(visible_slices(f, 0.0).count, 0);
    f.sigma = -1;
    f.eye[2] = -3;
    EXPECT_EQ(visible_slices(f, 0.0).count, 0);
    f.eye[2] = 1e300;  // far away: no overflow
    EXPECT_EQ(visible_slices(f, 0.0).count, 41);
}

TEST(PerspGeometry, SliceSegmentsAreTrapezoidCells) {
    const Spec s = cube_spec(41);
    Factorization f = factorize(s, persp_camera(0, 0, 100));
    EXPECT_DOUBLE_EQ(slice_segment(f, 40, 0), 0.5);  // front face
    EXPECT_DOUBLE_EQ(slice_segment(f, 17, 0), 1.0);
    EXPECT_DOUBLE_EQ(slice_segment(f, 0, 0), 0.5);  // back face
    double total = 0;
    for (int k = 0; k < 41; ++k) total += slice_segment(f, k, 0);
    EXPECT_DOUBLE_EQ(total, 40.0);  // the domain's depth
    f.eye[2] = 20.3;
    EXPECT_NEAR(slice_segment(f, 20, 0), 0.8, 1e-12);   // from the eye to depth 0.8
    EXPECT_NEAR(slice_segment(f, 19, 0.5), 1.0, 1e-12);  // [0.8, 1.8], beyond the near plane
    EXPECT_NEAR(slice_segment(f, 19, 1.0), 0.8, 1e-12);  // [1.0, 1.8]
    // The front visible slice reaches back to the near plane: the eye at 21.9
    // sees slice 21 first (depth 0.9), which stands for [0, 1.4].
    f.eye[2] = 21.9;
    EXPECT_NEAR(slice_segment(f, 21, 0.0, true), 1.4, 1e-12);
    EXPECT_NEAR(slice_segment(f, 21, 0.0, false), 1.0, 1e-12);
    // ... but never beyond the volume's face.
    f.eye[2] = 43;
    EXPECT_NEAR(slice_segment(f, 40, 0.0, true), 0.5, 1e-12);
}

// Each output pixel's slopes equal those of its ray measured in index space.
TEST(PerspGeometry, PixelSlopesMatchTheRays) {
    const Spec s = cube_spec(33, {0.5, 1.0, 2.0});
    for (const Camera& cam : {persp_camera(30, 20, 120), persp_camera(100, -30, 60, 60),
                              persp_camera(200, 10, 8, 90)}) {
        const Factorization f = factorize(s, cam);
        const Mat3 ps = pixel_to_slopes(f, s, cam, 64, 48);
        const Vec3 eye_w = camera_frame(cam).eye;
        for (auto [c, r] : {std::pair{0, 0}, std::pair{63, 47}, std::pair{20, 31}}) {
            const Vec3 dir = pixel_ray(cam, c, r, 64, 48);
            // A point 7 mm along the ray, in index coordinates.
            const Vec3 p_w{eye_w[0] + 7 * dir[0], eye_w[1] + 7 * dir[1], eye_w[2] + 7 * dir[2]};
            const Vec3 p = world_to_index(s, p_w);
            const double dc = f.sigma * (p[f.perm[2]] - f.eye[2]);
            const Vec3 h = apply(ps, c, r);
            // A ray of a wide view may turn away from the principal axis: then
            // its homogeneous depth says so.
            EXPECT_EQ(h[2] > 0, dc > 0);
            EXPECT_NEAR(h[0] / h[2], (p[f.perm[0]] - f.eye[0]) / dc, 1e-9);
            EXPECT_NEAR(h[1] / h[2], (p[f.perm[1]] - f.eye[1]) / dc, 1e-9);
        }
    }
}

// The warp matrix and the per-slice maps agree: a voxel of slice k seen
// through output pixel (c, r) lands on the same intermediate pixel both ways.
TEST(PerspGeometry, WarpAndSliceMapsAgree) {
    const Spec s = cube_spec(41);
    const Camera cam = persp_camera(30, 20, 90);
    const Factorization f = factorize(s, cam);
    const SliceRange sl = visible_slices(f, 0);
    const Mat3 ps = pixel_to_slopes(f, s, cam, 128, 128);
    const IntermediateGrid g = intermediate_grid(f, sl, ps, 128, 128, 1.0);
    ASSERT_FALSE(g.empty());
    const Mat3 warp = warp_matrix(ps, g);
    const Vec3 eye_w = camera_frame(cam).eye;
    for (auto [c, r] : {std::pair{64, 64}, std::pair{40, 90}, std::pair{100, 30}}) {
        const Vec3 h = apply(warp, c, r);
        const Vec3 dir = pixel_ray(cam, c, r, 128, 128);
        const int k = 25;
        // Where the ray crosses slice k (index coordinates).
        const Vec3 e = world_to_index(s, eye_w);
        const double dk = (k - e[f.perm[2]]) * s.spacing[f.perm[2]] / dir[f.perm[2]];
        const Vec3 hit =
            world_to_index(s, {eye_w[0] + dk * dir[0], eye_w[1] + dk * dir[1], eye_w[2] + dk * dir[2]});
        const SliceMap m = slice_map(f, g, k);
        EXPECT_NEAR(h[0] / h[2], (hit[f.perm[0]] - m.offset_a) / m.scale, 1e-9);
        EXPECT_NEAR(h[1] / h[2], (hit[f.perm[1]] - m.offset_b) / m.scale, 1e-9);
    }
}

TEST(PerspGeometry, IntermediateGridSizeFromQuality) {
    const Spec s = cube_spec(41);
    const Camera cam = persp_camera(0, 0, 100);
    const Factorization f = factorize(s, cam);
    const SliceRange sl = visible_slices(f, 0);
    const Mat3 ps = pixel_to_slopes(f, s, cam, 256, 256);
    const IntermediateGrid g1 = intermediate_grid(f, sl, ps, 256, 256, 1.0);
    // The farthest slice (depth 120) at one voxel per pixel; the output pixels
    // are finer (2 tan 20 / 256 = 0.00284 per pixel).
    EXPECT_NEAR(g1.pitch, 1.0 / 120, 1e-12);
    // The front slice (depth 80) grows: 2/3 voxel per pixel.
    EXPECT_NEAR(slice_map(f, g1, 40).scale, 80.0 / 120, 1e-12);
    // The projection of the front face (the widest) fits: 40 / 80 / pitch = 60 pixels, plus margins.
    EXPECT_EQ(g1.width, 63);
    EXPECT_EQ(g1.height, 63);
    const IntermediateGrid g2 = intermediate_grid(f, sl, ps, 256, 256, 2.0);
    EXPECT_NEAR(g2.pitch, g1.pitch / 2, 1e-15);
    EXPECT_EQ(g2.width, 123);
    // A far-away volume smaller than the output pixels: the output pitch wins
    // and every slice shrinks.
    const Camera far = persp_camera(0, 0, 20000);
    const Factorization ff = factorize(s, far);
    const Mat3 pf = pixel_to_slopes(ff, s, far, 256, 256);
    const IntermediateGrid gf = intermediate_grid(ff, visible_slices(ff, 0), pf, 256, 256, 1.0);
    EXPECT_NEAR(gf.pitch, output_pixel_pitch(pf, 256, 256), 1e-15);
    EXPECT_NEAR(gf.pitch, 2 * std::tan(20 * std::numbers::pi / 180) / 256, 1e-6);
    EXPECT_GT(slice_map(ff, gf, 40).scale, 1.0);
    // The eye inside: the frustum bounds the grid (the nearest slice would
    // otherwise project unboundedly large); at most about the output's pixels.
    Camera inside = persp_camera(0, 0, 3);
    const Factorization fi = factorize(s, inside);
    const Mat3 pi = pixel_to_slopes(fi, s, inside, 256, 256);
    const IntermediateGrid gi = intermediate_grid(fi, visible_slices(fi, 0), pi, 256, 256, 1.0);
    EXPECT_NEAR(gi.pitch, 1.0 / 23, 1e-12);  // the back slice at depth 23
    EXPECT_LE(gi.width, 20);
    EXPECT_GE(gi.width * gi.pitch, 2 * std::tan(20 * std::numbers::pi / 180));
    // Behind the eye: nothing.
    Camera behind = persp_camera(0, 0, 100);
    behind.azimuth_deg = 180;  // eye at -z looking towards +z ...
    Factorization fb = factorize(s, behind);
    fb.sigma = -fb.sigma;  // ... but rays turned away from the volume
    EXPECT_EQ(visible_slices(fb, 0).count, 0);
    EXPECT_TRUE(intermediate_grid(fb, visible_slices(fb, 0), pixel_to_slopes(fb, s, behind, 64, 64),
                                  64, 64, 1.0)
                    .empty());
}

TEST(PerspResample, BilinearWhenSlicesGrow) {
    Taps t;
    build_taps(-1.3, 0.5, 10, 40, t);
    // x = -1.3 + 0.5 u inside [0, 9]: u = 3 (x = 0.2) .. 20 (x = 8.7)
    EXPECT_EQ(t.first, 3);
    EXPECT_EQ(t.last, 20);
    EXPECT_EQ(t.stride, 2);
    EXPECT_EQ(t.start[0], 0);
    EXPECT_EQ(t.count[0], 2);
    EXPECT_NEAR(t.weight[0], 0.8, 1e-6);
    EXPECT_NEAR(t.weight[1], 0.2, 1e-6);
    const std::size_t u10 = 10 - 3;  // x = 3.7
    EXPECT_EQ(t.start[u10], 3);
    EXPECT_NEAR(t.weight[u10 * 2], 0.3, 1e-6);
    EXPECT_NEAR(t.weight[u10 * 2 + 1], 0.7, 1e-6);
    // Exactly on the last voxel: one tap.
    build_taps(0, 1, 10, 40, t);
    EXPECT_EQ(t.last, 9);
    EXPECT_EQ(t.count[9], 1);
    EXPECT_FLOAT_EQ(t.weight[18], 1.0f);
}

TEST(PerspResample, FootprintAverageWhenSlicesShrink) {
    EXPECT_DOUBLE_EQ(footprint_width(0.7), 0.0);
    EXPECT_DOUBLE_EQ(footprint_width(1.0), 0.0);
    EXPECT_DOUBLE_EQ(footprint_width(1.5), 1.0);
    EXPECT_DOUBLE_EQ(footprint_width(2.0), 2.0);
    EXPECT_DOUBLE_EQ(footprint_width(3.5), 3.5);
    Taps t;
    const double scale = 3.5;
    build_taps(0.25, scale, 60, 40, t);
    // A linear ramp V(m) = m averages to the footprint's centre away from the
    // edges, and the weights sum to one.
    for (int u = 2; u <= 15; ++u) {
        const std::size_t p = static_cast<std::size_t>(u - t.first);
        double sum = 0, value = 0;
        for (int k = 0; k < t.count[p]; ++k) {
            sum += t.weight[p * t.stride + k];
            value += t.weight[p * t.stride + k] * (t.start[p] + k);
        }
        EXPECT_NEAR(sum, 1.0, 1e-6) << u;
        EXPECT_NEAR(value, 0.25 + scale * u, 1e-5) << u;
    }
    // At the domain's edge the footprint is partly empty: pixel 0 covers
    // [-1.5, 2.0], of which [0, 2] holds the ramp's tents: coverage
    // (1/2 + 1 + 1/2 + ... ) / 3.5 = (0.5 + 1 + 0.5) / 3.5 for voxels 0, 1, 2 minus
    // voxel 2's and 3's tails: exactly 2 / 3.5 of a constant slice.
    double sum0 = 0;
    for (int k = 0; k < t.count[0]; ++k) sum0 += t.weight[k];
    EXPECT_NEAR(sum0, 2.0 / 3.5, 1e-6);
}

// A classified stack of one constant premultiplied colour: every ray's answer
// is known in closed form (1 - (1 - a)^(length / d0)).
struct UniformStack {
    std::vector<std::uint16_t> rgba;
    int n;
    float alpha;  // the stored (16-bit) opacity
    UniformStack(int size, std::array<float, 4> premult) : n(size) {
        rgba.resize(static_cast<std::size_t>(n) * n * n * 4);
        for (std::size_t i = 0; i < rgba.size(); ++i)
            rgba[i] = static_cast<std::uint16_t>(std::lround(premult[i % 4] * 65535.0f));
        alpha = rgba[3] / 65535.0f;
    }
    StackSource source() const {
        return [this](int) {
            StackView v;
            v.rgba = rgba.data();
            v.na = v.nb = v.nc = n;
            return v;
        };
    }
};

Options persp_options(const Camera& cam, int size) {
    Options o;
    o.camera = cam;
    o.width = o.height = size;
    o.ert_threshold = 1.0;
    return o;
}

// The pipeline on a synthetic stack, with its own pool and intermediate image.
Result<Image> render_stack(const Spec& s, const Options& o, const UniformStack& stack) {
    ThreadPool pool(2);
    Intermediate im;
    return render_perspective(s, o, stack.source(), pool, im, {});
}

TEST(PerspComposite, UniformVolumeMatchesTheClosedForm) {
    const int n = 21;
    const float a = 0.05f;
    const UniformStack stack(n, {a * 1.0f, a * 0.5f, a * 0.25f, a});
    const Spec s = cube_spec(n);
    const Camera cam = persp_camera(0, 0, 60);
    auto img = render_stack(s, persp_options(cam, 64), stack);
    ASSERT_TRUE(img.ok()) << img.error().to_string();
    // Near the centre the rays cross the two z faces: chord = 20 * |dir| / |dir_z|.
    for (auto [c, r] : {std::pair{31, 31}, std::pair{32, 28}, std::pair{36, 30}}) {
        const Vec3 dir = pixel_ray(cam, c, r, 64, 64);
        const double chord = 20 * std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]) /
                             std::abs(dir[2]);
        const double alpha = 1 - std::pow(1 - stack.alpha, chord);
        const float* px = img->pixel(c, r);
        EXPECT_NEAR(px[3], alpha, 2e-4) << c << "," << r;
        EXPECT_NEAR(px[0], alpha, 2e-4);
        EXPECT_NEAR(px[1], 0.5 * alpha, 1e-4);
        EXPECT_NEAR(px[2], 0.25 * alpha, 1e-4);
    }
    // The front face at depth 50 spans 20 / 50 / tan(20 deg) * 32 = 35 pixels:
    // rows and columns 0..13 and 50..63 see nothing.
    EXPECT_EQ(img->pixel(5, 31)[3], 0.0f);
    EXPECT_EQ(img->pixel(58, 58)[3], 0.0f);
    EXPECT_GT(img->pixel(20, 31)[3], 0.0f);
}

TEST(PerspComposite, VolumeBehindTheEyeIsBlack) {
    const int n = 21;
    const UniformStack stack(n, {0.1f, 0.1f, 0.1f, 0.1f});
    const Spec s = cube_spec(n);
    // The eye looks along -d; a negative distance puts it beyond the origin,
    // so the whole volume lies behind it.
    auto behind = render_stack(s, persp_options(persp_camera(30, 20, -40), 32), stack);
    ASSERT_TRUE(behind.ok());
    EXPECT_EQ(behind->width, 32);
    for (float v : behind->rgba) ASSERT_EQ(v, 0.0f);
    // The eye inside at z = -5 (index 5) looking towards -z sees slices 4 .. 0
    // only: the centre ray crosses 5 voxels (from the eye to the back face).
    auto part = render_stack(s, persp_options(persp_camera(0, 0, -5), 32), stack);
    ASSERT_TRUE(part.ok());
    EXPECT_NEAR(part->pixel(16, 16)[3], 1 - std::pow(1 - stack.alpha, 5.0), 2e-3);
    // The eye at the centre: half the volume, 10 voxels.
    auto centre = render_stack(s, persp_options(persp_camera(0, 0, 0), 32), stack);
    ASSERT_TRUE(centre.ok());
    EXPECT_NEAR(centre->pixel(16, 16)[3], 1 - std::pow(1 - stack.alpha, 10.0), 2e-3);
    // A field of view near 180 degrees: rays at the corners turn away from the
    // principal axis; they are dropped, never wrapped or infinite.
    Options wide = persp_options(persp_camera(0, 0, 0), 32);
    wide.camera.fov_deg = 179;
    auto w = render_stack(s, wide, stack);
    ASSERT_TRUE(w.ok());
    for (float v : w->rgba) ASSERT_TRUE(std::isfinite(v) && v >= 0 && v <= 1);
    // Extreme but finite eyes: nothing overflows.
    for (double d : {1e300, -1e300, 1e-300}) {
        auto e = render_stack(s, persp_options(persp_camera(30, 20, d, 179.9), 16), stack);
        ASSERT_TRUE(e.ok());
        for (float v : e->rgba) ASSERT_TRUE(std::isfinite(v) && v >= 0 && v <= 1);
    }
    // A far volume is a sub-pixel speck: every slice footprint covers the
    // whole volume, which averages to its pixel coverage.
    auto speck = render_stack(s, persp_options(persp_camera(0, 0, 1e6), 16), stack);
    ASSERT_TRUE(speck.ok());
    double total = 0;
    for (std::size_t i = 3; i < speck->rgba.size(); i += 4) total += speck->rgba[i];
    EXPECT_LT(total, 0.01);
}

// --- The whole mode through the Renderer, against the reference integrator ---

struct Pair {
    Image shearwarp, reference;
    double rmse_value = 0;
    double shearwarp_ms = 0;
};

Pair render_both(const Volume& v, const TransferFunction& tf, const Camera& cam, int size,
                 double quality = 1.0, Mode mode = Mode::shearwarp) {
    Renderer r(v);
    Options o;
    o.camera = cam;
    o.width = o.height = size;
    o.tf = tf;
    o.quality = quality;
    o.mode = Mode::reference;
    o.reference_step = 1.0 / 8;
    auto ref = r.render(o);
    EXPECT_TRUE(ref.ok()) << ref.error().to_string();
    o.mode = mode;
    o.ert_threshold = 1.0;  // the reference has no early termination
    auto sw = r.render(o);  // the first call builds the slice stack
    EXPECT_TRUE(sw.ok()) << sw.error().to_string();
    const auto t0 = std::chrono::steady_clock::now();
    sw = r.render(o);
    const auto t1 = std::chrono::steady_clock::now();
    Pair p;
    if (!ref.ok() || !sw.ok()) return p;
    p.reference = std::move(ref.value());
    p.shearwarp = std::move(sw.value());
    p.rmse_value = rmse(p.shearwarp, p.reference);
    p.shearwarp_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    return p;
}

using volio::render::test::all_finite;
using volio::render::test::mean_alpha;

// Thresholds: the measured RMSE (64^2, quality 1, reference step 1/8 voxel)
// plus about 10%; the measured values are in the comments.
TEST(PerspShearWarp, MarschnerLobbMatchesTheReference) {
    const Volume ml = marschner_lobb(41);
    struct View { double az, el, limit; } views[] = {
        {0, 0, 0.043},    // measured 0.0387
        {30, 20, 0.040},  // 0.0362
        {44, 0, 0.047},   // 0.0422 (near-worst shear)
    };
    for (const View& v : views) {
        const Pair p = render_both(ml, marschner_lobb_tf(), persp_camera(v.az, v.el, 105), 64);
        EXPECT_LT(p.rmse_value, v.limit) << v.az << "," << v.el;
        EXPECT_TRUE(all_finite(p.shearwarp));
        EXPECT_NEAR(mean_alpha(p.shearwarp), mean_alpha(p.reference), 0.01);
    }
    // The quality factor refines the intermediate image: 0.0387 -> 0.0308.
    const Pair q2 = render_both(ml, marschner_lobb_tf(), persp_camera(0, 0, 105), 64, 2.0);
    EXPECT_LT(q2.rmse_value, 0.034);
}

TEST(PerspShearWarp, BlobMatchesTheReference) {
    const Volume blob = gaussian_blob(64);
    const Pair oblique = render_both(blob, blob_tf(), persp_camera(30, 20, 165), 64);
    EXPECT_LT(oblique.rmse_value, 0.0010);  // measured 0.00079
    // Head on, 64^2 pixels are coarser than the voxels: every slice shrinks and
    // is footprint averaged (the point-sampling reference is not): 0.00182.
    const Pair axial = render_both(blob, blob_tf(), persp_camera(0, 0, 165), 64);
    EXPECT_LT(axial.rmse_value, 0.0022);
    const Pair fine = render_both(blob, blob_tf(), persp_camera(0, 0, 165), 64, 2.0);
    EXPECT_LT(fine.rmse_value, 0.0009);  // 0.00071
}

// The eye near the volume, inside it and at its centre: finite images that
// agree with the reference, which starts its rays at the eye too.
TEST(PerspShearWarp, EyeCloseToAndInsideTheVolume) {
    const Volume ml = marschner_lobb(41);
    // The mean opacity too: the eye at the centre (on a voxel of a local
    // maximum) comes out 0.039 more opaque than the reference (0.532 vs 0.493).
    struct View { double distance, limit, alpha; } views[] = {
        {25, 0.015, 0.005},   // the nearest corner 2.5 voxels from the eye; measured 0.0130
        {10, 0.0080, 0.005},  // inside: 0.0066
        {0, 0.050, 0.045},    // at the centre: 0.0453
    };
    for (const View& v : views) {
        const Pair p = render_both(ml, marschner_lobb_tf(), persp_camera(30, 20, v.distance), 64);
        EXPECT_LT(p.rmse_value, v.limit) << v.distance;
        EXPECT_TRUE(all_finite(p.shearwarp));
        EXPECT_NEAR(mean_alpha(p.shearwarp), mean_alpha(p.reference), v.alpha) << v.distance;
    }
    const Pair blob = render_both(gaussian_blob(64), blob_tf(), persp_camera(30, 20, 15), 64);
    EXPECT_LT(blob.rmse_value, 0.0007);  // 0.00052
    EXPECT_GT(mean_alpha(blob.shearwarp), 0.9);
}

TEST(PerspShearWarp, VolumeBehindTheEyeIsBlack) {
    const Volume ml = marschner_lobb(41);
    // The eye 100 mm beyond the origin, looking away from it.
    const Pair p = render_both(ml, marschner_lobb_tf(), persp_camera(30, 20, -100), 32);
    ASSERT_EQ(p.shearwarp.rgba.size(), 32u * 32 * 4);
    for (float v : p.shearwarp.rgba) ASSERT_EQ(v, 0.0f);
    for (float v : p.reference.rgba) ASSERT_EQ(v, 0.0f);
}

// The principal axis switches from z to x at az 45: the two images differ by
// less than their error against the reference (the references: 0.0024 apart).
TEST(PerspShearWarp, ContinuousAcrossThe45DegreeSwitch) {
    const Volume ml = marschner_lobb(41);
    struct View { double distance, limit; } views[] = {
        {105, 0.022},  // measured 0.0178 (errors 0.043, 0.047)
        {10, 0.0070},  // inside: 0.0054 (errors 0.0069, 0.0097)
    };
    for (const View& v : views) {
        const Pair a = render_both(ml, marschner_lobb_tf(), persp_camera(44.9, 0, v.distance), 64);
        const Pair b = render_both(ml, marschner_lobb_tf(), persp_camera(45.1, 0, v.distance), 64);
        const double jump = rmse(a.shearwarp, b.shearwarp);
        EXPECT_LT(jump, v.limit) << v.distance;
        EXPECT_LT(jump, std::min(a.rmse_value, b.rmse_value)) << v.distance;
        EXPECT_LT(rmse(a.reference, b.reference), 0.005);
    }
}

// Spacing 0.3 x 1 x 4 mm: x becomes the principal axis at small azimuths. The
// pre-classified slices are about 18% more opaque than the reference here, as
// the orthographic shear-warp is (0.0572 vs 0.0485 at (30,20)).
TEST(PerspShearWarp, AnisotropicSpacing) {
    Volume ml = marschner_lobb(41);
    ml.spec.spacing = {0.3, 1, 4};
    struct View { double az, el, limit; } views[] = {
        {30, 20, 0.036},  // measured 0.0326 (orthographic: 0.0550)
        {80, 10, 0.047},  // 0.0426 (orthographic: 0.0680)
    };
    for (const View& v : views) {
        const Pair p = render_both(ml, marschner_lobb_tf(), persp_camera(v.az, v.el, 400), 64);
        EXPECT_LT(p.rmse_value, v.limit) << v.az;
        EXPECT_TRUE(all_finite(p.shearwarp));
        EXPECT_NEAR(mean_alpha(p.shearwarp), mean_alpha(p.reference), 0.005) << v.az;
    }
}

TEST(PerspShearWarp, EarlyRayTermination) {
    const Volume ml = marschner_lobb(41);
    Renderer r(ml);
    Options o;
    o.camera = persp_camera(30, 20, 40);
    o.width = o.height = 64;
    o.tf = marschner_lobb_tf();
    o.ert_threshold = 1.0;
    auto full = r.render(o);
    o.ert_threshold = 0.99;  // the default
    auto e99 = r.render(o);
    o.ert_threshold = 0.9;
    auto e90 = r.render(o);
    ASSERT_TRUE(full.ok() && e99.ok() && e90.ok());
    EXPECT_LT(rmse(*full, *e99), 0.003);  // measured 0.0020
    EXPECT_GT(rmse(*full, *e90), 0.03);   // 0.054: the threshold is honoured
    // Stopped rays are at least 0.9 opaque (less the warp's blending of
    // neighbours) and never more opaque than without termination.
    for (std::size_t i = 3; i < full->rgba.size(); i += 4) {
        EXPECT_LE(e90->rgba[i], full->rgba[i] + 1e-6f);
        EXPECT_GE(e90->rgba[i], std::min(full->rgba[i], 0.9f) - 0.03f);
    }
}

// --- Pre-integrated perspective shear-warp ---

TEST(PerspPreintegrated, MatchesTheReference) {
    const Volume ml = marschner_lobb(41);
    struct View { double az, el, distance, limit; } views[] = {
        {0, 0, 105, 0.032},   // measured 0.0287 (shearwarp 0.0387)
        {30, 20, 105, 0.045}, // 0.0403 (0.0362)
        {44, 0, 105, 0.041},  // 0.0369 (0.0422)
        {30, 20, 25, 0.0070}, // eye near a corner: 0.0061 (0.0130)
        {30, 20, 10, 0.0013}, // inside: 0.0010 (0.0066)
        {30, 20, 0, 0.022},   // at the centre: 0.0193 (0.0453)
    };
    for (const View& v : views) {
        const Pair p = render_both(ml, marschner_lobb_tf(), persp_camera(v.az, v.el, v.distance), 64,
                                   1.0, Mode::preintegrated);
        EXPECT_LT(p.rmse_value, v.limit) << v.az << "," << v.el << " D " << v.distance;
        EXPECT_TRUE(all_finite(p.shearwarp));
    }
    const Pair q2 = render_both(ml, marschner_lobb_tf(), persp_camera(0, 0, 105), 64, 2.0,
                                Mode::preintegrated);
    EXPECT_LT(q2.rmse_value, 0.020);  // 0.0179
    const Volume blob = gaussian_blob(64);
    const Pair b = render_both(blob, blob_tf(), persp_camera(30, 20, 165), 64, 1.0, Mode::preintegrated);
    EXPECT_LT(b.rmse_value, 0.0007);  // 0.00058
    const Pair bi = render_both(blob, blob_tf(), persp_camera(30, 20, 15), 64, 1.0, Mode::preintegrated);
    EXPECT_LT(bi.rmse_value, 0.0002);  // inside: 0.00014
}

// A steep transfer function at the same slice count: pre-integration's case.
TEST(PerspPreintegrated, BeatsShearWarpOnASteepTransferFunction) {
    const Volume ml = marschner_lobb(41);
    const Camera cam = persp_camera(30, 20, 105);
    const Pair sw = render_both(ml, steep_tf(), cam, 64);
    const Pair pre = render_both(ml, steep_tf(), cam, 64, 1.0, Mode::preintegrated);
    EXPECT_LT(pre.rmse_value, 0.095);  // measured 0.0866
    EXPECT_LT(pre.rmse_value, 0.8 * sw.rmse_value);  // shearwarp: 0.1222
    // The nearest table lookup works too, a little worse than bilinear.
    Renderer r(ml);
    Options o;
    o.camera = cam;
    o.width = o.height = 64;
    o.tf = steep_tf();
    o.mode = Mode::preintegrated;
    o.ert_threshold = 1.0;
    o.preint_bilinear = false;
    auto nearest = r.render(o);
    ASSERT_TRUE(nearest.ok());
    EXPECT_LT(rmse(*nearest, pre.reference), 0.11);
    EXPECT_TRUE(all_finite(*nearest));
}

TEST(PerspPreintegrated, ContinuousAcrossThe45DegreeSwitchAndBlackBehindTheEye) {
    const Volume ml = marschner_lobb(41);
    // Measured: 0.0328 apart at D 105 (errors 0.039 and 0.023), 0.0021 with
    // the eye inside (errors 0.0020, 0.0012; the references: 0.0004).
    struct View { double distance, limit; } views[] = {{105, 0.037}, {10, 0.0025}};
    for (const View& v : views) {
        const Pair a = render_both(ml, marschner_lobb_tf(), persp_camera(44.9, 0, v.distance), 64, 1.0,
                                   Mode::preintegrated);
        const Pair b = render_both(ml, marschner_lobb_tf(), persp_camera(45.1, 0, v.distance), 64, 1.0,
                                   Mode::preintegrated);
        const double jump = rmse(a.shearwarp, b.shearwarp);
        EXPECT_LT(jump, v.limit) << v.distance;
        EXPECT_LT(jump, 1.5 * std::max(a.rmse_value, b.rmse_value)) << v.distance;
    }
    const Pair behind = render_both(ml, marschner_lobb_tf(), persp_camera(30, 20, -100), 32, 1.0,
                                    Mode::preintegrated);
    for (float v : behind.shearwarp.rgba) ASSERT_EQ(v, 0.0f);
}

// The detail probe: only the box is drawn, in both modes, as the reference does.
TEST(PerspShearWarp, DetailProbe) {
    const Volume ml = marschner_lobb(41);
    Renderer r(ml);
    Options o;
    o.width = o.height = 64;
    o.tf = marschner_lobb_tf();
    o.ert_threshold = 1.0;
    o.reference_step = 1.0 / 8;
    // RMSE limits for shearwarp and preintegrated: measured plus about 15%.
    struct View { double distance; double limit[2]; } views[] = {
        {105, {0.034, 0.028}},    // measured 0.0302, 0.0246 (mean opacity 0.085; unprobed 0.25)
        {10, {0.0068, 0.0021}},   // the eye inside the probe: 0.0059, 0.0017
        {3, {0.0085, 0.0055}},    // near its centre: 0.0073, 0.0047
    };
    o.camera = persp_camera(30, 20, 105);
    auto whole = r.render(o);  // without the probe
    ASSERT_TRUE(whole.ok());
    EXPECT_GT(mean_alpha(*whole), 0.2);
    o.probe = Probe{{-12.5, -20, -6}, {8, 7.5, 20}};
    for (const View& v : views) {
        o.camera = persp_camera(30, 20, v.distance);
        o.mode = Mode::reference;
        auto ref = r.render(o);
        ASSERT_TRUE(ref.ok());
        for (int i = 0; i < 2; ++i) {
            o.mode = i ? Mode::preintegrated : Mode::shearwarp;
            auto img = r.render(o);
            ASSERT_TRUE(img.ok()) << img.error().to_string();
            EXPECT_LT(rmse(*img, *ref), v.limit[i]) << v.distance << " mode " << i;
            EXPECT_NEAR(mean_alpha(*img), mean_alpha(*ref), 0.005) << v.distance << " mode " << i;
            EXPECT_TRUE(all_finite(*img));
        }
    }
}

}  // namespace
}  // namespace volio::render::persp
