// NIfTI round trips: every sample type, RGB24/RGBA32 and dim-5 channels, time
// steps, .nii/.nii.gz/.hdr+.img/.hdr.gz+.img.gz, NIfTI-1 and -2, both byte
// orders, with geometry (LPS in the model, RAS in the file), rescale and window;
// a big-endian file made by hand; and nibabel reads what volio wrote with the
// same array and affine.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "codecs/endian.h"
#include "formats/nifti/nifti.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::SampleType;
using volio::test::pattern_volume;
using volio::test::same_voxels;
using volio::test::TempDir;

volio::Volume geometry_volume(std::uint64_t frames, std::uint32_t channels, SampleType t) {
    volio::Volume v = pattern_volume(7, 5, 3, frames, channels, t, 11);
    v.spec.spacing = {0.5, 1.25, 3.0};
    v.spec.position = {-12.5, 4.0, 100.25};
    const double c = 0.8660254037844386, s = 0.5;  // 30 degrees about z
    v.spec.orientation = {c, s, 0, -s, c, 0, 0, 0, 1};
    if (frames > 1) v.spec.frame_duration = 2.5;
    return v;
}

void expect_same_geometry(const volio::Spec& a, const volio::Spec& b) {
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(a.spacing[i], b.spacing[i], 1e-6);
        EXPECT_NEAR(a.position[i], b.position[i], 1e-4);
    }
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(a.orientation[i], b.orientation[i], 1e-6) << i;
    EXPECT_EQ(a.frames, b.frames);
    if (a.frames > 1) {
        EXPECT_NEAR(a.frame_duration, b.frame_duration, 1e-6);
    }
}

std::string meta(const volio::Spec& s, const std::string& k) {
    for (const auto& [mk, mv] : s.metadata)
        if (mk == k) return mv;
    return "";
}

// The RAS affine (3x4, row-major) NIfTI should state for the model's geometry.
std::array<double, 12> ras_affine(const volio::Spec& s) {
    std::array<double, 12> a{};
    const double flip[3] = {-1, -1, 1};
    for (int j = 0; j < 3; ++j) {
        double o = s.position[j];
        for (int i = 0; i < 3; ++i) {
            a[4 * j + i] = flip[j] * s.orientation[3 * i + j] * s.spacing[i];
            o -= s.orientation[3 * i + j] * s.spacing[i] * (static_cast<double>(s.dims[i]) - 1) / 2;
        }
        a[4 * j + 3] = flip[j] * o;
    }
    return a;
}

TEST(NiftiLayout, StructsMatchNifti1AndNifti2Headers) {
    using volio::nifti::Header1;
    using volio::nifti::Header2;
    EXPECT_EQ(sizeof(Header1), 348u);
    EXPECT_EQ(sizeof(Header2), 540u);
    // Offsets as nifti1.h / nifti2.h (and the NIfTI-1 and -2 documents) give them.
    EXPECT_EQ(offsetof(Header1, dim), 40u);
    EXPECT_EQ(offsetof(Header1, datatype), 70u);
    EXPECT_EQ(offsetof(Header1, pixdim), 76u);
    EXPECT_EQ(offsetof(Header1, vox_offset), 108u);
    EXPECT_EQ(offsetof(Header1, scl_slope), 112u);
    EXPECT_EQ(offsetof(Header1, xyzt_units), 123u);
    EXPECT_EQ(offsetof(Header1, cal_max), 124u);
    EXPECT_EQ(offsetof(Header1, descrip), 148u);
    EXPECT_EQ(offsetof(Header1, qform_code), 252u);
    EXPECT_EQ(offsetof(Header1, quatern_b), 256u);
    EXPECT_EQ(offsetof(Header1, srow_x), 280u);
    EXPECT_EQ(offsetof(Header1, intent_name), 328u);
    EXPECT_EQ(offsetof(Header1, magic), 344u);
    EXPECT_EQ(offsetof(Header2, magic), 4u);
    EXPECT_EQ(offsetof(Header2, datatype), 12u);
    EXPECT_EQ(offsetof(Header2, dim), 16u);
    EXPECT_EQ(offsetof(Header2, pixdim), 104u);
    EXPECT_EQ(offsetof(Header2, vox_offset), 168u);
    EXPECT_EQ(offsetof(Header2, descrip), 240u);
    EXPECT_EQ(offsetof(Header2, qform_code), 344u);
    EXPECT_EQ(offsetof(Header2, srow_x), 400u);
    EXPECT_EQ(offsetof(Header2, slice_code), 496u);
    EXPECT_EQ(offsetof(Header2, intent_name), 508u);
    EXPECT_EQ(offsetof(Header2, dim_info), 524u);
}

