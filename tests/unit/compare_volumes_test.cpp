// compare_volumes (libvolio/src/ops/compare_volumes.cpp, spec/compare.md):
// the choice of check, the header tolerances, fields a format does not hold,
// the first difference and the counts, NaN, streaming, the values check.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/compare.h"

namespace {

using volio::CompareCheck;
using volio::CompareOptions;
using volio::FieldCheck;
using volio::Range;
using volio::SampleType;
using volio::Spec;
using volio::Volume;
using volio::VolumeComparison;
using volio::test::pattern_volume;

Volume copy(const Volume& v) {
    Volume out = Volume::allocate(v.spec);
    for (std::size_t f = 0; f < v.frames.size(); ++f)
        std::memcpy(out.frames[f].data(), v.frames[f].data(), v.frames[f].size());
    return out;
}

VolumeComparison compare(const Volume& a, const Volume& b, const CompareOptions& o = {}) {
    auto r = volio::compare_volumes(a, b, o);
    EXPECT_TRUE(r.ok()) << r.error().to_string();
    return r.ok() ? *r : VolumeComparison{};
}

const FieldCheck* field(const VolumeComparison& r, const std::string& name) {
    for (const auto& f : r.fields)
        if (f.field == name) return &f;
    return nullptr;
}

// The problems that start with "FIELD:".
std::vector<std::string> problems_of(const VolumeComparison& r, const std::string& name) {
    std::vector<std::string> out;
    for (const auto& p : r.problems)
        if (p.starts_with(name + ":")) out.push_back(p);
    return out;
}

Volume geometric(Volume v) {
    v.spec.spacing = {0.5, 0.75, 2.0};
    v.spec.position = {10.25, -3.5, 7.0};
    v.spec.orientation = {0, 1, 0, -1, 0, 0, 0, 0, 1};
    return v;
}

TEST(CompareVolumes, IdenticalVolumesPassTheExactCheck) {
    const Volume a = geometric(pattern_volume(7, 5, 4, 3, 2, SampleType::u16, 4));
    const VolumeComparison r = compare(a, copy(a));
    EXPECT_TRUE(r.passed()) << r.problems.front();
    EXPECT_EQ(r.check, CompareCheck::exact);
    EXPECT_TRUE(r.voxels_compared);
    EXPECT_EQ(r.frames_compared, 3u);
    EXPECT_EQ(r.samples_compared, 7u * 5 * 4 * 3 * 2);
    EXPECT_EQ(r.differing_samples, 0u);
    EXPECT_FALSE(r.first_difference);
    EXPECT_EQ(r.max_abs_error, 0.0);
    EXPECT_EQ(r.rmse, 0.0);
    std::vector<std::string> names;
    for (const auto& f : r.fields) {
        names.push_back(f.field);
        EXPECT_EQ(f.outcome, FieldCheck::Outcome::agree) << f.field;
    }
    EXPECT_EQ(names, (std::vector<std::string>{"dims", "frames", "channels", "spacing", "position", "orientation",
                                               "frame_duration", "type", "mapping", "rescale"}));
}

// Three samples changed in two voxels of frames 1 and 2: every one counted,
// the first in frame order reported with both values, the errors exact.
TEST(CompareVolumes, FirstDifferenceAndCountsOverEveryFrame) {
    Volume a = pattern_volume(4, 3, 2, 3, 2, SampleType::u16, 5);
    for (auto& c : a.spec.channels) c.mapped = Range{0, 65535};  // physical = stored
    Volume b = copy(a);
    auto set = [&](std::size_t f, std::size_t x, std::size_t y, std::size_t z, std::size_t c, std::uint16_t v) {
        b.samples<std::uint16_t>(f)[((z * 3 + y) * 4 + x) * 2 + c] = v;
    };
    const auto at = [&](std::size_t f, std::size_t x, std::size_t y, std::size_t z, std::size_t c) {
        return a.samples<std::uint16_t>(f)[((z * 3 + y) * 4 + x) * 2 + c];
    };
    const std::uint16_t o1 = at(2, 0, 0, 0, 0), o2 = at(1, 3, 1, 1, 1), o3 = at(1, 3, 1, 1, 0);
    set(2, 0, 0, 0, 0, static_cast<std::uint16_t>(o1 ^ 0x100));
    set(1, 3, 1, 1, 1, static_cast<std::uint16_t>(o2 ^ 0x8000));
    set(1, 3, 1, 1, 0, static_cast<std::uint16_t>(o3 ^ 0x1));
    const VolumeComparison r = compare(a, b);
    EXPECT_FALSE(r.passed());
    EXPECT_EQ(r.check, CompareCheck::exact);
    EXPECT_EQ(r.differing_samples, 3u);
    EXPECT_EQ(r.differing_voxels, 2u);
    ASSERT_TRUE(r.first_difference);
    const auto& d = *r.first_difference;
    EXPECT_EQ(d.frame, 1u);
    EXPECT_EQ(d.voxel, (std::array<std::uint64_t, 3>{3, 1, 1}));
    EXPECT_EQ(d.channel, 0u);
    EXPECT_EQ(d.original.stored, o3);
    EXPECT_EQ(d.converted.stored, o3 ^ 0x1);
    EXPECT_EQ(d.original.physical, o3);
    EXPECT_EQ(r.max_abs_error, 32768.0);
    EXPECT_DOUBLE_EQ(r.rmse, std::sqrt((256.0 * 256 + 32768.0 * 32768 + 1.0) / (4 * 3 * 2 * 3 * 2)));
    ASSERT_EQ(problems_of(r, "voxels").size(), 1u);
    const std::string p = problems_of(r, "voxels")[0];
    EXPECT_NE(p.find("3 of 144 samples differ, in 2 voxels; first at frame 1, voxel (3, 1, 1), channel 0: " +
                     std::to_string(o3) + " (physical " + std::to_string(o3) + ") and " +
                     std::to_string(o3 ^ 0x1)),
              std::string::npos)
        << p;
}

// Bit-equal, except that a NaN equals a NaN of any payload; -0 is not +0.
TEST(CompareVolumes, ExactFloatsNaNPayloadsAreEqualSignedZerosAreNot) {
    Volume a = pattern_volume(3, 1, 1, 1, 1, SampleType::f32, 2);
    auto s = a.samples<float>(0);
    const std::uint32_t quiet = 0x7fc00000u, payload = 0x7fc00123u;
    std::memcpy(&s[0], &quiet, 4);
    s[1] = 0.0f;
    Volume b = copy(a);
    auto t = b.samples<float>(0);
    std::memcpy(&t[0], &payload, 4);
    VolumeComparison r = compare(a, b);
    EXPECT_TRUE(r.passed()) << r.problems.front();
    EXPECT_EQ(r.max_abs_error, 0.0);
    t[1] = -0.0f;
    r = compare(a, b);
    EXPECT_FALSE(r.passed());
    EXPECT_EQ(r.differing_samples, 1u);
    ASSERT_TRUE(r.first_difference);
    EXPECT_EQ(r.first_difference->voxel[0], 1u);
    t[1] = 0.0f;
    t[0] = 1.0f;  // a number against a NaN: an infinite error
    r = compare(a, b);
    EXPECT_EQ(r.differing_samples, 1u);
    EXPECT_TRUE(std::isinf(r.max_abs_error));
}

// Frames may come one at a time and in any order; a frame not fed fails.
TEST(CompareVolumes, StreamsFrameByFrame) {
    const Volume a = pattern_volume(5, 4, 3, 3, 1, SampleType::u8, 7);
    Volume b = copy(a);
    b.samples<std::uint8_t>(0)[7] ^= 1;
    volio::VolumeComparer cmp(a.spec, b.spec);
    ASSERT_TRUE(cmp.comparable());
    ASSERT_EQ(cmp.frames(), 3u);
    ASSERT_TRUE(cmp.add_frame(2, a.frames[2].bytes(), b.frames[2].bytes()).ok());
    ASSERT_TRUE(cmp.add_frame(0, a.frames[0].bytes(), b.frames[0].bytes()).ok());
    EXPECT_EQ(cmp.add_frame(0, a.frames[0].bytes(), b.frames[0].bytes()).error().code, volio::Errc::usage);
    EXPECT_EQ(cmp.add_frame(3, a.frames[0].bytes(), b.frames[0].bytes()).error().code, volio::Errc::usage);
    EXPECT_EQ(cmp.add_frame(1, a.frames[1].bytes().first(10), b.frames[1].bytes()).error().code,
              volio::Errc::usage);
    VolumeComparison r = cmp.finish();
    EXPECT_EQ(r.frames_compared, 2u);
    ASSERT_EQ(problems_of(r, "voxels").size(), 2u);
    EXPECT_EQ(problems_of(r, "voxels")[0], "voxels: 1 of 3 frames not compared (first: frame 1)");
    EXPECT_EQ(r.first_difference->frame, 0u);
    EXPECT_EQ(r.first_difference->voxel, (std::array<std::uint64_t, 3>{2, 1, 0}));
    ASSERT_TRUE(cmp.add_frame(1, a.frames[1].bytes(), b.frames[1].bytes()).ok());
    r = cmp.finish();
    EXPECT_EQ(r.problems.size(), 1u);
    EXPECT_EQ(r.differing_samples, 1u);
}

// The tolerances of spec/compare.md, just inside and just outside.
TEST(CompareVolumes, HeaderTolerances) {
    const Volume a = geometric(pattern_volume(10, 10, 10, 2, 1, SampleType::u8, 3));
    struct Case {
        const char* field;
        void (*change)(Spec&);
        bool passes;
    };
    const Case cases[] = {
        {"spacing", [](Spec& s) { s.spacing[2] *= 1 + 5e-7; }, true},
        {"spacing", [](Spec& s) { s.spacing[2] *= 1 + 2e-6; }, false},
        {"spacing", [](Spec& s) { s.spacing[2] *= 1.25; }, false},
        // extent 20 mm: the tolerance is 1e-3 mm
        {"position", [](Spec& s) { s.position[1] += 9e-4; }, true},
        {"position", [](Spec& s) { s.position[1] += 1.1e-3; }, false},
        {"orientation", [](Spec& s) { s.orientation[4] += 9e-7; }, true},
        {"orientation", [](Spec& s) { s.orientation[4] += 1.1e-6; }, false},
        {"dims", [](Spec& s) { s.dims[2] -= 1; }, false},
        {"frames", [](Spec& s) { s.frames = 3; }, false},
        {"frame_duration", [](Spec& s) { s.frame_duration *= 1 + 5e-7; }, true},
        {"frame_duration", [](Spec& s) { s.frame_duration *= 1.5; }, false},
        {"channels", [](Spec& s) { s.set_channels(2); }, false},
    };
    for (const Case& c : cases) {
        Spec b = a.spec;
        c.change(b);
        volio::VolumeComparer cmp(a.spec, b);
        const VolumeComparison r = cmp.finish();
        const FieldCheck* f = field(r, c.field);
        ASSERT_TRUE(f) << c.field;
        EXPECT_EQ(f->outcome, c.passes ? FieldCheck::Outcome::agree : FieldCheck::Outcome::differs)
            << c.field << ": " << f->detail;
        EXPECT_EQ(problems_of(r, c.field).size(), c.passes ? 0u : 1u) << c.field;
    }
    Spec b = a.spec;
    b.spacing[2] = 2.5;
    const VolumeComparison r = volio::VolumeComparer(a.spec, b).finish();
    EXPECT_EQ(problems_of(r, "spacing"),
              (std::vector<std::string>{"spacing: 0.5 0.75 2 (original) and 0.5 0.75 2.5 (converted)"}));
    b = a.spec;
    b.dims = {10, 10, 9};
    const VolumeComparison d = volio::VolumeComparer(a.spec, b).finish();
    EXPECT_FALSE(d.voxels_compared);
    EXPECT_EQ(d.problems, (std::vector<std::string>{"dims: 10x10x10 (original) and 10x10x9 (converted)",
                                                    "voxels: not compared (the dims or channel counts differ)"}));
}

// A field the target does not hold is reported as such and never fails.
TEST(CompareVolumes, FieldsNotHeldAreNotCompared) {
    const Volume a = geometric(pattern_volume(6, 5, 4, 1, 1, SampleType::u8, 3));
    Volume b = copy(a);
    b.spec.spacing = {1, 1, 1};
    b.spec.position = {0, 0, 0};
    b.spec.orientation = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const CompareOptions rvf = volio::compare_options_for(*volio::find_format("rvf"), a.spec);
    const VolumeComparison r = compare(a, b, rvf);
    EXPECT_TRUE(r.passed()) << r.problems.front();
    for (const char* name : {"spacing", "position", "orientation", "mapping", "rescale"}) {
        const FieldCheck* f = field(r, name);
        ASSERT_TRUE(f) << name;
        EXPECT_EQ(f->outcome, FieldCheck::Outcome::not_held) << name;
        EXPECT_EQ(f->detail, "not held by rvf");
    }
    EXPECT_EQ(compare(a, b).problems.size(), 3u);  // all held: spacing, position, orientation differ
}

// What each writer keeps, from its own drops(): the Keeps bits compared.
TEST(CompareVolumes, HeldFieldsOfEveryWritableFormat) {
    using namespace volio;
    const Spec s = pattern_volume(4, 4, 4, 2, 2, SampleType::u16, 1).spec;
    const unsigned probed =
        keeps_spacing | keeps_position | keeps_orientation | keeps_frame_duration | keeps_ranges | keeps_rescale |
        keeps_frame;
    auto held = [&](const char* name, const FormatOptions& o = {}) {
        return held_fields(*find_format(name), s, o) & probed;
    };
    EXPECT_EQ(held("rvf"), 0u);
    EXPECT_EQ(held("raw"), 0u);
    EXPECT_EQ(held("pnm"), 0u);
    EXPECT_EQ(held("imagestack"), 0u);
    EXPECT_EQ(held("tiff"), unsigned{keeps_spacing | keeps_frame_duration});
    // Nrrd keeps a duration for one time step only (spec/Nrrd.md); s has two.
    EXPECT_EQ(held("nrrd"), unsigned{keeps_spacing | keeps_position | keeps_orientation | keeps_frame});
    EXPECT_EQ(held("avf"), unsigned{keeps_spacing | keeps_position | keeps_frame_duration | keeps_ranges});
    EXPECT_EQ(held("xvf"), probed);
    EXPECT_EQ(held("xvf", {{"flavor", "virvo"}}),
              unsigned{keeps_spacing | keeps_position | keeps_frame_duration | keeps_ranges});
    EXPECT_EQ(held("dicom"), probed);  // read only: what it reads, it holds
    // Text XVF keeps one mapping for all channels: different ones are not held.
    Spec two = s;
    two.channels[1].mapped = Range{-1, 1};
    EXPECT_EQ(held_fields(*find_format("xvf"), two, {{"flavor", "virvo"}}) & keeps_ranges, 0u);
}

// A 12-bit-range uint16 volume quantised to uint8 over its data range, the
// mapping following the data: the values check passes within half a step.
TEST(CompareVolumes, QuantisationWithTheMappingFollowingTheDataPasses) {
    Volume a = pattern_volume(9, 7, 5, 2, 1, SampleType::u16, 11);
    for (std::size_t f = 0; f < 2; ++f)
        for (auto& x : a.samples<std::uint16_t>(f)) x = static_cast<std::uint16_t>(100 + x % 3900);  // 100..3999
    const double lo = 100, hi = 3999;
    Spec s = a.spec;
    s.type = SampleType::u8;
    s.reset_ranges();
    s.channels[0].mapped = Range{lo / 65535, hi / 65535};  // a's mapping is 0..65535 -> 0..1
    Volume b = Volume::allocate(s);
    for (std::size_t f = 0; f < 2; ++f) {
        auto in = a.samples<std::uint16_t>(f);
        auto out = b.samples<std::uint8_t>(f);
        for (std::size_t i = 0; i < in.size(); ++i)
            out[i] = static_cast<std::uint8_t>(std::nearbyint((in[i] - lo) / (hi - lo) * 255));
    }
    VolumeComparison r = compare(a, b);
    EXPECT_TRUE(r.passed()) << r.problems.front();
    EXPECT_EQ(r.check, CompareCheck::values);
    const double step = (hi - lo) / 65535 / 255;
    EXPECT_DOUBLE_EQ(r.step, step);
    EXPECT_LE(r.max_abs_error, 0.5 * step * (1 + 1e-9));
    EXPECT_GT(r.max_abs_error, 0.4 * step);  // 3900 levels onto 256: some land half a step off
    EXPECT_EQ(field(r, "type")->outcome, FieldCheck::Outcome::differs);
    EXPECT_TRUE(problems_of(r, "type").empty());

    // One slice zeroed: far more than a step off.
    Volume z = copy(b);
    auto zs = z.samples<std::uint8_t>(1);
    std::fill(zs.begin() + 9 * 7 * 3, zs.begin() + 9 * 7 * 4, std::uint8_t{0});
    r = compare(a, z);
    EXPECT_FALSE(r.passed());
    ASSERT_TRUE(r.first_difference);
    EXPECT_EQ(r.first_difference->frame, 1u);
    EXPECT_EQ(r.first_difference->voxel[2], 3u);

    // The mapping left at 0..1 (the physical meaning lost) fails.
    Volume m = copy(b);
    m.spec.channels[0].mapped = Range{0, 1};
    r = compare(a, m);
    EXPECT_FALSE(r.passed());
    EXPECT_EQ(r.check, CompareCheck::values);
}

// Same type, another held mapping: values; the mapping not held: exact.
TEST(CompareVolumes, TheCheckFollowsTheTypeAndTheHeldMapping) {
    const Volume a = pattern_volume(4, 3, 2, 1, 1, SampleType::u8, 2);
    Volume b = copy(a);
    b.spec.channels[0].mapped = Range{0, 2};
    VolumeComparison r = compare(a, b);
    EXPECT_EQ(r.check, CompareCheck::values);
    EXPECT_FALSE(r.passed());  // every value doubled
    EXPECT_EQ(field(r, "mapping")->outcome, FieldCheck::Outcome::differs);
    CompareOptions no_ranges;
    no_ranges.held = volio::keeps_everything & ~unsigned{volio::keeps_ranges};
    no_ranges.target_format = "nrrd";
    r = compare(a, b, no_ranges);
    EXPECT_EQ(r.check, CompareCheck::exact);
    EXPECT_TRUE(r.passed()) << r.problems.front();
    EXPECT_EQ(field(r, "mapping")->detail, "not held by nrrd");
    // Float data has no mapping: float32 -> float64 is a values check within rounding.
    const Volume f = pattern_volume(4, 3, 2, 1, 1, SampleType::f32, 2);
    Spec ds = f.spec;
    ds.type = SampleType::f64;
    Volume g = Volume::allocate(ds);
    for (std::size_t i = 0; i < f.samples<float>(0).size(); ++i) g.samples<double>(0)[i] = f.samples<float>(0)[i];
    r = compare(f, g);
    EXPECT_EQ(r.check, CompareCheck::values);
    EXPECT_EQ(r.step, 0.0);
    EXPECT_TRUE(r.passed()) << r.problems.front();
    EXPECT_EQ(r.max_abs_error, 0.0);
}

TEST(CompareVolumes, RescaleIsAHeaderField) {
    Volume a = pattern_volume(4, 3, 2, 1, 1, SampleType::i16, 2);
    a.spec.rescale = volio::Rescale{1, -1024};
    Volume b = copy(a);
    b.spec.rescale.reset();
    VolumeComparison r = compare(a, b);
    EXPECT_EQ(problems_of(r, "rescale"),
              (std::vector<std::string>{"rescale: slope 1, intercept -1024 (original) and none (converted)"}));
    EXPECT_EQ(r.differing_samples, 0u);
    r = compare(a, b, volio::compare_options_for(*volio::find_format("nrrd"), a.spec));
    EXPECT_TRUE(r.passed()) << r.problems.front();
    EXPECT_EQ(field(r, "rescale")->outcome, FieldCheck::Outcome::not_held);
}

}  // namespace
