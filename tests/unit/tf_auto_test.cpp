// default_transfer_function (the histogram rule) and the presets: exact widget
// parameters on volumes whose histograms are known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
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
    // 16^3: half zeros (background), a quarter 100, a quarter 200 but for
    // 65 voxels of 136 .. 200 (more distinct values than a label volume has).
    std::vector<std::uint8_t> vals(4096, 0);
    for (std::size_t i = 2048; i < 3072; ++i) vals[i] = 100;
    for (std::size_t i = 3072; i < 4096; ++i) vals[i] = 200;
    for (std::size_t i = 0; i < 65; ++i) vals[3072 + i] = static_cast<std::uint8_t>(136 + i);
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
    for (std::size_t i = 0; i < p.size(); ++i)
        p[i] = i < 2048 ? 795000u : i < 3072 ? 1024500u + static_cast<std::uint32_t>(i % 100) : 1254000u;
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

// --- Label and mask volumes (spec/TF.md §5.1) ---

template <class T>
Volume cube_of(std::uint64_t n, SampleType type, const std::vector<T>& values) {
    Spec s;
    s.dims = {n, n, n};
    s.type = type;
    s.reset_ranges();
    Volume v = Volume::allocate(s);
    std::memcpy(v.frames[0].data(), values.data(), values.size() * sizeof(T));
    return v;
}

// A 6^3 volume of `fill` with the centre voxels (1..4 on each axis) set to `inner`.
template <class T>
std::vector<T> box_in_box(T fill, T inner) {
    std::vector<T> v(216, fill);
    for (std::size_t z = 1; z < 5; ++z)
        for (std::size_t y = 1; y < 5; ++y)
            for (std::size_t x = 1; x < 5; ++x) v[(z * 6 + y) * 6 + x] = inner;
    return v;
}

TEST(TfLabels, MasksAndLabelMapsAreRecognised) {
    // A 0/255 mask in uint8; the inner box (64 of 216 voxels) is the object.
    auto m = label_set(cube_of<std::uint8_t>(6, SampleType::u8, box_in_box<std::uint8_t>(0, 255)));
    ASSERT_TRUE(m);
    EXPECT_EQ(m->values, (std::vector<double>{0, 255}));
    EXPECT_EQ(m->background, 0.0);
    // A 0/1 mask in int16 whose object is most of the box (8^3 of 10^3): the
    // faces say 0 is background.
    std::vector<std::int16_t> big(1000, 0);
    for (std::size_t z = 1; z < 9; ++z)
        for (std::size_t y = 1; y < 9; ++y)
            for (std::size_t x = 1; x < 9; ++x) big[(z * 10 + y) * 10 + x] = 1;
    auto b = label_set(cube_of<std::int16_t>(10, SampleType::i16, big));
    ASSERT_TRUE(b);
    EXPECT_EQ(b->values, (std::vector<double>{0, 1}));
    EXPECT_EQ(b->background, 0.0);
    // Labels that are not 0..N, without a 0: the faces' value (-1) is background.
    std::vector<std::int32_t> l = box_in_box<std::int32_t>(-1, 2);
    l[(2 * 6 + 2) * 6 + 2] = 41;
    l[(3 * 6 + 3) * 6 + 3] = 1000;
    auto ls = label_set(cube_of<std::int32_t>(6, SampleType::i32, l));
    ASSERT_TRUE(ls);
    EXPECT_EQ(ls->values, (std::vector<double>{-1, 2, 41, 1000}));
    EXPECT_EQ(ls->background, -1.0);
    // Float 0/1 with NaN: NaN is not a value.
    std::vector<float> f = box_in_box<float>(0.0f, 1.0f);
    f[0] = f[5] = std::numeric_limits<float>::quiet_NaN();
    auto fl = label_set(cube_of<float>(6, SampleType::f32, f));
    ASSERT_TRUE(fl);
    EXPECT_EQ(fl->values, (std::vector<double>{0, 1}));
    // No value on the faces (all NaN): the frame's most common value, 7 of 64.
    std::vector<float> inner = box_in_box<float>(std::numeric_limits<float>::quiet_NaN(), 7.0f);
    inner[(2 * 6 + 2) * 6 + 2] = inner[(2 * 6 + 2) * 6 + 3] = 3.0f;
    auto nf = label_set(cube_of<float>(6, SampleType::f32, inner));
    ASSERT_TRUE(nf);
    EXPECT_EQ(nf->values, (std::vector<double>{3, 7}));
    EXPECT_EQ(nf->background, 7.0);
}

