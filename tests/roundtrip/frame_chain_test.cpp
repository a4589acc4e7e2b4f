// The anatomical frame (Spec::frame, issue 23 §3): readers record the frame of
// their numbers, writers convert to what their format states, and an oblique
// DICOM series taken DICOM -> NIfTI -> Nrrd -> MetaImage -> XVF keeps every
// voxel's LPS position within 1e-4 mm. A Nrrd in RAS goes the same way.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

#include "dicom_series_writer.h"
#include "formats/metaimage/metaimage.h"
#include "test_support.h"
#include "volio/compare.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::Frame;
using volio::Spec;
using volio::test::TempDir;

std::array<double, 3> unit(std::array<double, 3> v) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    return {v[0] / n, v[1] / n, v[2] / n};
}

// An oblique series: rows and columns turned off every patient axis.
volio::test::SeriesGeometry oblique() {
    volio::test::SeriesGeometry g;
    g.cols = 6, g.rows = 5, g.slices = 4;
    g.col_spacing = 0.5, g.row_spacing = 0.75, g.slice_spacing = 2.5;
    g.row_dir = unit({0.9, 0.3, -0.2});
    // The column: square to the row, mostly along -z (a coronal-ish oblique plane).
    const std::array<double, 3> c0{0.1, 0.2, -1.0};
    const double k = c0[0] * g.row_dir[0] + c0[1] * g.row_dir[1] + c0[2] * g.row_dir[2];
    g.col_dir = unit({c0[0] - k * g.row_dir[0], c0[1] - k * g.row_dir[1], c0[2] - k * g.row_dir[2]});
    g.centre = {-31.25, 12.5, 47.0};
    return g;
}

// The position of voxel (i, j, k) in LPS.
std::array<double, 3> world_lps(Spec s, double i, double j, double k) {
    EXPECT_TRUE(volio::is_patient(s.frame)) << volio::frame_name(s.frame);
    volio::convert_frame(s, Frame::lps);
    const double idx[3] = {i, j, k};
    std::array<double, 3> p = s.position;
    for (int a = 0; a < 3; ++a)
        for (int w = 0; w < 3; ++w)
            p[w] += s.orientation[3 * a + w] * s.spacing[a] * (idx[a] - (static_cast<double>(s.dims[a]) - 1) / 2);
    return p;
}

void expect_same_world(const Spec& a, const Spec& b, double tol) {
    ASSERT_EQ(a.dims, b.dims);
    double worst = 0;
    for (std::uint64_t k = 0; k < a.dims[2]; ++k)
        for (std::uint64_t j = 0; j < a.dims[1]; ++j)
            for (std::uint64_t i = 0; i < a.dims[0]; ++i) {
                const auto p = world_lps(a, i, j, k), q = world_lps(b, i, j, k);
                for (int w = 0; w < 3; ++w) worst = std::max(worst, std::fabs(p[w] - q[w]));
            }
    EXPECT_LE(worst, tol);
}

void write_text(const fs::path& p, const std::string& s) {
    std::vector<std::byte> b(s.size());
    std::memcpy(b.data(), s.data(), s.size());
    volio::test::write_file_bytes(p, b);
}

std::string text_of(const fs::path& p) {
    const auto b = volio::test::read_file_bytes(p);
    return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}

volio::Volume write_read(const volio::Volume& v, const fs::path& p) {
    auto w = volio::write(v, p.string());
    EXPECT_TRUE(w) << p << ": " << (w ? "" : w.error().to_string());
    auto r = volio::read(p.string());
    EXPECT_TRUE(r) << p << ": " << (r ? "" : r.error().to_string());
    return r ? std::move(*r) : volio::Volume{};
}

TEST(AnatomicalFrame, NamesAndConversion) {
    for (Frame f : {Frame::none, Frame::lps, Frame::ras, Frame::las, Frame::scanner})
        EXPECT_EQ(volio::parse_frame(volio::frame_name(f)), f);
    EXPECT_FALSE(volio::parse_frame("lps"));
    Spec s;
    s.frame = Frame::lps;
    s.position = {1, 2, 3};
    s.orientation = {0, 1, 0, -1, 0, 0, 0, 0, 1};
    volio::convert_frame(s, Frame::ras);
    EXPECT_EQ(s.frame, Frame::ras);
    EXPECT_EQ(s.position, (std::array<double, 3>{-1, -2, 3}));
    EXPECT_EQ(s.orientation, (std::array<double, 9>{0, -1, 0, 1, 0, 0, 0, 0, 1}));
    EXPECT_FALSE(std::signbit(s.orientation[6]));  // zeros stay +0
    volio::convert_frame(s, Frame::las);
    EXPECT_EQ(s.position, (std::array<double, 3>{1, -2, 3}));
    // Not between a patient frame and another.
    Spec n = s;
    volio::convert_frame(n, Frame::scanner);
    EXPECT_EQ(n.frame, Frame::las);
    EXPECT_EQ(n.position, s.position);
}

