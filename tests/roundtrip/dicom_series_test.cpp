// Series written here with DCMTK, then read back: shuffled file names and
// InstanceNumbers, a tilted orientation, odd spacing, rescale, explicit
// big-endian and 12 bits stored under junk high bits. Order, geometry and
// every voxel are checked; then gaps, tilt, time points, mixed sizes, several
// series in one folder, a DICOMDIR, and the compressed transfer syntaxes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dctk.h"

#include "../cli/cli_util.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using Vec = std::array<double, 3>;

Vec cross(const Vec& a, const Vec& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

std::string triple(const Vec& v) {
    char b[128];
    std::snprintf(b, sizeof b, "%.6f\\%.6f\\%.6f", v[0], v[1], v[2]);
    return b;
}

struct SeriesSpec {
    std::uint16_t nx = 7, ny = 5, nz = 6;
    Vec row{1, 0, 0}, col{0, 1, 0};
    Vec first{-12.5, 30.25, 7.0};
    double dx = 0.7, dy = 0.9, dz = 1.37;
    Vec shift{0, 0, 0};                  // extra per-slice offset (gantry tilt)
    std::vector<int> skip;               // slice indices left out (gaps)
    int time_points = 1;
    std::string uid = "1.2.826.0.1.3680043.9.9999.1";
    std::string number;                  // SeriesNumber; none when empty
    E_TransferSyntax xfer = EXS_BigEndianExplicit;
    bool junk_high_bits = true;          // 12 bits stored, bits 12..15 random
    bool trailing_padding = false;       // DataSetTrailingPadding after the pixel data
    std::uint32_t seed = 7;
};

// The stored (12-bit signed) value of voxel (x, y, z) at time t.
std::int16_t expected_value(const SeriesSpec& s, int x, int y, int z, int t) {
    int v = (x * 37 + y * 101 + z * 211 + t * 409 + static_cast<int>(s.seed) * 13) % 4096;
    return static_cast<std::int16_t>(v - 2048);
}

Vec normal_of(const SeriesSpec& s) { return cross(s.row, s.col); }

Vec position_of(const SeriesSpec& s, int z) {
    const Vec n = normal_of(s);
    Vec p = s.first;
    for (int i = 0; i < 3; ++i) p[static_cast<std::size_t>(i)] += z * (s.dz * n[static_cast<std::size_t>(i)] + s.shift[static_cast<std::size_t>(i)]);
    return p;
}

void write_slice(const SeriesSpec& s, const fs::path& file, int z, int t, int instance, std::mt19937& rng) {
    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    char uid[100];
    ds->putAndInsertString(DCM_SOPClassUID, UID_CTImageStorage);
    ds->putAndInsertString(DCM_SOPInstanceUID, dcmGenerateUniqueIdentifier(uid));
    ds->putAndInsertString(DCM_StudyInstanceUID, "1.2.826.0.1.3680043.9.9999.100");
    ds->putAndInsertString(DCM_SeriesInstanceUID, s.uid.c_str());
    if (!s.number.empty()) ds->putAndInsertString(DCM_SeriesNumber, s.number.c_str());
    ds->putAndInsertString(DCM_Modality, "CT");
    ds->putAndInsertString(DCM_PatientName, "Secret^Patient");
    ds->putAndInsertString(DCM_PatientID, "ID-12345");
    ds->putAndInsertString(DCM_SeriesDescription, "generated");
    ds->putAndInsertString(DCM_InstanceNumber, std::to_string(instance).c_str());
    ds->putAndInsertString(DCM_TemporalPositionIdentifier, std::to_string(t + 1).c_str());
    ds->putAndInsertUint16(DCM_Rows, s.ny);
    ds->putAndInsertUint16(DCM_Columns, s.nx);
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
    ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
    ds->putAndInsertUint16(DCM_BitsAllocated, 16);
    ds->putAndInsertUint16(DCM_BitsStored, 12);
    ds->putAndInsertUint16(DCM_HighBit, 11);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 1);
    ds->putAndInsertString(DCM_ImagePositionPatient, triple(position_of(s, z)).c_str());
    ds->putAndInsertString(DCM_ImageOrientationPatient, (triple(s.row) + "\\" + triple(s.col)).c_str());
    char ps[64];
    std::snprintf(ps, sizeof ps, "%.6f\\%.6f", s.dy, s.dx);  // row spacing (y), column spacing (x)
    ds->putAndInsertString(DCM_PixelSpacing, ps);
    ds->putAndInsertString(DCM_SliceThickness, "5");  // deliberately not the spacing
    ds->putAndInsertString(DCM_RescaleSlope, "2");
    ds->putAndInsertString(DCM_RescaleIntercept, "-1000");
    ds->putAndInsertString(DCM_WindowCenter, "40");
    ds->putAndInsertString(DCM_WindowWidth, "400");
    std::vector<Uint16> px(std::size_t{s.nx} * s.ny);
    for (int y = 0; y < s.ny; ++y)
        for (int x = 0; x < s.nx; ++x) {
            Uint16 v = static_cast<Uint16>(expected_value(s, x, y, z, t)) & 0x0FFF;
            if (s.junk_high_bits) v = static_cast<Uint16>(v | ((rng() & 0xF) << 12));
            px[static_cast<std::size_t>(y) * s.nx + static_cast<std::size_t>(x)] = v;
        }
    ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
    if (s.trailing_padding) {
        const Uint8 pad[6] = {0, 0, 0, 0, 0, 0};
        ds->putAndInsertUint8Array(DCM_DataSetTrailingPadding, pad, 6);
    }
    ASSERT_TRUE(ff.saveFile(file.c_str(), s.xfer).good()) << file;
}

// Writes the series into `dir`; file names are a shuffled permutation, so
// name order says nothing about position. Returns the files written.
std::vector<fs::path> write_series(const SeriesSpec& s, const fs::path& dir, const std::string& prefix = "im") {
    fs::create_directories(dir);
    std::mt19937 rng(s.seed);
    std::vector<std::pair<int, int>> images;  // z, t
    for (int t = 0; t < s.time_points; ++t)
        for (int z = 0; z < s.nz; ++z)
            if (std::find(s.skip.begin(), s.skip.end(), z) == s.skip.end()) images.emplace_back(z, t);
    std::vector<int> names(images.size());
    for (std::size_t i = 0; i < names.size(); ++i) names[i] = static_cast<int>(i);
    std::shuffle(names.begin(), names.end(), rng);
    std::vector<fs::path> files;
    for (std::size_t i = 0; i < images.size(); ++i) {
        char n[32];
        std::snprintf(n, sizeof n, "%s%03d.dcm", prefix.c_str(), names[i]);
        files.push_back(dir / n);
        // InstanceNumber runs against the position order: it must not be used.
        write_slice(s, files.back(), images[i].first, images[i].second,
                    static_cast<int>(images.size() - i), rng);
    }
    return files;
}

// A tilted, odd-spaced basis: rotations about z then x.
SeriesSpec tilted() {
    SeriesSpec s;
    const double a = 0.3, b = -0.45;
    s.row = {std::cos(a), std::sin(a), 0};
    s.col = {-std::sin(a) * std::cos(b), std::cos(a) * std::cos(b), std::sin(b)};
    return s;
}

