// Volume operations (libvolio/src/ops/convert_type.cpp): exact values of the
// type conversion, data_range, select_frames and select_channel.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "test_support.h"
#include "volio/ops.h"

namespace {

using volio::Errc;
using volio::Range;
using volio::SampleType;
using volio::Spec;
using volio::Volume;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// A volume of `values.size() / channels` voxels along x, one frame per entry of `frames`.
template <class T>
Volume make(SampleType t, const std::vector<std::vector<T>>& frames, std::uint32_t channels = 1) {
    Spec s;
    s.type = t;
    s.set_channels(channels);
    s.reset_ranges();
    s.dims = {frames.at(0).size() / channels, 1, 1};
    s.frames = frames.size();
    Volume v = Volume::allocate(s);
    for (std::size_t f = 0; f < frames.size(); ++f) {
        EXPECT_EQ(frames[f].size() * sizeof(T), v.frames[f].size());
        std::memcpy(v.frames[f].data(), frames[f].data(), v.frames[f].size());
    }
    return v;
}

template <class T>
std::vector<T> samples(const Volume& v, std::size_t frame = 0) {
    auto s = v.samples<T>(frame);
    return std::vector<T>(s.begin(), s.end());
}

Volume convert_ok(const Volume& v, SampleType t, std::optional<Range> r = std::nullopt) {
    auto out = volio::convert_type(v, t, r);
    EXPECT_TRUE(out.ok()) << out.error().to_string();
    if (!out.ok()) return Volume{};
    EXPECT_EQ(out->spec.type, t);
    EXPECT_EQ(out->spec.dims, v.spec.dims);
    EXPECT_EQ(out->spec.frames, v.spec.frames);
    EXPECT_EQ(out->frames.size(), v.frames.size());
    return std::move(*out);
}

TEST(ConvertType, Uint16ToUint8OverTheDataRange) {
    Volume v = make<std::uint16_t>(SampleType::u16, {{0, 100, 1000, 65535, 32767, 32768}});
    Volume o = convert_ok(v, SampleType::u8);
    // x * 255 / 65535: 0.389 -> 0, 3.89 -> 4, 127.498 -> 127, 127.502 -> 128.
    EXPECT_EQ(samples<std::uint8_t>(o), (std::vector<std::uint8_t>{0, 0, 4, 255, 127, 128}));
    EXPECT_EQ(o.spec.channels[0].range, (Range{0, 255}));
}

TEST(ConvertType, DataRangeIsUsedNotTheTypeRange) {
    // Data 100..1000: 100 -> 0 and 1000 -> 255 without any --range.
    Volume v = make<std::uint16_t>(SampleType::u16, {{100, 1000, 283}});
    Volume o = convert_ok(v, SampleType::u8);
    EXPECT_EQ(samples<std::uint8_t>(o), (std::vector<std::uint8_t>{0, 255, 52}));
}

TEST(ConvertType, ExplicitRangeRoundsToNearest) {
    Volume v = make<std::uint16_t>(SampleType::u16, {{100, 1000, 280, 281, 283, 325, 550}});
    Volume o = convert_ok(v, SampleType::u8, Range{100, 1000});
    // (x - 100) * 255 / 900: 280 -> 51, 281 -> 51.28 -> 51, 283 -> 51.85 -> 52 (not
    // truncated to 51), 325 -> 63.75 -> 64, 550 -> exactly 127.5 in double -> 128
    // (round to nearest, ties to even: see ExactTiesRoundToEven).
    EXPECT_EQ(samples<std::uint8_t>(o), (std::vector<std::uint8_t>{0, 255, 51, 51, 52, 64, 128}));
}

TEST(ConvertType, ExactTiesRoundToEven) {
    // Range 0..510 onto 0..255 is a scale of exactly 0.5: 1 -> 0.5, 3 -> 1.5, 5 -> 2.5, 7 -> 3.5.
    Volume v = make<std::uint16_t>(SampleType::u16, {{1, 3, 5, 7, 510}});
    Volume o = convert_ok(v, SampleType::u8, Range{0, 510});
    EXPECT_EQ(samples<std::uint8_t>(o), (std::vector<std::uint8_t>{0, 2, 2, 4, 255}));
}

TEST(ConvertType, ValuesOutsideTheRangeAreClamped) {
    Volume v = make<std::uint16_t>(SampleType::u16, {{0, 50, 99, 100, 1000, 1001, 65535}});
    Volume o = convert_ok(v, SampleType::u8, Range{100, 1000});
    EXPECT_EQ(samples<std::uint8_t>(o), (std::vector<std::uint8_t>{0, 0, 0, 0, 255, 255, 255}));

    Volume f = make<float>(SampleType::f32, {{-5.0f, 0.25f, 7.0f}});
    Volume s = convert_ok(f, SampleType::i8, Range{0, 1});
    // 0.25 -> -128 + 0.25 * 255 = -64.25 -> -64.
    EXPECT_EQ(samples<std::int8_t>(s), (std::vector<std::int8_t>{-128, -64, 127}));
}

TEST(ConvertType, NaNMapsToTheTargetMinimum) {
    Volume v = make<float>(SampleType::f32, {{std::nanf(""), 0.0f, 1.0f, -std::nanf(""), 0.5f}});
    Volume o = convert_ok(v, SampleType::u8);  // range from the data: 0..1, NaN skipped
    EXPECT_EQ(samples<std::uint8_t>(o), (std::vector<std::uint8_t>{0, 0, 255, 0, 128}));
    Volume s = convert_ok(v, SampleType::i16, Range{0, 1});
    EXPECT_EQ(samples<std::int16_t>(s), (std::vector<std::int16_t>{-32768, -32768, 32767, -32768, 0}));
}

TEST(ConvertType, InfinitiesClampToTheEnds) {
    Volume v = make<double>(SampleType::f64, {{-kInf, 0.0, 2.0, kInf}});
    Volume o = convert_ok(v, SampleType::u8);  // data range 0..2 (infinities skipped)
    EXPECT_EQ(samples<std::uint8_t>(o), (std::vector<std::uint8_t>{0, 0, 255, 255}));
}

TEST(ConvertType, FloatToFloatKeepsValues) {
    const std::vector<float> in{-1.5f, 0.0f, 3.25f, 1e30f, -1e-30f, 123456.789f};
    Volume v = make<float>(SampleType::f32, {in});
    Volume o = convert_ok(v, SampleType::f64);
    std::vector<double> expect(in.begin(), in.end());
    EXPECT_EQ(samples<double>(o), expect);
    EXPECT_EQ(o.spec.channels[0].range, (Range{-1.5, 1e30f}));

    Volume back = convert_ok(o, SampleType::f32);
    EXPECT_EQ(samples<float>(back), in);
}

TEST(ConvertType, FloatToFloatWithARangeClampsAndKeepsNaN) {
    Volume v = make<double>(SampleType::f64, {{-2.0, 0.5, 3.0, kNaN}});
    Volume o = convert_ok(v, SampleType::f32, Range{0, 1});
    auto s = samples<float>(o);
    ASSERT_EQ(s.size(), 4u);
    EXPECT_EQ(s[0], 0.0f);
    EXPECT_EQ(s[1], 0.5f);
    EXPECT_EQ(s[2], 1.0f);
    EXPECT_TRUE(std::isnan(s[3]));
    EXPECT_EQ(o.spec.channels[0].range, (Range{0, 1}));
}

TEST(ConvertType, Int16ToUint16) {
    Volume v = make<std::int16_t>(SampleType::i16, {{-32768, -1, 0, 1, 32767}});
    Volume o = convert_ok(v, SampleType::u16);
    // Data range -32768..32767 onto 0..65535 is a shift by 32768.
    EXPECT_EQ(samples<std::uint16_t>(o), (std::vector<std::uint16_t>{0, 32767, 32768, 32769, 65535}));
    EXPECT_EQ(o.spec.channels[0].range, (Range{0, 65535}));
}

TEST(ConvertType, Uint8ToUint32FullRange) {
    Volume v = make<std::uint8_t>(SampleType::u8, {{0, 255}});
    Volume o = convert_ok(v, SampleType::u32, Range{0, 255});
    EXPECT_EQ(samples<std::uint32_t>(o), (std::vector<std::uint32_t>{0, 4294967295u}));
}

TEST(ConvertType, DegenerateRangeMapsEverythingToTheMinimum) {
    Volume v = make<std::uint16_t>(SampleType::u16, {{7, 7, 7}});
    EXPECT_EQ(samples<std::uint8_t>(convert_ok(v, SampleType::u8)),
              (std::vector<std::uint8_t>{0, 0, 0}));
    EXPECT_EQ(samples<std::int8_t>(convert_ok(v, SampleType::i8)),
              (std::vector<std::int8_t>{-128, -128, -128}));
    // All NaN: no finite sample, so no range; still the minimum.
    Volume n = make<float>(SampleType::f32, {{std::nanf(""), std::nanf("")}});
    EXPECT_EQ(samples<std::uint16_t>(convert_ok(n, SampleType::u16)),
              (std::vector<std::uint16_t>{0, 0}));
}

TEST(ConvertType, EmptyOrInvertedRangeIsAUsageError) {
    Volume v = make<std::uint16_t>(SampleType::u16, {{1, 2}});
    for (Range r : {Range{5, 5}, Range{10, 2}, Range{kNaN, 1}}) {
        auto o = volio::convert_type(v, SampleType::u8, r);
        ASSERT_FALSE(o.ok()) << r.min << " " << r.max;
        EXPECT_EQ(o.error().code, Errc::usage);
        EXPECT_NE(o.error().message.find("--range"), std::string::npos) << o.error().message;
    }
}

TEST(ConvertType, RangeSpansAllChannelsAndFrames) {
    // Two channels, two frames: the default range is the union (10..1010).
    Volume v = make<std::uint16_t>(SampleType::u16, {{10, 500, 20, 600}, {30, 1010, 40, 700}}, 2);
    Volume o = convert_ok(v, SampleType::u8);
    // (x - 10) * 255 / 1000
    EXPECT_EQ(samples<std::uint8_t>(o, 0), (std::vector<std::uint8_t>{0, 125, 3, 150}));
    EXPECT_EQ(samples<std::uint8_t>(o, 1), (std::vector<std::uint8_t>{5, 255, 8, 176}));
    ASSERT_EQ(o.spec.channels.size(), 2u);
    EXPECT_EQ(o.spec.channels[1].range, (Range{0, 255}));
}

// Issue 12 item 10: the new full range stands for what the data's range stood
// for, so the physical values survive the conversion.
TEST(ConvertType, IntegerTargetMappingFollowsTheData) {
    // 12-bit data in uint16, default mapping 0..65535 -> 0..1.
    Volume v = make<std::uint16_t>(SampleType::u16, {{0, 4095, 2048}});
    Volume o = convert_ok(v, SampleType::u8);
    EXPECT_EQ(samples<std::uint8_t>(o), (std::vector<std::uint8_t>{0, 255, 128}));
    EXPECT_EQ(o.spec.channels[0].mapped, (Range{0, 4095.0 / 65535}));
    // A file's own mapping (e.g. Virvo's MINMAX) is carried through.
    Volume w = make<std::uint16_t>(SampleType::u16, {{1000, 3000}});
    w.spec.channels[0].mapped = Range{-100, 555.35};
    Volume ow = convert_ok(w, SampleType::i8);
    const double per = (555.35 - -100) / 65535;
    EXPECT_EQ(ow.spec.channels[0].mapped, (Range{-100 + 1000 / 65535.0 * (555.35 + 100),
                                                 -100 + 3000 / 65535.0 * (555.35 + 100)}));
    EXPECT_NEAR(ow.spec.channels[0].mapped.max - ow.spec.channels[0].mapped.min, 2000 * per, 1e-9);
    // --range: the given interval is what the new full range stands for.
    Volume r = convert_ok(v, SampleType::u8, Range{0, 65535});
    EXPECT_EQ(r.spec.channels[0].mapped, (Range{0, 1}));
    // Float sources: the values are the physical values.
    Volume f = make<float>(SampleType::f32, {{-2.5f, 0.0f, 2.5f}});
    EXPECT_EQ(convert_ok(f, SampleType::u8).spec.channels[0].mapped, (Range{-2.5, 2.5}));
    // One value: it, with the source mapping's width.
    Volume c = make<std::uint8_t>(SampleType::u8, {{51, 51}});
    EXPECT_EQ(convert_ok(c, SampleType::u16).spec.channels[0].mapped, (Range{0.2, 1.2}));
    // Float targets keep the values; their mapping is unused and left alone.
    EXPECT_EQ(convert_ok(v, SampleType::f32).spec.channels[0].mapped, v.spec.channels[0].mapped);
}

// Several channels share the conversion's range; each maps it through its own mapping.
TEST(ConvertType, MappingPerChannel) {
    Volume v = make<std::uint16_t>(SampleType::u16, {{0, 100, 655, 200}}, 2);
    v.spec.channels[1].mapped = Range{0, 2};
    Volume o = convert_ok(v, SampleType::u8);  // range 0..655 over both channels
    EXPECT_EQ(o.spec.channels[0].mapped, (Range{0, 655 / 65535.0}));
    EXPECT_EQ(o.spec.channels[1].mapped, (Range{0, 655 / 65535.0 * 2}));
}

TEST(ConvertType, KeepsTheRestOfTheSpec) {
    Volume v = make<std::uint16_t>(SampleType::u16, {{1, 2, 3}});
    v.spec.spacing = {0.5, 1, 2};
    v.spec.position = {1.5, -2, 3};
    v.spec.channels[0].name = "density";
    v.spec.metadata = {{"k", "v"}};
    Volume o = convert_ok(v, SampleType::u8);
    EXPECT_EQ(o.spec.spacing, v.spec.spacing);
    EXPECT_EQ(o.spec.position, v.spec.position);
    EXPECT_EQ(o.spec.channels[0].name, "density");
    EXPECT_EQ(o.spec.metadata, v.spec.metadata);
}

TEST(DataRange, SkipsNaNAndInfinities) {
    Volume v = make<float>(SampleType::f32,
                           {{std::nanf(""), std::numeric_limits<float>::infinity(), 2.0f,
                             -std::numeric_limits<float>::infinity(), -3.0f}});
    auto r = volio::data_range(v, 0);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(*r, (Range{-3, 2}));

    Volume n = make<double>(SampleType::f64, {{kNaN, kInf, -kInf}});
    EXPECT_FALSE(volio::data_range(n, 0).has_value());
}

TEST(DataRange, PerChannelOverAllFrames) {
    Volume v = make<std::int16_t>(SampleType::i16, {{-5, 100, 7, 200}, {3, -300, -9, 50}}, 2);
    EXPECT_EQ(volio::data_range(v, 0), (Range{-9, 7}));
    EXPECT_EQ(volio::data_range(v, 1), (Range{-300, 200}));
    EXPECT_FALSE(volio::data_range(v, 2).has_value());
}

TEST(DataRange, IntegerExtremes) {
    Volume v = make<std::uint32_t>(SampleType::u32, {{4294967295u, 0u}});
    EXPECT_EQ(volio::data_range(v, 0), (Range{0, 4294967295.0}));
    Volume w = make<std::int32_t>(SampleType::i32, {{-2147483647 - 1, 5}});
    EXPECT_EQ(volio::data_range(w, 0), (Range{-2147483648.0, 5}));
}

TEST(SelectFrames, KeepsExactlyThoseFrames) {
    Volume v = volio::test::pattern_volume(3, 2, 2, 5, 2, SampleType::u16, 7);
    Volume copy = volio::test::pattern_volume(3, 2, 2, 5, 2, SampleType::u16, 7);
    auto r = volio::select_frames(std::move(v), 1, 3);
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    EXPECT_EQ(r->spec.frames, 3u);
    ASSERT_EQ(r->frames.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
        ASSERT_EQ(r->frames[i].size(), copy.frames[i + 1].size());
        EXPECT_EQ(std::memcmp(r->frames[i].data(), copy.frames[i + 1].data(), r->frames[i].size()), 0)
            << "frame " << i;
    }
    EXPECT_EQ(r->spec.dims, copy.spec.dims);
    EXPECT_EQ(r->spec.channels, copy.spec.channels);

    auto last = volio::select_frames(volio::test::pattern_volume(3, 2, 2, 5, 2, SampleType::u16, 7), 4, 1);
    ASSERT_TRUE(last.ok());
    EXPECT_EQ(std::memcmp(last->frames[0].data(), copy.frames[4].data(), copy.frames[4].size()), 0);
}

TEST(SelectFrames, OutOfRangeIsAUsageError) {
    struct Case { std::uint64_t first, count; };
    for (Case c : {Case{0, 0}, Case{5, 1}, Case{4, 2}, Case{0, 6}, Case{1, ~std::uint64_t{0}},
                   Case{~std::uint64_t{0}, 2}}) {
        auto r = volio::select_frames(volio::test::pattern_volume(2, 2, 2, 5, 1, SampleType::u8), c.first,
                                      c.count);
        ASSERT_FALSE(r.ok()) << c.first << " " << c.count;
        EXPECT_EQ(r.error().code, Errc::usage);
        EXPECT_NE(r.error().message.find("0..4"), std::string::npos) << r.error().message;
    }
}

// The message shows the asked range; with count 0 it must not print a wrapped
// 2^64 - 1 as the last time step.
TEST(SelectFrames, MessageForAnEmptySelectionDoesNotWrap) {
    auto r = volio::select_frames(volio::test::pattern_volume(2, 2, 2, 5, 1, SampleType::u8), 0, 0);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().message.find("18446744073709551615"), std::string::npos) << r.error().message;
}