struct Variant {
    std::string name;
    volio::FormatOptions options;
};
const Variant kVariants[] = {
    {"a.nii", {}},
    {"b.nii.gz", {}},
    {"c.hdr", {}},
    {"d.hdr.gz", {}},
    {"e.nii", {{"endian", "big"}}},
    {"f.nii", {{"version", "2"}}},
    {"g.nii.gz", {{"version", "2"}, {"endian", "big"}}},
};

TEST(NiftiRoundTrip, EveryTypeEveryContainerBothByteOrders) {
    TempDir dir;
    for (SampleType t : volio::all_sample_types)
        for (const Variant& var : kVariants) {
            SCOPED_TRACE(std::string(volio::sample_type_name(t)) + " " + var.name);
            volio::Volume v = geometry_volume(2, 1, t);
            const fs::path p = dir / var.name;
            volio::WriteOptions wo;
            wo.options = var.options;
            ASSERT_TRUE(volio::write(v, p.string(), wo)) << p;
            auto back = volio::read(p.string());
            ASSERT_TRUE(back) << back.error().message;
            EXPECT_TRUE(same_voxels(v, *back));
            expect_same_geometry(v.spec, back->spec);
            EXPECT_EQ(back->spec.compression, var.name.ends_with(".gz") ? "gzip" : "none");
        }
}

TEST(NiftiRoundTrip, ChannelsRgbAndDim5) {
    TempDir dir;
    for (std::uint32_t c : {3u, 4u, 2u})
        for (SampleType t : {SampleType::u8, SampleType::f32})
            for (const char* name : {"x.nii", "x.nii.gz", "x.hdr"}) {
                SCOPED_TRACE(std::to_string(c) + " channels " + volio::sample_type_name(t) + " " + name);
                volio::Volume v = geometry_volume(3, c, t);
                const fs::path p = dir / name;
                ASSERT_TRUE(volio::write(v, p.string()));
                auto back = volio::read(p.string());
                ASSERT_TRUE(back) << back.error().message;
                EXPECT_TRUE(same_voxels(v, *back));
                // Frames read out of order (gzip restarts, dim-5 planes gathered).
                auto ov = volio::open(p.string());
                ASSERT_TRUE(ov);
                auto last = ov->read_frames(2, 1);
                ASSERT_TRUE(last);
                auto first = ov->read_frames(0, 1);
                ASSERT_TRUE(first);
                EXPECT_EQ(0, std::memcmp(last->frames[0].data(), v.frames[2].data(), v.frames[2].size()));
                EXPECT_EQ(0, std::memcmp(first->frames[0].data(), v.frames[0].data(), v.frames[0].size()));
            }
}

TEST(NiftiRoundTrip, ImgOpensThroughItsHeader) {
    TempDir dir;
    volio::Volume v = geometry_volume(1, 1, SampleType::i16);
    ASSERT_TRUE(volio::write(v, (dir / "pair.img").string()));
    EXPECT_TRUE(fs::exists(dir / "pair.hdr"));
    EXPECT_EQ(fs::file_size(dir / "pair.hdr"), 348u);
    EXPECT_EQ(fs::file_size(dir / "pair.img"), v.frames[0].size());
    auto back = volio::read((dir / "pair.img").string());
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_TRUE(same_voxels(v, *back));
}

TEST(NiftiRoundTrip, RescaleWindowDescripAndCodes) {
    TempDir dir;
    volio::Volume v = geometry_volume(1, 1, SampleType::i16);
    v.spec.rescale = volio::Rescale{2.0, -1024.0};
    v.spec.window = volio::Window{40.0, 400.0};
    v.spec.metadata = {{"nifti:descrip", "made by the round-trip test"}, {"nifti:sform_code", "2"},
                       {"nifti:qform_code", "1"}, {"nifti:intent_name", "label"}};
    ASSERT_TRUE(volio::write(v, (dir / "r.nii").string()));
    auto back = volio::read((dir / "r.nii").string());
    ASSERT_TRUE(back);
    ASSERT_TRUE(back->spec.rescale);
    EXPECT_EQ(back->spec.rescale->slope, 2.0);
    EXPECT_EQ(back->spec.rescale->intercept, -1024.0);
    ASSERT_TRUE(back->spec.window);
    EXPECT_EQ(back->spec.window->center, 40.0);
    EXPECT_EQ(back->spec.window->width, 400.0);
    EXPECT_TRUE(same_voxels(v, *back));  // stored values unchanged
    EXPECT_EQ(meta(back->spec, "nifti:descrip"), "made by the round-trip test");
    EXPECT_EQ(meta(back->spec, "nifti:sform_code"), "2");
    EXPECT_EQ(meta(back->spec, "nifti:qform_code"), "1");
    EXPECT_EQ(meta(back->spec, "nifti:intent_name"), "label");
}

