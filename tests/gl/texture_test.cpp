// The texture modes (issue 19): view-aligned slices through 3-D textures,
// drawn by OpenGL through the GL plugin (OSMesa), against the reference
// integrator of the same view; bricking against one texture; the GL warp of
// the shear-warp against the CPU warp. 128^2 (64^2 for the stress cases),
// at most 64 slices. The tolerances are the measured errors (spec/render.md
// "Texture modes") plus about 15%.
//
// Their own binary (volio_gl_tests), in the sanitizer pass of test.sh too,
// with OSMesa's own leaks suppressed (tests/lsan.supp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <variant>

#include <gtest/gtest.h>

#include "texture/bricks.h"
#include "texture/slices.h"
#include "volio/render.h"
#include "volio/render_modes.h"
#include "volio/test_volumes.h"
#include "../unit/render_test_util.h"

namespace volio::render {
namespace {

// Skips without the plugin; where the build made it, GL must work.
#ifdef VOLIO_HAVE_GL_PLUGIN
#define REQUIRE_GL()                                                                      \
    do {                                                                                  \
        const GlAvailability gl = gl_availability();                                      \
        ASSERT_TRUE(gl.available) << "the GL plugin was built but fails: " << gl.description; \
    } while (0)
#else
#define REQUIRE_GL() GTEST_SKIP() << "the GL plugin (libvolio-gl.so, OSMesa) is not built"
#endif

using test::render_ok;

// A view as the reference renders it: no early termination, step 1/8.
Options options(Mode mode, double az, double el, int size, const TransferFunction& tf) {
    Options o = test::view(mode, az, el, size, tf);
    o.ert_threshold = 1.0;
    o.reference_step = 1.0 / 8;
    return o;
}

Mode exact_twin(Mode m) { return *mode_info(m).exact; }

// RMSE of mode `o.mode` against its exact twin, same options.
double error_against_reference(const Volume& v, Options o, RenderStats* stats = nullptr) {
    Renderer r(v);
    o.stats = stats;
    const Image img = render_ok(r, o);
    o.stats = nullptr;
    o.mode = exact_twin(o.mode);
    const Image ref = render_ok(r, o);
    return rmse(img, ref);
}

double max_abs_diff(const Image& a, const Image& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) m = std::max(m, std::abs(double(a.rgba[i]) - b.rgba[i]));
    return m;
}

bool all_finite(const Image& a) {
    return std::all_of(a.rgba.begin(), a.rgba.end(),
                       [](float x) { return std::isfinite(x) && x >= 0 && x <= 1.0001f; });
}

double mean_alpha(const Image& a) {
    double s = 0;
    for (std::size_t i = 3; i < a.rgba.size(); i += 4) s += a.rgba[i];
    return s / static_cast<double>(a.rgba.size() / 4);
}

// Measured RMSE (or difference) plus about 15%: spec/render.md "Texture modes".
constexpr double kOrtho3020 = 0.0071, kOrtho3020Preint = 0.0083, kOrtho00 = 0.0009, kOrtho00Preint = 0.0005,
                 kOrtho450 = 0.0096, kOrtho450Preint = 0.0098;
constexpr double kSteepPreint = 0.105;
constexpr double kPerspFar = 0.0078, kPerspFarPreint = 0.0080, kPerspInside = 0.0045, kPerspInsidePreint = 0.0020,
                 kPerspCentre = 0.0122, kPerspCentrePreint = 0.0136;
constexpr double kClipRemoved = 0.0064, kClipOpaque = 0.0167, kClipOpaquePersp = 0.0425, kProbe = 0.0046;
constexpr double kMip = 0.00074, kMipInside = 0.0029;
constexpr double kBrickDiff = 1e-5, kBrickPreint = 0.0012;
constexpr double kEightBitDiff = 0.0027, kWideDiff = 1e-5, kColour = 0.0046;
constexpr double kAnisotropic = 0.0024, kFaintRelative = 0.005, kOpaqueRelative = 0.00076, kNaN = 0.0673;
constexpr double kWarpFootprint = 0.0073, kWarp = 1e-5;

void report(const char* what, double value) { std::printf("[ measured ] %s: %.3g\n", what, value); }

// --- Geometry without GL ---

TEST(GlTextureGeometry, PlaneInBoxIsTheCrossSection) {
    // The plane z = 0.5 through the unit cube: a square of area 1, two triangles.
    std::vector<float> tris;
    plane_in_box({0, 0, 1}, 0.5, {0, 0, 0}, {1, 1, 1}, 7, 1, tris);
    ASSERT_EQ(tris.size(), 6u * 5u);
    double area = 0;
    for (std::size_t t = 0; t < tris.size(); t += 15) {
        const double ax = tris[t + 5] - tris[t], ay = tris[t + 6] - tris[t + 1];
        const double bx = tris[t + 10] - tris[t], by = tris[t + 11] - tris[t + 1];
        area += 0.5 * std::abs(ax * by - ay * bx);
        for (int k = 0; k < 3; ++k) {
            EXPECT_FLOAT_EQ(tris[t + 5 * k + 2], 0.5f);
            EXPECT_FLOAT_EQ(tris[t + 5 * k + 3], 7.0f);
            EXPECT_FLOAT_EQ(tris[t + 5 * k + 4], 1.0f);
        }
    }
    EXPECT_NEAR(area, 1.0, 1e-6);
    // A diagonal plane through the centre cuts a regular hexagon (4 triangles) of area 3 sqrt(3) / 4.
    tris.clear();
    const double s = 1 / std::sqrt(3.0);
    plane_in_box({s, s, s}, 1.5 * s, {0, 0, 0}, {1, 1, 1}, 0, 0, tris);
    ASSERT_EQ(tris.size(), 4u * 3u * 5u);
    // A plane that misses the box: nothing.
    tris.clear();
    plane_in_box({0, 0, 1}, 2, {0, 0, 0}, {1, 1, 1}, 0, 0, tris);
    EXPECT_TRUE(tris.empty());
}

TEST(GlTextureGeometry, BricksOverlapByOneVoxelAndCoverTheVolume) {
    const BrickGrid g = make_bricks({41, 10, 2}, 16, 1, 0);
    EXPECT_EQ(g.count[0], 3);  // 40 steps in bricks of at most 15
    EXPECT_EQ(g.count[1], 1);
    EXPECT_EQ(g.count[2], 1);
    ASSERT_EQ(g.bricks.size(), 3u);
    EXPECT_EQ(g.bricks[0].lo[0], 0);
    EXPECT_EQ(g.bricks[0].hi[0], 13);
    EXPECT_EQ(g.bricks[1].lo[0], 13);  // the shared voxel
    EXPECT_EQ(g.bricks[1].hi[0], 26);
    EXPECT_EQ(g.bricks[2].lo[0], 26);
    EXPECT_EQ(g.bricks[2].hi[0], 40);
    for (const Brick& b : g.bricks) EXPECT_LE(b.dims()[0], 16);
    // The budget shrinks the bricks: 41^3 bytes do not fit in 4 KiB.
    const BrickGrid small = make_bricks({41, 41, 41}, 2048, 1, 4096);
    EXPECT_LE(small.max_brick_bytes, 4096u);
    EXPECT_GT(small.bricks.size(), 1u);
}

TEST(GlTextureGeometry, SlicesSpanTheBoxOneDeltaApart) {
    Spec s;
    s.dims = {11, 11, 11};
    Field f;
    f.n = {11, 11, 11};
    f.s = {1, 1, 1};
    Camera cam;  // looking down -z: depth = -z
    const View view = make_view(cam, 16, 16, f);
    const SliceSet set = make_slices(view, {-5, -5, -5}, {5, 5, 5}, 0.5, 0);
    EXPECT_EQ(set.first, -11);  // depth -5 - 0.5 ... 5 + 0.5
    EXPECT_EQ(set.last, 11);
    EXPECT_DOUBLE_EQ(set.depth(set.first), -5.5);
    EXPECT_DOUBLE_EQ(set.margin, 0.5 * 1.01);
}

// --- Against the reference (GL) ---

struct Case {
    Mode mode;
    double az, el, quality;
    double limit;
};

// The reference of o's view (its exact twin's image), once per view.
Image reference_of(const Volume& v, Options o) {
    Renderer r(v);
    o.mode = exact_twin(o.mode);
    return render_ok(r, o);
}

double error_of(const Volume& v, const Options& o, const Image& ref, RenderStats* stats = nullptr) {
    Renderer r(v);
    Options oo = o;
    oo.stats = stats;
    return rmse(render_ok(r, oo), ref);
}

TEST(GlTexture, MatchesTheReferenceOrthographic) {
    REQUIRE_GL();
    const Volume v = marschner_lobb(41);
    struct View {
        double az, el;
        int size;
        double limit_post, limit_preint;
    };
    for (const View& c : {View{30, 20, 128, kOrtho3020, kOrtho3020Preint}, View{0, 0, 64, kOrtho00, kOrtho00Preint},
                          View{45, 0, 64, kOrtho450, kOrtho450Preint}}) {
        Options o = options(Mode::texture, c.az, c.el, c.size, marschner_lobb_tf());
        o.quality = 0.9;
        const Image ref = reference_of(v, o);
        for (Mode m : {Mode::texture, Mode::texture_preint}) {
            o.mode = m;
            RenderStats st;
            const double e = error_of(v, o, ref, &st);
            char what[128];
            std::snprintf(what, sizeof what, "%s (%g, %g) %d^2 q 0.9, %llu slices",
                          std::string(mode_info(m).name).c_str(), c.az, c.el, c.size,
                          static_cast<unsigned long long>(st.slices));
            report(what, e);
            EXPECT_LE(st.slices, 64u);
            EXPECT_LT(e, m == Mode::texture ? c.limit_post : c.limit_preint) << what;
        }
    }
}

TEST(GlTexture, PreintegrationBeatsPostClassificationAtFewSlices) {
    REQUIRE_GL();
    // The steep peak between few slices: pre-integration's case.
    const Volume v = marschner_lobb(41);
    Options o = options(Mode::texture, 30, 20, 96, steep_tf());
    o.quality = 0.5;
    const Image ref = reference_of(v, o);
    const double post = error_of(v, o, ref);
    o.mode = Mode::texture_preint;
    const double pre = error_of(v, o, ref);
    report("steep_tf q 0.5, texture", post);
    report("steep_tf q 0.5, texture-preint", pre);
    EXPECT_LT(pre, 0.75 * post);
    EXPECT_LT(pre, kSteepPreint);
}

Camera persp(double az, double el, double distance) {
    Camera c;
    c.azimuth_deg = az;
    c.elevation_deg = el;
    c.distance = distance;
    c.fov_deg = 40;
    return c;
}

TEST(GlTexture, PerspectiveEyeOutsideNearAndInside) {
    REQUIRE_GL();
    const Volume v = marschner_lobb(41);
    struct P {
        double distance, limit_post, limit_preint;
    };
    for (const P& p : {P{105, kPerspFar, kPerspFarPreint}, P{10, kPerspInside, kPerspInsidePreint},
                       P{0, kPerspCentre, kPerspCentrePreint}}) {
        Options o = options(Mode::texture, 0, 0, 64, marschner_lobb_tf());
        o.camera = persp(30, 20, p.distance);
        o.quality = 0.9;
        const Image ref = reference_of(v, o);
        for (Mode m : {Mode::texture, Mode::texture_preint}) {
            o.mode = m;
            const double e = error_of(v, o, ref);
            char what[96];
            std::snprintf(what, sizeof what, "%s, perspective D %g", std::string(mode_info(m).name).c_str(),
                          p.distance);
            report(what, e);
            EXPECT_LT(e, m == Mode::texture ? p.limit_post : p.limit_preint) << what;
        }
    }
    // The volume behind the eye: black.
    Renderer r(v);
    Options o = options(Mode::texture, 0, 0, 32, marschner_lobb_tf());
    o.camera = persp(30, 20, -100);
    EXPECT_EQ(mean_alpha(render_ok(r, o)), 0.0);
}

TEST(GlTexture, ClipPlaneRemovedAndOpaqueAndProbe) {
    REQUIRE_GL();
    const Volume v = marschner_lobb(41);
    struct C {
        bool opaque, probe, perspective;
        double limit;
    };
    for (const C& c : {C{false, false, false, kClipRemoved}, C{true, false, false, kClipOpaque},
                       C{true, false, true, kClipOpaquePersp}, C{false, true, false, kProbe}}) {
        Options o = options(Mode::texture, 30, 20, 64, marschner_lobb_tf());
        o.quality = 0.9;
        if (c.perspective) o.camera = persp(30, 20, 25);
        if (!c.probe) o.clip = ClipPlane{{1, 0.5, 0.3}, 2, c.opaque};
        if (c.probe) o.probe = Probe{{-12.5, -20, -6}, {8, 7.5, 20}};
        const double e = error_against_reference(v, o);
        char what[96];
        std::snprintf(what, sizeof what, "texture, %s%s%s", c.probe ? "probe" : c.opaque ? "clip opaque" : "clip removed",
                      c.perspective ? ", perspective D 25" : "", "");
        report(what, e);
        EXPECT_LT(e, c.limit) << what;
    }
}

TEST(GlTexture, MipMatchesTheReferenceMip) {
    REQUIRE_GL();
    const Volume v = gaussian_blob(32);
    Options o = options(Mode::texture_mip, 30, 20, 64, blob_tf());
    const double ortho = error_against_reference(v, o);
    o.camera = persp(30, 20, 5);  // the eye inside
    const double inside = error_against_reference(v, o);
    report("texture-mip, blob 32, (30, 20)", ortho);
    report("texture-mip, blob 32, eye inside", inside);
    EXPECT_LT(ortho, kMip);
    EXPECT_LT(inside, kMipInside);
}

TEST(GlTexture, BricksDrawTheImageOfOneTexture) {
    REQUIRE_GL();
    const Volume v = marschner_lobb(41, 6, 0.25, SampleType::u16);
    for (Mode m : {Mode::texture, Mode::texture_preint, Mode::texture_mip}) {
        for (bool perspective : {false, true}) {
            Renderer r(v);
            Options o = options(m, 30, 20, 64, m == Mode::texture_mip ? blob_tf() : marschner_lobb_tf());
            o.quality = 0.9;
            o.clip = ClipPlane{{1, 0.5, 0.3}, 2, true};
            if (perspective) o.camera = persp(30, 20, 10);  // the eye inside: bricks on every side
            RenderStats st;
            o.stats = &st;
            const Image one = render_ok(r, o);
            EXPECT_EQ(st.bricks, 1u);
            o.texture_brick = 9;  // 5 x 5 x 5 bricks
            const Image bricked = render_ok(r, o);
            EXPECT_EQ(st.bricks, 125u);
            o.texture_budget = 2000;  // a brick fits, all of them do not: uploaded one by one
            const Image streamed = render_ok(r, o);
            EXPECT_EQ(st.bricks, 125u);
            char what[96];
            std::snprintf(what, sizeof what, "%s%s: bricked / streamed", std::string(mode_info(m).name).c_str(),
                          perspective ? " (eye inside)" : "");
            if (m == Mode::texture_preint) {
                // A slab that crosses a brick face is integrated in two parts,
                // each with its own end scalars: not the same image, as near.
                const double e = std::max(rmse(one, bricked), rmse(one, streamed));
                report(what, e);
                EXPECT_LT(e, kBrickPreint) << what;
            } else {
                // Each sample reads the one brick that owns it: the same image.
                const double d = std::max(max_abs_diff(one, bricked), max_abs_diff(one, streamed));
                report(what, d);
                EXPECT_LT(d, kBrickDiff) << what;
            }
            EXPECT_GT(mean_alpha(one), m == Mode::texture_mip ? 0.005 : 0.1);
        }
    }
}

// Every sample type and channel count: the same signal gives the same image
// (up to its quantisation), and colour volumes take their colour from the data.
Volume with_channels(const Volume& f32, SampleType type, int channels) {
    Spec s = f32.spec;
    s.type = type;
    s.channels.resize(static_cast<std::size_t>(channels));
    s.reset_ranges();
    if (is_float(type))
        for (auto& c : s.channels) c.range = {0.0, 1.0};
    Volume v = Volume::allocate(s);
    const float* src = reinterpret_cast<const float*>(f32.frames[0].data());
    const std::size_t n = f32.spec.voxels_per_frame();
    const auto [lo, hi] = natural_range(type);
    auto put = [&](std::size_t i, double x) {
        std::byte* p = v.frames[0].data() + i * sample_size(type);
        const double q = is_float(type) ? x : std::round(lo + std::clamp(x, 0.0, 1.0) * (hi - lo));
        switch (type) {
            case SampleType::u8: { auto y = static_cast<std::uint8_t>(q); std::memcpy(p, &y, 1); break; }
            case SampleType::i8: { auto y = static_cast<std::int8_t>(q); std::memcpy(p, &y, 1); break; }
            case SampleType::u16: { auto y = static_cast<std::uint16_t>(q); std::memcpy(p, &y, 2); break; }
            case SampleType::i16: { auto y = static_cast<std::int16_t>(q); std::memcpy(p, &y, 2); break; }
            case SampleType::u32: { auto y = static_cast<std::uint32_t>(q); std::memcpy(p, &y, 4); break; }
            case SampleType::i32: { auto y = static_cast<std::int32_t>(q); std::memcpy(p, &y, 4); break; }
            case SampleType::f32: { auto y = static_cast<float>(q); std::memcpy(p, &y, 4); break; }
            case SampleType::f64: { std::memcpy(p, &q, 8); break; }
        }
    };
    for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < channels; ++c) {
            // Channel 0 the signal; the others a colour that varies with it.
            const double x = src[i];
            put(i * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c),
                c == 0 ? x : c == 1 ? 1 - x : c == 2 ? x * x : 0.5);
        }
    return v;
}

