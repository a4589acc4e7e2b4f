// The bundled samples (samples/make_samples.py) decode to exactly the values
// their generator wrote: this suite needs nothing outside the repository.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "test_support.h"
#include "volio/io.h"

namespace {

using namespace volio;

std::string sample(const char* name) { return (test::samples_dir() / name).string(); }

TEST(Samples, Checker32RvfIsTheVirvoCheckerCube) {
    auto v = read(sample("checker32.rvf"));
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(v->spec.dims, (std::array<std::uint64_t, 3>{32, 32, 32}));
    EXPECT_EQ(v->spec.type, SampleType::u8);
    auto s = v->samples<std::uint8_t>(0);
    for (int z = 0; z < 32; ++z)
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x)
                ASSERT_EQ(s[static_cast<std::size_t>(x + 32 * (y + 32 * z))],
                          (x % 8 < 4 && y % 8 < 4 && z % 8 < 4) ? 255 : 0)
                    << x << "," << y << "," << z;
    // Same voxels as Virvo's own checkercube.rvf (corpus MANIFEST).
    EXPECT_EQ(test::volume_sha256(*v),
              "88cfd91c43992bbd3a99cd01c2dfb50fc471522f6ddc60b6d0c2413481b26f96");
}

TEST(Samples, SphereRvfHeader) {
    auto ov = open(sample("sphere40x32x24.rvf"));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->format->name, "rvf");
    EXPECT_EQ(ov->spec.dims, (std::array<std::uint64_t, 3>{40, 32, 24}));
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok());
    auto s = v->samples<std::uint8_t>(0);
    // The generator's formula (Python's round() is round-half-even, like nearbyint).
    for (int z = 0; z < 24; ++z)
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 40; ++x) {
                double d = std::sqrt((x - 19.5) * (x - 19.5) + (y - 15.5) * (y - 15.5) +
                                     ((z - 11.5) * 1.3) * ((z - 11.5) * 1.3));
                double want = d < 11.0 ? std::clamp(std::nearbyint(255 * (1 - d / 11.0)), 0.0, 255.0) : 0.0;
                ASSERT_EQ(s[static_cast<std::size_t>(x + 40 * (y + 32 * z))], want) << x << "," << y << "," << z;
            }
    EXPECT_EQ(s[19 + 40 * (15 + 32 * 11)], 233);  // next to the centre
}

TEST(Samples, Ramp16Avf) {
    if (!find_format("avf")) GTEST_SKIP() << "AVF reader not built";
    auto v = read(sample("ramp16.avf"));
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    const Spec& s = v->spec;
    EXPECT_EQ(s.dims, (std::array<std::uint64_t, 3>{12, 10, 6}));
    EXPECT_EQ(s.type, SampleType::u16);
    EXPECT_EQ(s.spacing, (std::array<double, 3>{0.5, 1.0, 2.5}));
    EXPECT_EQ(s.position, (std::array<double, 3>{10.0, -4.25, 3.0}));
    auto smp = v->samples<std::uint16_t>(0);
    for (unsigned z = 0; z < 6; ++z)
        for (unsigned y = 0; y < 10; ++y)
            for (unsigned x = 0; x < 12; ++x)
                ASSERT_EQ(smp[x + 12 * (y + 10 * z)], (x * 4099 + y * 317 + z * 10007) % 65536);
}

TEST(Samples, Rgb2FramesAvf) {
    if (!find_format("avf")) GTEST_SKIP() << "AVF reader not built";
    auto v = read(sample("rgb2frames.avf"));
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(v->spec.frames, 2u);
    EXPECT_EQ(v->spec.channel_count(), 3u);
    EXPECT_DOUBLE_EQ(v->spec.frame_duration, 0.5);
    for (unsigned t = 0; t < 2; ++t) {
        auto smp = v->samples<std::uint8_t>(t);
        for (unsigned z = 0; z < 4; ++z)
            for (unsigned y = 0; y < 6; ++y)
                for (unsigned x = 0; x < 8; ++x) {
                    std::size_t i = 3 * (x + 8 * (y + 6 * z));
                    ASSERT_EQ(smp[i + 0], (x * 32) ^ (t * 17));
                    ASSERT_EQ(smp[i + 1], (y * 40) ^ (t * 17));
                    ASSERT_EQ(smp[i + 2], (z * 60) ^ (t * 17));
                }
    }
}

TEST(Samples, FloatFieldAvf) {
    if (!find_format("avf")) GTEST_SKIP() << "AVF reader not built";
    auto v = read(sample("float_field.avf"));
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(v->spec.type, SampleType::f32);
    EXPECT_EQ(v->spec.channels[0].range, (Range{-2.5, 2.5}));
    EXPECT_EQ(v->spec.spacing, (std::array<double, 3>{1.25, 1.25, 1.25}));
    auto smp = v->samples<float>(0);
    for (int z = 0; z < 5; ++z)
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 10; ++x) {
                double d = 2.5 * std::sin(x * 0.7) * std::cos(y * 0.5) * (1 - z / 5.0);
                char buf[64];
                std::snprintf(buf, sizeof buf, "%.6f", d);
                ASSERT_EQ(smp[static_cast<std::size_t>(x + 10 * (y + 8 * z))], std::strtof(buf, nullptr))
                    << x << "," << y << "," << z;
            }
}

}  // namespace
