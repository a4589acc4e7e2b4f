// Shear-warp (standard, pre-integrated, MIP) against the reference integrator.
// Thresholds are the measured errors (spec/render.md, "Accuracy") plus a margin.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <string>

#include "render_test_util.h"
#include "volio/ops.h"

namespace {

using namespace volio;
using namespace volio::render;
using namespace volio::render::test;

struct ViewCase {
    double az, el;
};
constexpr ViewCase error_views[] = {{0, 0}, {30, 0}, {44, 0}, {30, 30}};

// RMSE of `mode` against the reference over `views` (references kept per case).
double mode_rmse(const Volume& v, const TransferFunction& tf, Mode mode, double quality, int size,
                 std::initializer_list<ViewCase> views) {
    static std::map<std::string, Image> refs;
    Renderer r(v);
    double sum = 0;
    for (const ViewCase& c : views) {
        const std::string key = tf.name + std::to_string(v.spec.dims[0]) + "/" + std::to_string(size) + "/" +
                                std::to_string(c.az) + "," + std::to_string(c.el);
        if (!refs.count(key)) refs[key] = r.render(view(Mode::reference, c.az, c.el, size, tf)).value();
        Options o = view(mode, c.az, c.el, size, tf);
        o.quality = quality;
        auto img = r.render(o);
        EXPECT_TRUE(img.ok());
        if (!img.ok()) return 1;
        const double e = rmse(refs[key], *img);
        sum += e * e;
    }
    return std::sqrt(sum / views.size());
}

double mode_rmse(const Volume& v, const TransferFunction& tf, Mode mode, double quality, int size = 64) {
    return mode_rmse(v, tf, mode, quality, size, {{0, 0}, {30, 0}, {44, 0}, {30, 30}});
}

// Marschner-Lobb at 128^2 (3 pixels per voxel: the image resolves the signal).
double ml_rmse(const TransferFunction& tf, Mode mode, double quality) {
    static const Volume ml = marschner_lobb(41);
    return mode_rmse(ml, tf, mode, quality, 128, {{30, 0}, {30, 30}});
}

TEST(RenderShearWarp, MarschnerLobbAgainstTheReference) {
    const double sw = ml_rmse(marschner_lobb_tf(), Mode::shearwarp, 1);
    const double pre = ml_rmse(marschner_lobb_tf(), Mode::preintegrated, 1);
    const double pre4 = ml_rmse(marschner_lobb_tf(), Mode::preintegrated, 4);
    const double pre_default = ml_rmse(marschner_lobb_tf(), Mode::preintegrated, 0);  // quality 1.5
    std::printf("ml41 128^2 RMSE: shearwarp %.4f, preintegrated %.4f, q4 %.4f, default %.4f\n", sw, pre, pre4,
                pre_default);
    EXPECT_LT(sw, 0.045);    // measured 0.0398
    EXPECT_LT(pre, 0.020);   // measured 0.0170
    EXPECT_LT(pre4, 0.005);  // measured 0.0043 (4 sub-slabs; 0.0050 with 2, 0.0096 without)
    EXPECT_LT(pre_default, 0.0106);  // measured 0.0097 (quality 1.5: 2 sub-slabs; quality 2: 0.0076)
    EXPECT_LT(pre4, pre_default) << "a finer intermediate image helps";
    EXPECT_LT(pre_default, pre);
}

TEST(RenderShearWarp, RenderIntoReusesTheImage) {
    // render(o, out) gives exactly render(o)'s pixels, and a turntable through
    // it keeps drawing into the same memory.
    const Volume blob = gaussian_blob(24);
    render::Renderer r(blob);
    render::Options o;
    o.tf = blob_tf();
    o.width = o.height = 48;
    render::Image out;
    for (double az : {0.0, 10.0, 50.0, 95.0}) {
        o.camera.azimuth_deg = az;
        auto fresh = r.render(o);
        ASSERT_TRUE(fresh.ok());
        ASSERT_TRUE(r.render(o, out).ok());
        EXPECT_EQ(out.width, 48);
        EXPECT_EQ(out.height, 48);
        EXPECT_EQ(out.rgba, fresh->rgba) << az;
    }
    // Same memory, frame after frame, in every mode (perspective and the reference too).
    for (Mode m : {Mode::shearwarp, Mode::preintegrated, Mode::mip, Mode::reference})
        for (bool persp : {false, true}) {
            o.mode = m;
            if (persp) o.camera.distance = 200.0;
            else o.camera.distance.reset();
            ASSERT_TRUE(r.render(o, out).ok());
            const float* again = out.rgba.data();
            ASSERT_TRUE(r.render(o, out).ok());
            EXPECT_EQ(out.rgba.data(), again) << int(m) << " " << persp;
            auto fresh = r.render(o);
            ASSERT_TRUE(fresh.ok());
            EXPECT_EQ(out.rgba, fresh->rgba) << int(m) << " " << persp;
        }
    o.width = 0;
    EXPECT_FALSE(r.render(o, out).ok());
    EXPECT_TRUE(out.rgba.empty());
}

TEST(RenderShearWarp, BlobAgainstTheReference) {
    const Volume blob = gaussian_blob(32);
    const double sw = mode_rmse(blob, blob_tf(), Mode::shearwarp, 1);
    const double pre = mode_rmse(blob, blob_tf(), Mode::preintegrated, 1);
    std::printf("blob32 64^2 RMSE: shearwarp %.5f, preintegrated %.5f\n", sw, pre);
    EXPECT_LT(sw, 0.0012);   // measured 0.00096
    EXPECT_LT(pre, 0.0009);  // measured 0.00072
}

TEST(RenderShearWarp, PreintegrationBeatsStandardOnASteepTf) {
    const double sw = ml_rmse(steep_tf(), Mode::shearwarp, 1);
    const double pre = ml_rmse(steep_tf(), Mode::preintegrated, 1);
    std::printf("ml41 steep RMSE: shearwarp %.4f, preintegrated %.4f\n", sw, pre);
    EXPECT_LT(pre, 0.8 * sw);
}

TEST(RenderShearWarp, ContinuousAcrossThePrincipalAxisSwitch) {
    const Volume ml = marschner_lobb(41);
    Renderer r(ml);
    auto ref_a = r.render(view(Mode::reference, 44.9, 0, 64, marschner_lobb_tf()));
    auto ref_b = r.render(view(Mode::reference, 45.1, 0, 64, marschner_lobb_tf()));
    const double ref_step = rmse(*ref_a, *ref_b);
    for (Mode m : {Mode::shearwarp, Mode::preintegrated, Mode::mip}) {
        auto a = r.render(view(m, 44.9, 0, 64, marschner_lobb_tf()));
        auto b = r.render(view(m, 45.1, 0, 64, marschner_lobb_tf()));
        ASSERT_TRUE(a.ok() && b.ok());
        std::printf("az 44.9 vs 45.1 RMSE: mode %d %.4f (reference %.4f)\n", int(m), rmse(*a, *b), ref_step);
        // measured 0.0018, 0.0063 (quality 1.5), 0.0076 (mip, x 1/0.6 since: 0.0126)
        EXPECT_LT(rmse(*a, *b), 0.01 * (m == Mode::mip ? mip_scale(marschner_lobb_tf()) : 1.0)) << "mode " << int(m);
    }
}

TEST(RenderShearWarp, AnisotropicSpacing) {
    Volume v = marschner_lobb(24);
    v.spec.spacing = {0.3, 1.0, 4.0};
    Renderer r(v);
    for (const ViewCase& c : error_views) {
        auto ref = r.render(view(Mode::reference, c.az, c.el, 48, marschner_lobb_tf()));
        for (Mode m : {Mode::shearwarp, Mode::preintegrated}) {
            auto img = r.render(view(m, c.az, c.el, 48, marschner_lobb_tf()));
            ASSERT_TRUE(img.ok() && ref.ok());
            EXPECT_TRUE(all_finite(*img));
            std::printf("anisotropic %g,%g mode %d RMSE %.4f alpha %.3f/%.3f\n", c.az, c.el, int(m), rmse(*ref, *img),
                        mean_alpha(*img), mean_alpha(*ref));
            // measured at most 0.071 (standard) and 0.040 (pre-integrated)
            EXPECT_LT(rmse(*ref, *img), m == Mode::shearwarp ? 0.08 : 0.045) << c.az << "," << c.el << " mode " << int(m);
        }
    }
}

TEST(RenderShearWarp, OpacityNearZeroAndNearOne) {
    const Volume blob = gaussian_blob(24);
    for (float a : {1e-4f, 0.9999f}) {
        TransferFunction tf = blob_tf();
        std::get<Ramp>(tf.widgets[0].widget).opacity = a;
        Renderer r(blob);
        auto ref = r.render(view(Mode::reference, 30, 20, 48, tf));
        for (Mode m : {Mode::shearwarp, Mode::preintegrated}) {
            Options o = view(m, 30, 20, 48, tf);
            o.ert_threshold = 1;
            auto img = r.render(o);
            ASSERT_TRUE(img.ok());
            EXPECT_TRUE(all_finite(*img));
            std::printf("opacity %g mode %d RMSE %.3g alpha %.6g/%.6g\n", a, int(m), rmse(*ref, *img), mean_alpha(*img),
                        mean_alpha(*ref));
            // Relative to what the view shows: faint stays faint but present, opaque stays opaque.
            EXPECT_GT(mean_alpha(*ref), a < 0.5 ? 1e-5 : 0.1);
            // measured: faint 0.105 (standard) and 0.031 (pre-integrated) of the mean opacity;
            // opaque 0.0068 and 0.0044; mean opacity within 2.5%
            EXPECT_LT(rmse(*ref, *img), a < 0.5 ? 0.13 * mean_alpha(*ref) : 0.008);
            EXPECT_NEAR(mean_alpha(*img), mean_alpha(*ref), 0.03 * mean_alpha(*ref));
        }
    }
}

TEST(RenderShearWarp, NanAndInfinityVoxelsGiveFiniteImages) {
    Volume v = marschner_lobb(20, 6, 0.25, SampleType::f32);
    auto s = v.samples<float>(0);
    for (std::size_t i = 0; i < s.size(); i += 7) s[i] = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 3; i < s.size(); i += 11) s[i] = std::numeric_limits<float>::infinity();
    for (std::size_t i = 5; i < s.size(); i += 13) s[i] = -std::numeric_limits<float>::infinity();
    Renderer r(v);
    for (Mode m : {Mode::reference, Mode::shearwarp, Mode::preintegrated, Mode::mip, Mode::reference_mip}) {
        auto img = r.render(view(m, 30, 30, 32, marschner_lobb_tf()));
        ASSERT_TRUE(img.ok()) << img.error().to_string();
        EXPECT_TRUE(all_finite(*img)) << "mode " << int(m);
        EXPECT_GT(mean_alpha(*img), 0.01);
    }
}

