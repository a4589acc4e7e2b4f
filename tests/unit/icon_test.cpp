// make_icon: maximum-intensity projection along z, letterboxed, exact bytes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "volio/icon.h"

namespace {

using namespace volio;

Volume u8_volume(const std::vector<int>& vox, std::uint64_t nx, std::uint64_t ny, std::uint64_t nz) {
    Spec s;
    s.dims = {nx, ny, nz};
    Volume v = Volume::allocate(s);
    for (std::size_t i = 0; i < vox.size(); ++i) v.frames[0].data()[i] = std::byte(vox[i]);
    return v;
}

std::vector<int> grey(const Icon& icon) {
    std::vector<int> g;
    for (std::size_t i = 0; i < icon.rgba.size(); i += 4) {
        EXPECT_EQ(icon.rgba[i], icon.rgba[i + 1]);
        EXPECT_EQ(icon.rgba[i], icon.rgba[i + 2]);
        EXPECT_EQ(icon.rgba[i + 3], 255) << "opaque";
        g.push_back(icon.rgba[i]);
    }
    return g;
}

TEST(Icon, MaximumAlongZSameSize) {
    // 2x2x2: z=0 then z=1.
    Volume v = u8_volume({10, 200, 30, 40, 50, 60, 255, 0}, 2, 2, 2);
    auto icon = make_icon(v, 2);
    ASSERT_TRUE(icon.ok());
    EXPECT_EQ(icon->size, 2u);
    ASSERT_EQ(icon->rgba.size(), 16u);
    EXPECT_EQ(grey(*icon), (std::vector<int>{50, 200, 255, 40}));
}

TEST(Icon, NormalisedOverTheChannelRange) {
    Volume v = u8_volume({0, 100, 150, 200}, 4, 1, 1);
    v.spec.channels[0].range = {100, 200};
    auto icon = make_icon(v, 4);
    ASSERT_TRUE(icon.ok());
    // 1 row of content centred in 4: rows 0 and 2, 3 black? (4 - 1) / 2 = 1 -> row 1.
    const std::vector<int> g = grey(*icon);
    EXPECT_EQ(g, (std::vector<int>{0, 0, 0, 0,          //
                                   0, 0, 128, 255,      // (150-100)/100*255 = 127.5 -> 128
                                   0, 0, 0, 0,          //
                                   0, 0, 0, 0}));
}

TEST(Icon, DownsamplesByMaximumAndLetterboxes) {
    // 4x2, one slice: the icon of 2 holds the maximum of each 2x2 block in row 0.
    Volume v = u8_volume({1, 2, 3, 4,  //
                          5, 6, 7, 8},
                         4, 2, 1);
    v.spec.channels[0].range = {0, 8};
    auto icon = make_icon(v, 2);
    ASSERT_TRUE(icon.ok());
    // content 2x1 at row 0 (offset (2-1)/2 = 0): max(1,2,5,6) = 6, max(3,4,7,8) = 8
    EXPECT_EQ(grey(*icon), (std::vector<int>{191, 255, 0, 0}));  // 6/8*255 = 191.25
}

TEST(Icon, EnlargesByNearestAndKeepsPhysicalAspect) {
    Volume v = u8_volume({0, 255}, 2, 1, 1);
    v.spec.spacing = {1.0, 2.0, 1.0};  // 2 mm x 2 mm: square
    auto icon = make_icon(v, 4);
    ASSERT_TRUE(icon.ok());
    EXPECT_EQ(grey(*icon), (std::vector<int>{0, 0, 255, 255,  //
                                             0, 0, 255, 255,  //
                                             0, 0, 255, 255,  //
                                             0, 0, 255, 255}));
    // Tall: 1 x 3 voxels in an icon of 3 -> one column in the middle.
    Volume t = u8_volume({255, 0, 255}, 1, 3, 1);
    auto ti = make_icon(t, 3);
    ASSERT_TRUE(ti.ok());
    EXPECT_EQ(grey(*ti), (std::vector<int>{0, 255, 0,  //
                                           0, 0, 0,    //
                                           0, 255, 0}));
}

TEST(Icon, FloatSkipsNanAndSignedTypes) {
    Spec s;
    s.dims = {3, 1, 2};
    s.type = SampleType::f32;
    s.reset_ranges();
    s.channels[0].range = {-1, 1};
    Volume v = Volume::allocate(s);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float vals[] = {nan, -1.0f, 0.0f,  //
                          nan, -0.5f, 2.0f};
    std::memcpy(v.frames[0].data(), vals, sizeof vals);
    auto icon = make_icon(v, 3);
    ASSERT_TRUE(icon.ok());
    // Column 0 only NaN -> black; column 1 max -0.5 -> 0.25 -> 64; column 2 clamps to 255.
    EXPECT_EQ(grey(*icon), (std::vector<int>{0, 0, 0,  //
                                             0, 64, 255,  //
                                             0, 0, 0}));

    Spec si;
    si.dims = {2, 1, 1};
    si.type = SampleType::i16;
    si.reset_ranges();  // -32768..32767
    Volume vi = Volume::allocate(si);
    const std::int16_t iv[] = {-32768, 32767};
    std::memcpy(vi.frames[0].data(), iv, sizeof iv);
    auto ii = make_icon(vi, 2);
    ASSERT_TRUE(ii.ok());
    EXPECT_EQ(grey(*ii), (std::vector<int>{0, 255, 0, 0}));
}

TEST(Icon, ChannelAndTransferFunction) {
    // 2 channels; channel 1 is used.
    Spec s;
    s.dims = {2, 1, 1};
    s.channels.clear();
    s.set_channels(2);
    Volume w = Volume::allocate(s);
    const std::uint8_t vox[] = {0, 255, 0, 51};
    std::memcpy(w.frames[0].data(), vox, 4);
    auto g = make_icon(w, 2, 1);
    ASSERT_TRUE(g.ok());
    EXPECT_EQ(grey(*g), (std::vector<int>{255, 51, 0, 0}));
    // A TF: colour pins red -> blue over [0, 1], ramp opacity 0 at 0 .. 1 at 1.
    TransferFunction tf;
    tf.colors = {{0.0f, {1, 0, 0}}, {1.0f, {0, 0, 1}}};
    tf.widgets.push_back({"", Ramp{0.5f, 1.0f, true, 1.0f}});
    auto c = make_icon(w, 2, 1, &tf);
    ASSERT_TRUE(c.ok());
    // x = 1: blue, opacity 1 -> (0, 0, 255); x = 0.2: colour (0.8, 0, 0.2), opacity 0.2 -> (41, 0, 10)
    EXPECT_EQ(c->rgba, (std::vector<std::uint8_t>{0, 0, 255, 255, 41, 0, 10, 255, 0, 0, 0, 255, 0, 0, 0, 255}));
}

TEST(Icon, Errors) {
    Volume v = u8_volume({1}, 1, 1, 1);
    EXPECT_EQ(make_icon(v, 0).error().code, Errc::usage);
    EXPECT_EQ(make_icon(v, 4097).error().code, Errc::usage);
    EXPECT_EQ(make_icon(v, 8, 1).error().code, Errc::usage);
    Volume empty;
    empty.spec.dims = {1, 1, 1};
    EXPECT_EQ(make_icon(empty, 8).error().code, Errc::usage);
}

}  // namespace
