// 2-D volumes (one axis of one voxel) drawn as images in every mode, the camera
// roll and the default views (spec/render.md "2-D volumes", "Default views").
// Expected images are computed here from the conventions of spec/render.md §1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dctk.h"

#include "render_test_util.h"
#include "test_support.h"
#include "volio/format.h"
#include "volio/io.h"
#include "volio/tf_auto.h"

namespace {

using namespace volio;
using namespace volio::render;
using volio::test::TempDir;
namespace rt = volio::render::test;
using V = std::array<double, 3>;

constexpr Mode all_modes[] = {Mode::shearwarp, Mode::preintegrated, Mode::mip, Mode::reference,
                              Mode::reference_mip};

// The preset "grey": white, opacity 0.1 * t. A 2-D image shows it at t (relative to 0.1).
TransferFunction grey(const Spec& s) { return *tf_preset("grey", tf_domain(s, 0)); }

// t of a voxel: an integer sample over its type's full range, a float over the channel's range.
double t_of(const Volume& v, std::size_t i) {
    const std::size_t k = i * v.spec.channel_count();
    switch (v.spec.type) {
        case SampleType::u8: return v.samples<std::uint8_t>(0)[k] / 255.0;
        case SampleType::u16: return v.samples<std::uint16_t>(0)[k] / 65535.0;
        case SampleType::i16: return (v.samples<std::int16_t>(0)[k] + 32768.0) / 65535.0;
        case SampleType::f32: {
            const Range r = v.spec.channels[0].range;
            return std::clamp((v.samples<float>(0)[k] - r.min) / (r.max - r.min), 0.0, 1.0);
        }
        default: ADD_FAILURE() << "no t_of for " << sample_type_name(v.spec.type); return 0;
    }
}

// Bilinear t at voxel coordinates (u along `col`, w along `row`) of a 2-D volume.
double bilinear_t(const Volume& v, int col, int row, double u, double w) {
    const auto& d = v.spec.dims;
    const std::array<std::size_t, 3> stride{1, d[0], d[0] * d[1]};
    const int nu = static_cast<int>(d[col]), nw = static_cast<int>(d[row]);
    const int u0 = std::min(static_cast<int>(u), nu - 2), w0 = std::min(static_cast<int>(w), nw - 2);
    const double fu = u - u0, fw = w - w0;
    auto at = [&](int a, int b) { return t_of(v, a * stride[col] + b * stride[row]); };
    return (1 - fw) * ((1 - fu) * at(u0, w0) + fu * at(u0 + 1, w0)) + fw * ((1 - fu) * at(u0, w0 + 1) + fu * at(u0 + 1, w0 + 1));
}

// The face-on image viewer's picture of a 2-D volume: image right = +col axis,
// image up = -row axis, S fitting the sheet, each pixel the bilinear t in grey.
Image expected_face_on(const Volume& v, int col, int row, int W, int H) {
    const auto& d = v.spec.dims;
    const auto& s = v.spec.spacing;
    const double hc = (d[col] - 1) * s[col] / 2, hr = (d[row] - 1) * s[row] / 2;
    const double S = std::max(hr, hc * H / W);
    Image e;
    e.width = W;
    e.height = H;
    e.rgba.assign(static_cast<std::size_t>(W) * H * 4, 0.0f);
    for (int r = 0; r < H; ++r)
        for (int c = 0; c < W; ++c) {
            const double x = ((c + 0.5) / W * 2 - 1) * W / H * S, y = (1 - (r + 0.5) / H * 2) * S;
            const double u = x / s[col] + (d[col] - 1) / 2.0, w = -y / s[row] + (d[row] - 1) / 2.0;
            if (u < 0 || u > d[col] - 1.0 || w < 0 || w > d[row] - 1.0) continue;
            const double t = bilinear_t(v, col, row, u, w);
            float* px = e.pixel(c, r);
            px[0] = px[1] = px[2] = px[3] = static_cast<float>(t);
        }
    return e;
}

// Every mode, orthographic and face-on, draws exactly the expected picture.
void expect_face_on_in_every_mode(const Volume& v, int W, int H) {
    const auto flat = flat_axis(v.spec.dims);
    ASSERT_TRUE(flat.has_value());
    const int col = *flat == 0 ? 1 : 0, row = *flat == 2 ? 1 : 2;
    const Image want = expected_face_on(v, col, row, W, H);
    ASSERT_GT(rt::mean_alpha(want), 0.05);
    Renderer r(v);
    for (Mode m : all_modes) {
        Options o;
        o.mode = m;
        o.width = W;
        o.height = H;
        o.tf = grey(v.spec);
        o.camera = image_view(v.spec, 0, 0, W, H);
        auto img = r.render(o);
        ASSERT_TRUE(img.ok()) << img.error().to_string();
        EXPECT_LT(rt::max_abs_diff(*img, want), 2e-5) << "mode " << static_cast<int>(m);
    }
}

Volume sheet(std::array<std::uint64_t, 3> dims, std::array<double, 3> spacing = {1, 1, 1}) {
    Spec s;
    s.dims = dims;
    s.spacing = spacing;
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint8_t>(0);
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint8_t>((i * 37 + i * i * 11) % 251 + 4);
    return v;
}

V axis(int a, double sign = 1) {
    V v{0, 0, 0};
    v[a] = sign;
    return v;
}

void expect_near(const V& a, const V& b, const char* what) {
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-12) << what << "[" << i << "]";
}

