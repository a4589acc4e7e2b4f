// The automatic transfer function makes the object stand out in a thumbnail
// (issue 21 item 3, spec/TF.md §5.2): masks, label maps, CT and MR phantoms
// rendered as `volio thumb` renders them (the histogram TF, shear-warp, the
// image view turned 30 degrees and tilted 20).
//
// Contrast: the mean luminance Y = 0.2126 R + 0.7152 G + 0.0722 B (over black)
// of the pixels inside the object's projection minus that of the pixels
// outside it. The projection is measured by rendering the object's indicator
// (uint8, 255 inside, 0 outside) with an opaque step at 0.5 through the same
// camera: inside where that image's opacity is at least 0.5, outside where it
// is 0 (the rim between counts for neither).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"
#include "volio/render.h"
#include "volio/tf_auto.h"

namespace {

using namespace volio;

constexpr int kSize = 64;                // thumbnail pixels a side
constexpr double kMinContrast = 0.25;  // every case below (measured: 0.27 .. 0.77)

render::Options thumb_options(const Spec& spec, const TransferFunction& tf) {
    render::Options o;
    o.mode = render::Mode::shearwarp;
    o.width = o.height = kSize;
    o.camera = render::image_view(spec, 30, 20, kSize, kSize);
    o.tf = tf;
    return o;
}

double luminance(const float* px) { return 0.2126 * px[0] + 0.7152 * px[1] + 0.0722 * px[2]; }

// Voxel centres on [-1, 1] per axis.
struct Grid {
    std::array<std::uint64_t, 3> n;
    double c(int axis, std::uint64_t i) const { return -1 + 2 * (static_cast<double>(i) + 0.5) / static_cast<double>(n[static_cast<std::size_t>(axis)]); }
};

Volume make(const std::array<std::uint64_t, 3>& dims, SampleType type) {
    Spec s;
    s.dims = dims;
    s.type = type;
    s.reset_ranges();
    return Volume::allocate(s);
}

// Fills `v` (and the object indicator) from value(x, y, z, in_object&).
template <class T>
Volume fill(Volume& v, const std::function<double(double, double, double, bool&)>& value) {
    Volume object = make(v.spec.dims, SampleType::u8);
    object.spec.spacing = v.spec.spacing;
    const Grid g{v.spec.dims};
    auto p = v.samples<T>(0);
    auto o = object.samples<std::uint8_t>(0);
    std::size_t i = 0;
    for (std::uint64_t z = 0; z < g.n[2]; ++z)
        for (std::uint64_t y = 0; y < g.n[1]; ++y)
            for (std::uint64_t x = 0; x < g.n[0]; ++x, ++i) {
                bool inside = false;
                p[i] = static_cast<T>(value(g.c(0, x), g.c(1, y), g.c(2, z), inside));
                o[i] = inside ? 255 : 0;
            }
    return object;
}

struct Contrast {
    double inside = 0, outside = 0;
    std::size_t n_inside = 0, n_outside = 0;
    double value() const { return inside - outside; }
};

Contrast contrast(const Volume& v, const Volume& object) {
    Contrast c;
    const TransferFunction tf = default_transfer_function(v);
    TransferFunction step;
    step.widgets.push_back({"object", Ramp{.pos = 0.5f, .width = 0.0f, .ascending = true, .opacity = 1.0f}});
    render::Renderer rv(v), ro(object);
    auto img = rv.render(thumb_options(v.spec, tf));
    auto mask = ro.render(thumb_options(object.spec, step));
    EXPECT_TRUE(img.ok() && mask.ok());
    if (!img.ok() || !mask.ok()) return c;
    for (int r = 0; r < kSize; ++r)
        for (int col = 0; col < kSize; ++col) {
            const float a = mask->pixel(col, r)[3];
            const double y = luminance(img->pixel(col, r));
            if (a >= 0.5f) {
                c.inside += y;
                ++c.n_inside;
            } else if (a == 0.0f) {
                c.outside += y;
                ++c.n_outside;
            }
        }
    // Both regions must be there for the figure to mean anything.
    EXPECT_GT(c.n_inside, static_cast<std::size_t>(kSize * kSize / 20));
    EXPECT_GT(c.n_outside, static_cast<std::size_t>(kSize * kSize / 20));
    if (c.n_inside) c.inside /= static_cast<double>(c.n_inside);
    if (c.n_outside) c.outside /= static_cast<double>(c.n_outside);
    return c;
}

std::string describe(const Contrast& c) {
    return "inside " + std::to_string(c.inside) + " (" + std::to_string(c.n_inside) + " px), outside " +
           std::to_string(c.outside) + " (" + std::to_string(c.n_outside) + " px)";
}

// Uniform integer noise in [-a, a] (mt19937's sequence is fixed by the standard).
struct Noise {
    std::mt19937 rng{21};
    int operator()(int a) { return static_cast<int>(rng() % static_cast<unsigned>(2 * a + 1)) - a; }
};

bool in_ball(double x, double y, double z, double cx, double cy, double cz, double r) {
    return (x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz) <= r * r;
}

TEST(AutoTfContrast, Masks) {
    const auto ball = [](double on) {
        return [on](double x, double y, double z, bool& in) {
            in = in_ball(x, y, z, 0, 0, 0, 0.6);
            return in ? on : 0.0;
        };
    };
    for (const auto& [type, on] : {std::pair{SampleType::u8, 255.0}, std::pair{SampleType::u8, 1.0},
                                   std::pair{SampleType::i16, 1.0}, std::pair{SampleType::f32, 1.0}}) {
        Volume v = make({32, 32, 32}, type);
        Volume object = type == SampleType::u8    ? fill<std::uint8_t>(v, ball(on))
                        : type == SampleType::i16 ? fill<std::int16_t>(v, ball(on))
                                                  : fill<float>(v, ball(on));
        ASSERT_TRUE(label_set(v));
        const Contrast c = contrast(v, object);
        EXPECT_GE(c.value(), kMinContrast) << sample_type_name(type) << " 0/" << on << ": " << describe(c);
        EXPECT_EQ(c.outside, 0.0) << "the background is transparent";
    }
}

// Five labels that are not 0..N, in five balls.
TEST(AutoTfContrast, LabelMapWithFiveLabels) {
    Volume v = make({32, 32, 32}, SampleType::u16);
    const double labels[5] = {2, 41, 1000, 7, 300};
    const double centres[5][3] = {{-0.45, -0.45, 0}, {0.45, -0.45, 0}, {-0.45, 0.45, 0}, {0.45, 0.45, 0}, {0, 0, 0.45}};
    Volume object = fill<std::uint16_t>(v, [&](double x, double y, double z, bool& in) {
        for (int i = 0; i < 5; ++i)
            if (in_ball(x, y, z, centres[i][0], centres[i][1], centres[i][2], 0.35)) {
                in = true;
                return labels[i];
            }
        return 0.0;
    });
    const auto ls = label_set(v);
    ASSERT_TRUE(ls);
    EXPECT_EQ(ls->values.size(), 6u);
    const Contrast c = contrast(v, object);
    EXPECT_GE(c.value(), kMinContrast) << describe(c);
    EXPECT_EQ(c.outside, 0.0);
}

// A CT: padding -3024 or -2048 outside the scanner's circular field of view,
// air about -1000 (clamped at -1024) or all -1024, a body of soft tissue
// 40 +- 20 HU with a bone (700 +- 50) inside. The body is the object.
TEST(AutoTfContrast, CtLike) {
    for (const auto& [padding, air_noise] : {std::pair{-3024.0, 30}, std::pair{-2048.0, 30}, std::pair{-3024.0, 0}}) {
        Volume v = make({40, 40, 24}, SampleType::i16);
        Noise noise;
        Volume object = fill<std::int16_t>(v, [&](double x, double y, double z, bool& in) {
            in = x * x / 0.5 + y * y / 0.3 <= 1 && std::abs(z) < 0.8;
            if (x * x + y * y > 1) return padding;
            if (!in) return air_noise > 0 ? std::max(-1024.0, -1000.0 + noise(air_noise)) : -1024.0;
            if (x * x + (y + 0.1) * (y + 0.1) < 0.04) return 700.0 + noise(50);
            return 40.0 + noise(20);
        });
        ASSERT_FALSE(label_set(v));
        const Contrast c = contrast(v, object);
        EXPECT_GE(c.value(), kMinContrast) << "padding " << padding << ", air noise " << air_noise << ": " << describe(c);
        if (air_noise == 0) {
            EXPECT_EQ(c.outside, 0.0) << "air, all -1024, is blanked";
        }
    }
}

// An MR: zero background, a head whose signal falls from 900 at the centre to
// 300 at the rim, +- 30 of noise; as uint16 and as float with NaN outside.
TEST(AutoTfContrast, MrLike) {
    for (const SampleType type : {SampleType::u16, SampleType::f32}) {
        Volume v = make({32, 32, 32}, type);
        if (type == SampleType::f32) v.spec.channels[0].range = {0, 1000};
        Noise noise;
        const auto head = [&](double x, double y, double z, bool& in) {
            const double r2 = x * x / 0.6 + y * y / 0.8 + z * z / 0.6;
            in = r2 <= 1;
            if (!in) return type == SampleType::f32 ? std::numeric_limits<double>::quiet_NaN() : 0.0;
            return 900 - 600 * r2 + noise(30);
        };
        Volume object = type == SampleType::u16 ? fill<std::uint16_t>(v, head) : fill<float>(v, head);
        const Contrast c = contrast(v, object);
        EXPECT_GE(c.value(), kMinContrast) << sample_type_name(type) << ": " << describe(c);
    }
}

// The corpus's binary ball (int16 0/257): an opaque coloured ball, nothing else.
TEST(AutoTfContrast, CorpusBallBinary) {
    VOLIO_REQUIRE_CORPUS();
    const auto path = volio::test::corpus_dir() / "real" / "nrrd" / "BallBinary30x30x30.nrrd";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is missing";
    auto ov = volio::open(path.string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    auto v = ov->read_frames(0, 1);
    ASSERT_TRUE(v.ok());
    const auto ls = label_set(*v);
    ASSERT_TRUE(ls);
    EXPECT_EQ(ls->values, (std::vector<double>{0, 257}));
    EXPECT_EQ(ls->background, 0.0);
    Volume object = make(v->spec.dims, SampleType::u8);
    object.spec.spacing = v->spec.spacing;
    const auto s = v->samples<std::int16_t>(0);
    auto o = object.samples<std::uint8_t>(0);
    for (std::size_t i = 0; i < s.size(); ++i) o[i] = s[i] != 0 ? 255 : 0;
    const Contrast c = contrast(*v, object);
    EXPECT_GE(c.value(), kMinContrast) << describe(c);
    EXPECT_EQ(c.outside, 0.0);
}

}  // namespace