void expect_voxels(const volio::Volume& v, const SeriesSpec& s) {
    ASSERT_EQ(v.spec.type, volio::SampleType::i16);
    for (int t = 0; t < s.time_points; ++t) {
        auto d = v.samples<std::int16_t>(static_cast<std::size_t>(t));
        for (int z = 0; z < s.nz; ++z)
            for (int y = 0; y < s.ny; ++y)
                for (int x = 0; x < s.nx; ++x) {
                    const std::size_t i = (static_cast<std::size_t>(z) * s.ny + static_cast<std::size_t>(y)) * s.nx +
                                          static_cast<std::size_t>(x);
                    ASSERT_EQ(d[i], expected_value(s, x, y, z, t)) << "x " << x << " y " << y << " z " << z << " t " << t;
                }
    }
}

bool has_note(const volio::OpenedVolume& ov, const std::string& code) {
    for (const auto& n : ov.reader->notes())
        if (n.code == code) return true;
    return false;
}

TEST(DicomSeries, ShuffledTiltedBigEndianSeriesReadsInPositionOrder) {
    volio::test::TempDir tmp;
    const SeriesSpec s = tilted();
    write_series(s, tmp.path());
    auto ov = volio::open(tmp.path().string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    const volio::Spec& sp = ov->spec;
    EXPECT_EQ(ov->format->name, "dicom");
    EXPECT_EQ(sp.dims, (std::array<std::uint64_t, 3>{s.nx, s.ny, s.nz}));
    EXPECT_EQ(sp.frames, 1u);
    EXPECT_NEAR(sp.spacing[0], s.dx, 1e-9);
    EXPECT_NEAR(sp.spacing[1], s.dy, 1e-9);
    EXPECT_NEAR(sp.spacing[2], s.dz, 1e-5);  // from the positions, not SliceThickness 5
    const Vec n = normal_of(s);
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(sp.orientation[static_cast<std::size_t>(i)], s.row[static_cast<std::size_t>(i)], 1e-6);
        EXPECT_NEAR(sp.orientation[static_cast<std::size_t>(3 + i)], s.col[static_cast<std::size_t>(i)], 1e-6);
        EXPECT_NEAR(sp.orientation[static_cast<std::size_t>(6 + i)], n[static_cast<std::size_t>(i)], 1e-6);
        const double centre = s.first[static_cast<std::size_t>(i)] + s.row[static_cast<std::size_t>(i)] * s.dx * (s.nx - 1) / 2 +
                              s.col[static_cast<std::size_t>(i)] * s.dy * (s.ny - 1) / 2 +
                              n[static_cast<std::size_t>(i)] * s.dz * (s.nz - 1) / 2;
        EXPECT_NEAR(sp.position[static_cast<std::size_t>(i)], centre, 1e-5) << i;
    }
    ASSERT_TRUE(sp.rescale.has_value());
    EXPECT_EQ(*sp.rescale, (volio::Rescale{2, -1000}));
    ASSERT_TRUE(sp.window.has_value());
    EXPECT_EQ(*sp.window, (volio::Window{40, 400}));
    EXPECT_EQ(sp.channels[0].range, (volio::Range{-2048, 2047}));
    for (const auto& [k, v] : sp.metadata) {
        EXPECT_NE(k, "dicom.PatientName");
        EXPECT_EQ(v.find("Secret"), std::string::npos) << k;
    }
    EXPECT_TRUE(ov->reader->notes().empty()) << ov->reader->notes().front().message;
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    expect_voxels(*v, s);

    // read_slices decodes just the slices asked for.
    std::vector<std::byte> two(2 * sp.bytes_per_slice());
    ASSERT_TRUE(ov->reader->read_slices(0, 3, 5, two).ok());
    EXPECT_EQ(std::memcmp(two.data(), v->frames[0].data() + 3 * sp.bytes_per_slice(), two.size()), 0);
}

TEST(DicomSeries, RescaleGivesInt16WhenIntegralAndInRange) {
    volio::test::TempDir tmp;
    const SeriesSpec s;
    write_series(s, tmp.path());
    volio::ReadOptions ro;
    ro.options = {{"rescale", "1"}};
    auto v = volio::read(tmp.path().string(), ro);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(v->spec.type, volio::SampleType::i16);
    EXPECT_FALSE(v->spec.rescale.has_value());
    auto d = v->samples<std::int16_t>(0);
    for (int z = 0; z < s.nz; ++z)
        for (int y = 0; y < s.ny; ++y)
            for (int x = 0; x < s.nx; ++x)
                ASSERT_EQ(d[(static_cast<std::size_t>(z) * s.ny + static_cast<std::size_t>(y)) * s.nx + static_cast<std::size_t>(x)],
                          2 * expected_value(s, x, y, z, 0) - 1000);
}

// Native little-endian pixel data that ends the file is read with pread at its
// offset, not through DCMTK: the same voxels, rescaled in place, and a file that
// changes size between the scan and the read is an error naming it.
TEST(DicomSeries, NativeLittleEndianPixelsAreReadAtTheirOffset) {
    for (E_TransferSyntax xfer : {EXS_LittleEndianImplicit, EXS_LittleEndianExplicit}) {
        SCOPED_TRACE(xfer == EXS_LittleEndianImplicit ? "implicit" : "explicit");
        volio::test::TempDir tmp;
        SeriesSpec s = tilted();
        s.xfer = xfer;
        auto files = write_series(s, tmp.path());
        auto v = volio::read(tmp.path().string());
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        expect_voxels(*v, s);
        volio::ReadOptions ro;
        ro.options = {{"rescale", "1"}};
        auto r = volio::read(tmp.path().string(), ro);
        ASSERT_TRUE(r.ok()) << r.error().to_string();
        ASSERT_EQ(r->spec.type, volio::SampleType::i16);
        auto d = r->samples<std::int16_t>(0);
        for (int z = 0; z < s.nz; ++z)
            for (int y = 0; y < s.ny; ++y)
                for (int x = 0; x < s.nx; ++x)
                    ASSERT_EQ(d[(static_cast<std::size_t>(z) * s.ny + static_cast<std::size_t>(y)) * s.nx +
                                static_cast<std::size_t>(x)],
                              2 * expected_value(s, x, y, z, 0) - 1000);
        auto ov = volio::open(tmp.path().string());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        fs::resize_file(files[2], fs::file_size(files[2]) - 2);
        auto cut = ov->read_all();
        ASSERT_FALSE(cut.ok());
        EXPECT_EQ(cut.error().code, volio::Errc::cannot_open);
        EXPECT_EQ(cut.error().file, files[2].string());
        EXPECT_EQ(cut.error().message, "changed while the series was being read");
    }
}

// Anything after the pixel data (here DataSetTrailingPadding): read through DCMTK, same voxels.
TEST(DicomSeries, PixelDataBeforeOtherElementsIsReadThroughDcmtk) {
    volio::test::TempDir tmp;
    SeriesSpec s;
    s.xfer = EXS_LittleEndianExplicit;
    s.trailing_padding = true;
    auto files = write_series(s, tmp.path());
    auto ov = volio::open(tmp.path().string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    expect_voxels(*v, s);
    // The pixel data is found by parsing again: without the padding element (18 bytes:
    // tag, VR, reserved, length, 6 bytes) the file still reads, where a located one would not.
    fs::resize_file(files[0], fs::file_size(files[0]) - 18);
    auto again = ov->read_all();
    ASSERT_TRUE(again.ok()) << again.error().to_string();
    expect_voxels(*again, s);
}

TEST(DicomSeries, GapsAreRefusedUnlessAllowed) {
    volio::test::TempDir tmp;
    SeriesSpec s;
    s.skip = {3};
    write_series(s, tmp.path());
    auto refused = volio::open(tmp.path().string());
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().code, volio::Errc::unsupported);
    EXPECT_NE(refused.error().message.find("1.37 1.37 2.74 1.37"), std::string::npos) << refused.error().message;
    EXPECT_NE(refused.error().message.find("1 slice(s) missing"), std::string::npos) << refused.error().message;
    volio::ReadOptions ro;
    ro.options = {{"allow-irregular", "1"}};
    auto kept = volio::open(tmp.path().string(), ro);
    ASSERT_TRUE(kept.ok()) << kept.error().to_string();
    EXPECT_EQ(kept->spec.dims[2], 5u);
    EXPECT_TRUE(has_note(*kept, "missing-slices"));
    EXPECT_NEAR(kept->spec.spacing[2], 5 * 1.37 / 4, 1e-5);  // the mean over the span
}