TEST(RenderCamera, RollTurnsThePictureClockwise) {
    Camera c;
    c.roll_deg = 90;
    const CameraAxes a = camera_axes(c);
    expect_near(a.d, axis(2), "d");
    expect_near(a.right, axis(1), "right");   // +x, right before, is now at the bottom
    expect_near(a.up, axis(0, -1), "up");
    // A 2-voxel-wide bright column at x = max: after roll 90 at the bottom of the picture.
    Spec s;
    s.dims = {8, 8, 8};
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint8_t>(0);
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = i % 8 >= 6 ? 255 : 0;
    Renderer r(v);
    Options o = rt::view(Mode::reference, 0, 0, 16, grey(s));
    o.camera.roll_deg = 90;
    const Image img = r.render(o).value();
    double top = 0, bottom = 0, left = 0, right = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const double a4 = img.pixel(x, y)[3];
            (y < 8 ? top : bottom) += a4;
            (x < 8 ? left : right) += a4;
        }
    EXPECT_GT(bottom, 4 * top);
    EXPECT_NEAR(left, right, 1e-3 * (left + right));
}

// Pixel (c, r) of a square picture turned a quarter clockwise is (r, n - 1 - c) of the original.
Image quarter_turn(const Image& a) {
    Image b = a;
    const int n = a.width;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) std::copy_n(a.pixel(y, n - 1 - x), 4, b.pixel(x, y));
    return b;
}

// Roll 90 turns every mode's picture by a quarter turn clockwise.
TEST(RenderCamera, RollTurnsEveryModesPicture) {
    const Volume v = marschner_lobb(17);
    Renderer r(v);
    const int n = 24;
    for (Mode m : all_modes)
        for (bool persp : {false, true}) {
            Options o = rt::view(m, 30, 20, n, marschner_lobb_tf());
            if (persp) o.camera.distance = 60;
            const Image plain = r.render(o).value();
            EXPECT_GT(rt::mean_alpha(plain), 0.01);
            o.camera.roll_deg = 90;
            const Image rolled = r.render(o).value();
            const Image turned = quarter_turn(plain);
            if (!persp || m == Mode::reference || m == Mode::reference_mip) {
                // The same rays; the orthographic warp samples the intermediate image
                // at the same points up to its fixed-point stepping.
                EXPECT_LT(rt::max_abs_diff(rolled, turned), 1e-4) << "mode " << static_cast<int>(m);
            } else {
                // The perspective intermediate grid follows the frustum, which the roll
                // turns: other sample points, a difference within the mode's error.
                Options ref = o;
                ref.mode = m == Mode::mip ? Mode::reference_mip : Mode::reference;
                const double err = rmse(rolled, r.render(ref).value());
                ref.camera.roll_deg = 0;
                const double err_plain = rmse(plain, r.render(ref).value());
                EXPECT_LT(rmse(rolled, turned), 1.5 * err) << "mode " << static_cast<int>(m);
                EXPECT_LT(err, 1.25 * err_plain) << "mode " << static_cast<int>(m);
            }
        }
}