// Appends `v` to `out` big-endian.
template <class T>
void put_be(std::vector<std::byte>& out, std::size_t at, T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::little) std::reverse(b, b + sizeof(T));
    std::memcpy(out.data() + at, b, sizeof(T));
}

// A NIfTI-1 file written byte by byte, big-endian: 3x2x2 int16, sform only
// (qform_code 0), spacing in micrometres, a scl_slope, one extension.
TEST(NiftiRead, BigEndianFileWrittenByHand) {
    std::vector<std::byte> f(352 + 16 + 24, std::byte{0});
    put_be<std::int32_t>(f, 0, 348);
    const std::int16_t dim[8] = {3, 3, 2, 2, 1, 1, 1, 1};
    for (int i = 0; i < 8; ++i) put_be<std::int16_t>(f, 40 + 2 * i, dim[i]);
    put_be<std::int16_t>(f, 70, 4);   // int16
    put_be<std::int16_t>(f, 72, 16);  // bitpix
    const float pixdim[8] = {1, 500, 250, 2000, 0, 0, 0, 0};
    for (int i = 0; i < 8; ++i) put_be<float>(f, 76 + 4 * i, pixdim[i]);
    put_be<float>(f, 108, 368);  // vox_offset: after a 16-byte extension
    put_be<float>(f, 112, 0.5f);
    put_be<float>(f, 116, 10.0f);
    f[123] = std::byte{3};  // micrometres
    put_be<std::int16_t>(f, 254, 1);  // sform_code
    // sform (RAS, micrometres): x to the Left, y Anterior, z Superior; origin (1000, -2000, 3000).
    const float srow[12] = {-500, 0, 0, 1000, 0, 250, 0, -2000, 0, 0, 2000, 3000};
    for (int i = 0; i < 12; ++i) put_be<float>(f, 280 + 4 * i, srow[i]);
    std::memcpy(f.data() + 344, "n+1\0", 4);
    f[348] = std::byte{1};  // an extension follows
    put_be<std::int32_t>(f, 352, 16);  // esize
    put_be<std::int32_t>(f, 356, 6);   // ecode: comment
    std::memcpy(f.data() + 360, "hello!!\0", 8);
    for (int i = 0; i < 12; ++i) put_be<std::int16_t>(f, 368 + 2 * i, static_cast<std::int16_t>(i * 1000 - 3000));

    auto src = volio::memory_source(f, "big.nii");
    auto ov = volio::open(std::move(src));
    ASSERT_TRUE(ov) << ov.error().message;
    const volio::Spec& s = ov->spec;
    EXPECT_EQ(s.type, SampleType::i16);
    EXPECT_EQ(s.dims, (std::array<std::uint64_t, 3>{3, 2, 2}));
    EXPECT_DOUBLE_EQ(s.spacing[0], 0.5);
    EXPECT_DOUBLE_EQ(s.spacing[1], 0.25);
    EXPECT_DOUBLE_EQ(s.spacing[2], 2.0);
    // LPS: RAS x -> -x, y -> -y: axis x runs along +L (= +x in LPS), axis y along -P.
    const std::array<double, 9> orient{1, 0, 0, 0, -1, 0, 0, 0, 1};
    EXPECT_EQ(s.orientation, orient);
    // First voxel (LPS mm): (-1, 2, 3); centre = first + (1*0.5, -0.5*0.25, 0.5*2).
    EXPECT_DOUBLE_EQ(s.position[0], -1 + 0.5);
    EXPECT_DOUBLE_EQ(s.position[1], 2 - 0.125);
    EXPECT_DOUBLE_EQ(s.position[2], 3 + 1);
    ASSERT_TRUE(s.rescale);
    EXPECT_EQ(s.rescale->slope, 0.5);
    EXPECT_EQ(s.rescale->intercept, 10.0);
    auto v = ov->read_all();
    ASSERT_TRUE(v) << v.error().message;
    auto samples = v->samples<std::int16_t>(0);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(samples[i], i * 1000 - 3000);
    bool ext_note = false;
    for (const auto& n : ov->reader->notes()) ext_note |= n.code == "extensions-skipped";
    EXPECT_TRUE(ext_note);
}

// nibabel (Debian python3-nibabel) reads every variant with the same array and affine.
std::string system_python() {
    for (const char* p : {"/usr/bin/python3", "/usr/local/bin/python3"})
        if (fs::exists(p)) return p;
    return "";
}

