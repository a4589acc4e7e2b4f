// Every DICOM file and series folder of corpus/real opens with the facts of
// corpus/real/MANIFEST.md (dims, type, channels, spacing, first position, the
// series order it lists); transfer-syntax variants decode to the same voxels;
// the irregular series is refused, then kept with its gaps reported; 12-bit
// data with junk high bits is masked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::test::corpus_dir;

fs::path dicom_dir() { return corpus_dir() / "real" / "dicom"; }

std::vector<double> numbers_in(const std::string& s) {
    std::vector<double> v;
    std::istringstream in(s);
    double d;
    while (in >> d) v.push_back(d);
    return v;
}

std::string meta(const volio::Spec& s, const std::string& key) {
    for (const auto& [k, v] : s.metadata)
        if (k == key) return v;
    return {};
}

std::vector<volio::test::ManifestRow> dicom_rows() {
    std::string problem;
    auto rows = volio::test::read_manifest_table(corpus_dir() / "real" / "MANIFEST.md",
                                                 {"path", "format", "x", "y", "z", "t", "c", "dtype", "spacing",
                                                  "origin", "notes"},
                                                 problem);
    EXPECT_TRUE(problem.empty()) << problem;
    std::vector<volio::test::ManifestRow> out;
    for (auto& r : rows)
        if (r["format"].rfind("dicom", 0) == 0 && r["notes"].find("EXPECT_ERROR") == std::string::npos) out.push_back(r);
    return out;
}

volio::ReadOptions irregular_ok() {
    volio::ReadOptions ro;
    ro.options = {{"allow-irregular", "1"}};
    return ro;
}

TEST(DicomCorpus, EveryManifestRowOpensWithItsFacts) {
    VOLIO_REQUIRE_CORPUS();
    auto rows = dicom_rows();
    ASSERT_GE(rows.size(), 40u);
    for (auto& r : rows) {
        SCOPED_TRACE(r["path"]);
        auto ov = volio::open((dicom_dir().parent_path() / r["path"]).string(), irregular_ok());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        const volio::Spec& s = ov->spec;
        EXPECT_EQ(ov->format->name, "dicom");
        EXPECT_EQ(s.dims[0], std::stoull(r["x"]));
        EXPECT_EQ(s.dims[1], std::stoull(r["y"]));
        EXPECT_EQ(s.dims[2], std::stoull(r["z"]));
        EXPECT_EQ(s.frames, std::stoull(r["t"]));
        EXPECT_EQ(s.channel_count(), std::stoul(r["c"]));
        EXPECT_STREQ(volio::sample_type_name(s.type), r["dtype"].c_str());
        // Spacing cells list what the file states (x y [z]); blanks are not stated.
        auto sp = numbers_in(r["spacing"]);
        if (sp.size() == 3 || sp.size() == 2) {
            for (std::size_t i = 0; i < sp.size(); ++i) EXPECT_NEAR(s.spacing[i], sp[i], 1e-4 * std::max(1.0, sp[i])) << i;
        } else if (sp.size() == 1) {
            EXPECT_NEAR(s.spacing[2], sp[0], 1e-6);  // only z stated (no PixelSpacing)
        }
        auto origin = numbers_in(r["origin"]);
        if (origin.size() == 3) {
            auto first = numbers_in(meta(s, "dicom.first_position"));
            ASSERT_EQ(first.size(), 3u);
            for (int i = 0; i < 3; ++i) EXPECT_NEAR(first[static_cast<std::size_t>(i)], origin[static_cast<std::size_t>(i)], 1e-4);
            // The model's position is the centre: first voxel + half the extent along each axis.
            for (int i = 0; i < 3; ++i) {
                double c = origin[static_cast<std::size_t>(i)];
                for (int a = 0; a < 3; ++a)
                    c += s.orientation[static_cast<std::size_t>(3 * a + i)] * s.spacing[static_cast<std::size_t>(a)] *
                         (static_cast<double>(s.dims[static_cast<std::size_t>(a)]) - 1) / 2;
                EXPECT_NEAR(s.position[static_cast<std::size_t>(i)], c, 1e-3) << "axis " << i;
            }
        }
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
    }
}