TEST(GlTexture, EveryTypeAndChannelCount) {
    REQUIRE_GL();
    const Volume f32 = marschner_lobb(24, 6, 0.25, SampleType::f32);
    Options o = options(Mode::texture, 30, 20, 48, marschner_lobb_tf());
    o.quality = 1;
    Renderer base(f32);
    const Image want = render_ok(base, o);
    for (SampleType t : {SampleType::u8, SampleType::i8, SampleType::u16, SampleType::i16, SampleType::u32,
                         SampleType::i32, SampleType::f32, SampleType::f64}) {
        for (int c : {1, 2, 3, 4}) {
            const Volume v = with_channels(f32, t, c);
            Renderer r(v);
            const Image img = render_ok(r, o);
            ASSERT_TRUE(all_finite(img));
            const std::string what = std::string(sample_type_name(t)) + " x " + std::to_string(c);
            if (c < 3) {
                // 8 bits: the quantised signal; wider: the same to float rounding.
                const double d = rmse(img, want);
                std::printf("[ measured ] %s: %.6f\n", what.c_str(), d);
                EXPECT_LT(d, sample_size(t) == 1 ? kEightBitDiff : kWideDiff) << what;
            } else {
                // Colour from the data: against the reference of the same volume.
                Options ro = o;
                ro.mode = Mode::reference;
                const double e = rmse(img, render_ok(r, ro));
                std::printf("[ measured ] %s: %.6f\n", what.c_str(), e);
                EXPECT_LT(e, kColour) << what << ": " << e;
            }
        }
    }
}

