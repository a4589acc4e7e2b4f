// Perspective shear-warp, issue 4: the clip plane (removal and opaque cut face),
// MIP, and the stress cases (the 45 degree switch, the eye close to and inside
// the volume, anisotropic spacing, opacity near 0 and 1, NaN and infinite
// voxels), each against the reference integrator of the same view.
#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>

#include "persp_geometry.h"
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

Image render_ok(Renderer& r, const Options& o) {
    auto img = r.render(o);
    EXPECT_TRUE(img.ok()) << img.error().to_string();
    return img.ok() ? std::move(img.value()) : Image{};
}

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
        for (int opaque = 0; opaque < 2; ++opaque) {
            Options o = options(Mode::reference, c.cam, size, tf);
            o.clip = c.clip;
            o.clip->opaque = opaque != 0;
            const Image ref = render_ok(r, o);
            Options whole = o;
            whole.clip.reset();
            const Image unclipped = render_ok(r, whole);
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

}  // namespace
}  // namespace volio::render