TEST(RenderShearWarp, EverySampleTypeGivesTheSameImage) {
    const Volume base = marschner_lobb(20, 6, 0.25, SampleType::f64);
    Renderer rb(base);
    auto want = rb.render(view(Mode::shearwarp, 30, 20, 48, marschner_lobb_tf()));
    ASSERT_TRUE(want.ok());
    for (SampleType t : all_sample_types) {
        const Volume v = marschner_lobb(20, 6, 0.25, t);
        Renderer r(v);
        auto img = r.render(view(Mode::shearwarp, 30, 20, 48, marschner_lobb_tf()));
        ASSERT_TRUE(img.ok()) << sample_type_name(t);
        // 8-bit quantisation of the scalar is the only difference.
        EXPECT_LT(rmse(*want, *img), t == SampleType::u8 || t == SampleType::i8 ? 0.01 : 1e-4) << sample_type_name(t);
    }
}

// Channel 0 the Marschner-Lobb signal, channels 1.. constant.
Volume with_channels(std::uint32_t nc, std::array<std::uint8_t, 3> rest) {
    const Volume ml = marschner_lobb(16);
    Spec s = ml.spec;
    s.set_channels(nc);
    Volume v = Volume::allocate(s);
    const auto* src = reinterpret_cast<const std::uint8_t*>(ml.frames[0].data());
    auto* dst = reinterpret_cast<std::uint8_t*>(v.frames[0].data());
    for (std::size_t i = 0; i < ml.spec.voxels_per_frame(); ++i) {
        dst[i * nc] = src[i];
        for (std::uint32_t c = 1; c < nc; ++c) dst[i * nc + c] = rest[(c - 1) % 3];
    }
    return v;
}