TEST(DicomSeries, GantryTiltShearsTheZAxis) {
    volio::test::TempDir tmp;
    SeriesSpec s;
    s.shift = {0, 0.5, 0};  // every slice moves 0.5 mm along y as well as 1.37 along z
    write_series(s, tmp.path());
    auto ov = volio::open(tmp.path().string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_TRUE(has_note(*ov, "gantry-tilt"));
    const double len = std::sqrt(1.37 * 1.37 + 0.25);
    EXPECT_NEAR(ov->spec.spacing[2], len, 1e-5);
    EXPECT_NEAR(ov->spec.orientation[7], 0.5 / len, 1e-6);
    EXPECT_NEAR(ov->spec.orientation[8], 1.37 / len, 1e-6);
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok());
    expect_voxels(*v, s);
}

TEST(DicomSeries, SeveralImagesPerPositionBecomeTimeSteps) {
    volio::test::TempDir tmp;
    SeriesSpec s;
    s.time_points = 3;
    write_series(s, tmp.path());
    auto ov = volio::open(tmp.path().string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.frames, 3u);
    EXPECT_EQ(ov->spec.dims[2], s.nz);
    EXPECT_TRUE(has_note(*ov, "time-points"));
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    expect_voxels(*v, s);
}

// A strided read (thumbnails, issue 21) decodes only the files of the slices
// it keeps, on all cores, and gives the same samples as the whole frame.
TEST(DicomSeries, StridedReadKeepsEveryKthSliceOfTheTimeStep) {
    volio::test::TempDir tmp;
    SeriesSpec s = tilted();
    s.nz = 9;
    s.time_points = 2;
    write_series(s, tmp.path());
    auto ov = volio::open(tmp.path().string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_TRUE(ov->reader->random_access_slices(1));
    auto full = ov->read_all();
    ASSERT_TRUE(full.ok()) << full.error().to_string();
    for (const std::array<std::uint64_t, 3> step : {std::array<std::uint64_t, 3>{2, 2, 3}, {3, 1, 2}}) {
        auto v = ov->read_strided(1, step);
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        EXPECT_TRUE(volio::test::same_voxels(*v, volio::test::subsample(*full, 1, step)));
    }
    // The files of the slices left out are not read: removing them changes nothing.
    std::vector<fs::path> left_out;
    for (const auto& e : fs::directory_iterator(tmp.path())) {
        auto one = volio::open(e.path().string());
        ASSERT_TRUE(one.ok());
        const double z = one->spec.position[0] * normal_of(s)[0] + one->spec.position[1] * normal_of(s)[1] +
                         one->spec.position[2] * normal_of(s)[2];
        const double z0 = position_of(s, 0)[0] * normal_of(s)[0] + position_of(s, 0)[1] * normal_of(s)[1] +
                          position_of(s, 0)[2] * normal_of(s)[2];
        if (std::lround((z - z0) / s.dz) % 3 != 1) left_out.push_back(e.path());
    }
    ASSERT_EQ(left_out.size(), 12u);  // 6 positions of 9, 2 time steps
    for (const auto& f : left_out) fs::remove(f);
    auto v = ov->read_strided(1, {2, 2, 3});
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(*v, volio::test::subsample(*full, 1, {2, 2, 3})));
    EXPECT_FALSE(ov->read_strided(1, {1, 1, 1}).ok()) << "the whole frame needs the removed files";
}

TEST(DicomSeries, MixedSizesAreRefused) {
    volio::test::TempDir tmp;
    SeriesSpec a;
    write_series(a, tmp.path());
    SeriesSpec b = a;
    b.nx = 9;
    b.first = {-12.5, 30.25, 100};
    write_series(b, tmp.path(), "other");
    auto r = volio::open(tmp.path().string());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, volio::Errc::unsupported);
    EXPECT_NE(r.error().message.find("7x5"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("9x5"), std::string::npos) << r.error().message;
}

TEST(DicomSeries, SeveralSeriesAreListedAndPickedByUidOrPlace) {
    volio::test::TempDir tmp;
    SeriesSpec a;
    write_series(a, tmp.path() / "a");
    SeriesSpec b = tilted();
    b.uid = "1.2.826.0.1.3680043.9.9999.2";
    b.nz = 4;
    b.seed = 3;
    write_series(b, tmp.path() / "b");
    auto r = volio::open(tmp.path().string());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, volio::Errc::usage);
    EXPECT_NE(r.error().message.find("#1: " + a.uid), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("#2: " + b.uid), std::string::npos) << r.error().message;
    volio::ReadOptions ro;
    ro.options = {{"series", "#2"}};
    auto two = volio::read(tmp.path().string(), ro);
    ASSERT_TRUE(two.ok()) << two.error().to_string();
    expect_voxels(*two, b);
    ro.options = {{"series", a.uid}};
    auto one = volio::read(tmp.path().string(), ro);
    ASSERT_TRUE(one.ok()) << one.error().to_string();
    expect_voxels(*one, a);
    for (const char* bad : {"#3", "#0", "#", "#x", "# 1", "3", "2", "x"}) {
        ro.options = {{"series", bad}};
        auto none = volio::open(tmp.path().string(), ro);
        ASSERT_FALSE(none.ok()) << bad;
        EXPECT_EQ(none.error().code, volio::Errc::usage) << bad;
        EXPECT_NE(none.error().message.find("the input holds: #1: " + a.uid), std::string::npos) << none.error().message;
    }
}

// A DICOMDIR names its images relative to its folder; names leading out are refused.
void write_dicomdir(const fs::path& path, const std::vector<std::string>& ids) {
    DcmFileFormat ff;
    ff.getMetaInfo()->putAndInsertString(DCM_MediaStorageSOPClassUID, UID_MediaStorageDirectoryStorage);
    DcmDataset* ds = ff.getDataset();
    ds->putAndInsertString(DCM_FileSetID, "TEST");
    for (const auto& id : ids) {
        DcmItem* rec = nullptr;
        ASSERT_TRUE(ds->findOrCreateSequenceItem(DCM_DirectoryRecordSequence, rec, -2).good());
        rec->putAndInsertString(DCM_DirectoryRecordType, "IMAGE");
        rec->putAndInsertString(DCM_ReferencedFileID, id.c_str());
    }
    ASSERT_TRUE(ff.saveFile(path.c_str(), EXS_LittleEndianExplicit).good());
}