TEST(NiftiNibabel, ReadsWhatVolioWrote) {
    const std::string py = system_python();
    if (py.empty()) GTEST_SKIP() << "no python3; skipping the nibabel check";
    auto probe = volio::test::run_program(py, {"-c", "import nibabel, numpy"});
    if (probe.exit_code != 0) GTEST_SKIP() << "nibabel is not installed (apt-get install python3-nibabel); skipping";
    TempDir dir;
    struct Case {
        std::string file;
        volio::Volume v;
        volio::FormatOptions options;
    };
    std::vector<Case> cases;
    int k = 0;
    for (SampleType t : volio::all_sample_types)
        for (const Variant& var : kVariants)
            cases.push_back({std::to_string(k++) + var.name, geometry_volume(2, 1, t), var.options});
    cases.push_back({"rgb.nii", geometry_volume(1, 3, SampleType::u8), {}});
    cases.push_back({"rgba.nii.gz", geometry_volume(2, 4, SampleType::u8), {}});
    cases.push_back({"vec.nii", geometry_volume(2, 2, SampleType::f32), {}});
    std::string script =
        "import sys, hashlib, nibabel as nib, numpy as np\n"
        "for p in sys.argv[1:]:\n"
        "    img = nib.load(p)\n"
        "    a = np.asanyarray(img.dataobj.get_unscaled())\n"
        "    if a.dtype.fields is None: a = a.astype(a.dtype.newbyteorder('='))\n"
        "    if a.ndim == 5: a = np.moveaxis(a, 4, 0)\n"  // components interleaved, as the model holds them
        "    print(p.rsplit('/', 1)[-1], hashlib.sha256(a.tobytes(order='F')).hexdigest(),"
        " ' '.join(repr(float(x)) for x in img.affine[:3].ravel()))\n";
    std::vector<std::string> args{"-c", script};
    for (Case& c : cases) {
        volio::WriteOptions wo;
        wo.options = c.options;
        ASSERT_TRUE(volio::write(c.v, (dir / c.file).string(), wo));
        args.push_back((dir / c.file).string());
    }
    auto r = volio::test::run_program(py, args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream lines(r.out);
    for (Case& c : cases) {
        SCOPED_TRACE(c.file);
        std::string name, sha;
        ASSERT_TRUE(lines >> name >> sha);
        EXPECT_EQ(name, c.file);
        // nibabel's array, x fastest (then time, then for dim 5 the components, moved first).
        std::vector<std::byte> all;
        for (const auto& f : c.v.frames) all.insert(all.end(), f.data(), f.data() + f.size());
        EXPECT_EQ(sha, volio::test::sha256_hex(all.data(), all.size()));
        const auto want = ras_affine(c.v.spec);
        for (int i = 0; i < 12; ++i) {
            double x = 0;
            ASSERT_TRUE(lines >> x);
            EXPECT_NEAR(x, want[i], 1e-4) << "affine element " << i;
        }
    }
}

}  // namespace

namespace {

// --rescale (the reader option rescale) applies scl_slope/scl_inter: int16 when
// integral and in range, else float32; the rescale is then gone from the spec.
TEST(NiftiRead, RescaleOptionAppliesSlopeAndIntercept) {
    TempDir dir;
    volio::Volume v = pattern_volume(4, 3, 2, 2, 1, SampleType::u8, 3);
    struct Case {
        volio::Rescale r;
        SampleType want;
    };
    for (const Case& c : {Case{{2.0, -100.0}, SampleType::i16}, Case{{0.5, 3.0}, SampleType::f32},
                          Case{{300.0, 0.0}, SampleType::f32}}) {
        v.spec.rescale = c.r;
        const fs::path p = dir / "s.nii.gz";
        ASSERT_TRUE(volio::write(v, p.string()));
        volio::ReadOptions ro;
        ro.options = {{"rescale", "1"}};
        auto back = volio::read(p.string(), ro);
        ASSERT_TRUE(back) << back.error().message;
        EXPECT_EQ(back->spec.type, c.want);
        EXPECT_FALSE(back->spec.rescale);
        for (std::size_t f = 0; f < 2; ++f) {
            auto in = v.samples<std::uint8_t>(f);
            for (std::size_t i = 0; i < in.size(); ++i) {
                const double want = c.r.slope * in[i] + c.r.intercept;
                if (c.want == SampleType::i16) EXPECT_EQ(back->samples<std::int16_t>(f)[i], static_cast<std::int16_t>(want));
                else EXPECT_EQ(back->samples<float>(f)[i], static_cast<float>(want));
            }
        }
        auto kept = volio::read(p.string());  // without the option: stored values and the rescale
        ASSERT_TRUE(kept);
        EXPECT_TRUE(same_voxels(v, *kept));
        ASSERT_TRUE(kept->spec.rescale);
        EXPECT_EQ(*kept->spec.rescale, c.r);
    }
}

}  // namespace