TEST(TfLabels, ContinuousDataIsNotALabelVolume) {
    // 64 distinct integers are still labels, 65 are not.
    std::vector<std::uint16_t> d(216, 0);
    for (std::size_t i = 0; i < 216; ++i) d[i] = static_cast<std::uint16_t>(3 * (i % 64));
    EXPECT_TRUE(label_set(cube_of<std::uint16_t>(6, SampleType::u16, d)));
    d[215] = 1;
    EXPECT_FALSE(label_set(cube_of<std::uint16_t>(6, SampleType::u16, d)));
    // Two float values, one not an integer: not labels.
    EXPECT_FALSE(label_set(cube_of<float>(6, SampleType::f32, box_in_box<float>(0.0f, 0.5f))));
    // One value: nothing to tell apart.
    EXPECT_FALSE(label_set(cube_of<std::uint8_t>(6, SampleType::u8, std::vector<std::uint8_t>(216, 9))));
}

TEST(TfLabels, EachLabelAnOpaquePeakOfItsColour) {
    std::vector<std::int16_t> l = box_in_box<std::int16_t>(0, 2);
    l[(2 * 6 + 2) * 6 + 2] = 41;
    l[(3 * 6 + 3) * 6 + 3] = 1000;
    const Volume v = cube_of<std::int16_t>(6, SampleType::i16, l);
    const TransferFunction tf = default_transfer_function(v);
    EXPECT_EQ(tf.name, "auto-labels");
    ASSERT_EQ(tf.widgets.size(), 3u);  // 2, 41, 1000; not the background 0
    // int16 maps -32768 .. 32767 onto 0 .. 1; the renderer's table spans the
    // data (0 .. 1000), and each plateau two of its 4095 steps to either side.
    const auto mapped = [](double raw) { return (raw + 32768) / 65535; };
    const double reach = 2 * (mapped(1000) - mapped(0)) / 4095;
    const double labels[3] = {2, 41, 1000};
    for (int i = 0; i < 3; ++i) {
        const NamedWidget& w = tf.widgets[static_cast<std::size_t>(i)];
        EXPECT_EQ(w.name, "label " + std::to_string(static_cast<int>(labels[i])));
        const Peak p = std::get<Peak>(w.widget);
        EXPECT_EQ(p.pos, static_cast<float>(mapped(labels[i])));
        EXPECT_EQ(p.top, static_cast<float>(2 * reach));
        EXPECT_EQ(p.bottom, p.top);
        EXPECT_EQ(p.opacity, 1.0f);
        EXPECT_EQ(p.color, label_color(labels[i]));
        const Rgba at = evaluate(tf, mapped(labels[i]));
        EXPECT_EQ(at.a, 1.0f);
        EXPECT_EQ((Rgb{at.r, at.g, at.b}), label_color(labels[i]));
    }
    EXPECT_EQ(evaluate(tf, mapped(0)).a, 0.0f);  // the background
    EXPECT_EQ(evaluate(tf, mapped(40)).a, 0.0f);  // no label: clear
    // uint8 labels 0, 1, 2 (a separate blob each): the table spans the type,
    // 16 steps a byte, so the plateaus are two steps wide each side.
    std::vector<std::uint8_t> b = box_in_box<std::uint8_t>(0, 1);
    b[(4 * 6 + 4) * 6 + 4] = 2;
    b[(1 * 6 + 1) * 6 + 1] = 2;  // 2 meets 0 at a face: a label map, not a ramp
    const TransferFunction small = default_transfer_function(cube_of<std::uint8_t>(6, SampleType::u8, b));
    ASSERT_EQ(small.widgets.size(), 2u);
    EXPECT_EQ(std::get<Peak>(small.widgets[0].widget).top, static_cast<float>(4.0 / 4095));
    EXPECT_EQ(std::get<Peak>(small.widgets[1].widget).pos, static_cast<float>(2.0 / 255));
}