TEST(AnatomicalFrame, MetaImageCodesAreItksFromLetters) {
    using volio::metaimage::anatomical_code;
    EXPECT_EQ(anatomical_code({1, 0, 0, 0, 1, 0, 0, 0, 1}), "RAI");  // LPS's own axes
    EXPECT_EQ(anatomical_code({-1, 0, 0, 0, -1, 0, 0, 0, 1}), "LPI");  // RAS's
    EXPECT_EQ(anatomical_code({0, 1, 0, 0, 0, -1, 1, 0, 0}), "ASR");   // a sagittal series
    // Rows at 45 degrees do not share an axis.
    const double h = std::sqrt(0.5);
    EXPECT_EQ(anatomical_code({h, h, 0, -h, h, 0, 0, 0, 1}).size(), 3u);
    EXPECT_NE(anatomical_code({h, h, 0, -h, h, 0, 0, 0, 1}).substr(0, 2), "RR");
    EXPECT_TRUE(volio::metaimage::is_anatomical_code("RAI", 3));
    EXPECT_TRUE(volio::metaimage::is_anatomical_code("rai?", 3));
    EXPECT_FALSE(volio::metaimage::is_anatomical_code("RLI", 3));
    EXPECT_FALSE(volio::metaimage::is_anatomical_code("??", 2));
}

TEST(AnatomicalFrame, DicomNiftiNrrdMetaImageXvfKeepEveryVoxelsPosition) {
    TempDir dir;
    const auto g = oblique();
    ASSERT_TRUE(volio::test::write_dicom_series(dir / "dicom", g, [](int c, int r, int k) {
        return static_cast<std::uint16_t>(1000 * k + 50 * r + c);
    }));
    auto dicom = volio::read((dir / "dicom").string());
    ASSERT_TRUE(dicom) << dicom.error().to_string();
    EXPECT_EQ(dicom->spec.frame, Frame::lps);
    // The reader's geometry is the series' own.
    for (int c : {0, 5})
        for (int k : {0, 3}) {
            const auto p = world_lps(dicom->spec, c, 4, k), q = g.at(c, 4, k);
            for (int w = 0; w < 3; ++w) EXPECT_NEAR(p[w], q[w], 1e-6);
        }

    auto nifti = write_read(*dicom, dir / "a.nii");
    EXPECT_EQ(nifti.spec.frame, Frame::lps);
    auto nrrd = write_read(nifti, dir / "b.nrrd");
    EXPECT_EQ(nrrd.spec.frame, Frame::lps);
    EXPECT_NE(text_of(dir / "b.nrrd").find("\nspace: left-posterior-superior\n"), std::string::npos);
    auto mha = write_read(nrrd, dir / "c.mha");
    EXPECT_EQ(mha.spec.frame, Frame::lps);
    const std::string code = volio::metaimage::anatomical_code(dicom->spec.orientation);
    EXPECT_NE(text_of(dir / "c.mha").find("\nAnatomicalOrientation = " + code + "\n"), std::string::npos);
    auto xvf = write_read(mha, dir / "d.xvf");
    EXPECT_EQ(xvf.spec.frame, Frame::lps);

    expect_same_world(dicom->spec, xvf.spec, 1e-4);
    EXPECT_TRUE(volio::test::same_voxels(*dicom, xvf));
    const auto report = volio::compare_volumes(*dicom, xvf, volio::CompareOptions{});
    ASSERT_TRUE(report);
    EXPECT_TRUE(report->problems.empty()) << report->problems.front();
}