TEST(RenderShearWarp, ChannelsOneToFour) {
    const Volume one = with_channels(1, {0, 0, 0});
    Renderer r1(one);
    auto want = r1.render(view(Mode::shearwarp, 20, 10, 32, marschner_lobb_tf()));
    ASSERT_TRUE(want.ok());
    const Volume two = with_channels(2, {99, 0, 0});
    Renderer r2(two);
    auto img2 = r2.render(view(Mode::shearwarp, 20, 10, 32, marschner_lobb_tf()));
    EXPECT_EQ(img2->rgba, want->rgba) << "2 channels: colour and opacity from channel 0's TF";
    for (std::uint32_t nc : {3u, 4u}) {
        // RGB(A): colour from channels 0..2 (here red = the ML value, green 255, blue 0).
        const Volume v = with_channels(nc, {255, 0, 77});
        Renderer r(v);
        for (Mode m : {Mode::shearwarp, Mode::reference}) {
            auto img = r.render(view(m, 20, 10, 32, marschner_lobb_tf()));
            ASSERT_TRUE(img.ok());
            double g = 0, b = 0, a = 0;
            for (std::size_t i = 0; i < img->rgba.size(); i += 4) {
                g += img->rgba[i + 1];
                b += img->rgba[i + 2];
                a += img->rgba[i + 3];
            }
            EXPECT_NEAR(g, a, 1e-3 * a) << nc << " channels: green = 1 from the data";
            EXPECT_LT(b, 1e-6) << nc << " channels: blue = 0";
            EXPECT_NEAR(a / (img->rgba.size() / 4), mean_alpha(*want), 0.02) << "opacity from channel 0";
        }
    }
}

