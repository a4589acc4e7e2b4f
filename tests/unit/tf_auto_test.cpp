// default_transfer_function (the histogram rule) and the presets: exact widget
// parameters on volumes whose histograms are known.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <variant>
#include <vector>

#include "volio/tf_auto.h"

namespace {

using namespace volio;

Volume u8_cube(std::uint64_t n, const std::vector<std::uint8_t>& values) {
    Spec s;
    s.dims = {n, n, n};
    Volume v = Volume::allocate(s);
    std::memcpy(v.frames[0].data(), values.data(), values.size());
    return v;
}

// A copy: callers pass temporaries.
Ramp only_ramp(const TransferFunction& tf) {
    EXPECT_EQ(tf.widgets.size(), 1u);
    return std::get<Ramp>(tf.widgets.at(0).widget);
}

TEST(TfAuto, BackgroundSkippedMedianTo99thPercentile) {
    // 16^3: half zeros (background), a quarter 100, a quarter 200.
    std::vector<std::uint8_t> vals(4096, 0);
    for (std::size_t i = 2048; i < 3072; ++i) vals[i] = 100;
    for (std::size_t i = 3072; i < 4096; ++i) vals[i] = 200;
    const TransferFunction tf = default_transfer_function(u8_cube(16, vals));
    EXPECT_EQ(tf.name, "auto");
    EXPECT_TRUE(tf.colors.empty());  // white
    const Ramp r = only_ramp(tf);
    // The bins span the data, 0 .. 200/255: 100/255 is the lower edge of bin 128,
    // 200/255 the top of bin 255: the ramp spans bins 128 .. 255 inclusive.
    const float lo = static_cast<float>(0.0 + (200.0 / 255) * 128.0 / 256);
    const float hi = static_cast<float>(0.0 + (200.0 / 255) * 256.0 / 256);
    EXPECT_EQ(lo, static_cast<float>(100.0 / 255));
    EXPECT_EQ(r.pos, (lo + hi) / 2);
    EXPECT_EQ(r.width, hi - lo);
    EXPECT_TRUE(r.ascending);
    EXPECT_EQ(r.opacity, 0.25f);  // 4 / 16 voxels
}

TEST(TfAuto, NoBackgroundWhenBinZeroIsRare) {
    // Every value 0..255 sixteen times: bin 0 holds 1/256 < 10 %, so it counts.
    std::vector<std::uint8_t> vals(4096);
    for (std::size_t i = 0; i < vals.size(); ++i) vals[i] = static_cast<std::uint8_t>(i / 16);
    Volume v = u8_cube(16, vals);
    v.spec.spacing = {1, 1, 4};  // shortest side 16 smallest spacings (the longest: 64)
    const Ramp r = only_ramp(default_transfer_function(v));
    // Median: the 2048th sample is value 127 (bin 127); 99 %: the 4056th is 253 (bin 253).
    EXPECT_EQ(r.pos, (127.0f / 256 + 254.0f / 256) / 2);
    EXPECT_EQ(r.width, 127.0f / 256);
    EXPECT_EQ(r.opacity, 0.25f);
}

TEST(TfAuto, FloatDataUsesTheValueRangeAndSkipsNaN) {
    Spec s;
    s.dims = {4, 4, 4};
    s.type = SampleType::f32;
    s.channels[0].range = {0.0, 8.0};
    Volume v = Volume::allocate(s);
    auto f = v.samples<float>(0);
    for (std::size_t i = 0; i < f.size(); ++i) f[i] = i < 32 ? std::numeric_limits<float>::quiet_NaN() : 4.0f;
    const TransferFunction tf = default_transfer_function(v);
    const Ramp r = only_ramp(tf);
    // 4.0 on [0, 8] is bin 128; the 32 finite samples all sit there.
    EXPECT_EQ(r.pos - r.width / 2, 4.0f);
    EXPECT_EQ(r.pos + r.width / 2, 129.0f / 32);
    EXPECT_EQ(r.opacity, 1.0f);  // 4 / 4 voxels
    EXPECT_EQ(tf_domain(v.spec, 0), (Range{0.0, 8.0}));
}

TEST(TfAuto, NoFiniteSampleRampsOverTheDomain) {
    Spec s;
    s.dims = {201, 1, 1};
    s.spacing = {1, 1000, 1000};  // shortest side: 201 smallest spacings
    s.type = SampleType::f64;
    s.channels[0].range = {-1.0, 1.0};
    Volume v = Volume::allocate(s);
    for (double& x : v.samples<double>(0)) x = std::numeric_limits<double>::infinity();
    const Ramp r = only_ramp(default_transfer_function(v));
    EXPECT_EQ(r.pos, 0.0f);
    EXPECT_EQ(r.width, 2.0f);
    EXPECT_EQ(r.opacity, 0.02f);  // 4 / 201 is below the floor
}

// Issue 12 item 9: an RT dose grid (uint32 795,000 .. 1,254,000) fell into one
// of 256 bins over the type's range; the bins now span the data.
TEST(TfAuto, HistogramSpansTheDataNotTheType) {
    Spec s;
    s.dims = {16, 16, 16};
    s.type = SampleType::u32;
    s.reset_ranges();
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint32_t>(0);
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = i < 2048 ? 795000u : i < 3072 ? 1024500u : 1254000u;
    const double lo = 795000.0 / 4294967295.0, hi = 1254000.0 / 4294967295.0;
    ASSERT_TRUE(tf_data_range(v).has_value());
    EXPECT_EQ(*tf_data_range(v), (Range{lo, hi}));
    EXPECT_EQ(tf_range(v), (Range{lo, hi}));
    const Ramp r = only_ramp(default_transfer_function(v));
    // Background: the 2048 samples at the minimum; the ramp runs from the bin
    // of 1,024,500 (the middle of the range: bin 127 or 128) to the top.
    const double bin = (hi - lo) / 256;
    EXPECT_NEAR(r.pos - r.width / 2, lo + 128 * bin, 1.01 * bin);
    EXPECT_NEAR(r.pos + r.width / 2, hi, 1e-6 * (hi - lo));
    EXPECT_GT(r.width, 100 * bin);
    // The presets lie over the same range.
    const Ramp grey = only_ramp(*tf_preset("grey", tf_range(v)));
    EXPECT_EQ(grey.pos - grey.width / 2, static_cast<float>(lo));
    EXPECT_EQ(grey.pos + grey.width / 2, static_cast<float>(hi));
}

TEST(TfAuto, RangeFallsBackToTheDomainForOneValue) {
    Volume v = u8_cube(2, std::vector<std::uint8_t>(8, 7));
    EXPECT_EQ(*tf_data_range(v), (Range{7.0 / 255, 7.0 / 255}));
    EXPECT_EQ(tf_range(v), (Range{0, 1}));
}

// A few outliers do not squeeze the presets: their top is the 99.5th percentile.
TEST(TfAuto, PresetRangeLeavesOutliersAbove) {
    Spec s;
    s.dims = {10, 10, 10};
    s.type = SampleType::u16;
    s.reset_ranges();
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint16_t>(0);
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint16_t>(i < 995 ? i % 100 : 4095);
    EXPECT_EQ(tf_range(v), (Range{0, 4095.0 / 65535}));
    // The 995th sample, 99, is in bin 99 of 4096 over 0 .. 4095/65535.
    EXPECT_EQ(preset_range(v), (Range{0, (4095.0 / 65535) * 100.0 / 4096}));
    // No outliers: the top bin's edge is the maximum itself.
    for (std::size_t i = 995; i < p.size(); ++i) p[i] = 99;
    EXPECT_EQ(preset_range(v), tf_range(v));
}

TEST(TfAuto, ClassifiesNothing) {
    const Range dom{0, 1};
    TransferFunction none;  // Virvo's usual: no widgets at all
    EXPECT_TRUE(classifies_nothing(none, dom));
    none.colors = {{0.5f, {1, 0, 0}}};  // colour without opacity
    EXPECT_TRUE(classifies_nothing(none, dom));

    TransferFunction blank;
    blank.widgets.push_back({"b", Blank{.pos = 0.5f, .width = 1.0f}});
    EXPECT_TRUE(classifies_nothing(blank, dom));

    TransferFunction ramp;
    ramp.widgets.push_back({"r", Ramp{.pos = 0.9f, .width = 0.1f, .ascending = true, .opacity = 0.01f}});
    EXPECT_FALSE(classifies_nothing(ramp, dom));
    EXPECT_TRUE(classifies_nothing(ramp, Range{0, 0.5}));  // all of it above this domain

    // Narrower than the 4096 probes' spacing: seen at its centre.
    TransferFunction needle;
    needle.widgets.push_back({"p", Peak{.pos = 0.30001f, .top = 0.0f, .bottom = 1e-6f, .opacity = 1.0f, .color = std::nullopt}});
    EXPECT_FALSE(classifies_nothing(needle, dom));
    TransferFunction outside;
    outside.widgets.push_back({"p", Peak{.pos = 2.0f, .top = 0.0f, .bottom = 0.5f, .opacity = 1.0f, .color = std::nullopt}});
    EXPECT_TRUE(classifies_nothing(outside, dom));

    TransferFunction table;
    table.table.assign(4 * 256, 255);
    for (std::size_t i = 0; i < 256; ++i) table.table[4 * i + 3] = 0;
    EXPECT_TRUE(classifies_nothing(table, dom));
    table.table[4 * 200 + 3] = 1;
    EXPECT_FALSE(classifies_nothing(table, dom));
}

// The opacity follows the thinnest side: a slab of two slices is drawn as
// opaque as a cube of two voxels (issue 12 item 9: thin DICOM stacks were faint).
TEST(TfAuto, OpacityFollowsTheShortestSide) {
    Spec s;
    s.dims = {100, 100, 2};
    EXPECT_EQ(auto_opacity(s), 1.0f);
    s.dims = {100, 100, 40};
    EXPECT_EQ(auto_opacity(s), 0.1f);
    s.spacing = {0.5, 0.5, 2};  // sides 50, 50, 80 mm: 100 d0 of 0.5 mm
    EXPECT_EQ(auto_opacity(s), 0.04f);
    s.dims = {1000, 1000, 1000};
    s.spacing = {1, 1, 1};
    EXPECT_EQ(auto_opacity(s), 0.02f);
    // The presets scale with it: grey's top is one unit, bone's eight (at most 1).
    EXPECT_EQ(only_ramp(*tf_preset("grey", {0, 1}, 0.04f)).opacity, 0.04f);
    EXPECT_EQ(only_ramp(*tf_preset("hot", {0, 1}, 0.04f)).opacity, 0.08f);
    EXPECT_EQ(only_ramp(*tf_preset("bone", {0, 1}, 0.04f)).opacity, 0.32f);
    EXPECT_EQ(only_ramp(*tf_preset("bone", {0, 1}, 0.5f)).opacity, 1.0f);
}

TEST(TfAuto, Presets) {
    ASSERT_EQ(tf_preset_names().size(), 4u);
    for (std::string_view name : tf_preset_names()) {
        auto tf = tf_preset(name, {10.0, 20.0});
        ASSERT_TRUE(tf) << name;
        EXPECT_EQ(tf->name, name);
        EXPECT_EQ(evaluate(*tf, 10.0, 10.0, 20.0).a, 0.0f) << name << ": transparent at the bottom";
        EXPECT_GT(evaluate(*tf, 20.0, 10.0, 20.0).a, 0.0f) << name;
    }
    const Ramp grey = only_ramp(*tf_preset("grey", {10.0, 20.0}));
    EXPECT_EQ(grey.pos, 15.0f);
    EXPECT_EQ(grey.width, 10.0f);
    EXPECT_EQ(grey.opacity, 0.1f);
    const Rgba top = evaluate(*tf_preset("hot", {0.0, 1.0}), 1.0);
    EXPECT_EQ(top.r, 1.0f);
    EXPECT_EQ(top.g, 1.0f);
    EXPECT_EQ(top.b, 1.0f);
    EXPECT_EQ(top.a, 0.2f);
    EXPECT_FALSE(tf_preset("nonesuch", {0.0, 1.0}));
}

}  // namespace