TEST(DicomSeries, DicomdirListsTheSeriesFiles) {
    volio::test::TempDir tmp;
    const SeriesSpec s = tilted();
    auto files = write_series(s, tmp.path() / "IMG");
    std::vector<std::string> ids;
    for (const auto& f : files) ids.push_back("IMG\\" + f.filename().string());
    write_dicomdir(tmp.path() / "DICOMDIR", ids);
    auto v = volio::read((tmp.path() / "DICOMDIR").string());
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    expect_voxels(*v, s);
    // The folder holding the DICOMDIR reads the same.
    auto w = volio::read(tmp.path().string());
    ASSERT_TRUE(w.ok()) << w.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(*v, *w));

    write_dicomdir(tmp.path() / "ESCAPE", {"..\\etc\\passwd"});
    volio::ReadOptions forced;
    forced.format = "dicom";
    auto bad = volio::open((tmp.path() / "ESCAPE").string(), forced);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, volio::Errc::corrupt);
    EXPECT_NE(bad.error().message.find("outside"), std::string::npos) << bad.error().message;
}

// dcmtk's own encoders make the compressed variants; each decodes to the same voxels.
TEST(DicomSeries, CompressedTransferSyntaxesDecodeIdentically) {
    if (std::system("command -v dcmcjpls >/dev/null 2>&1 && command -v dcmcrle >/dev/null 2>&1 && "
                    "command -v dcmcjpeg >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "dcmtk command-line tools (dcmcjpls, dcmcrle, dcmcjpeg) not installed";
    volio::test::TempDir tmp;
    SeriesSpec s;
    s.junk_high_bits = false;  // lossless encoders see the 12 stored bits only
    s.xfer = EXS_LittleEndianExplicit;
    auto files = write_series(s, tmp.path() / "native");
    struct Variant {
        const char* folder;
        const char* tool;
        const char* compression;
    };
    for (const Variant& var : {Variant{"rle", "dcmcrle", "rle"}, Variant{"jpls", "dcmcjpls", "jpeg-ls"},
                               Variant{"jpeg14", "dcmcjpeg +e1", "jpeg"}}) {
        SCOPED_TRACE(var.folder);
        fs::create_directories(tmp.path() / var.folder);
        for (const auto& f : files) {
            const std::string cmd = std::string(var.tool) + " '" + f.string() + "' '" +
                                    (tmp.path() / var.folder / f.filename()).string() + "'";
            ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        }
        auto ov = volio::open((tmp.path() / var.folder).string());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(ov->spec.compression, var.compression);
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        expect_voxels(*v, s);
    }
}

// --- the command line: several series, lists of files ------------------------------

// One line of `volio info` text: the key padded to the value column (20).
std::string info_line(const std::string& key, const std::string& value) {
    std::string head = key + ":";
    head.resize(std::max<std::size_t>(20, head.size() + 1), ' ');
    return head + value + "\n";
}

bool has_line(const std::string& text, const std::string& line) {
    return text.find(line) != std::string::npos;
}

// Structural equality of two JSON values (numbers by their text).
bool same_json(const volio::test::cli::JValue& a, const volio::test::cli::JValue& b) {
    using K = volio::test::cli::JValue::Kind;
    if (a.kind != b.kind) return false;
    switch (a.kind) {
        case K::null: return true;
        case K::boolean: return a.b == b.b;
        case K::number: return a.raw_number == b.raw_number;
        case K::string: return a.str == b.str;
        case K::array:
            if (a.arr.size() != b.arr.size()) return false;
            for (std::size_t i = 0; i < a.arr.size(); ++i)
                if (!same_json(a.arr[i], b.arr[i])) return false;
            return true;
        case K::object:
            if (a.obj.size() != b.obj.size()) return false;
            for (std::size_t i = 0; i < a.obj.size(); ++i)
                if (a.obj[i].first != b.obj[i].first || !same_json(a.obj[i].second, b.obj[i].second)) return false;
            return true;
    }
    return false;
}

struct TwoSeries {
    SeriesSpec a, b;
    std::vector<fs::path> files_a, files_b;
};

// Series 2 (4 slices, tilted) has slice 1 left out with `gap_in_b`: 3 files, 4 positions.
// SeriesNumbers 3 and 8: neither is the series' place in the list.
TwoSeries write_two_series(const fs::path& dir, bool gap_in_b = false) {
    TwoSeries t;
    t.a.number = "3";
    t.files_a = write_series(t.a, dir / "a");
    t.b = tilted();
    t.b.uid = "1.2.826.0.1.3680043.9.9999.2";
    t.b.number = "8";
    t.b.nz = 4;
    t.b.seed = 3;
    if (gap_in_b) t.b.skip = {1};
    t.files_b = write_series(t.b, dir / "b");
    return t;
}

TEST(DicomCli, InfoOnAFolderOfSeveralSeriesPrintsEverySeries) {
    volio::test::TempDir tmp;
    const TwoSeries t = write_two_series(tmp.path());
    const std::string dir = tmp.path().string();
    auto r = volio::test::run_cli({"info", dir});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    const std::size_t second = r.out.find(info_line("series", "#2 of 2 (--series '#2')"));
    ASSERT_NE(second, std::string::npos) << r.out;
    const std::string one = r.out.substr(0, second), two = r.out.substr(second);
    EXPECT_EQ(one.rfind(info_line("series", "#1 of 2 (--series '#1')"), 0), 0u) << one;
    EXPECT_TRUE(has_line(one, info_line("series number", "3"))) << one;
    EXPECT_TRUE(has_line(one, info_line("id", t.a.uid))) << one;
    EXPECT_TRUE(has_line(one, info_line("dims", "7x5x6"))) << one;
    EXPECT_TRUE(has_line(one, info_line("type", "int16"))) << one;
    EXPECT_TRUE(has_line(one, info_line("rescale", "slope 2, intercept -1000"))) << one;
    EXPECT_TRUE(has_line(one, info_line("window", "center 40, width 400"))) << one;
    EXPECT_TRUE(has_line(one, "dicom.images = 6\n")) << one;
    EXPECT_TRUE(has_line(one, "dicom.Modality = CT\n")) << one;
    EXPECT_TRUE(has_line(one, "dicom.SeriesDescription = generated\n")) << one;
    EXPECT_TRUE(has_line(one, "dicom.TransferSyntaxUID = 1.2.840.10008.1.2.2\n")) << one;
    EXPECT_TRUE(has_line(two, info_line("series number", "8"))) << two;
    EXPECT_TRUE(has_line(two, info_line("id", t.b.uid))) << two;
    EXPECT_TRUE(has_line(two, info_line("dims", "7x5x4"))) << two;
    EXPECT_TRUE(has_line(two, "dicom.images = 4\n")) << two;
    EXPECT_TRUE(has_line(two, "dicom.SeriesNumber = 8\n")) << two;
    // Each block is what `info --series '#K'` prints, after the three lines that pick it;
    // --series N is the SeriesNumber.
    auto picked = volio::test::run_cli({"info", dir, "--series", "#2"});
    ASSERT_EQ(picked.exit_code, 0) << picked.err;
    auto by_number = volio::test::run_cli({"info", dir, "--series", "8"});
    ASSERT_EQ(by_number.exit_code, 0) << by_number.err;
    EXPECT_EQ(by_number.out, picked.out);
    const std::size_t body = two.find("path:");
    ASSERT_NE(body, std::string::npos);
    EXPECT_EQ(two.substr(body), picked.out);

    // JSON: one object for the input, a "series" array of what --series N gives.
    auto j = volio::test::run_cli({"info", "--json", dir});
    ASSERT_EQ(j.exit_code, 0) << j.err;
    std::string why;
    auto doc = volio::test::cli::parse_json(j.out, &why);
    ASSERT_TRUE(doc) << why << "\n" << j.out;
    EXPECT_EQ((*doc)["schema"].str, "volio-info/1");
    EXPECT_EQ((*doc)["path"].str, dir);
    EXPECT_EQ((*doc)["format"].str, "dicom");
    EXPECT_EQ((*doc)["parts"].u64(), 2u);
    const auto& series = (*doc)["series"];
    ASSERT_EQ(series.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
        const auto& e = series[i];
        EXPECT_EQ(e["index"].u64(), i + 1);
        EXPECT_EQ(e["id"].str, i == 0 ? t.a.uid : t.b.uid);
        EXPECT_EQ(e["select"]["series"].str, "#" + std::to_string(i + 1));
        EXPECT_EQ(e["number"].str, i == 0 ? "3" : "8");
        EXPECT_EQ(e["dims"][2].u64(), i == 0 ? 6u : 4u);
        EXPECT_EQ(e["metadata"]["dicom.SeriesInstanceUID"].str, i == 0 ? t.a.uid : t.b.uid);
        auto single = volio::test::run_cli({"info", "--json", dir, "--series", "#" + std::to_string(i + 1)});
        ASSERT_EQ(single.exit_code, 0) << single.err;
        auto s1 = volio::test::cli::parse_json(single.out);
        ASSERT_TRUE(s1);
        // Every member of the one-series object, equal, in the element.
        for (const auto& [k, v] : s1->obj) {
            ASSERT_TRUE(e.has(k)) << k;
            EXPECT_TRUE(same_json(e[k], v)) << k;
        }
        EXPECT_EQ(e.size(), s1->size() + 4);  // index, number, id, select
    }
    // --series by UID still picks one.
    auto by_uid = volio::test::run_cli({"info", dir, "--series", t.b.uid});
    ASSERT_EQ(by_uid.exit_code, 0) << by_uid.err;
    EXPECT_EQ(by_uid.out, picked.out);

    // convert still wants a choice: usage (2), the series listed with both numbers.
    auto c = volio::test::run_cli({"convert", dir, (tmp.path() / "out.xvf").string()});
    EXPECT_EQ(c.exit_code, 2);
    EXPECT_NE(c.err.find("2 series; pick one with --series N (its SeriesNumber), --series '#K' (the K-th in "
                         "this list) or --series UID"), std::string::npos) << c.err;
    EXPECT_NE(c.err.find("#1: " + t.a.uid + "  CT  7x5  6 image(s)  SeriesNumber 3  \"generated\""),
              std::string::npos) << c.err;
    EXPECT_NE(c.err.find("#2: " + t.b.uid + "  CT  7x5  4 image(s)  SeriesNumber 8"), std::string::npos) << c.err;
    EXPECT_FALSE(fs::exists(tmp.path() / "out.xvf"));
    // validate checks each series, as if each were an input of its own.
    auto v = volio::test::run_cli({"validate", dir});
    EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
    EXPECT_EQ(v.out, dir + " [series #1 of 2, number 3]: ok (dicom, 7x5x6, 1 frame)\n" +
                         dir + " [series #2 of 2, number 8]: ok (dicom, 7x5x4, 1 frame)\n");
}

TEST(DicomCli, InfoOnADicomdirOfSeveralSeriesPrintsEverySeries) {
    volio::test::TempDir tmp;
    const TwoSeries t = write_two_series(tmp.path());
    std::vector<std::string> ids;
    for (const auto& f : t.files_b) ids.push_back("b\\" + f.filename().string());
    for (const auto& f : t.files_a) ids.push_back("a\\" + f.filename().string());
    write_dicomdir(tmp.path() / "DICOMDIR", ids);
    const std::string dicomdir = (tmp.path() / "DICOMDIR").string();
    auto r = volio::test::run_cli({"info", dicomdir});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Numbered in the order the DICOMDIR lists them: series b first.
    const std::size_t second = r.out.find(info_line("series", "#2 of 2 (--series '#2')"));
    ASSERT_NE(second, std::string::npos) << r.out;
    EXPECT_TRUE(has_line(r.out.substr(0, second), info_line("id", t.b.uid))) << r.out;
    EXPECT_TRUE(has_line(r.out.substr(0, second), info_line("dims", "7x5x4"))) << r.out;
    EXPECT_TRUE(has_line(r.out.substr(second), info_line("id", t.a.uid))) << r.out;
    EXPECT_TRUE(has_line(r.out.substr(second), info_line("dims", "7x5x6"))) << r.out;
    auto c = volio::test::run_cli({"convert", dicomdir, (tmp.path() / "o.xvf").string(), "--series", "#2"});
    ASSERT_EQ(c.exit_code, 0) << c.err;
    auto v = volio::read((tmp.path() / "o.xvf").string());
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    expect_voxels(*v, t.a);
}

TEST(DicomCli, InfoOfSeveralSeriesReportsASeriesThatFailsAndTheOthers) {
    volio::test::TempDir tmp;
    const TwoSeries t = write_two_series(tmp.path(), /*gap_in_b=*/true);
    const std::string dir = tmp.path().string();
    auto r = volio::test::run_cli({"info", dir});
    EXPECT_EQ(r.exit_code, 7) << r.err;  // unsupported: series 2 has a gap
    EXPECT_NE(r.err.find("about 1 slice(s) missing at a spacing of 1.370001 mm"), std::string::npos) << r.err;
    EXPECT_TRUE(has_line(r.out, info_line("dims", "7x5x6"))) << r.out;
    const std::size_t second = r.out.find(info_line("series", "#2 of 2 (--series '#2')"));
    ASSERT_NE(second, std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\nerror:", second), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("irregular series", second), std::string::npos) << r.out;
    // With --allow-irregular every series opens; the irregular one says why.
    auto a = volio::test::run_cli({"info", dir, "--allow-irregular"});
    ASSERT_EQ(a.exit_code, 0) << a.err;
    const std::size_t at = a.out.find(info_line("series", "#2 of 2 (--series '#2')"));
    ASSERT_NE(at, std::string::npos) << a.out;
    EXPECT_TRUE(has_line(a.out.substr(at), info_line("dims", "7x5x3"))) << a.out;  // the 3 files, as they lie
    EXPECT_TRUE(has_line(a.out.substr(at), "missing-slices: about 1 slice(s) missing at a spacing of 1.370001 mm\n"))
        << a.out;
    EXPECT_EQ(a.out.substr(0, at).find("missing"), std::string::npos) << a.out;
}

TEST(DicomCli, AListOfFilesIsOneInputInAnyOrder) {
    volio::test::TempDir tmp;
    SeriesSpec s = tilted();
    s.xfer = EXS_LittleEndianExplicit;
    auto files = write_series(s, tmp.path() / "slices");
    std::vector<std::string> names;
    for (const auto& f : files) names.push_back(f.string());
    std::mt19937 rng(11);
    std::shuffle(names.begin(), names.end(), rng);

    // The library: any order gives the folder's volume.
    auto folder = volio::read((tmp.path() / "slices").string());
    ASSERT_TRUE(folder.ok()) << folder.error().to_string();
    for (int k = 0; k < 3; ++k) {
        std::shuffle(names.begin(), names.end(), rng);
        auto ov = volio::open_files(names);
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(ov->format->name, "dicom");
        EXPECT_EQ(ov->spec.dims, (std::array<std::uint64_t, 3>{7, 5, 6}));
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        expect_voxels(*v, s);
        EXPECT_EQ(v->spec.spacing, folder->spec.spacing);
        EXPECT_EQ(v->spec.position, folder->spec.position);
        EXPECT_EQ(v->spec.orientation, folder->spec.orientation);
    }

    // info: one block for all the files named.
    std::vector<std::string> cmd{"info"};
    cmd.insert(cmd.end(), names.begin(), names.end());
    auto r = volio::test::run_cli(cmd);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.rfind(info_line("path", names.front() + " (and 5 more files)"), 0), 0u) << r.out;
    EXPECT_TRUE(has_line(r.out, info_line("dims", "7x5x6"))) << r.out;
    EXPECT_EQ(r.out.find("\npath:"), std::string::npos) << "one block only:\n" << r.out;

    // convert: the files, then OUT; the same voxels as the folder.
    cmd = {"convert"};
    cmd.insert(cmd.end(), names.begin(), names.end());
    cmd.push_back((tmp.path() / "cmd.xvf").string());
    auto c = volio::test::run_cli(cmd);
    ASSERT_EQ(c.exit_code, 0) << c.err;
    auto out = volio::read((tmp.path() / "cmd.xvf").string());
    ASSERT_TRUE(out.ok()) << out.error().to_string();
    expect_voxels(*out, s);

    // @LIST: paths relative to the list's folder, blank and # lines skipped.
    fs::create_directories(tmp.path() / "lists");
    {
        std::FILE* f = std::fopen((tmp.path() / "lists" / "series.txt").c_str(), "wb");
        ASSERT_TRUE(f);
        std::fputs("# the slices, shuffled\n\n", f);
        for (const auto& n : names) std::fprintf(f, "../slices/%s\r\n", fs::path(n).filename().c_str());
        std::fclose(f);
    }
    const std::string list = "@" + (tmp.path() / "lists" / "series.txt").string();
    auto cl = volio::test::run_cli({"convert", list, (tmp.path() / "list.xvf").string()});
    ASSERT_EQ(cl.exit_code, 0) << cl.err;
    auto lv = volio::read((tmp.path() / "list.xvf").string());
    ASSERT_TRUE(lv.ok()) << lv.error().to_string();
    expect_voxels(*lv, s);
    auto vl = volio::test::run_cli({"validate", list});
    EXPECT_EQ(vl.exit_code, 0) << vl.out << vl.err;
    EXPECT_EQ(vl.out.rfind(list + ": ok (dicom, 7x5x6, 1 frame", 0), 0u) << vl.out;
    auto il = volio::test::run_cli({"info", list});
    ASSERT_EQ(il.exit_code, 0) << il.err;
    EXPECT_TRUE(has_line(il.out, info_line("path", list))) << il.out;
    EXPECT_TRUE(has_line(il.out, "dicom.images = 6\n")) << il.out;
}

TEST(DicomCli, AMissingFileOfAListIsAnErrorNamingIt) {
    volio::test::TempDir tmp;
    SeriesSpec s;
    auto files = write_series(s, tmp.path() / "slices");
    const std::string missing = (tmp.path() / "slices" / "gone.dcm").string();
    {
        std::FILE* f = std::fopen((tmp.path() / "list.txt").c_str(), "wb");
        ASSERT_TRUE(f);
        std::fprintf(f, "slices/%s\nslices/gone.dcm\n", files[0].filename().c_str());
        std::fclose(f);
    }
    const std::string list = (tmp.path() / "list.txt").string();
    auto c = volio::test::run_cli({"convert", "@" + list, (tmp.path() / "o.xvf").string()});
    EXPECT_EQ(c.exit_code, 3);
    EXPECT_NE(c.err.find(missing), std::string::npos) << c.err;
    EXPECT_NE(c.err.find("listed in " + list + " line 2"), std::string::npos) << c.err;
    auto i = volio::test::run_cli({"info", "@" + list});
    EXPECT_EQ(i.exit_code, 3);
    EXPECT_NE(i.err.find(missing), std::string::npos) << i.err;
    auto nolist = volio::test::run_cli({"info", "@" + (tmp.path() / "nolist.txt").string()});
    EXPECT_EQ(nolist.exit_code, 3);
    EXPECT_NE(nolist.err.find("nolist.txt"), std::string::npos) << nolist.err;
    // On the command line: convert names the missing file.
    auto m = volio::test::run_cli({"convert", files[0].string(), missing, files[1].string(),
                                   (tmp.path() / "o.xvf").string()});
    EXPECT_EQ(m.exit_code, 3);
    EXPECT_NE(m.err.find(missing), std::string::npos) << m.err;
    EXPECT_FALSE(fs::exists(tmp.path() / "o.xvf"));
    // The library: a file that is not DICOM is named, not skipped.
    const std::string junk = (tmp.path() / "junk.dcm").string();
    {
        std::FILE* f = std::fopen(junk.c_str(), "wb");
        std::fputs("not dicom", f);
        std::fclose(f);
    }
    auto bad = volio::open_files({files[0].string(), junk});
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, volio::Errc::corrupt);
    EXPECT_EQ(bad.error().file, junk);
    auto twice = volio::open_files({files[0].string(), files[1].string(), files[0].string()});
    ASSERT_FALSE(twice.ok());
    EXPECT_EQ(twice.error().code, volio::Errc::usage);
    EXPECT_NE(twice.error().message.find("named twice"), std::string::npos) << twice.error().message;
    auto gone = volio::open_files({files[0].string(), missing});
    ASSERT_FALSE(gone.ok());
    EXPECT_EQ(gone.error().code, volio::Errc::cannot_open);
    EXPECT_EQ(gone.error().file, missing);
}

TEST(DicomCli, FilesOfTwoSeriesTogetherAreGroupedLikeAFolder) {
    volio::test::TempDir tmp;
    const TwoSeries t = write_two_series(tmp.path());
    std::vector<std::string> cmd{"info"};
    // Interleaved, series b's files first: the numbering follows the sorted paths, as for a folder.
    for (std::size_t i = 0; i < std::max(t.files_a.size(), t.files_b.size()); ++i) {
        if (i < t.files_b.size()) cmd.push_back(t.files_b[i].string());
        if (i < t.files_a.size()) cmd.push_back(t.files_a[i].string());
    }
    auto r = volio::test::run_cli(cmd);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto folder = volio::test::run_cli({"info", tmp.path().string()});
    ASSERT_EQ(folder.exit_code, 0) << folder.err;
    // The same blocks as the folder's, but for the path line.
    auto strip = [](std::string s) {
        std::string out;
        for (std::size_t at = 0; at < s.size();) {
            std::size_t end = s.find('\n', at);
            if (end == std::string::npos) end = s.size();
            const std::string line = s.substr(at, end - at);
            if (line.rfind("path:", 0) != 0) out += line + "\n";
            at = end + 1;
        }
        return out;
    };
    EXPECT_EQ(strip(r.out), strip(folder.out));
    EXPECT_TRUE(has_line(r.out, info_line("id", t.a.uid))) << r.out;
    // validate: one line per series, named by the input (the first file named) and the series.
    cmd[0] = "validate";
    auto v = volio::test::run_cli(cmd);
    EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
    const std::string input = t.files_b[0].string() + " (and 9 more files)";
    EXPECT_EQ(v.out, input + " [series #1 of 2, number 3]: ok (dicom, 7x5x6, 1 frame)\n" + input +
                         " [series #2 of 2, number 8]: ok (dicom, 7x5x4, 1 frame)\n");
}

// Four unrelated series in four folders: a plain one, one with gantry tilt (a
// note), one with a gap (refused: unsupported) and a lone slice of another size.
struct FourSeries {
    std::vector<SeriesSpec> specs;
    std::vector<std::string> files;  // every file, in the order written
};

FourSeries write_four_series(const fs::path& dir) {
    FourSeries f;
    SeriesSpec a;
    a.number = "3";
    SeriesSpec b;
    b.uid = "1.2.826.0.1.3680043.9.9999.2";
    b.number = "5";
    b.shift = {0.3, 0, 0};
    b.seed = 4;
    SeriesSpec c;
    c.uid = "1.2.826.0.1.3680043.9.9999.3";
    c.number = "7";
    c.skip = {2};
    SeriesSpec d;
    d.uid = "1.2.826.0.1.3680043.9.9999.4";
    d.nx = 9;
    d.ny = 4;
    d.nz = 1;
    d.seed = 5;
    f.specs = {a, b, c, d};
    const char* folders[] = {"a", "b", "c", "d"};
    for (std::size_t i = 0; i < 4; ++i)
        for (const auto& p : write_series(f.specs[i], dir / folders[i])) f.files.push_back(p.string());
    return f;
}

TEST(DicomCli, ValidateChecksTheSeriesOfDicomFilesOneByOne) {
    volio::test::TempDir tmp;
    const FourSeries four = write_four_series(tmp.path());
    ASSERT_EQ(four.files.size(), 18u);  // 6 + 6 + 5 + 1
    std::vector<std::string> cmd{"validate"};
    cmd.insert(cmd.end(), four.files.begin(), four.files.end());
    auto r = volio::test::run_cli(cmd);
    // Each series has its line; the exit status is the first failure's (series #3: unsupported).
    EXPECT_EQ(r.exit_code, 7) << r.out << r.err;
    const std::string input = four.files.front() + " (and 17 more files)";
    const std::string lines[] = {
        input + " [series #1 of 4, number 3]: ok (dicom, 7x5x6, 1 frame)\n",
        input + " [series #2 of 4, number 5]: ok (dicom, 7x5x6, 1 frame)\n  warning: gantry-tilt: ",
        // The error names the series' own first file.
        input + " [series #3 of 4, number 7]: FAILED: " + (tmp.path() / "c" / "im000.dcm").string() +
            ": irregular series; slice spacing is not uniform",
        input + " [series #4 of 4]: ok (dicom, 9x4x1, 1 frame)\n",
    };
    std::size_t at = 0;
    for (const std::string& line : lines) {
        const std::size_t found = r.out.find(line, at);
        ASSERT_NE(found, std::string::npos) << line << "\nin\n" << r.out;
        at = found + line.size();
    }
    EXPECT_EQ(r.out.rfind(lines[0], 0), 0u) << r.out;
    // --strict: the note fails series #2 first (1).
    cmd.push_back("--strict");
    auto strict = volio::test::run_cli(cmd);
    EXPECT_EQ(strict.exit_code, 1) << strict.out;
    EXPECT_NE(strict.out.find(input + " [series #2 of 4, number 5]: FAILED: 1 note under --strict (dicom, 7x5x6)\n"),
              std::string::npos) << strict.out;
    cmd.pop_back();

    // JSON: one object per series, led by what picks it, each what the series' files alone give.
    cmd.push_back("--json");
    auto j = volio::test::run_cli(cmd);
    EXPECT_EQ(j.exit_code, 7);
    std::string why;
    auto doc = volio::test::cli::parse_json(j.out, &why);
    ASSERT_TRUE(doc) << why << "\n" << j.out;
    ASSERT_EQ(doc->size(), 4u) << j.out;
    const std::size_t first_file[] = {0, 6, 12, 17}, file_count[] = {6, 6, 5, 1};
    const char* numbers[] = {"3", "5", "7", nullptr};
    const int codes[] = {0, 0, 7, 0};
    for (std::size_t i = 0; i < 4; ++i) {
        const auto& e = (*doc)[i];
        EXPECT_EQ(e["schema"].str, "volio-validate/1");
        EXPECT_EQ(e["path"].str, input);
        EXPECT_EQ(e["index"].u64(), i + 1);
        if (numbers[i]) EXPECT_EQ(e["number"].str, numbers[i]);
        else EXPECT_TRUE(e["number"].is_null());
        EXPECT_EQ(e["id"].str, four.specs[i].uid);
        EXPECT_EQ(e["select"]["series"].str, "#" + std::to_string(i + 1));
        EXPECT_EQ(e["exit_code"].u64(), static_cast<std::uint64_t>(codes[i]));
        EXPECT_EQ(e["ok"].b, codes[i] == 0);
        std::vector<std::string> alone{"validate", "--json"};
        alone.insert(alone.end(), four.files.begin() + static_cast<std::ptrdiff_t>(first_file[i]),
                     four.files.begin() + static_cast<std::ptrdiff_t>(first_file[i] + file_count[i]));
        auto a = volio::test::run_cli(alone);
        EXPECT_EQ(a.exit_code, codes[i]) << a.out;
        auto one = volio::test::cli::parse_json(a.out);
        ASSERT_TRUE(one) << a.out;
        for (const char* k : {"format", "ok", "exit_code"}) EXPECT_TRUE(same_json(e[k], (*one)[k])) << i << " " << k;
        ASSERT_EQ(e["problems"].size(), (*one)["problems"].size()) << i;
        for (std::size_t p = 0; p < e["problems"].size(); ++p) {
            EXPECT_EQ(e["problems"][p]["code"].str, (*one)["problems"][p]["code"].str) << i;
            EXPECT_EQ(e["problems"][p]["severity"].str, (*one)["problems"][p]["severity"].str) << i;
        }
    }
    EXPECT_EQ((*doc)[1]["problems"][0]["code"].str, "gantry-tilt");
    EXPECT_EQ((*doc)[2]["problems"][0]["code"].str, "unsupported");
    cmd.pop_back();

    // info: one block per series, each led by its place and its SeriesNumber.
    cmd[0] = "info";
    auto info = volio::test::run_cli(cmd);
    EXPECT_EQ(info.exit_code, 7) << info.err;
    EXPECT_TRUE(has_line(info.out, info_line("series", "#4 of 4 (--series '#4')") + info_line("series number", "none") +
                                       info_line("id", four.specs[3].uid)))
        << info.out;
    EXPECT_TRUE(has_line(info.out, info_line("series", "#2 of 4 (--series '#2')") + info_line("series number", "5")))
        << info.out;

    // convert: the files are one input, which must be one series; it says so and how to pick one.
    std::vector<std::string> conv{"convert"};
    conv.insert(conv.end(), four.files.begin(), four.files.end());
    conv.push_back((tmp.path() / "o.xvf").string());
    auto c = volio::test::run_cli(conv);
    EXPECT_EQ(c.exit_code, 2);
    EXPECT_NE(c.err.find("the 18 files named are one input and hold 4 series; pick one with --series N (its "
                         "SeriesNumber), --series '#K' (the K-th in this list) or --series UID: #1: " +
                         four.specs[0].uid),
              std::string::npos)
        << c.err;
    EXPECT_FALSE(fs::exists(tmp.path() / "o.xvf"));
    // Picked by SeriesNumber, by place, by UID.
    const std::pair<std::string, std::size_t> picks[] = {{"3", 0}, {"#4", 3}, {four.specs[1].uid, 1}, {"5", 1}};
    for (const auto& [pick, which] : picks) {
        std::vector<std::string> one = conv;
        one.push_back("--series");
        one.push_back(pick);
        auto o = volio::test::run_cli(one);
        ASSERT_EQ(o.exit_code, 0) << pick << ": " << o.err;
        auto v = volio::read((tmp.path() / "o.xvf").string());
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        EXPECT_EQ(v->spec.dims[0], four.specs[which].nx) << pick;
        EXPECT_EQ(v->spec.dims[2], four.specs[which].nz) << pick;
        expect_voxels(*v, four.specs[which]);
    }
}

TEST(DicomCli, SeriesNumberNamesTheSeriesAndASharedOneIsRefused) {
    volio::test::TempDir tmp;
    SeriesSpec a;
    a.number = "4";
    write_series(a, tmp.path() / "a");
    SeriesSpec b = tilted();
    b.uid = "1.2.826.0.1.3680043.9.9999.2";
    b.number = "4";
    b.nz = 4;
    b.seed = 3;
    write_series(b, tmp.path() / "b");
    SeriesSpec c;
    c.uid = "1.2.826.0.1.3680043.9.9999.3";
    c.number = "1";
    c.nz = 3;
    c.seed = 9;
    write_series(c, tmp.path() / "c");
    const std::string dir = tmp.path().string();
    auto dims_of = [&](const std::vector<std::string>& pick) {
        std::vector<std::string> cmd{"info", "--json", dir};
        cmd.insert(cmd.end(), pick.begin(), pick.end());
        auto r = volio::test::run_cli(cmd);
        if (r.exit_code != 0) return std::string("exit ") + std::to_string(r.exit_code);
        auto doc = volio::test::cli::parse_json(r.out);
        return doc ? std::to_string((*doc)["dims"][2].u64()) + " " + (*doc)["metadata"]["dicom.SeriesInstanceUID"].str
                   : std::string("bad json");
    };
    // --series 1 is SeriesNumber 1 (series c, #3 in the list), not the first in the list.
    EXPECT_EQ(dims_of({"--series", "1"}), "3 " + c.uid);
    EXPECT_EQ(dims_of({"--series", "#1"}), "6 " + a.uid);
    EXPECT_EQ(dims_of({"--series=#2"}), "4 " + b.uid);
    EXPECT_EQ(dims_of({"--series", b.uid}), "4 " + b.uid);
    EXPECT_EQ(dims_of({"--series", "001"}), "3 " + c.uid);  // an IS value: leading zeros are the same number
    // SeriesNumber 4 names two series: refused, both named, and the spellings that pick one.
    for (const char* cmd : {"info", "validate", "convert"}) {
        std::vector<std::string> args{cmd, dir};
        if (std::string(cmd) == "convert") args.push_back((tmp.path() / "o.nrrd").string());
        args.push_back("--series");
        args.push_back("4");
        auto r = volio::test::run_cli(args);
        EXPECT_EQ(r.exit_code, 2) << cmd;
        const std::string& text = std::string(cmd) == "validate" ? r.out : r.err;
        EXPECT_NE(text.find("SeriesNumber 4 is shared by 2 series (#1, #2); pick one with --series '#K' (its place in "
                            "the list) or --series UID; the input holds: #1: " + a.uid),
                  std::string::npos)
            << cmd << ": " << text;
        EXPECT_NE(text.find("#2: " + b.uid + "  CT  7x5  4 image(s)  SeriesNumber 4"), std::string::npos) << text;
    }
    EXPECT_FALSE(fs::exists(tmp.path() / "o.nrrd"));
    // A number no series has; a place past the list.
    auto none = volio::test::run_cli({"info", dir, "--series", "2"});
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_NE(none.err.find("no series has SeriesNumber 2 (for #2 in the list: --series '#2'); the input holds: #1: "),
              std::string::npos) << none.err;
    auto past = volio::test::run_cli({"info", dir, "--series", "#4"});
    EXPECT_EQ(past.exit_code, 2);
    EXPECT_NE(past.err.find("--series '#4': a place in the list is #1 to #3; the input holds:"), std::string::npos)
        << past.err;
    // info lists both numbers, in text and JSON.
    auto r = volio::test::run_cli({"info", dir});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(has_line(r.out, info_line("series", "#3 of 3 (--series '#3')") + info_line("series number", "1") +
                                    info_line("id", c.uid)))
        << r.out;
    auto j = volio::test::run_cli({"info", "--json", dir});
    auto doc = volio::test::cli::parse_json(j.out);
    ASSERT_TRUE(doc) << j.out;
    EXPECT_EQ((*doc)["series"][2]["index"].u64(), 3u);
    EXPECT_EQ((*doc)["series"][2]["number"].str, "1");
    EXPECT_EQ((*doc)["series"][2]["select"]["series"].str, "#3");
}

// The shared corpus' series given file by file, all together: each series is
// checked on its own, as `validate` of its folder would.
TEST(DicomCli, ValidateOnCorpusFilesOfSeveralSeries) {
    VOLIO_REQUIRE_CORPUS();
    const fs::path root = volio::test::corpus_dir() / "real" / "dicom";
    const char* folders[] = {"ct_5slices_16x16", "mr_sag_fieldmap_5slices", "mr_sag_t1_35slices"};
    std::vector<std::string> cmd{"validate"};
    for (const char* f : folders) {
        if (!fs::is_directory(root / f)) GTEST_SKIP() << "corpus folder missing: " << (root / f).string();
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(root / f)) names.push_back(e.path().string());
        std::sort(names.begin(), names.end());
        cmd.insert(cmd.end(), names.begin(), names.end());
    }
    auto r = volio::test::run_cli(cmd);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    std::size_t lines = 0;
    for (std::size_t at = 0; (at = r.out.find(" of 3", at)) != std::string::npos; ++at) ++lines;
    EXPECT_EQ(lines, 3u) << r.out;
    for (const char* f : folders) {
        auto alone = volio::test::run_cli({"validate", (root / f).string()});
        ASSERT_EQ(alone.exit_code, 0) << alone.out;
        // "DIR: ok (dicom, WxHxD, 1 frame)": the same verdict in the series' line.
        const std::string verdict = alone.out.substr(alone.out.find(": ok (dicom, "));
        EXPECT_NE(r.out.find(verdict.substr(0, verdict.find('\n') + 1)), std::string::npos) << f << "\n" << r.out;
    }
    // misc/: seven unrelated files, six series. Two files share a SeriesInstanceUID
    // (one image, two encodings with different BitsStored): that series fails and
    // says how its files differ; the five others are ok; exit 7 (unsupported).
    const fs::path misc = root / "misc";
    if (!fs::is_directory(misc)) GTEST_SKIP() << "corpus folder missing: " << misc.string();
    std::vector<std::string> files{"validate"};
    for (const auto& e : fs::directory_iterator(misc)) files.push_back(e.path().string());
    std::sort(files.begin() + 1, files.end());
    ASSERT_EQ(files.size(), 8u);
    auto m = volio::test::run_cli(files);
    EXPECT_EQ(m.exit_code, 7) << m.out;
    const std::string input = files[1] + " (and 6 more files)";
    EXPECT_NE(m.out.find(input + " [series #1 of 6, number 2]: FAILED: " + files[1] +
                         ": mixed image sizes or pixel formats in one series: 512x512 16-bit (14 stored, high bit 13) "
                         "signed 1-sample MONOCHROME2 (1), 512x512 16-bit (16 stored, high bit 15) signed 1-sample "
                         "MONOCHROME2 (1)\n"),
              std::string::npos) << m.out;
    std::size_t ok = 0;
    for (std::size_t at = 0; (at = m.out.find(" of 6, number ", at)) != std::string::npos; ++at)
        if (m.out.compare(m.out.find("]: ", at), 7, "]: ok (") == 0) ++ok;
    EXPECT_EQ(ok, 5u) << m.out;
}

}  // namespace