TEST(AnatomicalFrame, RasNrrdIsConvertedWhereTheFormatStatesLps) {
    TempDir dir;
    const fs::path src = dir / "ras.nhdr";
    volio::test::write_file_bytes(dir / "ras.raw", std::vector<std::byte>(4 * 3 * 2, std::byte{7}));
    write_text(src,
                            "NRRD0004\ntype: uint8\ndimension: 3\nspace: RAS\nsizes: 4 3 2\n"
                            "space directions: (0,0.5,0) (-0.75,0,0) (0,0,2)\nkinds: domain domain domain\n"
                            "encoding: raw\nspace origin: (10,-20,30)\ndata file: ras.raw\n");
    auto ras = volio::read(src.string());
    ASSERT_TRUE(ras) << ras.error().to_string();
    EXPECT_EQ(ras->spec.frame, Frame::ras);
    // The reader keeps the file's numbers: the origin is the first voxel's, in RAS.
    {
        Spec s = ras->spec;
        double first[3];
        for (int w = 0; w < 3; ++w) {
            first[w] = s.position[w];
            for (int a = 0; a < 3; ++a)
                first[w] -= s.orientation[3 * a + w] * s.spacing[a] * (static_cast<double>(s.dims[a]) - 1) / 2;
        }
        EXPECT_NEAR(first[0], 10, 1e-12);
        EXPECT_NEAR(first[1], -20, 1e-12);
        EXPECT_NEAR(first[2], 30, 1e-12);
    }
    // Nrrd and XVF state RAS; MetaImage and NIfTI (read as LPS) convert.
    auto nrrd = write_read(*ras, dir / "a.nrrd");
    EXPECT_EQ(nrrd.spec.frame, Frame::ras);
    EXPECT_NE(text_of(dir / "a.nrrd").find("\nspace: right-anterior-superior\n"), std::string::npos);
    EXPECT_EQ(nrrd.spec.position, ras->spec.position);
    auto xvf = write_read(nrrd, dir / "b.xvf");
    EXPECT_EQ(xvf.spec.frame, Frame::ras);
    EXPECT_EQ(xvf.spec.orientation, ras->spec.orientation);
    auto mha = write_read(xvf, dir / "c.mha");
    EXPECT_EQ(mha.spec.frame, Frame::lps);
    EXPECT_NEAR(mha.spec.position[0], -ras->spec.position[0], 1e-12);
    auto nii = write_read(mha, dir / "d.nii.gz");
    EXPECT_EQ(nii.spec.frame, Frame::lps);
    expect_same_world(ras->spec, nii.spec, 1e-4);

    // compare_volumes compares the geometry in one frame: RAS against LPS agrees,
    // a frame named wrong does not.
    auto report = volio::compare_volumes(*ras, nii, volio::CompareOptions{});
    ASSERT_TRUE(report);
    EXPECT_TRUE(report->problems.empty()) << report->problems.front();
    volio::Volume wrong = write_read(nii, dir / "e.xvf");
    wrong.spec.frame = Frame::ras;  // LPS numbers called RAS
    report = volio::compare_volumes(*ras, wrong, volio::CompareOptions{});
    ASSERT_TRUE(report);
    EXPECT_FALSE(report->problems.empty());
}

TEST(AnatomicalFrame, FramesWithoutAPatientAndBadValues) {
    TempDir dir;
    volio::Volume v = volio::test::pattern_volume(3, 2, 2, 1, 1, volio::SampleType::u8, 1);
    v.spec.position = {1, 2, 3};
    // A scanner frame: Nrrd and XVF state it, NIfTI and MetaImage cannot (a drop, not a conversion).
    v.spec.frame = Frame::scanner;
    EXPECT_EQ(write_read(v, dir / "s.nrrd").spec.frame, Frame::scanner);
    EXPECT_NE(text_of(dir / "s.nrrd").find("\nspace: scanner-xyz\n"), std::string::npos);
    EXPECT_EQ(write_read(v, dir / "s.xvf").spec.frame, Frame::scanner);
    const volio::FormatInfo* nifti = volio::find_format("nifti");
    ASSERT_TRUE(nifti);
    const auto drops = nifti->make_writer()->drops(v.spec);
    EXPECT_NE(std::find(drops.begin(), drops.end(), "anatomical frame"), drops.end());
    // No frame: Nrrd names no space.
    v.spec.frame = Frame::none;
    EXPECT_EQ(write_read(v, dir / "n.nrrd").spec.frame, Frame::none);
    EXPECT_NE(text_of(dir / "n.nrrd").find("\nspace dimension: 3\n"), std::string::npos);
    // ITK's "??" (no anatomy) stays metadata and comes back.
    v.spec.metadata = {{"metaimage:AnatomicalOrientation", "???"}};
    auto mha = write_read(v, dir / "n.mha");
    EXPECT_EQ(mha.spec.frame, Frame::none);
    const auto kept = std::find_if(mha.spec.metadata.begin(), mha.spec.metadata.end(),
                                   [](const auto& kv) { return kv.first == "metaimage:AnatomicalOrientation"; });
    ASSERT_NE(kept, mha.spec.metadata.end());
    EXPECT_EQ(kept->second, "???");
}

}  // namespace