TEST(GlTexture, StressAnisotropicAlphaExtremesAndNaN) {
    REQUIRE_GL();
    // Spacing 0.3 x 1 x 4 mm.
    Volume an = marschner_lobb(24);
    an.spec.spacing = {0.3, 1, 4};
    Options o = options(Mode::texture, 30, 20, 64, marschner_lobb_tf());
    const double e_an = error_against_reference(an, o);
    report("anisotropic 0.3 x 1 x 4", e_an);
    EXPECT_LT(e_an, kAnisotropic);
    // Opacity 1e-4 and 0.9999: relative to the mean opacity, and nearly opaque.
    const Volume blob = gaussian_blob(32);
    for (float a : {1e-4f, 0.9999f}) {
        TransferFunction tf = blob_tf();
        std::get<Ramp>(tf.widgets[0].widget).opacity = a;
        Options ob = options(Mode::texture, 30, 20, 48, tf);
        Renderer r(blob);
        const Image img = render_ok(r, ob);
        ob.mode = Mode::reference;
        const Image ref = render_ok(r, ob);
        // Faint: relative to the mean opacity; opaque: absolute.
        const double rel = rmse(img, ref) / (a < 0.5f ? std::max(1e-12, mean_alpha(ref)) : 1.0);
        char what[64];
        std::snprintf(what, sizeof what, "opacity %g: RMSE%s", a, a < 0.5f ? " / mean opacity" : "");
        report(what, rel);
        EXPECT_LT(rel, a < 0.5f ? kFaintRelative : kOpaqueRelative) << what;
    }
    // NaN, +inf, -inf voxels in a float volume read as 0, 1, 0: a finite image near the reference's.
    Volume nan = marschner_lobb(24, 6, 0.25, SampleType::f32);
    float* p = reinterpret_cast<float*>(nan.frames[0].data());
    for (std::size_t i = 0; i < nan.spec.voxels_per_frame(); ++i) {
        if (i % 7 == 0) p[i] = std::numeric_limits<float>::quiet_NaN();
        if (i % 11 == 0) p[i] = std::numeric_limits<float>::infinity();
        if (i % 13 == 0) p[i] = -std::numeric_limits<float>::infinity();
    }
    Options on = options(Mode::texture, 30, 20, 48, marschner_lobb_tf());
    on.clip = ClipPlane{{1, 0.5, 0.3}, 2, true};
    Renderer rn(nan);
    const Image img = render_ok(rn, on);
    EXPECT_TRUE(all_finite(img));
    on.mode = Mode::reference;
    const double e_nan = rmse(img, render_ok(rn, on));
    report("NaN / inf voxels, clip opaque", e_nan);
    EXPECT_LT(e_nan, kNaN);
}

TEST(GlTexture, GlWarpMatchesTheCpuWarp) {
    REQUIRE_GL();
    const Volume v = marschner_lobb(41);
    for (Mode m : {Mode::shearwarp, Mode::preintegrated, Mode::mip}) {
        for (bool perspective : {false, true}) {
            Renderer r(v);
            Options o = options(m, 30, 20, 128, marschner_lobb_tf());
            if (perspective) o.camera = persp(30, 20, 105);
            const Image cpu = render_ok(r, o);
            o.gl_warp = true;
            const Image gpu = render_ok(r, o);
            const double e = rmse(cpu, gpu);
            char what[64];
            std::snprintf(what, sizeof what, "--warp gl vs cpu, %s%s", std::string(mode_info(m).name).c_str(),
                          perspective ? " perspective" : "");
            report(what, e);
            // Orthographic shearwarp and preint: the CPU warp's footprint rule
            // at silhouettes is all the difference; elsewhere float rounding.
            const bool footprint = !perspective && m != Mode::mip;
            EXPECT_LT(e, footprint ? kWarpFootprint : kWarp) << what;
            EXPECT_GT(mean_alpha(gpu), m == Mode::mip ? 0.01 : 0.1);
        }
    }
}

}  // namespace
}  // namespace volio::render