TEST(RenderCamera, AnglesOfAFrameRoundTrip) {
    for (double az : {-170.0, -30.0, 0.0, 45.0, 150.0})
        for (double el : {-89.0, -20.0, 0.0, 35.0, 89.0})
            for (double roll : {-120.0, 0.0, 90.0, 180.0}) {
                Camera c;
                c.azimuth_deg = az;
                c.elevation_deg = el;
                c.roll_deg = roll;
                const CameraAxes a = camera_axes(c);
                const CameraAxes b = camera_axes(camera_with_axes(a.d, a.right));
                expect_near(b.d, a.d, "d");
                expect_near(b.right, a.right, "right");
                expect_near(b.up, a.up, "up");
            }
}

TEST(RenderCamera, FlatAxisIsTheOnlyAxisOfOneVoxel) {
    EXPECT_EQ(flat_axis({5, 4, 1}), 2);
    EXPECT_EQ(flat_axis({1, 4, 3}), 0);
    EXPECT_EQ(flat_axis({5, 1, 3}), 1);
    EXPECT_FALSE(flat_axis({5, 4, 2}).has_value());
    EXPECT_FALSE(flat_axis({5, 1, 1}).has_value());  // a line
    EXPECT_FALSE(flat_axis({1, 1, 1}).has_value());  // a point
}

TEST(RenderCamera, ImageViewerAndFacingFrames) {
    Spec s;
    s.dims = {6, 5, 4};
    // A volume: r = +x, u = -y, d = -z turned 30 about u and tilted 20 towards u.
    const double a = 30 * M_PI / 180, e = 20 * M_PI / 180;
    const CameraAxes v = camera_axes(image_view(s, 30, 20, 64, 64));
    expect_near(v.d, {std::sin(a) * std::cos(e), -std::sin(e), -std::cos(a) * std::cos(e)}, "d");
    expect_near(v.right, {std::cos(a), 0, std::sin(a)}, "right");
    const Camera c = image_view(s, 30, 20, 64, 64);
    EXPECT_NEAR(c.azimuth_deg, 150, 1e-9);
    EXPECT_NEAR(c.elevation_deg, -20, 1e-9);
    EXPECT_NEAR(std::abs(c.roll_deg), 180, 1e-9);
    EXPECT_EQ(c.scale, 0);
    // 2-D volumes face-on: the other two axes as columns and rows, in file order.
    struct Case {
        std::array<std::uint64_t, 3> dims;
        V right, up;
    };
    for (const Case& k : {Case{{6, 5, 1}, axis(0), axis(1, -1)}, Case{{6, 1, 5}, axis(0), axis(2, -1)},
                          Case{{1, 6, 5}, axis(1), axis(2, -1)}}) {
        s.dims = k.dims;
        const CameraAxes f = camera_axes(image_view(s, 0, 0, 64, 64));
        expect_near(f.right, k.right, "right");
        expect_near(f.up, k.up, "up");
        // render's default looks along the flat axis too (render's own conventions).
        const CameraAxes g = camera_axes(facing_view(k.dims));
        const int flat = *flat_axis(k.dims);
        EXPECT_NEAR(std::abs(g.d[static_cast<std::size_t>(flat)]), 1, 1e-12);
    }
    EXPECT_EQ(facing_view({6, 5, 4}).azimuth_deg, 0);
    EXPECT_EQ(facing_view({6, 5, 4}).elevation_deg, 0);
    // The scale fits the sheet: 11 x 3 mm seen in a 2:1 image.
    s.dims = {12, 4, 1};
    EXPECT_DOUBLE_EQ(image_view(s, 0, 0, 64, 32).scale, 2.75);  // max(1.5, 5.5 * 32 / 64)
}

TEST(RenderSheet, FlatAlongZIsItsImageInEveryMode) {
    expect_face_on_in_every_mode(sheet({13, 9, 1}), 32, 32);
    expect_face_on_in_every_mode(sheet({7, 11, 1}, {0.7, 1.3, 2}), 40, 24);  // anisotropic, not square
}

TEST(RenderSheet, FlatAlongXOrYIsItsImageInEveryMode) {
    expect_face_on_in_every_mode(sheet({1, 10, 7}), 32, 32);
    expect_face_on_in_every_mode(sheet({9, 1, 6}), 32, 32);
}