TEST(RenderShearWarp, AnyFrame) {
    const Volume a = marschner_lobb(16), b = gaussian_blob(16);
    Spec s = a.spec;
    s.frames = 2;
    Volume v = Volume::allocate(s);
    std::memcpy(v.frames[0].data(), a.frames[0].data(), a.frames[0].size());
    std::memcpy(v.frames[1].data(), b.frames[0].data(), b.frames[0].size());
    Renderer r(v), rb(b);
    Options o = view(Mode::shearwarp, 10, 10, 32, blob_tf());
    auto f0 = r.render(o);
    o.frame = 1;
    auto f1 = r.render(o);
    Options o0 = o;
    o0.frame = 0;
    auto want = rb.render(o0);
    ASSERT_TRUE(f0.ok() && f1.ok() && want.ok());
    EXPECT_EQ(f1->rgba, want->rgba);
    EXPECT_NE(f0->rgba, f1->rgba);
    o.frame = 2;
    auto bad = r.render(o);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, Errc::usage);
}

TEST(RenderShearWarp, MaximumIntensityProjection) {
    const Volume blob = gaussian_blob(32);
    Renderer r(blob);
    for (const ViewCase& c : error_views) {
        auto ref = r.render(view(Mode::reference_mip, c.az, c.el, 48, blob_tf()));
        auto img = r.render(view(Mode::mip, c.az, c.el, 48, blob_tf()));
        ASSERT_TRUE(ref.ok() && img.ok());
        std::printf("mip %g,%g RMSE %.5f\n", c.az, c.el, rmse(*ref, *img));
        EXPECT_LT(rmse(*ref, *img), 3e-4 * mip_scale(blob_tf()));  // measured at most 0.0002 (x 1/0.15 since)
    }
}

