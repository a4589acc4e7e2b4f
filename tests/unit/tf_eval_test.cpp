#include <gtest/gtest.h>

#include <cmath>

#include "volio/tf.h"

namespace {

using namespace volio;

TransferFunction with(Widget w) {
    TransferFunction tf;
    tf.widgets.push_back({"w", std::move(w)});
    return tf;
}

TEST(TfEvaluate, EmptyIsWhiteAndTransparent) {
    Rgba c = evaluate(TransferFunction{}, 0.3);
    EXPECT_EQ(c.r, 1.0f);
    EXPECT_EQ(c.g, 1.0f);
    EXPECT_EQ(c.b, 1.0f);
    EXPECT_EQ(c.a, 0.0f);
}

TEST(TfEvaluate, PeakPlateauAndFlanks) {
    auto tf = with(Peak{0.5, 0.2, 0.4, 0.8f, std::nullopt});
    EXPECT_FLOAT_EQ(evaluate(tf, 0.5).a, 0.8f);
    EXPECT_FLOAT_EQ(evaluate(tf, 0.41).a, 0.8f);
    EXPECT_NEAR(evaluate(tf, 0.35).a, 0.4f, 1e-6);
    EXPECT_NEAR(evaluate(tf, 0.65).a, 0.4f, 1e-6);
    EXPECT_EQ(evaluate(tf, 0.25).a, 0.0f);
    EXPECT_EQ(evaluate(tf, 0.75).a, 0.0f);
}

TEST(TfEvaluate, RampAscendingAndDescending) {
    auto up = with(Ramp{0.5, 0.5, true, 1.0f});
    EXPECT_EQ(evaluate(up, 0.1).a, 0.0f);
    EXPECT_FLOAT_EQ(evaluate(up, 0.5).a, 0.5f);
    EXPECT_EQ(evaluate(up, 0.9).a, 1.0f);
    auto down = with(Ramp{0.5, 0.5, false, 0.6f});
    EXPECT_FLOAT_EQ(evaluate(down, 0.1).a, 0.6f);
    EXPECT_FLOAT_EQ(evaluate(down, 0.625).a, 0.15f);  // 0.6 * (1 - 0.75)
    EXPECT_EQ(evaluate(down, 0.9).a, 0.0f);
}

TEST(TfEvaluate, BlankDominatesEverything) {
    auto tf = with(Peak{0.5, 1.0, 1.0, 1.0f, std::nullopt});
    tf.widgets.push_back({"hole", Blank{0.5, 0.1}});
    EXPECT_EQ(evaluate(tf, 0.5).a, 0.0f);
    EXPECT_EQ(evaluate(tf, 0.55).a, 0.0f);  // edge is inside
    EXPECT_EQ(evaluate(tf, 0.56).a, 1.0f);
}

TEST(TfEvaluate, OpacityIsTheMaximum) {
    auto tf = with(Peak{0.5, 1.0, 1.0, 0.3f, std::nullopt});
    tf.widgets.push_back({"b", Peak{0.5, 0.0, 0.2, 0.9f, std::nullopt}});
    EXPECT_FLOAT_EQ(evaluate(tf, 0.5).a, 0.9f);
    EXPECT_FLOAT_EQ(evaluate(tf, 0.2).a, 0.3f);
}

TEST(TfEvaluate, BellIsGaussianWithSigmaWidthOverFive) {
    auto tf = with(Bell{0.5, 0.5, 0.8f, std::nullopt});
    EXPECT_FLOAT_EQ(evaluate(tf, 0.5).a, 0.8f);
    EXPECT_NEAR(evaluate(tf, 0.6).a, 0.8 * std::exp(-0.5), 1e-6);
    EXPECT_EQ(evaluate(tf, 0.76).a, 0.0f);
    auto tall = with(Bell{0.5, 0.5, 3.0f, std::nullopt});
    EXPECT_EQ(evaluate(tall, 0.5).a, 1.0f);  // clamped
}

TEST(TfEvaluate, CustomPiecewiseLinearWithZeroEdges) {
    Custom c{0.5, 0.4, {{-0.1, 1.0f}, {0.1, 0.5f}}};
    auto tf = with(c);
    EXPECT_NEAR(evaluate(tf, 0.5).a, 0.75f, 1e-6);
    EXPECT_NEAR(evaluate(tf, 0.35).a, 0.5f, 1e-6);
    EXPECT_NEAR(evaluate(tf, 0.65).a, 0.25f, 1e-6);
    EXPECT_EQ(evaluate(tf, 0.8).a, 0.0f);
}

TEST(TfEvaluate, ColourPinsRgbAndHsv) {
    TransferFunction tf;
    tf.colors = {{0.0, {1, 0, 0}}, {1.0, {0, 0, 1}}};
    Rgba c = evaluate(tf, 0.25);
    EXPECT_FLOAT_EQ(c.r, 0.75f);
    EXPECT_FLOAT_EQ(c.g, 0.0f);
    EXPECT_FLOAT_EQ(c.b, 0.25f);
    EXPECT_EQ(evaluate(tf, -1.0).r, 1.0f);  // held beyond the outermost pins
    EXPECT_EQ(evaluate(tf, 2.0).b, 1.0f);
    tf.interpolation = ColorSpace::hsv;  // red -> blue the short way: through magenta
    c = evaluate(tf, 0.5);
    EXPECT_NEAR(c.r, 1.0f, 1e-6);
    EXPECT_NEAR(c.g, 0.0f, 1e-6);
    EXPECT_NEAR(c.b, 1.0f, 1e-6);
}

TEST(TfEvaluate, OwnColoursCombineByMaximum) {
    TransferFunction tf;
    tf.colors = {{0.0, {0.1f, 0.1f, 0.1f}}};
    tf.widgets.push_back({"a", Peak{0.5, 0.0, 0.4, 1.0f, Rgb{1.0f, 0.2f, 0.0f}}});
    tf.widgets.push_back({"b", Bell{0.5, 0.4, 1.0f, Rgb{0.0f, 0.5f, 0.3f}}});
    Rgba c = evaluate(tf, 0.5);
    EXPECT_EQ(c.r, 1.0f);
    EXPECT_EQ(c.g, 0.5f);
    EXPECT_EQ(c.b, 0.3f);
    EXPECT_FLOAT_EQ(evaluate(tf, 0.9).r, 0.1f);  // outside both: the pins
}

TEST(TfEvaluate, DiscreteColourBands) {
    TransferFunction tf;
    tf.colors = {{0.0, {0, 0, 0}}, {1.0, {1, 1, 1}}};
    tf.discrete_colors = 2;
    EXPECT_FLOAT_EQ(evaluate(tf, 0.1).r, 0.25f);
    EXPECT_FLOAT_EQ(evaluate(tf, 0.49).r, 0.25f);
    EXPECT_FLOAT_EQ(evaluate(tf, 0.51).r, 0.75f);
    // Bands follow the mapped range, not [0, 1] (Virvo assumes [0, 1]).
    tf.colors = {{0.0, {0, 0, 0}}, {100.0, {1, 1, 1}}};
    EXPECT_FLOAT_EQ(evaluate(tf, 30.0, 0.0, 100.0).r, 0.25f);
    EXPECT_FLOAT_EQ(evaluate(tf, 99.0, 0.0, 100.0).r, 0.75f);
}

TEST(TfBake, RoundsRatherThanTruncates) {
    auto tf = with(Peak{0.5, 10.0, 10.0, 0.5f, std::nullopt});
    auto lut = bake(tf, 256);
    ASSERT_EQ(lut.size(), 1024u);
    EXPECT_EQ(lut[3], 128);  // 127.5 rounds up; Virvo would store 127
    EXPECT_EQ(lut[0], 255);  // white
}

TEST(TfBake, RampGivesTheIdentityTable) {
    auto tf = with(Ramp{0.5, 1.0, true, 1.0f});
    auto lut = bake(tf, 256);
    for (int i = 0; i < 256; ++i) ASSERT_EQ(lut[4 * i + 3], i);
    auto big = bake(tf, 4096, 0.0, 1.0);
    EXPECT_EQ(big[4 * 4095 + 3], 255);
    EXPECT_EQ(big[4 * 2048 + 3], 128);  // 2048/4095*255 = 127.53
}

TEST(TfEvaluate, LookupTableNearestEntry) {
    TransferFunction tf;
    tf.table = {0, 0, 0, 0, 255, 128, 0, 255};
    EXPECT_EQ(evaluate(tf, 0.4).a, 0.0f);
    Rgba c = evaluate(tf, 0.6);
    EXPECT_EQ(c.a, 1.0f);
    EXPECT_FLOAT_EQ(c.g, 128.0f / 255.0f);
    EXPECT_EQ(evaluate(tf, std::nan("")).a, 0.0f);
}

TEST(TfVirvo, BellPeakConversionRoundTrips) {
    float peak = virvo_bell_peak(1.0f, 0.2);
    EXPECT_NEAR(peak, 0.5 / (std::sqrt(2 * M_PI) * 0.2), 1e-6);
    EXPECT_NEAR(virvo_bell_opacity(peak, 0.2), 1.0f, 1e-6);
}

}  // namespace