TEST(RenderSheet, ARampShowsMonotoneBrightness) {
    // The histogram TF (the default of thumb and render): brightness follows the values.
    Spec s;
    s.dims = {32, 4, 1};
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint8_t>(0);
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint8_t>(i % 32 * 8);
    Renderer r(v);
    for (Mode m : all_modes) {
        Options o;
        o.mode = m;
        o.width = o.height = 64;
        o.tf = default_transfer_function(v);
        o.camera = facing_view(s.dims);  // render's default: +x right as well
        const Image img = r.render(o).value();
        const int row = 32;
        float prev = 0;
        for (int c = 0; c < 64; ++c) {
            EXPECT_GE(img.pixel(c, row)[0], prev - 1e-6f) << c;
            prev = img.pixel(c, row)[0];
        }
        EXPECT_GT(prev, 0.95f) << "the top values near full brightness, mode " << static_cast<int>(m);
    }
}

TEST(RenderSheet, ObliqueEdgeOnPerspectiveClipAndProbe) {
    const Volume v = sheet({16, 16, 1});
    Renderer r(v);
    Options o = rt::view(Mode::shearwarp, 30, 20, 32, grey(v.spec));
    const Image oblique = r.render(o).value();
    EXPECT_GT(rt::mean_alpha(oblique), 0.05);
    for (Mode m : all_modes) {  // one path: every mode the same picture
        o.mode = m;
        EXPECT_EQ(rt::max_abs_diff(r.render(o).value(), oblique), 0);
    }
    o.camera.azimuth_deg = 90;  // edge-on
    o.camera.elevation_deg = 0;
    EXPECT_EQ(rt::mean_alpha(r.render(o).value()), 0);

    o.camera = Camera{};
    o.camera.distance = 40;
    o.camera.fov_deg = 30;
    const Image persp = r.render(o).value();
    EXPECT_GT(rt::mean_alpha(persp), 0.05);
    o.camera.distance = -40;  // the sheet behind the eye
    EXPECT_EQ(rt::mean_alpha(r.render(o).value()), 0);

    o.camera = Camera{};
    const Image whole = r.render(o).value();
    o.clip = ClipPlane{{1, 0, 0}, 0, true};  // x > 0 removed: the right half
    const Image half = r.render(o).value();
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            if (x >= 16) EXPECT_EQ(half.pixel(x, y)[3], 0) << x << "," << y;
            else EXPECT_EQ(half.pixel(x, y)[3], whole.pixel(x, y)[3]) << x << "," << y;
        }
    o.clip.reset();
    o.probe = Probe{{-20, -20, 1}, {20, 20, 3}};  // misses the plane z = 0
    EXPECT_EQ(rt::mean_alpha(r.render(o).value()), 0);
    o.probe = Probe{{-20, -20, -1}, {0, 20, 1}};
    EXPECT_EQ(rt::max_abs_diff(r.render(o).value(), half), 0);
}

TEST(RenderSheet, ColourImageShowsTheDataColour) {
    Spec s;
    s.dims = {8, 8, 1};
    s.set_channels(3);
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint8_t>(0);
    for (std::size_t i = 0; i < 64; ++i) {
        p[3 * i] = 255;                                     // red everywhere
        p[3 * i + 1] = static_cast<std::uint8_t>(i % 8 * 32);  // green along x
        p[3 * i + 2] = 0;
    }
    Renderer r(v);
    Options o;
    o.width = o.height = 16;
    TransferFunction opaque;
    opaque.widgets.push_back({"ramp", Ramp{.pos = 0.5f, .width = 2.0f, .opacity = 0.3f}});  // flat over [0, 1]
    o.tf = opaque;
    o.camera = image_view(s, 0, 0, 16, 16);
    const Image img = r.render(o).value();
    // The opacity of channel 0 (red, 255 everywhere) is the TF's largest: full.
    for (int c = 0; c < 16; ++c) {
        const float* px = img.pixel(c, 8);
        EXPECT_NEAR(px[3], 1, 1e-6) << c;
        EXPECT_NEAR(px[0], 1, 1e-6) << c;
        EXPECT_NEAR(px[2], 0, 1e-6) << c;
        // green along x as in the data: 32 per voxel, the fitted view spans 7 voxels in 16 pixels
        EXPECT_NEAR(px[1], ((c + 0.5) / 16 * 7) * 32 / 255, 1e-5) << c;
    }
}