// Values that change only by steps to the next value present are a quantised
// field (a 32-level ramp), drawn by the histogram TF; a mask is always labels.
TEST(TfLabels, AQuantisedRampIsNotALabelMap) {
    std::vector<std::uint8_t> ramp(216);
    for (std::size_t i = 0; i < ramp.size(); ++i) ramp[i] = static_cast<std::uint8_t>(i % 6 * 8);
    EXPECT_FALSE(label_set(cube_of<std::uint8_t>(6, SampleType::u8, ramp)));
    ramp[7] = 40;  // 40 next to 0 and 16: regions of any values meet
    EXPECT_TRUE(label_set(cube_of<std::uint8_t>(6, SampleType::u8, ramp)));
    // Nested shells 0 / 1 / 2 only step too.
    std::vector<std::uint8_t> shells = box_in_box<std::uint8_t>(0, 1);
    shells[(2 * 6 + 2) * 6 + 2] = 2;
    EXPECT_FALSE(label_set(cube_of<std::uint8_t>(6, SampleType::u8, shells)));
}

TEST(TfLabels, ColoursDependOnTheValueAndDifferFromNeighbours) {
    // Value 1: hue 0.618 turn (sector 3), tone 1 (saturation 0.65).
    const Rgb one = label_color(1);
    EXPECT_NEAR(one.r, 0.35, 1e-6);
    EXPECT_NEAR(one.g, 1 - 0.65 * (6 * 0.6180339887498949 - 3), 1e-6);
    EXPECT_NEAR(one.b, 1.0, 1e-6);
    // The same value gives the same colour whatever else the volume holds.
    const Volume a = cube_of<std::uint8_t>(6, SampleType::u8, box_in_box<std::uint8_t>(0, 7));
    std::vector<std::uint8_t> other = box_in_box<std::uint8_t>(0, 7);
    other[0] = 200;
    other[1] = 3;
    const Volume b = cube_of<std::uint8_t>(6, SampleType::u8, other);
    const auto colour_of_7 = [](const TransferFunction& tf) {
        for (const NamedWidget& w : tf.widgets)
            if (w.name == "label 7") return *std::get<Peak>(w.widget).color;
        return Rgb{-1, -1, -1};
    };
    EXPECT_EQ(colour_of_7(default_transfer_function(a)), label_color(7));
    EXPECT_EQ(colour_of_7(default_transfer_function(b)), label_color(7));
    // Labels up to 20 apart differ: a hue 44 degrees apart or another tone;
    // every colour is at least kLabelLuminance bright; neighbours (d = 1) are
    // at least 0.5 apart in RGB.
    const auto hue = [](Rgb c) {
        const float mx = std::max({c.r, c.g, c.b}), mn = std::min({c.r, c.g, c.b});
        float h = mx == c.r ? (c.g - c.b) / (mx - mn) : mx == c.g ? 2 + (c.b - c.r) / (mx - mn) : 4 + (c.r - c.g) / (mx - mn);
        return h < 0 ? h / 6 + 1 : h / 6;
    };
    const auto rgb_distance = [](Rgb p, Rgb q) {
        return std::sqrt((p.r - q.r) * (p.r - q.r) + (p.g - q.g) * (p.g - q.g) + (p.b - q.b) * (p.b - q.b));
    };
    for (int value = -1100; value <= 1100; ++value) {
        const Rgb c = label_color(value);
        EXPECT_GE(0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b, kLabelLuminance - 1e-6f) << value;
        EXPECT_GT(rgb_distance(c, label_color(value + 1)), 0.5f) << value;
        for (int d = 1; d <= 20; ++d) {
            if (d % 3 != 0) continue;  // another tone
            float dh = std::abs(hue(c) - hue(label_color(value + d)));
            dh = std::min(dh, 1 - dh);
            EXPECT_GE(dh * 360, 44.0f) << value << " and " << value + d;
        }
    }
}

// --- Data dominated by one value (spec/TF.md §5) ---

