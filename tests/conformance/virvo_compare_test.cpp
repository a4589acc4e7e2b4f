// compare_volumes on conversions Virvo itself made (corpus/virvo/MANIFEST.md):
// the faithful ones pass the exact check, Virvo's 16 -> 8 bit reduction passes
// the values check, and what its notes say went wrong (bytes swapped through
// its Nrrd writer, channels lost, spacing lost through RVF, another volume)
// fails with the right problem.
#include <gtest/gtest.h>

#include <string>

#include "test_support.h"
#include "volio/compare.h"
#include "volio/io.h"

namespace {

using volio::CompareCheck;
using volio::VolumeComparison;

// Virvo writes text XVF 4.0: compare_options_for() tells it from binary XVF.
VolumeComparison compare_corpus(const std::string& original, const std::string& converted) {
    const auto dir = volio::test::corpus_dir() / "virvo";
    auto a = volio::open((dir / original).string());
    auto b = volio::open((dir / converted).string());
    EXPECT_TRUE(a.ok()) << a.error().to_string();
    EXPECT_TRUE(b.ok()) << b.error().to_string();
    if (!a.ok() || !b.ok()) return {};
    auto r = volio::compare_volumes(*a, *b, volio::compare_options_for(*b, a->spec));
    EXPECT_TRUE(r.ok()) << r.error().to_string();
    return r.ok() ? *r : VolumeComparison{};
}

std::string problems(const VolumeComparison& r) {
    std::string out;
    for (const auto& p : r.problems) out += "\n  " + p;
    return out;
}

bool only(const VolumeComparison& r, std::initializer_list<const char*> fields) {
    if (r.problems.empty()) return false;
    for (const auto& p : r.problems) {
        bool known = false;
        for (const char* f : fields) known = known || p.starts_with(std::string(f) + ":");
        if (!known) return false;
    }
    return true;
}

TEST(VirvoCompare, FaithfulVirvoConversionsPassExactly) {
    VOLIO_REQUIRE_CORPUS();
    const std::pair<const char*, const char*> cases[] = {
        {"sphere8.avf", "rt_sphere8_from_avf.xvf"},  // spacing 0.5 1 2, position, time step kept
        {"sphere8.rvf", "rt_sphere8_from_rvf.xvf"},
        {"aniso8_rle.xvf", "rt_aniso8_from_nrd.xvf"},  // through Teem
        {"rgb8_rle.xvf", "rt_rgb8_from_avf.xvf"},      // 3 channels
        {"anim4_rle.xvf", "rt_anim4_from_avf.xvf"},    // 4 time steps
        {"sphere8_rle.xvf", "sphere8_nocomp.xvf"},     // RLE and raw frames
    };
    for (const auto& [a, b] : cases) {
        SCOPED_TRACE(std::string(a) + " -> " + b);
        if (std::string(b).ends_with(".xvf")) {  // text XVF: no orientation, no rescale
            auto opened = volio::open((volio::test::corpus_dir() / "virvo" / b).string());
            ASSERT_TRUE(opened.ok());
            const unsigned held = volio::compare_options_for(*opened, opened->spec).held;
            EXPECT_EQ(held & (volio::keeps_orientation | volio::keeps_rescale), 0u);
            EXPECT_NE(held & volio::keeps_spacing, 0u);
        }
        const VolumeComparison r = compare_corpus(a, b);
        EXPECT_TRUE(r.passed()) << problems(r);
        EXPECT_EQ(r.check, CompareCheck::exact);
        EXPECT_GT(r.samples_compared, 0u);
    }
}

// `vconv -bpc 1` keeps the high byte and the mapping 0..1: within one step.
TEST(VirvoCompare, VirvoEightBitReductionPassesTheValuesCheck) {
    VOLIO_REQUIRE_CORPUS();
    for (const char* b : {"ramp16_to8.xvf", "ramp16.rvf"}) {
        SCOPED_TRACE(b);
        const VolumeComparison r = compare_corpus("ramp16_rle.xvf", b);
        EXPECT_TRUE(r.passed()) << problems(r);
        EXPECT_EQ(r.check, CompareCheck::values);
        EXPECT_DOUBLE_EQ(r.step, 1.0 / 255);
        EXPECT_LE(r.max_abs_error, 255.0 / 65535 * (1 + 1e-12));  // truncation: (255 - k) / 65535
        EXPECT_GT(r.max_abs_error, 0.5 / 255);                     // more than rounding would give
    }
}

TEST(VirvoCompare, WhatVirvoLostFails) {
    VOLIO_REQUIRE_CORPUS();
    // 16-bit bytes swapped through Virvo's Nrrd writer (MANIFEST note 4).
    VolumeComparison r = compare_corpus("ramp16_rle.xvf", "rt_ramp16_from_nrd.xvf");
    EXPECT_TRUE(only(r, {"voxels"})) << problems(r);
    EXPECT_EQ(r.check, CompareCheck::exact);
    EXPECT_GT(r.differing_samples, r.samples_compared / 2);
    // Three channels read back as one.
    r = compare_corpus("rgb8_rle.xvf", "rt_rgb8_from_nrd.xvf");
    EXPECT_TRUE(only(r, {"channels", "voxels"})) << problems(r);
    EXPECT_FALSE(r.voxels_compared);
    // Spacing and position lost through RVF.
    r = compare_corpus("sphere8_rle.xvf", "rt_sphere8_from_rvf.xvf");
    EXPECT_TRUE(only(r, {"spacing", "position"})) << problems(r);
    EXPECT_EQ(r.differing_samples, 0u);
    // Issue 12's two unrelated volumes.
    r = compare_corpus("sphere8_rle.xvf", "aniso8_rle.xvf");
    EXPECT_TRUE(only(r, {"dims", "spacing", "position", "voxels"})) << problems(r);
    // One time step of four, and another than the first.
    r = compare_corpus("anim4_rle.xvf", "anim4_frame2.xvf");
    EXPECT_TRUE(only(r, {"frames", "voxels"})) << problems(r);
    ASSERT_TRUE(r.first_difference);
    EXPECT_EQ(r.first_difference->frame, 0u);
}

}  // namespace