TEST(SelectChannel, ExactSamples) {
    // Three uint16 channels, two frames; voxel i, channel c = 1000 * f + 10 * i + c.
    std::vector<std::vector<std::uint16_t>> frames(2);
    for (int f = 0; f < 2; ++f)
        for (int i = 0; i < 4; ++i)
            for (int c = 0; c < 3; ++c) frames[f].push_back(static_cast<std::uint16_t>(1000 * f + 10 * i + c));
    Volume v = make<std::uint16_t>(SampleType::u16, frames, 3);
    v.spec.channels[1].name = "green";
    v.spec.channels[1].range = Range{1, 1031};
    auto r = volio::select_channel(v, 1);
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    ASSERT_EQ(r->spec.channels.size(), 1u);
    EXPECT_EQ(r->spec.channels[0].name, "green");
    EXPECT_EQ(r->spec.channels[0].range, (Range{1, 1031}));
    EXPECT_EQ(r->spec.frames, 2u);
    EXPECT_EQ(r->frames[0].size(), 8u);
    EXPECT_EQ(samples<std::uint16_t>(*r, 0), (std::vector<std::uint16_t>{1, 11, 21, 31}));
    EXPECT_EQ(samples<std::uint16_t>(*r, 1), (std::vector<std::uint16_t>{1001, 1011, 1021, 1031}));

    auto first = volio::select_channel(v, 0);
    ASSERT_TRUE(first.ok());
    EXPECT_EQ(samples<std::uint16_t>(*first, 1), (std::vector<std::uint16_t>{1000, 1010, 1020, 1030}));
    auto last = volio::select_channel(v, 2);
    ASSERT_TRUE(last.ok());
    EXPECT_EQ(samples<std::uint16_t>(*last, 0), (std::vector<std::uint16_t>{2, 12, 22, 32}));
}

TEST(SelectChannel, SingleChannelIsACopy) {
    Volume v = volio::test::pattern_volume(5, 4, 3, 2, 1, SampleType::f64, 3);
    auto r = volio::select_channel(v, 0);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(volio::test::same_voxels(*r, v));
}

TEST(SelectChannel, OutOfRangeIsAUsageError) {
    Volume v = volio::test::pattern_volume(2, 2, 2, 1, 3, SampleType::u8);
    auto r = volio::select_channel(v, 3);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::usage);
    EXPECT_NE(r.error().message.find("0..2"), std::string::npos) << r.error().message;
}

}  // namespace
