// The order of a DICOM series' time points comes from its headers only
// (spec/DICOM.md "Time points"): every multi-volume series here is written
// under names in image order, reversed and shuffled, and beside another series
// in one folder, and must read back identically. Images of two kinds at one
// position (magnitude and phase, two echoes) go into time points by kind. An
// enhanced file whose frames carry their own rescale is rescaled frame by
// frame. Files without ImagePositionPatient get no invented z spacing.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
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

constexpr int kNx = 5, kNy = 4;

// One image file: where it lies, which volume it belongs to (for its pixels)
// and the headers that order it.
struct Image {
    int z = 0;       // position index (ImagePositionPatient z = 2.5 * z), -1: no position
    int volume = 0;  // which volume's pixels it holds
    std::optional<int> temporal, instance;
    std::optional<std::string> date, time, datetime;
    std::optional<double> trigger;
    std::string image_type = "ORIGINAL\\PRIMARY\\M\\ND";
    std::optional<int> echo;
    std::string uid_suffix;  // SOPInstanceUID = base + suffix (unique per image)
};

std::uint16_t pixel(int x, int y, int z, int volume) {
    return static_cast<std::uint16_t>(1000 * volume + 100 * z + 10 * y + x);
}

void write_image(const fs::path& file, const Image& im, const std::string& series_uid) {
    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    ds->putAndInsertString(DCM_SOPClassUID, UID_MRImageStorage);
    ds->putAndInsertString(DCM_SOPInstanceUID, ("1.2.826.0.1.3680043.9.9999.7." + im.uid_suffix).c_str());
    ds->putAndInsertString(DCM_SeriesInstanceUID, series_uid.c_str());
    ds->putAndInsertString(DCM_Modality, "MR");
    ds->putAndInsertString(DCM_ImageType, im.image_type.c_str());
    if (im.echo) ds->putAndInsertString(DCM_EchoNumbers, std::to_string(*im.echo).c_str());
    if (im.instance) ds->putAndInsertString(DCM_InstanceNumber, std::to_string(*im.instance).c_str());
    if (im.temporal) ds->putAndInsertString(DCM_TemporalPositionIdentifier, std::to_string(*im.temporal).c_str());
    if (im.date) ds->putAndInsertString(DCM_AcquisitionDate, im.date->c_str());
    if (im.time) ds->putAndInsertString(DCM_AcquisitionTime, im.time->c_str());
    if (im.datetime) ds->putAndInsertString(DCM_AcquisitionDateTime, im.datetime->c_str());
    if (im.trigger) ds->putAndInsertString(DCM_TriggerTime, std::to_string(*im.trigger).c_str());
    ds->putAndInsertUint16(DCM_Rows, kNy);
    ds->putAndInsertUint16(DCM_Columns, kNx);
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
    ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
    ds->putAndInsertUint16(DCM_BitsAllocated, 16);
    ds->putAndInsertUint16(DCM_BitsStored, 16);
    ds->putAndInsertUint16(DCM_HighBit, 15);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
    if (im.z >= 0) {
        ds->putAndInsertString(DCM_ImagePositionPatient, ("-3\\4\\" + std::to_string(2.5 * im.z)).c_str());
        ds->putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\1\\0");
    }
    ds->putAndInsertString(DCM_PixelSpacing, "0.5\\0.75");
    ds->putAndInsertString(DCM_SliceThickness, "2");
    ds->putAndInsertString(DCM_SpacingBetweenSlices, "7");  // never the z spacing here
    std::vector<Uint16> px(std::size_t{kNx} * kNy);
    for (int y = 0; y < kNy; ++y)
        for (int x = 0; x < kNx; ++x) px[static_cast<std::size_t>(y * kNx + x)] = pixel(x, y, im.z, im.volume);
    ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
    ASSERT_TRUE(ff.saveFile(file.c_str(), EXS_LittleEndianExplicit).good()) << file;
}

