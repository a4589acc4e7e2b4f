// Perspective shear-warp, issue 4: the clip plane (removal and opaque cut face),
// MIP, and the stress cases (the 45 degree switch, the eye close to and inside
// the volume, anisotropic spacing, opacity near 0 and 1, NaN and infinite
// voxels), each against the reference integrator of the same view.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <variant>

#include <gtest/gtest.h>

#include "shearwarp/persp_composite.h"
#include "shearwarp/persp_geometry.h"
#include "shearwarp/persp_render.h"
#include "render_test_util.h"
#include "shearwarp/shearwarp_common.h"
#include "render_test_util.h"
#include "volio/render.h"
#include "volio/test_volumes.h"

namespace volio::render {
namespace {

using test::all_finite;
using test::mean_alpha;

Camera persp(double az, double el, double distance, double fov = 40) {
    Camera c;
    c.azimuth_deg = az;
    c.elevation_deg = el;
    c.distance = distance;
    c.fov_deg = fov;
    return c;
}

Options options(Mode mode, const Camera& cam, int size, const TransferFunction& tf) {
    Options o;
    o.mode = mode;
    o.camera = cam;
    o.width = o.height = size;
    o.tf = tf;
    o.ert_threshold = 1.0;  // the reference has no early termination
    o.reference_step = 1.0 / 8;
    return o;
}

using test::render_ok;

// --- Geometry of the clip plane along a ray ---

TEST(PerspClipGeometry, KeptDepthsFollowThePlane) {
    Spec s;
    s.dims = {41, 41, 41};
    s.spacing = {1, 1, 1};
    // Eye on +z at 105 looking down -z: principal axis z, rays advance along -z.
    const persp::Factorization f = persp::factorize(s, persp(0, 0, 105));
    ASSERT_EQ(f.principal, 2);
    ASSERT_EQ(f.sigma, -1);
    // z > 3 removed: the central ray (slopes 0, 0) is at world z = 105 - depth,
    // so it keeps depths >= 102 and enters the kept side there.
    const persp::ClipIndex c = persp::clip_index(f, ClipPlane{{0, 0, 1}, 3.0, true});
    bool enters = false;
    persp::DepthRange k = c.kept(0, 0, &enters);
    EXPECT_NEAR(k.lo, 102, 1e-9);
    EXPECT_EQ(k.hi, std::numeric_limits<double>::infinity());
    EXPECT_TRUE(enters);
    // The opposite normal keeps what is in front of z = 3: depths <= 102.
    const persp::ClipIndex c2 = persp::clip_index(f, ClipPlane{{0, 0, -1}, -3.0, false});
    k = c2.kept(0, 0, &enters);
    EXPECT_NEAR(k.hi, 102, 1e-9);
    EXPECT_FALSE(enters);
    // An oblique ray and an oblique plane: x + y > 1 removed, spacing 2 mm in x.
    s.spacing = {2, 1, 1};
    const persp::Factorization g = persp::factorize(s, persp(0, 0, 105));
    const persp::ClipIndex c3 = persp::clip_index(g, ClipPlane{{1, 1, 0}, 1.0, false});
    // Slopes (0.1, -0.05): at depth t the ray is at index (eye_a + 0.1 t, eye_b - 0.05 t),
    // world x = 0.2 t (eye at x = 0), y = -0.05 t: x + y = 0.15 t <= 1.
    k = c3.kept(0.1, -0.05, &enters);
    EXPECT_NEAR(k.hi, 1 / 0.15, 1e-9);
    EXPECT_EQ(k.lo, -std::numeric_limits<double>::infinity());
    // A plane parallel to the ray: all or nothing.
    k = persp::clip_index(g, ClipPlane{{1, 0, 0}, 1.0, false}).kept(0, 0.3);
    EXPECT_LT(k.lo, -1e300);
    k = persp::clip_index(g, ClipPlane{{1, 0, 0}, -1.0, false}).kept(0, 0.3);
    EXPECT_GT(k.lo, k.hi);
    // The ray in the box: the central ray crosses z = 20 .. -20 at depths 85 .. 125.
    const persp::DepthRange box = persp::ray_in_box(f, 0, 0, 0);
    EXPECT_NEAR(box.lo, 85, 1e-9);
    EXPECT_NEAR(box.hi, 125, 1e-9);
}

// The opacity corrections' 2^x (inline, integer part by truncation).
TEST(PerspComposite, Exp2NegativeIsAccurate) {
    double worst = 0;
    for (int i = 0; i < 126000; ++i) {  // x in (-126, 0]; below: 0
        const float x = -static_cast<float>(i) / 1000.0f;
        const double want = std::exp2(static_cast<double>(x));
        worst = std::max(worst, std::abs(exp2_negative(x) - want) / want);
    }
    std::printf("exp2_negative: worst relative error %.3g\n", worst);
    EXPECT_LT(worst, 1e-6);  // measured 2.2e-7
    EXPECT_EQ(exp2_negative(0.0f), 1.0f);
    EXPECT_EQ(exp2_negative(-1.0f), 0.5f);
    EXPECT_EQ(exp2_negative(-200.0f), 0.0f);
    EXPECT_EQ(exp2_negative(-std::numeric_limits<float>::infinity()), 0.0f);
    EXPECT_EQ(exp2_negative(std::numeric_limits<float>::quiet_NaN()), 0.0f);
}

// The opacity-correction tables' 1 - 2^x, near 0 (tiny opacities) included.
TEST(PerspComposite, OneMinusExp2IsAccurate) {
    double worst = 0;
    for (int i = 1; i < 200000; ++i) {  // x from -1e-7 down to about -126
        const float x = -1e-7f * std::pow(1.0001f, static_cast<float>(i));
        if (x < -126.0f) break;
        const double want = -std::expm1(static_cast<double>(x) * std::log(2.0));
        worst = std::max(worst, std::abs(one_minus_exp2(x) - want) / want);
    }
    std::printf("one_minus_exp2: worst relative error %.3g\n", worst);
    EXPECT_LT(worst, 5e-7);
    EXPECT_EQ(one_minus_exp2(0.0f), 0.0f);
    EXPECT_EQ(one_minus_exp2(-200.0f), 1.0f);
}

// --- The clip plane against the reference ---

struct ClipCase {
    const char* name;
    Camera cam;
    ClipPlane clip;
    double limit[2][2];  // [shearwarp, preintegrated][removed, opaque]
};

void check_clip_cases(const Volume& v, const TransferFunction& tf, const ClipCase* cases, std::size_t n,
                      int size = 64) {
    Renderer r(v);
    for (std::size_t i = 0; i < n; ++i) {
        const ClipCase& c = cases[i];
        const Image unclipped = render_ok(r, options(Mode::reference, c.cam, size, tf));
        for (int opaque = 0; opaque < 2; ++opaque) {
            Options o = options(Mode::reference, c.cam, size, tf);
            o.clip = c.clip;
            o.clip->opaque = opaque != 0;
            const Image ref = render_ok(r, o);
            for (int m = 0; m < 2; ++m) {
                o.mode = m ? Mode::preintegrated : Mode::shearwarp;
                const Image img = render_ok(r, o);
                const double e = rmse(img, ref);
                std::printf("clip %s opaque %d mode %s: RMSE %.4f (clip changes the reference by %.4f) alpha %.4f/%.4f\n",
                            c.name, opaque, m ? "preint" : "shearwarp", e, rmse(ref, unclipped), mean_alpha(img),
                            mean_alpha(ref));
                EXPECT_LT(e, c.limit[m][opaque]) << c.name << " opaque " << opaque << " mode " << m;
                EXPECT_TRUE(all_finite(img)) << c.name;
                // measured at most 0.014 apart (shearwarp, "close")
                EXPECT_NEAR(mean_alpha(img), mean_alpha(ref), 0.016) << c.name << " opaque " << opaque << " mode " << m;
            }
            // The clip plane does something in every case (not a test that cannot fail).
            EXPECT_GT(rmse(ref, unclipped), 0.02) << c.name;
        }
    }
}

TEST(PerspClip, MarschnerLobbMatchesTheReference) {
    const Volume ml = marschner_lobb(41);
    // Limits: the measured RMSE plus about 15% ({shearwarp}, {preintegrated};
    // each {removed, opaque}); the measured values in the comments.
    const ClipCase cases[] = {
        // principal axis z at az 0: the plane z = 3.3 is parallel to the
        // slices, between two of them: 0.0409, 0.0281; 0.0334, 0.0216
        {"parallel", persp(0, 0, 105), {{0, 0, 1}, 3.3, false}, {{0.046, 0.032}, {0.038, 0.025}}},
        // the same plane with the eye inside (z = 10 mm, on the removed side;
        // opaque: all face): 0.0049, below 1e-5; 0.0013, below 1e-5
        {"parallel inside", persp(0, 0, 10), {{0, 0, 1}, 3.3, false}, {{0.0057, 1e-5}, {0.0016, 1e-5}}},
        // 0.0342, 0.0259; 0.0358, 0.0321
        {"oblique", persp(30, 20, 105), {{1, 0.5, 0.3}, 2.0, false}, {{0.039, 0.030}, {0.041, 0.037}}},
        // the eye 2.5 voxels from the nearest corner: 0.0434, 0.0235; 0.0192, 0.0095
        {"close", persp(30, 20, 25), {{1, 0, 0.5}, 2.0, false}, {{0.049, 0.027}, {0.022, 0.011}}},
        // the eye inside (at (4.7, 3.4, 8.1) mm) on the kept side, the cut ahead
        // of it (no face: the rays leave the kept side): 0.0071; 0.0021
        {"inside kept", persp(30, 20, 10), {{-1, 0, -0.5}, 2.0, false}, {{0.0082, 0.0082}, {0.0025, 0.0025}}},
        // the eye inside on the removed side: every ray crosses into the kept
        // side ahead of it; opaque, all of the image is the cut face, which both
        // draw per output pixel as the reference: 0.0213, 2.5e-6; 0.0063, 2.5e-6
        {"inside removed", persp(30, 20, 10), {{1, 0, 0.5}, 2.0, false}, {{0.024, 1e-5}, {0.0073, 1e-5}}},
    };
    check_clip_cases(ml, marschner_lobb_tf(), cases, std::size(cases));
}


// The clip plane with the detail probe: both cut the drawn part.
TEST(PerspClip, WithTheProbe) {
    const Volume ml = marschner_lobb(41);
    Renderer r(ml);
    for (int opaque = 0; opaque < 2; ++opaque) {
        for (double distance : {105.0, 10.0}) {
            Options o = options(Mode::reference, persp(30, 20, distance), 64, marschner_lobb_tf());
            o.probe = Probe{{-12.5, -20, -6}, {8, 7.5, 20}};
            o.clip = ClipPlane{{1, 0.5, 0.3}, 2.0, opaque != 0};
            const Image ref = render_ok(r, o);
            for (Mode m : {Mode::shearwarp, Mode::preintegrated}) {
                o.mode = m;
                const Image img = render_ok(r, o);
                const double e = rmse(img, ref);
                std::printf("clip+probe D %g opaque %d mode %d: RMSE %.4f alpha %.4f/%.4f\n", distance, opaque,
                            static_cast<int>(m), e, mean_alpha(img), mean_alpha(ref));
                // measured (shearwarp, preintegrated): D 105 0.0292, 0.0231 (opaque 0.0275,
                // 0.0220); the eye inside D 10: 0.0216, 0.0115 (opaque 0.0019, 0.0003)
                const double limit = distance > 50 ? (m == Mode::shearwarp ? 0.034 : 0.027)
                                     : opaque      ? (m == Mode::shearwarp ? 0.0025 : 0.0006)
                                                   : (m == Mode::shearwarp ? 0.025 : 0.0135);
                EXPECT_LT(e, limit) << distance << " opaque " << opaque << " mode " << static_cast<int>(m);
                EXPECT_NEAR(mean_alpha(img), mean_alpha(ref), 0.0095);  // measured at most 0.0082 apart
            }
        }
    }
}

// --- Maximum-intensity projection in perspective ---

TEST(PerspMip, MatchesReferenceMip) {
    struct Case {
        const char* name;
        Camera cam;
        std::optional<ClipPlane> clip;
        std::optional<Probe> probe;
        double limit;
    };
    const Volume blob = gaussian_blob(32);
    const Volume ml = marschner_lobb(41);
    const Case cases[] = {
        // limits: measured plus about 20% (small numbers; the orthographic mip: 0.0002)
        {"blob far", persp(30, 20, 80), {}, {}, 0.00014},                // measured 0.00011
        {"blob axial", persp(0, 0, 80), {}, {}, 0.00026},                // 0.00021
        {"blob inside", persp(30, 20, 5), {}, {}, 0.00022},              // 0.00018
        // the ends of each ray's drawn part are sampled: 0.00070 -> 0.00012 with
        // the plane, 0.00177 -> 0.00020 inside
        {"blob clip", persp(30, 20, 80), ClipPlane{{1, 0.5, 0.3}, 1.0, false}, {}, 0.00015},
        {"blob clip inside", persp(30, 20, 5), ClipPlane{{1, 0, 0.5}, 1.0, false}, {}, 0.00025},
        // the probe's silhouette, blurred by the warp: 0.00151
        {"blob probe", persp(30, 20, 80), {}, Probe{{-4, -10, -2}, {6, 3, 10}}, 0.0018},
    };
    for (const Case& c : cases) {
        Renderer r(blob);
        Options o = options(Mode::reference_mip, c.cam, 64, blob_tf());
        o.clip = c.clip;
        o.probe = c.probe;
        const Image ref = render_ok(r, o);
        o.mode = Mode::mip;
        const Image img = render_ok(r, o);
        std::printf("mip %s: RMSE %.5f alpha %.4f/%.4f\n", c.name, rmse(img, ref), mean_alpha(img), mean_alpha(ref));
        EXPECT_LT(rmse(img, ref), c.limit * test::mip_scale(blob_tf())) << c.name;
        EXPECT_TRUE(all_finite(img));
        EXPECT_GT(mean_alpha(ref), 0.004) << c.name;
    }
    Renderer r(ml);
    for (double distance : {105.0, 10.0}) {
        // The ramp: the maximum is what shows (marschner_lobb_tf's peak at 0.5 hides it).
        Options o = options(Mode::reference_mip, persp(30, 20, distance), 64, blob_tf());
        const Image ref = render_ok(r, o);
        o.mode = Mode::mip;
        const Image img = render_ok(r, o);
        std::printf("mip ml D %g: RMSE %.5f alpha %.4f/%.4f\n", distance, rmse(img, ref), mean_alpha(img),
                    mean_alpha(ref));
        EXPECT_LT(rmse(img, ref), (distance > 50 ? 0.0055 : 0.0029) * test::mip_scale(blob_tf()));  // measured 0.00456, 0.00241 (x 1/0.15 since)
        EXPECT_GT(mean_alpha(ref), 0.04);
    }
}

// --- Stress cases ---

// Across the 45 degree switch of the principal axis the images change little:
// less than their error against the reference.
TEST(PerspStress, ClippedAndMipAcrossThe45DegreeSwitch) {
    const Volume ml = marschner_lobb(41);
    // Measured (shearwarp, preintegrated, mip): D 105 0.0106, 0.0221, 0.0037
    // (errors 0.031/0.034, 0.028/0.015, 0.0044/0.0043; references 0.0016 apart);
    // inside, D 10: 0.0143, 0.0066, 0.0037 (errors 0.027/0.031, 0.0074/0.0057,
    // 0.0038/0.0013). Limits: plus about 20%.
    const auto limit = [](double distance, Mode m) {
        if (m == Mode::mip) return 0.0045 * test::mip_scale(blob_tf());
        if (distance > 50) return m == Mode::shearwarp ? 0.013 : 0.026;
        return m == Mode::shearwarp ? 0.017 : 0.008;
    };
    Renderer r(ml);
    for (double distance : {105.0, 10.0}) {
        for (Mode m : {Mode::shearwarp, Mode::preintegrated, Mode::mip}) {
            Image img[2], ref[2];
            for (int side = 0; side < 2; ++side) {
                Options o = options(m == Mode::mip ? Mode::reference_mip : Mode::reference,
                                    persp(side ? 45.1 : 44.9, 0, distance), 64, marschner_lobb_tf());
                // The eye inside (D 10) is on the removed side: the rays cross into the
                // kept side ahead of it (removal only: opaque, the face would cover all).
                o.clip = ClipPlane{{1, 0.5, 0.3}, 2.0, m != Mode::mip && distance > 50};
                if (m == Mode::mip) o.tf = blob_tf();
                ref[side] = render_ok(r, o);
                o.mode = m;
                img[side] = render_ok(r, o);
            }
            const double jump = rmse(img[0], img[1]);
            std::printf("45 switch D %g mode %d: images %.4f apart (references %.4f), errors %.4f %.4f\n", distance,
                        static_cast<int>(m), jump, rmse(ref[0], ref[1]), rmse(img[0], ref[0]), rmse(img[1], ref[1]));
            EXPECT_LT(jump, 1.5 * std::max(rmse(img[0], ref[0]), rmse(img[1], ref[1]))) << distance;
            EXPECT_LT(jump, limit(distance, m)) << distance << " mode " << static_cast<int>(m);
        }
    }
}

// Opacity near 0 and near 1, with the eye outside and inside: faint stays
// faint but present, opaque stays opaque.
TEST(PerspStress, OpacityNearZeroAndNearOne) {
    const Volume blob = gaussian_blob(32);
    for (float a : {1e-4f, 0.9999f}) {
        TransferFunction tf = blob_tf();
        std::get<Ramp>(tf.widgets[0].widget).opacity = a;
        Renderer r(blob);
        for (double distance : {80.0, 5.0}) {
            const Image ref = render_ok(r, options(Mode::reference, persp(30, 20, distance), 48, tf));
            for (Mode m : {Mode::shearwarp, Mode::preintegrated}) {
                const Image img = render_ok(r, options(m, persp(30, 20, distance), 48, tf));
                std::printf("opacity %g D %g mode %d: RMSE %.3g alpha %.6g/%.6g\n", a, distance, static_cast<int>(m),
                            rmse(img, ref), mean_alpha(img), mean_alpha(ref));
                EXPECT_TRUE(all_finite(img));
                // Measured: faint, RMSE relative to the mean opacity, D 80: 0.12
                // (shearwarp), 0.013 (preintegrated); D 5: 0.016, 0.0012; opaque
                // (absolute): D 80 0.0049, 0.0028; D 5 0.0131, 0.0021. Limits: plus 20%.
                const bool sw = m == Mode::shearwarp, far = distance > 50;
                if (a < 0.5) {
                    EXPECT_GT(mean_alpha(ref), far ? 4e-5 : 1e-3);
                    const double rel = far ? (sw ? 0.14 : 0.015) : (sw ? 0.019 : 0.0015);
                    EXPECT_LT(rmse(img, ref), rel * mean_alpha(ref)) << distance << " mode " << static_cast<int>(m);
                    EXPECT_NEAR(mean_alpha(img), mean_alpha(ref), 0.04 * mean_alpha(ref));
                } else {
                    EXPECT_LT(rmse(img, ref), far ? (sw ? 0.0058 : 0.0033) : (sw ? 0.0155 : 0.0026))
                        << distance << " mode " << static_cast<int>(m);
                    if (!far) {  // the eye inside an opaque volume
                        EXPECT_GT(mean_alpha(img), 0.9999);
                    }
                }
            }
        }
    }
}

// NaN and infinite voxels in a float volume: finite images in every
// perspective mode, close to the reference's (which reads NaN and -inf as 0,
// +inf as 1, as the shear-warps' classification does).
TEST(PerspStress, NanAndInfinityVoxels) {
    Volume v = marschner_lobb(24, 6, 0.25, SampleType::f32);
    auto s = v.samples<float>(0);
    for (std::size_t i = 0; i < s.size(); i += 7) s[i] = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 3; i < s.size(); i += 11) s[i] = std::numeric_limits<float>::infinity();
    for (std::size_t i = 5; i < s.size(); i += 13) s[i] = -std::numeric_limits<float>::infinity();
    Renderer r(v);
    for (double distance : {60.0, 5.0}) {
        for (Mode m : {Mode::shearwarp, Mode::preintegrated, Mode::mip}) {
            Options o = options(m == Mode::mip ? Mode::reference_mip : Mode::reference, persp(30, 20, distance), 48,
                                m == Mode::mip ? blob_tf() : marschner_lobb_tf());
            o.clip = ClipPlane{{1, 0, 0.5}, 1.0, m != Mode::mip};
            const Image ref = render_ok(r, o);
            o.mode = m;
            const Image img = render_ok(r, o);
            std::printf("nan/inf D %g mode %d: RMSE %.4f alpha %.4f/%.4f\n", distance, static_cast<int>(m),
                        rmse(img, ref), mean_alpha(img), mean_alpha(ref));
            EXPECT_TRUE(all_finite(img)) << "mode " << static_cast<int>(m);
            EXPECT_GT(mean_alpha(img), 0.03);
            // Measured D 60: 0.1326 (shearwarp), 0.0568 (preintegrated), 0.0080 (mip);
            // D 5: 0.1727, 0.0332, 0.0047. The spikes (a third of the voxels at 0 or
            // 1) are where pre-classification differs most from the reference's
            // post-classification: the orthographic shearwarp is 0.2066 off here
            // (0.0404 without them). Limits: plus about 17%.
            const double limit[2][3] = {{0.155, 0.066, 0.0095}, {0.20, 0.039, 0.0056}};
            EXPECT_LT(rmse(img, ref), limit[distance > 50 ? 0 : 1][static_cast<int>(m) - 1] *
                                          (m == Mode::mip ? test::mip_scale(blob_tf()) : 1.0))
                << distance << " mode " << static_cast<int>(m);
        }
    }
}

// Spacing 0.3 x 1 x 4 mm with the clip plane and MIP, the eye outside and inside.
TEST(PerspStress, AnisotropicSpacingClippedAndMip) {
    Volume ml = marschner_lobb(41);
    ml.spec.spacing = {0.3, 1, 4};
    Renderer r(ml);
    for (double distance : {400.0, 30.0}) {
        for (Mode m : {Mode::shearwarp, Mode::preintegrated, Mode::mip}) {
            Options o = options(m == Mode::mip ? Mode::reference_mip : Mode::reference, persp(30, 20, distance), 64,
                                m == Mode::mip ? blob_tf() : marschner_lobb_tf());
            o.clip = ClipPlane{{0.2, 1, 0.1}, 3.0, m != Mode::mip};
            const Image ref = render_ok(r, o);
            o.mode = m;
            const Image img = render_ok(r, o);
            std::printf("anisotropic D %g mode %d: RMSE %.4f alpha %.4f/%.4f\n", distance, static_cast<int>(m),
                        rmse(img, ref), mean_alpha(img), mean_alpha(ref));
            EXPECT_TRUE(all_finite(img));
            // Measured D 400: 0.0236 (shearwarp), 0.0043 (preintegrated), 0.0029 (mip);
            // the eye inside, D 30: 0.0855, 0.0444, 0.0049 (without the plane the
            // shearwarp is 0.0793 off: pre-classification across 4 mm voxels).
            const double limit[2][3] = {{0.028, 0.0051, 0.0035}, {0.099, 0.052, 0.0058}};
            EXPECT_LT(rmse(img, ref), limit[distance > 100 ? 0 : 1][static_cast<int>(m) - 1] *
                                          (m == Mode::mip ? test::mip_scale(blob_tf()) : 1.0))
                << distance << " mode " << static_cast<int>(m);
        }
    }
}

// Pre-integration skips resampling the slice rows whose scalars the table
// cannot see, and MIP the rows that cannot raise a maximum: the images are
// the same as without the rows' ranges, to the bit.
TEST(PerspSkipping, RowRangesDoNotChangeTheImage) {
    const Volume ml = marschner_lobb(41);
    SliceStacks stacks(ml);
    for (Mode mode : {Mode::preintegrated, Mode::mip}) {
        for (double distance : {105.0, 10.0}) {
            Options o = options(mode, persp(30, 20, distance), 48, mode == Mode::mip ? blob_tf() : marschner_lobb_tf());
            o.ert_threshold = 0.99;
            o.clip = ClipPlane{{1, 0.5, 0.3}, 2.0, false};
            ASSERT_TRUE(stacks.prepare(o).ok());
            const persp::Factorization f = persp::factorize(ml.spec, o.camera);
            const ScalarStack& st = stacks.scalars(f.principal);
            Image img[2];
            std::size_t skippable = 0;
            for (int ranges = 0; ranges < 2; ++ranges) {
                persp::PreintSource pre;
                pre.scalars = [&](int) {
                    persp::ScalarView view;
                    view.t = st.t.data();
                    view.na = st.na;
                    view.nb = st.nb;
                    view.nc = st.nc;
                    view.d0 = stacks.field().d0;
                    if (ranges) {
                        view.row_min = st.row_min.data();
                        view.row_max = st.row_max.data();
                    }
                    return view;
                };
                pre.mip = mode == Mode::mip;
                pre.table = &stacks.preint(o.preint_table_size);
                pre.lut = &stacks.classify_table();
                const persp::StackSource none_classified = [](int) { return persp::StackView{}; };
                auto r = persp::render_perspective(ml.spec, o, none_classified, stacks.pool(), stacks.intermediate(), {}, &pre);
                ASSERT_TRUE(r.ok());
                img[ranges] = std::move(r.value());
            }
            const PreintTable& tab = stacks.preint(o.preint_table_size);
            for (std::size_t i = 0; i < st.row_min.size(); ++i)
                if (st.row_max[i] < tab.visible_lo || st.row_min[i] > tab.visible_hi) ++skippable;
            EXPECT_EQ(img[0].rgba, img[1].rgba) << "mode " << static_cast<int>(mode) << " D " << distance;
            EXPECT_GT(mean_alpha(img[1]), 0.01);
            // Not a test that cannot fail: pre-integration has rows to skip here.
            if (mode == Mode::preintegrated) {
                EXPECT_GT(skippable, st.row_min.size() / 10);
            }
        }
    }
}

}  // namespace
}  // namespace volio::render