// The marker at voxel (0, 0, 0) (first row, first column, first slice) appears
// at the top left of the image viewer's view, of a volume and of an image.
TEST(RenderSheet, FirstRowAndColumnAtTheTopLeftOfTheImageView) {
    for (std::uint64_t nz : {1u, 12u}) {
        Spec s;
        s.dims = {12, 12, nz};
        Volume v = Volume::allocate(s);
        auto p = v.samples<std::uint8_t>(0);
        std::fill(p.begin(), p.end(), std::uint8_t{0});
        for (std::uint64_t z = 0; z < std::min<std::uint64_t>(nz, 3); ++z)
            for (int y = 0; y < 3; ++y)
                for (int x = 0; x < 3; ++x) p[(z * 12 + y) * 12 + x] = 255;
        Renderer r(v);
        Options o;
        o.width = o.height = 48;
        o.tf = grey(s);
        o.camera = nz == 1 ? image_view(s, 0, 0, 48, 48) : image_view(s, 30, 20, 48, 48);
        const Image img = r.render(o).value();
        double sum = 0, cx = 0, cy = 0;
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 48; ++x) {
                const double a = img.pixel(x, y)[3];
                sum += a;
                cx += a * x;
                cy += a * y;
            }
        ASSERT_GT(sum, 0) << nz;
        EXPECT_LT(cx / sum, 20) << "marker on the left, nz " << nz;
        EXPECT_LT(cy / sum, 20) << "marker at the top, nz " << nz;
    }
}

// --- 2-D inputs read from files ------------------------------------------------

TEST(RenderSheet, OnePgmImage) {
    TempDir dir;
    const std::string path = (dir / "ramp.pgm").string();
    {
        std::ofstream f(path, std::ios::binary);
        f << "P5\n9 6\n255\n";
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 9; ++x) f.put(static_cast<char>(x * 25 + y * 7));
    }
    auto v = volio::read(path);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    ASSERT_EQ(v->spec.dims, (std::array<std::uint64_t, 3>{9, 6, 1}));
    expect_face_on_in_every_mode(*v, 36, 24);
}

TEST(RenderSheet, OneSliceXvfAndAvf) {
    TempDir dir;
    const Volume v = sheet({10, 7, 1}, {0.5, 0.8, 3});
    for (const char* name : {"one.xvf", "one.avf"}) {
        const FormatInfo* f = find_format(std::string(name).substr(4));
        if (!f || !f->make_writer || !f->make_reader) continue;
        const std::string path = (dir / name).string();
        ASSERT_TRUE(volio::write(v, path).ok()) << name;
        auto back = volio::read(path);
        ASSERT_TRUE(back.ok()) << back.error().to_string();
        expect_face_on_in_every_mode(*back, 32, 32);
    }
}

TEST(RenderSheet, OneDicomSlice) {
    TempDir dir;
    const std::string path = (dir / "slice.dcm").string();
    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    char uid[100];
    ds->putAndInsertString(DCM_SOPClassUID, UID_CTImageStorage);
    ds->putAndInsertString(DCM_SOPInstanceUID, dcmGenerateUniqueIdentifier(uid));
    ds->putAndInsertString(DCM_StudyInstanceUID, "1.2.826.0.1.3680043.9.9999.200");
    ds->putAndInsertString(DCM_SeriesInstanceUID, "1.2.826.0.1.3680043.9.9999.201");
    ds->putAndInsertString(DCM_Modality, "CT");
    ds->putAndInsertString(DCM_InstanceNumber, "1");
    const Uint16 nx = 11, ny = 7;
    ds->putAndInsertUint16(DCM_Rows, ny);
    ds->putAndInsertUint16(DCM_Columns, nx);
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
    ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
    ds->putAndInsertUint16(DCM_BitsAllocated, 16);
    ds->putAndInsertUint16(DCM_BitsStored, 16);
    ds->putAndInsertUint16(DCM_HighBit, 15);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
    ds->putAndInsertString(DCM_ImagePositionPatient, "0\\0\\0");
    ds->putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\1\\0");
    ds->putAndInsertString(DCM_PixelSpacing, "0.9\\0.6");  // rows (y), columns (x)
    std::vector<Uint16> px(std::size_t{nx} * ny);
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<Uint16>(i % nx * 5000 + i / nx * 900);
    ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
    ASSERT_TRUE(ff.saveFile(path.c_str(), EXS_LittleEndianExplicit).good());
    auto v = volio::read(path);
    if (!v.ok() && v.error().code == Errc::unknown_format) GTEST_SKIP() << "no DICOM reader: " << v.error().to_string();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    ASSERT_EQ(v->spec.dims, (std::array<std::uint64_t, 3>{11, 7, 1}));
    expect_face_on_in_every_mode(*v, 32, 32);
}

}  // namespace