enum class Naming { in_order, reversed, shuffled };

// Writes `images` into `dir`, file k of the list named after its place in the
// naming: in list order, reversed or shuffled.
void write_images(const fs::path& dir, const std::vector<Image>& images, Naming naming,
                  const std::string& series_uid = "1.2.826.0.1.3680043.9.9999.70", const std::string& prefix = "f") {
    fs::create_directories(dir);
    std::vector<std::size_t> name(images.size());
    for (std::size_t i = 0; i < name.size(); ++i) name[i] = i;
    if (naming == Naming::reversed) std::reverse(name.begin(), name.end());
    if (naming == Naming::shuffled) {
        std::mt19937 rng(11);
        std::shuffle(name.begin(), name.end(), rng);
    }
    for (std::size_t i = 0; i < images.size(); ++i) {
        char n[32];
        std::snprintf(n, sizeof n, "%s%04zu.dcm", prefix.c_str(), name[i]);
        write_image(dir / n, images[i], series_uid);
    }
}

volio::Volume read_dir(const fs::path& dir, volio::ReadOptions ro = {}) {
    auto v = volio::read(dir.string(), ro);
    EXPECT_TRUE(v.ok()) << dir << ": " << (v.ok() ? "" : v.error().to_string());
    return v.ok() ? std::move(*v) : volio::Volume{};
}

std::string meta(const volio::Spec& s, const std::string& key) {
    for (const auto& [k, v] : s.metadata)
        if (k == key) return v;
    return {};
}

// Time point t, slice z of `v` holds volume expected[t]'s pixels at position z.
void expect_volumes(const volio::Volume& v, int nz, const std::vector<int>& expected) {
    ASSERT_EQ(v.spec.type, volio::SampleType::u16);
    ASSERT_EQ(v.spec.dims, (std::array<std::uint64_t, 3>{kNx, kNy, static_cast<std::uint64_t>(nz)}));
    ASSERT_EQ(v.spec.frames, expected.size());
    for (std::size_t t = 0; t < expected.size(); ++t) {
        auto d = v.samples<std::uint16_t>(t);
        for (int z = 0; z < nz; ++z)
            for (int y = 0; y < kNy; ++y)
                for (int x = 0; x < kNx; ++x)
                    ASSERT_EQ(d[static_cast<std::size_t>((z * kNy + y) * kNx + x)], pixel(x, y, z, expected[t]))
                        << "time point " << t << " z " << z << " y " << y << " x " << x;
    }
}

// Every naming, and the series beside another in one folder (picked by UID),
// reads as `expected` with the same geometry.
void expect_order_by_headers(const std::vector<Image>& images, int nz, const std::vector<int>& expected) {
    volio::test::TempDir tmp;
    std::optional<volio::Spec> first;
    for (Naming n : {Naming::in_order, Naming::reversed, Naming::shuffled}) {
        SCOPED_TRACE(static_cast<int>(n));
        const fs::path dir = tmp.path() / ("naming" + std::to_string(static_cast<int>(n)));
        write_images(dir, images, n);
        const volio::Volume v = read_dir(dir);
        expect_volumes(v, nz, expected);
        if (!first) first = v.spec;
        EXPECT_EQ(v.spec.spacing, first->spacing);
        EXPECT_EQ(v.spec.position, first->position);
        EXPECT_EQ(v.spec.orientation, first->orientation);
        EXPECT_EQ(v.spec.metadata, first->metadata);
    }
    // The series twice in one folder (a copy in a subfolder, other names): each
    // image is read once, and the repeat is a note.
    const fs::path twice = tmp.path() / "twice";
    write_images(twice, images, Naming::shuffled, "1.2.826.0.1.3680043.9.9999.70", "a");
    write_images(twice / "copy", images, Naming::reversed, "1.2.826.0.1.3680043.9.9999.70", "b");
    {
        const volio::Volume v = read_dir(twice);
        expect_volumes(v, nz, expected);
        EXPECT_EQ(v.spec.position, first->position);
        EXPECT_EQ(v.spec.spacing, first->spacing);
        auto ov = volio::open(twice.string());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        bool noted = false;
        for (const auto& n : ov->reader->notes())
            noted |= n.code == "duplicate-files" &&
                     n.message.find(std::to_string(images.size()) + " file(s) repeat") != std::string::npos;
        EXPECT_TRUE(noted);
    }
    // Beside another multi-volume series (its images under interleaved names).
    const fs::path both = tmp.path() / "both";
    write_images(both, images, Naming::shuffled, "1.2.826.0.1.3680043.9.9999.70", "s");
    std::vector<Image> other = images;
    for (auto& im : other) im.uid_suffix += ".2";
    write_images(both, other, Naming::reversed, "1.2.826.0.1.3680043.9.9999.71", "r");
    volio::ReadOptions ro;
    ro.options = {{"series", "1.2.826.0.1.3680043.9.9999.70"}};
    expect_volumes(read_dir(both, ro), nz, expected);
    ro.options = {{"series", "1.2.826.0.1.3680043.9.9999.71"}};
    const volio::Volume v = read_dir(both, ro);
    expect_volumes(v, nz, expected);
    EXPECT_EQ(v.spec.position, first->position);
}

