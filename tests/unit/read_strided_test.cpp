// OpenedVolume::read_strided (issue 21: thumbnails read only what they draw):
// the samples, the spec and the slices read, for readers with random access
// to slices and for those that decode a whole frame.
#include <array>

#include "test_support.h"
#include "volio/io.h"

namespace volio::test {
namespace {

using Steps = std::array<std::uint64_t, 3>;

struct Case {
    const char* name;
    const char* format;
    FormatOptions options;
    bool random_access;  // the reader reads single slices
};

TEST(ReadStrided, SamplesAndSpecOfEveryReaderKind) {
    TempDir dir;
    // 2 frames, 2 channels, 16-bit: the frame, the channel interleave and the byte order count.
    Volume v = pattern_volume(11, 9, 14, 2, 2, SampleType::u16, 5);
    v.spec.spacing = {0.5, 2.0, 1.25};
    // Runs of 4 equal voxels, so that RLE shrinks the frames (the XVF writer
    // stores a frame RLE only when that is smaller).
    for (std::uint64_t f = 0; f < 2; ++f) {
        auto p = v.samples<std::uint16_t>(f);
        for (std::size_t i = 0; i < p.size(); ++i) p[i] = p[(i / 8) * 8 + i % 2];
    }
    const std::vector<Case> cases = {
        {"a.nrrd", "nrrd", {}, true},
        {"gz.nrrd", "nrrd", {{"encoding", "gzip"}}, false},
        {"a.xvf", "xvf", {{"compression", "none"}}, true},
        {"rle.xvf", "xvf", {{"compression", "rle"}}, false},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string path = (dir / c.name).string();
        ASSERT_TRUE(write(v, path, WriteOptions{c.format, false, c.options}));
        auto ov = open(path);
        ASSERT_TRUE(ov) << ov.error().to_string();
        EXPECT_EQ(ov->reader->random_access_slices(1), c.random_access);
        auto full = ov->read_all();
        ASSERT_TRUE(full);
        for (const Steps& step : {Steps{3, 2, 4}, Steps{1, 1, 5}, Steps{4, 3, 1}, Steps{11, 9, 14}}) {
            auto s = ov->read_strided(1, step);
            ASSERT_TRUE(s) << s.error().to_string();
            EXPECT_TRUE(same_voxels(*s, subsample(*full, 1, step))) << step[0] << step[1] << step[2];
            for (int a = 0; a < 3; ++a)
                EXPECT_EQ(s->spec.spacing[a], v.spec.spacing[a] * static_cast<double>(step[a]));
        }
        // Steps of 1 are the frame itself.
        auto one = ov->read_strided(0, {1, 1, 1});
        ASSERT_TRUE(one);
        EXPECT_TRUE(same_voxels(*one, subsample(*full, 0, {1, 1, 1})));
        EXPECT_FALSE(ov->read_strided(2, {2, 2, 2})) << "no frame 2";
    }
}

// The samples sit centred: dims 11 at step 3 are voxels 0, 3, 6, 9 (centre 4.5,
// the volume's 5: -0.5 voxel), dims 12 at step 4 are 1, 5, 9 (5 against 5.5),
// dims 10 at step 3 are 0, 3, 6, 9 (no shift); the position moves along the
// axes' directions in patient space.
TEST(ReadStrided, PositionIsTheSampledGridsCentre) {
    TempDir dir;
    Volume v = pattern_volume(11, 12, 10, 1, 1, SampleType::u8, 2);
    v.spec.spacing = {2.0, 0.5, 3.0};
    v.spec.position = {10.0, -20.0, 30.0};
    // x along patient y, y along patient -x, z along patient z.
    v.spec.orientation = {0, 1, 0, -1, 0, 0, 0, 0, 1};
    const std::string path = (dir / "o.nrrd").string();
    ASSERT_TRUE(write(v, path));
    auto ov = open(path);
    ASSERT_TRUE(ov) << ov.error().to_string();
    auto s = ov->read_strided(0, {3, 4, 3});
    ASSERT_TRUE(s);
    EXPECT_EQ(s->spec.dims, (std::array<std::uint64_t, 3>{4, 3, 4}));
    const double shift_x = -0.5 * 2.0, shift_y = -0.5 * 0.5;  // voxels times spacing, mm
    EXPECT_NEAR(s->spec.position[0], ov->spec.position[0] - shift_y, 1e-9);
    EXPECT_NEAR(s->spec.position[1], ov->spec.position[1] + shift_x, 1e-9);
    EXPECT_NEAR(s->spec.position[2], ov->spec.position[2], 1e-9);
    EXPECT_EQ(s->spec.orientation, ov->spec.orientation);
    EXPECT_TRUE(same_voxels(*s, subsample(*ov->read_all(), 0, {3, 4, 3})));
}

}  // namespace
}  // namespace volio::test