// Slice k of a series is the file MANIFEST lists k-th ("files in sorted order: ...").
TEST(DicomCorpus, SeriesOrderIsTheManifestOrder) {
    VOLIO_REQUIRE_CORPUS();
    int series = 0;
    for (auto& r : dicom_rows()) {
        if (r["format"] != "dicom-series") continue;
        SCOPED_TRACE(r["path"]);
        ++series;
        const std::string& notes = r["notes"];
        const std::string key = "files in sorted order: ";
        auto at = notes.find(key);
        ASSERT_NE(at, std::string::npos);
        std::string list = notes.substr(at + key.size());
        list = list.substr(0, list.find(';'));
        std::istringstream in(list);
        std::vector<std::string> files;
        for (std::string f; in >> f;) files.push_back(f);
        const fs::path folder = dicom_dir().parent_path() / r["path"];
        auto whole = volio::read(folder.string(), irregular_ok());
        ASSERT_TRUE(whole.ok()) << whole.error().to_string();
        ASSERT_EQ(files.size(), whole->spec.dims[2]);
        const std::size_t slice = whole->spec.bytes_per_slice();
        for (std::size_t k = 0; k < files.size(); ++k) {
            auto one = volio::read((folder / files[k]).string());
            ASSERT_TRUE(one.ok()) << one.error().to_string();
            ASSERT_EQ(one->frames[0].size(), slice);
            EXPECT_EQ(std::memcmp(one->frames[0].data(), whole->frames[0].data() + k * slice, slice), 0)
                << "slice " << k << " is not " << files[k];
        }
    }
    EXPECT_EQ(series, 4);
}

void expect_same_voxels(const std::vector<std::string>& files) {
    SCOPED_TRACE(files.front());
    auto ref = volio::read((dicom_dir() / files.front()).string());
    ASSERT_TRUE(ref.ok()) << ref.error().to_string();
    for (std::size_t i = 1; i < files.size(); ++i) {
        auto v = volio::read((dicom_dir() / files[i]).string());
        ASSERT_TRUE(v.ok()) << files[i] << ": " << v.error().to_string();
        EXPECT_TRUE(volio::test::same_voxels(*ref, *v)) << files[i];
    }
}

TEST(DicomCorpus, TransferSyntaxVariantsDecodeIdentically) {
    VOLIO_REQUIRE_CORPUS();
    expect_same_voxels({"mr_small_ts/MR_small.dcm", "mr_small_ts/MR_small_implicit.dcm",
                        "mr_small_ts/MR_small_bigendian.dcm", "mr_small_ts/MR_small_expb.dcm",
                        "mr_small_ts/MR_small_RLE.dcm", "mr_small_ts/MR_small_jpeg_ls_lossless.dcm",
                        "mr_small_ts/MR_small_jp2klossless.dcm", "mr_small_ts/MR_small_padded.dcm"});
    expect_same_voxels({"multiframe/emri_small.dcm", "multiframe/emri_small_big_endian.dcm",
                        "multiframe/emri_small_RLE.dcm", "multiframe/emri_small_jpeg_ls_lossless.dcm",
                        "multiframe/emri_small_jpeg_2k_lossless.dcm"});
    expect_same_voxels({"multiframe/rtdose.dcm", "multiframe/rtdose_expb.dcm", "multiframe/rtdose_rle.dcm"});
    expect_same_voxels({"multiframe/SC_rgb_expb_16bit_2frame.dcm", "multiframe/SC_rgb_rle_16bit_2frame.dcm"});
    std::vector<std::string> mosaic;
    for (int i = 1; i <= 9; ++i) mosaic.push_back("transfer_syntax_mosaic/" + std::to_string(i) + ".dcm");
    expect_same_voxels(mosaic);
}

TEST(DicomCorpus, IrregularSeriesIsRefusedThenKeptWithItsGaps) {
    VOLIO_REQUIRE_CORPUS();
    const std::string dir = (dicom_dir() / "ct_4slices_irregular").string();
    auto refused = volio::open(dir);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().code, volio::Errc::unsupported);
    EXPECT_NE(refused.error().message.find("202.5 1.25 1.25"), std::string::npos) << refused.error().message;
    EXPECT_NE(refused.error().message.find("--allow-irregular"), std::string::npos);

    auto kept = volio::open(dir, irregular_ok());
    ASSERT_TRUE(kept.ok()) << kept.error().to_string();
    std::vector<std::string> codes;
    for (const auto& n : kept->reader->notes()) codes.push_back(n.code);
    EXPECT_NE(std::find(codes.begin(), codes.end(), "non-uniform-spacing"), codes.end());
    EXPECT_NE(std::find(codes.begin(), codes.end(), "missing-slices"), codes.end());
    EXPECT_EQ(meta(kept->spec, "dicom.slice_positions"), "-99.480003 103.019997 104.269997 105.519997");
}