std::string suffix(int z, int volume) { return std::to_string(z) + "." + std::to_string(volume); }

TEST(DicomOrder, AcquisitionDateAndTimeOrderTimePointsAcrossMidnight) {
    // Three volumes at four positions. Volume 2 is acquired after midnight: its
    // AcquisitionTime alone is the smallest, so the date must be read too.
    // InstanceNumber runs against the acquisition order: it only breaks ties.
    const char* times[3][2] = {{"20240101", "235958.25"}, {"20240101", "235959.750000"}, {"20240102", "000001.125"}};
    std::vector<Image> images;
    for (int vol = 0; vol < 3; ++vol)
        for (int z = 0; z < 4; ++z) {
            Image im;
            im.z = z;
            im.volume = vol;
            im.date = times[vol][0];
            im.time = times[vol][1];
            im.instance = 100 - (vol * 4 + z);
            im.uid_suffix = suffix(z, vol);
            images.push_back(im);
        }
    expect_order_by_headers(images, 4, {0, 1, 2});
    volio::test::TempDir tmp;
    write_images(tmp.path(), images, Naming::reversed);
    const volio::Volume v = read_dir(tmp.path());
    EXPECT_EQ(meta(v.spec, "dicom.time_order"), "acquisition date and time, InstanceNumber");
    EXPECT_DOUBLE_EQ(v.spec.spacing[2], 2.5);  // from the positions, not SpacingBetweenSlices 7
}

TEST(DicomOrder, AcquisitionDateTimeAndTemporalPositionComeFirst) {
    // AcquisitionDateTime (DT with fractions and a zone offset) against InstanceNumber...
    std::vector<Image> images;
    const char* dt[3] = {"20240301101500.5+0100", "20240301091500.75+0000", "20240301101501-0000"};
    // ...in UTC: 09:15:00.5, 09:15:00.75, 10:15:01: volume order 0, 1, 2.
    for (int vol = 0; vol < 3; ++vol)
        for (int z = 0; z < 2; ++z) {
            Image im;
            im.z = z;
            im.volume = vol;
            im.datetime = dt[vol];
            im.instance = 10 - vol;
            im.uid_suffix = suffix(z, vol);
            images.push_back(im);
        }
    expect_order_by_headers(images, 2, {0, 1, 2});
    // TemporalPositionIdentifier, where every image has it, goes before the times.
    for (auto& im : images) im.temporal = 3 - im.volume;
    expect_order_by_headers(images, 2, {2, 1, 0});
}