TEST(RenderShearWarp, ClipPlaneAndProbe) {
    const Volume ml = marschner_lobb(32);
    Renderer r(ml);
    // The opaque face is drawn per output pixel after the warp (cut_face.h), as
    // the reference draws it: 0.1215 when shearwarp drew it from its slices.
    for (Mode m : {Mode::shearwarp, Mode::preintegrated})
        for (bool opaque : {false, true}) {
            Options o = view(Mode::reference, 30, 20, 48, marschner_lobb_tf());
            o.clip = ClipPlane{{1, 0, 0.5}, 2.0, opaque};
            auto ref = r.render(o);
            o.mode = m;
            auto img = r.render(o);
            ASSERT_TRUE(ref.ok() && img.ok());
            auto full = r.render(view(m, 30, 20, 48, marschner_lobb_tf()));
            std::printf("clip mode %d opaque=%d RMSE %.4f (unclipped differs by %.4f)\n", int(m), opaque,
                        rmse(*ref, *img), rmse(*full, *img));
            // measured: shearwarp 0.0466 removed, 0.0354 opaque; preintegrated 0.0286, 0.0117
            const double limit = m == Mode::shearwarp ? (opaque ? 0.041 : 0.054) : (opaque ? 0.0135 : 0.033);
            EXPECT_LT(rmse(*ref, *img), limit) << int(m) << " " << opaque;
            EXPECT_GT(rmse(*full, *img), 0.2);
        }
    Options o = view(Mode::reference, 30, 20, 48, marschner_lobb_tf());
    o.probe = Probe{{-5, -20, -20}, {20, 5, 20}};
    auto ref = r.render(o);
    for (Mode m : {Mode::shearwarp, Mode::preintegrated}) {
        o.mode = m;
        auto img = r.render(o);
        ASSERT_TRUE(img.ok());
        std::printf("probe mode %d RMSE %.4f\n", int(m), rmse(*ref, *img));
        EXPECT_LT(rmse(*ref, *img), 0.04);  // measured 0.0337 and 0.0195 (quality 1.5)
        // The top-left corner of the image is outside the probe (x < -5, y > 5).
        EXPECT_EQ(img->pixel(2, 2)[3], 0.0f);
    }
}

TEST(RenderShearWarp, ProbeFarBeyondTheVolume) {
    const Volume blob = gaussian_blob(16);
    Renderer r(blob);
    for (Mode m : {Mode::shearwarp, Mode::preintegrated, Mode::mip, Mode::reference}) {
        Options o = view(m, 30, 20, 16, blob_tf());
        auto whole = r.render(o);
        o.probe = Probe{{-1e300, -1e300, -1e300}, {1e300, 1e300, 1e300}};
        auto img = r.render(o);
        ASSERT_TRUE(whole.ok() && img.ok());
        EXPECT_EQ(img->rgba, whole->rgba) << "mode " << int(m);
        o.probe = Probe{{1e300, 1e300, 1e300}, {2e300, 2e300, 2e300}};
        img = r.render(o);
        EXPECT_EQ(mean_alpha(*img), 0.0) << "mode " << int(m);
    }
}

TEST(RenderShearWarp, EarlyRayTerminationAndThreads) {
    const Volume ml = marschner_lobb(41);
    Renderer r(ml);
    Options o = view(Mode::shearwarp, 30, 0, 64, marschner_lobb_tf());
    o.ert_threshold = 1;
    auto off = r.render(o);
    o.ert_threshold = 0.95;
    auto on = r.render(o);
    o.threads = 1;
    auto one = r.render(o);
    ASSERT_TRUE(off.ok() && on.ok() && one.ok());
    EXPECT_LT(max_abs_diff(*off, *on), 0.05 + 1e-6);
    EXPECT_EQ(on->rgba, one->rgba) << "threads do not change the image";
}

// Quality 0 is the mode's default: the very same image as quality 1.5 for
// pre-integration, as quality 1 for the standard shear-warp and MIP.
TEST(RenderShearWarp, QualityZeroIsTheModeDefault) {
    const Volume ml = marschner_lobb(24);
    Renderer r(ml);
    for (Mode m : {Mode::shearwarp, Mode::preintegrated, Mode::mip}) {
        Options o = view(m, 30, 20, 48, marschner_lobb_tf());
        o.quality = 0;
        auto dflt = r.render(o);
        o.quality = m == Mode::preintegrated ? 1.5 : 1;
        auto same = r.render(o);
        o.quality = m == Mode::preintegrated ? 1 : 2;
        auto other = r.render(o);
        ASSERT_TRUE(dflt.ok() && same.ok() && other.ok());
        EXPECT_EQ(dflt->rgba, same->rgba) << "mode " << int(m);
        EXPECT_GT(rmse(*dflt, *other), 1e-4) << "mode " << int(m);
    }
}