TEST(DicomCorpus, TwelveBitJunkHighBitsAreMasked) {
    VOLIO_REQUIRE_CORPUS();
    for (const char* f : {"bits12/12bitUnsigned.dcm", "bits12/12bitUnsigned_0x0F0F.dcm"}) {
        SCOPED_TRACE(f);
        auto v = volio::read((dicom_dir() / f).string());
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        auto s = v->samples<std::uint16_t>(0);
        EXPECT_LE(*std::max_element(s.begin(), s.end()), 4095);
        EXPECT_GT(*std::max_element(s.begin(), s.end()), 0);
    }
    // The clean file's raw data has bit 12 set in 42 pixels (raw maximum 4379): BitsStored
    // masks them. The 0x0F0F file is that image with 360 pixels overwritten by 0x0F0F or
    // 0xFFFF, which read as 0x0F0F and 0x0FFF.
    auto clean = volio::read((dicom_dir() / "bits12/12bitUnsigned.dcm").string());
    auto junk = volio::read((dicom_dir() / "bits12/12bitUnsigned_0x0F0F.dcm").string());
    ASSERT_TRUE(clean.ok() && junk.ok());
    auto a = clean->samples<std::uint16_t>(0), b = junk->samples<std::uint16_t>(0);
    ASSERT_EQ(a.size(), b.size());
    std::size_t marked = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i] == b[i]) continue;
        ASSERT_TRUE(b[i] == 0x0F0F || b[i] == 0x0FFF) << i << ": " << b[i];
        ++marked;
    }
    EXPECT_EQ(marked, 360u);
    // Signed 12-bit: sign-extended from bit 11, so within [-2048, 2047].
    auto sgn = volio::read((dicom_dir() / "bits12/12bitSigned_0x0F0F.dcm").string());
    ASSERT_TRUE(sgn.ok()) << sgn.error().to_string();
    auto s = sgn->samples<std::int16_t>(0);
    EXPECT_GE(*std::min_element(s.begin(), s.end()), -2048);
    EXPECT_LE(*std::max_element(s.begin(), s.end()), 2047);
}

TEST(DicomCorpus, PatientFieldsOnlyWithShowPhi) {
    VOLIO_REQUIRE_CORPUS();
    const std::string f = (dicom_dir() / "misc" / "CT_small.dcm").string();
    auto hidden = volio::read_spec(f);
    ASSERT_TRUE(hidden.ok());
    EXPECT_EQ(meta(*hidden, "dicom.PatientName"), "");
    EXPECT_EQ(meta(*hidden, "dicom.PatientID"), "");
    volio::ReadOptions ro;
    ro.options = {{"show-phi", "1"}};
    auto shown = volio::read_spec(f, ro);
    ASSERT_TRUE(shown.ok());
    EXPECT_EQ(meta(*shown, "dicom.PatientName"), "CompressedSamples^CT1");
    EXPECT_EQ(meta(*shown, "dicom.Modality"), "CT");
}

TEST(DicomCorpus, RescaleAppliesSlopeAndIntercept) {
    VOLIO_REQUIRE_CORPUS();
    const std::string f = (dicom_dir() / "misc" / "CT_small.dcm").string();
    auto stored = volio::read(f);
    ASSERT_TRUE(stored.ok());
    ASSERT_TRUE(stored->spec.rescale.has_value());
    const volio::Rescale r = *stored->spec.rescale;
    volio::ReadOptions ro;
    ro.options = {{"rescale", "1"}};
    auto hu = volio::read(f, ro);
    ASSERT_TRUE(hu.ok()) << hu.error().to_string();
    EXPECT_FALSE(hu->spec.rescale.has_value());
    // CT_small stores 16 bits: the rescaled range -33792..31743 does not fit int16.
    ASSERT_EQ(hu->spec.type, volio::SampleType::f32);
    auto a = stored->samples<std::int16_t>(0);
    auto b = hu->samples<float>(0);
    for (std::size_t i = 0; i < a.size(); ++i)
        ASSERT_EQ(b[i], static_cast<float>(r.slope * a[i] + r.intercept)) << i;
}

}  // namespace