TEST(DicomOrder, TriggerTimeOrdersOnlyWhereItDiffersAtOnePosition) {
    // A cine: four phases at three positions, one AcquisitionTime per position;
    // the phases differ only in TriggerTime; InstanceNumber runs against it.
    std::vector<Image> images;
    for (int phase = 0; phase < 4; ++phase)
        for (int z = 0; z < 3; ++z) {
            Image im;
            im.z = z;
            im.volume = phase;
            im.time = "1200" + std::to_string(10 + z) + ".5";
            im.trigger = 40.0 * phase + z;
            im.instance = 50 - phase;
            im.uid_suffix = suffix(z, phase);
            images.push_back(im);
        }
    expect_order_by_headers(images, 3, {0, 1, 2, 3});
    // TriggerTime that is the same at each position (one per slice) orders nothing:
    // InstanceNumber does.
    for (auto& im : images) im.trigger = 10.0 * (3 - im.z);
    expect_order_by_headers(images, 3, {3, 2, 1, 0});
    // TriggerTime on some images only orders nothing either.
    for (auto& im : images) im.trigger = 40.0 * im.volume + im.z;
    images[5].trigger.reset();
    expect_order_by_headers(images, 3, {3, 2, 1, 0});
}

TEST(DicomOrder, InstanceNumberThenSopInstanceUidWithoutTimes) {
    std::vector<Image> images;
    for (int vol = 0; vol < 3; ++vol)
        for (int z = 0; z < 3; ++z) {
            Image im;
            im.z = z;
            im.volume = vol;
            im.instance = 1 + vol * 3 + (2 - z);
            im.uid_suffix = suffix(z, vol);
            images.push_back(im);
        }
    expect_order_by_headers(images, 3, {0, 1, 2});
    // No InstanceNumber either: SOPInstanceUID (compared as text), never the file name.
    for (auto& im : images) {
        im.instance.reset();
        im.uid_suffix = std::to_string(9 - im.volume) + "." + std::to_string(im.z);
    }
    expect_order_by_headers(images, 3, {2, 1, 0});
}

// Two kinds at each of four positions, acquired together; InstanceNumbers put
// magnitude first at even positions and phase first at odd ones, so that time
// order alone would mix the kinds.
std::vector<Image> two_kinds(const std::function<void(Image&, int kind)>& mark) {
    std::vector<Image> images;
    for (int z = 0; z < 4; ++z)
        for (int kind = 0; kind < 2; ++kind) {
            Image im;
            im.z = z;
            im.volume = kind;
            im.date = "20230505";
            im.time = "081500";
            im.instance = 1 + 2 * z + (z % 2 == 0 ? kind : 1 - kind);
            im.uid_suffix = suffix(z, kind);
            mark(im, kind);
            images.push_back(im);
        }
    return images;
}