// Pre-integration skips the slabs whose ends both lie on one side of the TF's
// visible scalars. With sub-slabs the scalar between the slices is not linear
// along an oblique ray, so a slab whose ends are both invisible may still cross
// the visible range between them (a grazing ray of a steep TF): skipping must
// not change the image. The same TF plus an opacity of 1e-30 everywhere makes
// every slab visible (nothing skipped) and the image the same to 1e-6; before
// the sub-slabs' inner samples counted, pixels differed by 0.31 to 0.52.
TEST(RenderShearWarp, PreintegrationSkipsNoVisibleSubSlab) {
    const Volume ml = marschner_lobb(41);
    TransferFunction tf = steep_tf();
    TransferFunction everywhere = tf;
    everywhere.widgets.push_back({"faint", Peak{0.5f, 1.0f, 1.0f, 1e-30f, std::nullopt}});
    Renderer a(ml), b(ml);
    for (double q : {2.0, 4.0})
        for (const ViewCase c : {ViewCase{30, 0}, ViewCase{44, 0}, ViewCase{30, 30}}) {
            Options o = view(Mode::preintegrated, c.az, c.el, 64, tf);
            o.quality = q;
            o.ert_threshold = 1;
            auto skipped = a.render(o);
            o.tf = everywhere;
            auto all = b.render(o);
            ASSERT_TRUE(skipped.ok() && all.ok());
            EXPECT_LT(max_abs_diff(*skipped, *all), 1e-6) << "quality " << q << ", view " << c.az << "," << c.el;
        }
}

// RenderStats: looking down z at quality 1, every slice's samples cover the
// same na x nb pixels, so with no skipping the frame takes one sample per
// voxel, exactly the pairs in the box; skipping, termination and the probe only
// take fewer; an invisible TF takes none; a perspective frame does not count.
TEST(RenderShearWarp, StatsCountWhatTheFrameTouched) {
    const Volume ml = marschner_lobb(24);
    Renderer r(ml);
    const std::uint64_t voxels = 24 * 24 * 24;
    auto stats = [&](Options o) {
        RenderStats st;
        o.stats = &st;
        EXPECT_TRUE(r.render(o).ok());
        return st;
    };
    Options o = view(Mode::shearwarp, 0, 0, 48, marschner_lobb_tf());
    o.empty_space_skipping = false;
    o.ert_threshold = 1;
    const RenderStats all = stats(o);
    EXPECT_EQ(all.samples, voxels);
    EXPECT_EQ(all.samples_in_box, voxels);
    EXPECT_EQ(all.pixels, 25u * 25u);  // the intermediate image: n + 1 pixels a side at quality 1
    EXPECT_EQ(all.pixels_opaque, 0u);
    EXPECT_GT(all.pixels_lit, 0u);
    o.empty_space_skipping = true;
    const RenderStats ess = stats(o);
    EXPECT_LT(ess.samples, all.samples);
    EXPECT_EQ(ess.samples_in_box, voxels);
    EXPECT_EQ(ess.pixels_lit, all.pixels_lit);
    o.tf = steep_tf();
    o.ert_threshold = 0.5;
    const RenderStats ert = stats(o);
    EXPECT_GT(ert.pixels_opaque, 0u);
    EXPECT_LE(ert.pixels_opaque, ert.pixels_lit);
    o.probe = Probe{{-5, -5, -5}, {5, 5, 5}};
    EXPECT_LT(stats(o).samples, ert.samples);
    o.probe.reset();
    TransferFunction invisible;
    invisible.widgets.push_back({"zero", Peak{0.5f, 1.0f, 1.0f, 0.0f, std::nullopt}});
    o.tf = invisible;
    const RenderStats none = stats(o);
    EXPECT_EQ(none.samples, 0u);
    EXPECT_EQ(none.pixels_lit, 0u);
    o.tf = marschner_lobb_tf();
    o.camera.distance = 80;
    RenderStats persp = all;  // left over from another frame: zeroed
    o.stats = &persp;
    EXPECT_TRUE(r.render(o).ok());
    EXPECT_EQ(persp.samples, 0u);
    EXPECT_EQ(persp.samples_in_box, 0u);
}

}  // namespace