// A CT's histogram: padding at -3024 (20 %, bin 0), air clamped to -1024
// (50 %), tissue 0 .. 399 (30 %). Padding is left out of the percentiles; air
// stays in them (the ramp starts in its bin) and is blanked.
TEST(TfAuto, DominantValuesAreBackground) {
    std::vector<std::int16_t> d(4096);
    for (std::size_t i = 0; i < d.size(); ++i)
        d[i] = static_cast<std::int16_t>(i < 819 ? -3024 : i < 2867 ? -1024 : static_cast<int>(i % 400));
    Spec s;
    s.dims = {16, 16, 16};
    s.type = SampleType::i16;
    s.reset_ranges();
    Volume v = Volume::allocate(s);
    std::memcpy(v.frames[0].data(), d.data(), d.size() * 2);
    const auto mapped = [](double raw) { return (raw + 32768) / 65535; };
    const double lo = mapped(-3024), width = mapped(399) - lo;
    // The 3277 kept samples, 2048 of air then the tissue sorted: the median
    // (the 1639th) is air, the 99th percentile the 3245th.
    std::vector<int> tissue(d.begin() + 2867, d.end());
    std::sort(tissue.begin(), tissue.end());
    const auto bin = [&](double raw) { return std::floor((mapped(raw) - lo) / width * 256); };
    const double b_lo = bin(-1024), b_hi = bin(tissue[3245 - 2048 - 1]) + 1;
    const TransferFunction tf = default_transfer_function(v);
    ASSERT_EQ(tf.widgets.size(), 2u);
    const Ramp r = std::get<Ramp>(tf.widgets[0].widget);
    const float r_lo = static_cast<float>(lo + width * b_lo / 256), r_hi = static_cast<float>(lo + width * b_hi / 256);
    EXPECT_EQ(r.pos, (r_lo + r_hi) / 2);
    EXPECT_EQ(r.width, r_hi - r_lo);
    const Blank air = std::get<Blank>(tf.widgets[1].widget);
    EXPECT_EQ(air.pos, static_cast<float>(mapped(-1024)));
    // Two steps of the classification table over the data (int16: t spans it).
    EXPECT_EQ(air.width, static_cast<float>(2 * width / 4095));
    EXPECT_EQ(evaluate(tf, mapped(-1024)).a, 0.0f);
    EXPECT_GT(evaluate(tf, mapped(-1010)).a, 0.0f);
    EXPECT_EQ(evaluate(tf, mapped(-3024)).a, 0.0f);
}

// A dominant value inside the ramp is cut out: velocity data with 20 % zeros
// between 45 % negative values (-1 .. 0) and 35 % positive ones (0 .. 0.9).
// The median is 0, inside bin 134 of 256 over -1 .. 0.9, where the ramp starts.
TEST(TfAuto, DominantValueInsideTheRampIsBlanked) {
    Spec s;
    s.dims = {10, 10, 10};
    s.type = SampleType::f32;
    s.channels[0].range = {-1.0, 1.0};
    Volume v = Volume::allocate(s);
    auto f = v.samples<float>(0);
    for (std::size_t i = 0; i < f.size(); ++i)
        f[i] = i < 450 ? -1.0f + static_cast<float>(i) / 450 : i < 650 ? 0.0f : 0.9f * static_cast<float>(i - 649) / 350;
    const TransferFunction tf = default_transfer_function(v);
    ASSERT_EQ(tf.widgets.size(), 2u);
    const Ramp r = std::get<Ramp>(tf.widgets[0].widget);
    EXPECT_NEAR(r.pos - r.width / 2, -1 + (1 + double{0.9f}) * 134 / 256, 1e-6);  // below 0
    const Blank b = std::get<Blank>(tf.widgets[1].widget);
    EXPECT_EQ(tf.widgets[1].name, "background");
    EXPECT_EQ(b.pos, 0.0f);
    EXPECT_EQ(b.width, static_cast<float>(2 * 2.0 / 4095));  // two steps of the table over -1 .. 1
    EXPECT_EQ(evaluate(tf, 0.0, -1, 1).a, 0.0f);
    EXPECT_GT(evaluate(tf, 0.01, -1, 1).a, 0.0f);
    // A dominant value above the median is data (saturation), not background.
    for (std::size_t i = 0; i < f.size(); ++i) f[i] = i < 800 ? static_cast<float>(i) / 1000 : 1.0f;
    const TransferFunction sat = default_transfer_function(v);
    ASSERT_EQ(sat.widgets.size(), 1u);
    EXPECT_GT(evaluate(sat, 1.0, -1, 1).a, 0.0f);
}

}  // namespace