TEST(DicomOrder, TwoImageKindsAtOnePositionSplitByKind) {
    const auto mag_phase = two_kinds([](Image& im, int kind) {
        im.image_type = kind == 0 ? "ORIGINAL\\PRIMARY\\M\\ND" : "ORIGINAL\\PRIMARY\\P\\ND";
    });
    expect_order_by_headers(mag_phase, 4, {0, 1});
    volio::test::TempDir tmp;
    write_images(tmp.path(), mag_phase, Naming::reversed);
    auto ov = volio::open(tmp.path().string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(meta(ov->spec, "dicom.time_point_kinds"),
              "1: ImageType=ORIGINAL\\PRIMARY\\M\\ND; 2: ImageType=ORIGINAL\\PRIMARY\\P\\ND");
    bool noted = false;
    for (const auto& n : ov->reader->notes())
        if (n.code == "time-points") {
            noted = true;
            EXPECT_NE(n.message.find("they differ in ImageType"), std::string::npos) << n.message;
        }
    EXPECT_TRUE(noted);

    // Two echoes, told apart by EchoNumbers; the echo acquired second has the
    // smaller InstanceNumber at position 0, so it is time point 1.
    auto echoes = two_kinds([](Image& im, int kind) { im.echo = kind + 1; });
    for (auto& im : echoes)
        if (im.z == 0) im.instance = im.volume == 0 ? 2 : 1;
    expect_order_by_headers(echoes, 4, {1, 0});

    // Kinds that are not alike at every position do not split: time order does, with a note.
    auto uneven = two_kinds([](Image& im, int kind) { im.echo = im.z == 3 ? 3 : kind + 1; });
    volio::test::TempDir tmp2;
    write_images(tmp2.path(), uneven, Naming::shuffled);
    auto ou = volio::open(tmp2.path().string());
    ASSERT_TRUE(ou.ok()) << ou.error().to_string();
    bool kinds_note = false;
    for (const auto& n : ou->reader->notes()) kinds_note = kinds_note || n.code == "image-kinds";
    EXPECT_TRUE(kinds_note);
}

TEST(DicomOrder, InfoReportsWhatDistinguishesTheTimePoints) {
    const auto images = two_kinds([](Image& im, int kind) {
        im.image_type = kind == 0 ? "ORIGINAL\\PRIMARY\\M\\ND" : "ORIGINAL\\PRIMARY\\P\\ND";
        im.echo = 1;
    });
    volio::test::TempDir tmp;
    write_images(tmp.path(), images, Naming::shuffled);
    auto text = volio::test::run_cli({"info", tmp.path().string()});
    ASSERT_EQ(text.exit_code, 0) << text.err;
    EXPECT_TRUE(volio::test::cli::contains(text.out, "read as 2 time steps, ordered by acquisition date and time, "
                                                "InstanceNumber; they differ in ImageType"))
        << text.out;
    EXPECT_TRUE(volio::test::cli::contains(text.out, "dicom.time_point_kinds = 1: ImageType=ORIGINAL\\PRIMARY\\M\\ND; "
                                                "2: ImageType=ORIGINAL\\PRIMARY\\P\\ND"))
        << text.out;
    auto json = volio::test::run_cli({"info", "--json", tmp.path().string()});
    ASSERT_EQ(json.exit_code, 0) << json.err;
    auto doc = volio::test::cli::parse_json(json.out);
    ASSERT_TRUE(doc) << json.out;
    EXPECT_TRUE(volio::test::cli::contains(json.out, "\"dicom.time_point_kinds\": \"1: ImageType=ORIGINAL\\\\PRIMARY\\\\M\\\\ND; "
                                                "2: ImageType=ORIGINAL\\\\PRIMARY\\\\P\\\\ND\""))
        << json.out;
    EXPECT_TRUE(volio::test::cli::contains(json.out, "they differ in ImageType")) << json.out;
}

// --- files without ImagePositionPatient -------------------------------------------

TEST(DicomOrder, FilesWithoutPositionsAreTimePointsWithoutInventedSpacing) {
    std::vector<Image> images;
    for (int vol = 0; vol < 3; ++vol) {
        Image im;
        im.z = -1;
        im.volume = vol;
        im.instance = 7 + vol;
        im.uid_suffix = suffix(0, vol);
        images.push_back(im);
    }
    for (Naming n : {Naming::in_order, Naming::reversed, Naming::shuffled}) {
        volio::test::TempDir tmp;
        write_images(tmp.path(), images, n);
        auto ov = volio::open(tmp.path().string());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(ov->spec.dims[2], 1u);
        EXPECT_EQ(ov->spec.frames, 3u);
        EXPECT_EQ(ov->spec.spacing[2], 1.0);  // not SpacingBetweenSlices 7
        bool noted = false;
        for (const auto& note : ov->reader->notes())
            if (note.code == "no-positions") {
                noted = true;
                EXPECT_NE(note.message.find("3 files carry no ImagePositionPatient: read as 3 time points"),
                          std::string::npos)
                    << note.message;
            }
        EXPECT_TRUE(noted);
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        for (int t = 0; t < 3; ++t) EXPECT_EQ(v->samples<std::uint16_t>(static_cast<std::size_t>(t))[6], pixel(1, 1, -1, t));
    }
    // Some with positions, some without: a stack in time order, its z spacing unknown.
    images[1].z = 4;
    images[2].z = 5;
    volio::test::TempDir tmp;
    write_images(tmp.path(), images, Naming::reversed);
    auto ov = volio::open(tmp.path().string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.dims[2], 3u);
    EXPECT_EQ(ov->spec.frames, 1u);
    EXPECT_EQ(ov->spec.spacing[2], 1.0);
    bool noted = false;
    for (const auto& note : ov->reader->notes())
        noted = noted || (note.code == "no-positions" && note.message.find("z spacing is unknown") != std::string::npos);
    EXPECT_TRUE(noted);
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    auto d = v->samples<std::uint16_t>(0);
    for (int z = 0; z < 3; ++z)
        EXPECT_EQ(d[static_cast<std::size_t>(z * kNx * kNy)], pixel(0, 0, images[static_cast<std::size_t>(z)].z, z));
}

// --- an enhanced file whose frames carry their own values --------------------------

// Frame f of the enhanced file: position z = f % 3, kind f / 3 (magnitude, then
// a field map), stored magnitude first.
struct FrameKind {
    double slope, intercept, centre, width, rw_slope;
    const char* frame_type;
};
const FrameKind kKinds[2] = {{1, 0, 300, 600, 1, "ORIGINAL\\PRIMARY\\M\\NONE"},
                             {2, -4096, 0, 1000, 0.5, "DERIVED\\PRIMARY\\FIELD_MAP\\NONE"}};

std::uint16_t enhanced_pixel(int x, int y, int z, int kind) {
    return static_cast<std::uint16_t>(kind == 0 ? 50 * z + 7 * y + x : 3000 + 37 * z + 11 * y + 3 * x);
}

void write_enhanced(const fs::path& file, bool same_rescale) {
    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    ds->putAndInsertString(DCM_SOPClassUID, UID_EnhancedMRImageStorage);
    ds->putAndInsertString(DCM_SOPInstanceUID, "1.2.826.0.1.3680043.9.9999.80.1");
    ds->putAndInsertString(DCM_SeriesInstanceUID, "1.2.826.0.1.3680043.9.9999.80");
    ds->putAndInsertString(DCM_Modality, "MR");
    ds->putAndInsertString(DCM_ImageType, "ORIGINAL\\PRIMARY\\MIXED\\NONE");
    ds->putAndInsertString(DCM_NumberOfFrames, "6");
    ds->putAndInsertUint16(DCM_Rows, kNy);
    ds->putAndInsertUint16(DCM_Columns, kNx);
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
    ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
    ds->putAndInsertUint16(DCM_BitsAllocated, 16);
    ds->putAndInsertUint16(DCM_BitsStored, 12);  // so that either rescale alone would fit int16
    ds->putAndInsertUint16(DCM_HighBit, 11);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
    DcmItem* shared = nullptr;
    ASSERT_TRUE(ds->findOrCreateSequenceItem(DCM_SharedFunctionalGroupsSequence, shared, 0).good());
    DcmItem* it = nullptr;
    ASSERT_TRUE(shared->findOrCreateSequenceItem(DCM_PixelMeasuresSequence, it, 0).good());
    it->putAndInsertString(DCM_PixelSpacing, "0.5\\0.75");
    it->putAndInsertString(DCM_SliceThickness, "3");
    ASSERT_TRUE(shared->findOrCreateSequenceItem(DCM_PlaneOrientationSequence, it, 0).good());
    it->putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\1\\0");
    std::vector<Uint16> px;
    for (int f = 0; f < 6; ++f) {
        const int z = f % 3, kind = f / 3;
        const FrameKind& k = kKinds[same_rescale ? 0 : kind];
        DcmItem* frame = nullptr;
        ASSERT_TRUE(ds->findOrCreateSequenceItem(DCM_PerFrameFunctionalGroupsSequence, frame, -2).good());
        ASSERT_TRUE(frame->findOrCreateSequenceItem(DCM_PlanePositionSequence, it, 0).good());
        it->putAndInsertString(DCM_ImagePositionPatient, ("10\\20\\" + std::to_string(3 * z)).c_str());
        ASSERT_TRUE(frame->findOrCreateSequenceItem(DCM_FrameContentSequence, it, 0).good());
        it->putAndInsertString(DCM_FrameAcquisitionDateTime, ("2024010112000" + std::to_string(z) + ".5").c_str());
        ASSERT_TRUE(frame->findOrCreateSequenceItem(DCM_PixelValueTransformationSequence, it, 0).good());
        it->putAndInsertString(DCM_RescaleSlope, std::to_string(k.slope).c_str());
        it->putAndInsertString(DCM_RescaleIntercept, std::to_string(k.intercept).c_str());
        ASSERT_TRUE(frame->findOrCreateSequenceItem(DCM_FrameVOILUTSequence, it, 0).good());
        it->putAndInsertString(DCM_WindowCenter, std::to_string(kKinds[kind].centre).c_str());
        it->putAndInsertString(DCM_WindowWidth, std::to_string(kKinds[kind].width).c_str());
        ASSERT_TRUE(frame->findOrCreateSequenceItem(DCM_RealWorldValueMappingSequence, it, 0).good());
        it->putAndInsertFloat64(DCM_RealWorldValueSlope, kKinds[kind].rw_slope);
        it->putAndInsertFloat64(DCM_RealWorldValueIntercept, 0);
        it->putAndInsertString(DCM_LUTLabel, kind == 0 ? "MAG" : "HZ");
        ASSERT_TRUE(frame->findOrCreateSequenceItem(DCM_MRImageFrameTypeSequence, it, 0).good());
        it->putAndInsertString(DCM_FrameType, kKinds[kind].frame_type);
        for (int y = 0; y < kNy; ++y)
            for (int x = 0; x < kNx; ++x) px.push_back(enhanced_pixel(x, y, z, kind));
    }
    ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
    ASSERT_TRUE(ff.saveFile(file.c_str(), EXS_LittleEndianExplicit).good()) << file;
}

const volio::Note* find_note(const volio::OpenedVolume& ov, const std::string& code) {
    for (const auto& n : ov.reader->notes())
        if (n.code == code) return &n;
    return nullptr;
}

TEST(DicomOrder, EnhancedFramesAreRescaledEachWithItsOwnValues) {
    volio::test::TempDir tmp;
    const fs::path file = tmp / "enhanced.dcm";
    write_enhanced(file, false);

    // By default the stored values, two time points (the kinds), the first frame's rescale recorded.
    auto ov = volio::open(file.string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.type, volio::SampleType::u16);
    EXPECT_EQ(ov->spec.dims, (std::array<std::uint64_t, 3>{kNx, kNy, 3}));
    EXPECT_EQ(ov->spec.frames, 2u);
    EXPECT_DOUBLE_EQ(ov->spec.spacing[2], 3.0);
    ASSERT_TRUE(ov->spec.rescale);
    EXPECT_EQ(*ov->spec.rescale, (volio::Rescale{1, 0}));
    const volio::Note* r = find_note(*ov, "rescale-varies");
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(r->message, "RescaleSlope/Intercept differ between frames (time point 1: slope 1 intercept 0; "
                          "time point 2: slope 2 intercept -4096): the first is recorded; --rescale applies each");
    const volio::Note* w = find_note(*ov, "window-varies");
    ASSERT_NE(w, nullptr);
    EXPECT_NE(w->message.find("time point 1: centre 300 width 600; time point 2: centre 0 width 1000"),
              std::string::npos)
        << w->message;
    const volio::Note* rw = find_note(*ov, "real-world-varies");
    ASSERT_NE(rw, nullptr);
    EXPECT_NE(rw->message.find("time point 1: slope 1 intercept 0 MAG; time point 2: slope 0.5 intercept 0 HZ"),
              std::string::npos)
        << rw->message;
    EXPECT_EQ(meta(ov->spec, "dicom.RealWorldValueMapping"), "slope 1 intercept 0 units MAG");
    EXPECT_EQ(meta(ov->spec, "dicom.time_point_kinds"),
              "1: FrameType=ORIGINAL\\PRIMARY\\M\\NONE; 2: FrameType=DERIVED\\PRIMARY\\FIELD_MAP\\NONE");
    auto stored = ov->read_all();
    ASSERT_TRUE(stored.ok()) << stored.error().to_string();
    for (int kind = 0; kind < 2; ++kind) {
        auto d = stored->samples<std::uint16_t>(static_cast<std::size_t>(kind));
        for (int z = 0; z < 3; ++z)
            for (int y = 0; y < kNy; ++y)
                for (int x = 0; x < kNx; ++x)
                    ASSERT_EQ(d[static_cast<std::size_t>((z * kNy + y) * kNx + x)], enhanced_pixel(x, y, z, kind));
    }

    // --rescale: float32 (the slopes differ, though each alone would give int16),
    // each frame by its own values, exactly.
    volio::ReadOptions ro;
    ro.options = {{"rescale", "1"}};
    auto rv = volio::open(file.string(), ro);
    ASSERT_TRUE(rv.ok()) << rv.error().to_string();
    EXPECT_EQ(rv->spec.type, volio::SampleType::f32);
    EXPECT_FALSE(rv->spec.rescale);
    ASSERT_NE(find_note(*rv, "rescale-varies"), nullptr);
    EXPECT_NE(find_note(*rv, "rescale-varies")->message.find("each applied to its own image (float32)"), std::string::npos);
    auto v = rv->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    for (int kind = 0; kind < 2; ++kind) {
        auto d = v->samples<float>(static_cast<std::size_t>(kind));
        for (int z = 0; z < 3; ++z)
            for (int y = 0; y < kNy; ++y)
                for (int x = 0; x < kNx; ++x) {
                    const double expect = kKinds[kind].slope * enhanced_pixel(x, y, z, kind) + kKinds[kind].intercept;
                    ASSERT_EQ(d[static_cast<std::size_t>((z * kNy + y) * kNx + x)], static_cast<float>(expect))
                        << "kind " << kind << " z " << z << " y " << y << " x " << x;
                }
    }
    // The field map's values are the scaled ones, not the stored 3000s.
    EXPECT_EQ(v->samples<float>(1)[0], 2.0f * 3000 - 4096);

    // Frames that agree keep the integer rule: int16, no note.
    const fs::path same = tmp / "same.dcm";
    write_enhanced(same, true);
    auto sv = volio::open(same.string(), ro);
    ASSERT_TRUE(sv.ok()) << sv.error().to_string();
    EXPECT_EQ(sv->spec.type, volio::SampleType::i16);
    EXPECT_EQ(find_note(*sv, "rescale-varies"), nullptr);
}

TEST(DicomOrder, InfoSaysTheRescaleVariesPerFrame) {
    volio::test::TempDir tmp;
    const fs::path file = tmp / "enhanced.dcm";
    write_enhanced(file, false);
    auto r = volio::test::run_cli({"info", file.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(volio::test::cli::contains(r.out, "rescale-varies: RescaleSlope/Intercept differ between frames")) << r.out;
    auto j = volio::test::run_cli({"info", "--json", "--rescale", file.string()});
    ASSERT_EQ(j.exit_code, 0) << j.err;
    EXPECT_TRUE(volio::test::cli::contains(j.out, "\"type\": \"float32\"")) << j.out;
    EXPECT_TRUE(volio::test::cli::contains(j.out, "\"code\": \"rescale-varies\"")) << j.out;
}

}  // namespace
