// Transfer syntaxes on files made here (issue 16, item 5): an uncompressed
// original written with DCMTK, then DCMTK's own tools make each variant (JPEG
// baseline 8-bit, JPEG extended 12-bit, JPEG-LS near-lossless, RLE with three
// samples, deflated explicit little endian; big-endian and implicit little-endian
// multi-frame files are written directly). Every voxel is checked against the
// original: exactly for the lossless ones; for the lossy ones within the codec's
// bound (JPEG-LS: NEAR) or exactly as DCMTK's own decompressor gives them (JPEG,
// which has no stated bound), and `info` notes "lossy". Also: the compiled-in
// data dictionary against the one DCMTK loads from its files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dctk.h"

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;

constexpr Uint16 kCols = 24, kRows = 20;

struct Original {
    int bits = 8;         // 8: 8-bit samples; 12: 12 of 16 bits
    int samples = 1;      // 1 or 3 (RGB, interleaved)
    int frames = 1;
};

// A smooth ramp with a little texture: JPEG keeps it close, and every value differs.
int value(const Original& o, int x, int y, int f, int c) {
    const int top = o.bits == 8 ? 255 : 4095;
    return (x * 9 + y * 5 + f * 37 + c * 60 + ((x * y) % 7)) * (top / 255) % (top + 1);
}

// The original as stored samples, frame-major, interleaved.
std::vector<int> original_samples(const Original& o) {
    std::vector<int> v;
    for (int f = 0; f < o.frames; ++f)
        for (int y = 0; y < kRows; ++y)
            for (int x = 0; x < kCols; ++x)
                for (int c = 0; c < o.samples; ++c) v.push_back(value(o, x, y, f, c));
    return v;
}

void write_original(const Original& o, const fs::path& path, E_TransferSyntax xfer) {
    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    char uid[100];
    ds->putAndInsertString(DCM_SOPClassUID, o.frames > 1 ? UID_MultiframeGrayscaleWordSecondaryCaptureImageStorage
                                                         : UID_SecondaryCaptureImageStorage);
    ds->putAndInsertString(DCM_SOPInstanceUID, dcmGenerateUniqueIdentifier(uid));
    ds->putAndInsertString(DCM_SeriesInstanceUID, "1.2.826.0.1.3680043.9.9999.160");
    ds->putAndInsertString(DCM_Modality, "OT");
    ds->putAndInsertUint16(DCM_Rows, kRows);
    ds->putAndInsertUint16(DCM_Columns, kCols);
    ds->putAndInsertUint16(DCM_SamplesPerPixel, static_cast<Uint16>(o.samples));
    ds->putAndInsertString(DCM_PhotometricInterpretation, o.samples == 3 ? "RGB" : "MONOCHROME2");
    if (o.samples == 3) ds->putAndInsertUint16(DCM_PlanarConfiguration, 0);
    ds->putAndInsertUint16(DCM_BitsAllocated, o.bits == 8 ? 8 : 16);
    ds->putAndInsertUint16(DCM_BitsStored, static_cast<Uint16>(o.bits));
    ds->putAndInsertUint16(DCM_HighBit, static_cast<Uint16>(o.bits - 1));
    ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
    if (o.frames > 1) ds->putAndInsertString(DCM_NumberOfFrames, std::to_string(o.frames).c_str());
    const std::vector<int> v = original_samples(o);
    if (o.bits == 8) {
        std::vector<Uint8> px(v.begin(), v.end());
        ds->putAndInsertUint8Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
    } else {
        std::vector<Uint16> px(v.begin(), v.end());
        ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
    }
    ASSERT_TRUE(ff.saveFile(path.c_str(), xfer).good()) << path;
}

// Every sample of a volume as ints, frame-major (the order of original_samples).
std::vector<int> decoded_samples(const volio::Volume& v) {
    std::vector<int> out;
    for (std::uint64_t f = 0; f < v.spec.frames; ++f) {
        if (v.spec.type == volio::SampleType::u8) {
            for (auto s : v.samples<std::uint8_t>(static_cast<std::size_t>(f))) out.push_back(s);
        } else {
            for (auto s : v.samples<std::uint16_t>(static_cast<std::size_t>(f))) out.push_back(s);
        }
    }
    return out;
}

bool has_note(const volio::OpenedVolume& ov, const std::string& code) {
    for (const auto& n : ov.reader->notes())
        if (n.code == code) return true;
    return false;
}

bool have_tools() {
    return std::system("command -v dcmcjpeg >/dev/null 2>&1 && command -v dcmdjpeg >/dev/null 2>&1 && "
                       "command -v dcmcjpls >/dev/null 2>&1 && command -v dcmcrle >/dev/null 2>&1 && "
                       "command -v dcmconv >/dev/null 2>&1") == 0;
}

void run(const std::string& cmd) { ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd; }

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

struct Case {
    const char* name;
    Original original;
    const char* tool;        // made from the original with "TOOL in out"
    const char* compression; // Spec::compression
    int max_error;           // 0: lossless; > 0: the codec's bound; -1: JPEG (no bound: as dcmdjpeg decodes)
};

TEST(DicomTransferSyntax, EveryVariantDecodesToTheOriginalOrWithinItsBound) {
    if (!have_tools()) GTEST_SKIP() << "dcmtk command-line tools (dcmcjpeg, dcmdjpeg, dcmcjpls, dcmcrle, dcmconv) not installed";
    volio::test::TempDir tmp;
    const Case cases[] = {
        {"jpeg-baseline-8bit", {8, 1, 1}, "dcmcjpeg +eb +q 95", "jpeg", -1},
        {"jpeg-extended-12bit", {12, 1, 1}, "dcmcjpeg +ee +q 95", "jpeg", -1},
        {"jpeg-ls-near-lossless", {12, 1, 1}, "dcmcjpls +en +md 3", "jpeg-ls", 3},
        {"jpeg-ls-near-lossless-multiframe", {8, 1, 3}, "dcmcjpls +en +md 2", "jpeg-ls", 2},
        {"rle-rgb", {8, 3, 1}, "dcmcrle", "rle", 0},
        {"rle-rgb-multiframe", {8, 3, 2}, "dcmcrle", "rle", 0},
        {"deflated", {12, 1, 1}, "dcmconv +td", "deflate", 0},
        {"deflated-rgb-multiframe", {8, 3, 3}, "dcmconv +td", "deflate", 0},
        {"big-endian-multiframe", {12, 1, 4}, nullptr, "none", 0},
        {"implicit-little-endian-multiframe", {12, 1, 4}, nullptr, "none", 0},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const fs::path original = tmp / (std::string(c.name) + "-original.dcm");
        const fs::path variant = tmp / (std::string(c.name) + ".dcm");
        const bool direct = c.tool == nullptr;
        const E_TransferSyntax direct_xfer =
            std::string(c.name).starts_with("big") ? EXS_BigEndianExplicit : EXS_LittleEndianImplicit;
        write_original(c.original, original, EXS_LittleEndianExplicit);
        if (direct) write_original(c.original, variant, direct_xfer);
        else run(std::string(c.tool) + " " + q(original) + " " + q(variant));

        auto ov = volio::open(variant.string());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(ov->spec.compression, c.compression);
        EXPECT_EQ(ov->spec.channels.size(), static_cast<std::size_t>(c.original.samples));
        EXPECT_EQ(ov->spec.dims[0] * ov->spec.dims[1] * ov->spec.dims[2] * ov->spec.frames,
                  std::uint64_t{kCols} * kRows * static_cast<std::uint64_t>(c.original.frames));
        EXPECT_EQ(has_note(*ov, "lossy"), c.max_error != 0) << "the lossy note";
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        const std::vector<int> got = decoded_samples(*v), want = original_samples(c.original);
        ASSERT_EQ(got.size(), want.size());

        std::vector<int> reference = want;
        int bound = c.max_error;
        if (c.max_error < 0) {
            // JPEG: exactly what DCMTK's decompressor makes of the file, and near the original.
            const fs::path plain = tmp / (std::string(c.name) + "-dcmdjpeg.dcm");
            run("dcmdjpeg " + q(variant) + " " + q(plain));
            auto r = volio::read(plain.string());
            ASSERT_TRUE(r.ok()) << r.error().to_string();
            reference = decoded_samples(*r);
            ASSERT_EQ(reference.size(), want.size());
            bound = 0;
            int worst = 0;
            for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::abs(got[i] - want[i]));
            EXPECT_LE(worst, c.original.bits == 8 ? 16 : 256) << "JPEG at quality 95 far from a smooth original";
        }
        int worst = 0;
        std::size_t at = 0;
        for (std::size_t i = 0; i < got.size(); ++i)
            if (std::abs(got[i] - reference[i]) > worst) worst = std::abs(got[i] - reference[i]), at = i;
        EXPECT_LE(worst, bound) << "sample " << at << ": " << got[at] << " against " << reference[at];
        if (c.max_error > 0) {
            EXPECT_GT(worst, 0) << "a near-lossless variant decoded exactly: was it compressed?";
        }

        // From memory the same voxels.
        const auto bytes = volio::test::read_file_bytes(variant);
        volio::ReadOptions ro;
        ro.format = "dicom";
        auto m = volio::open(volio::memory_source(bytes), ro);
        ASSERT_TRUE(m.ok()) << m.error().to_string();
        auto mv = m->read_all();
        ASSERT_TRUE(mv.ok()) << mv.error().to_string();
        EXPECT_TRUE(volio::test::same_voxels(*v, *mv));
    }
}

// `info` prints the note; a lossless variant has none.
TEST(DicomTransferSyntax, InfoSaysLossy) {
    if (!have_tools()) GTEST_SKIP() << "dcmtk command-line tools not installed";
    volio::test::TempDir tmp;
    write_original({8, 1, 1}, tmp / "original.dcm", EXS_LittleEndianExplicit);
    run("dcmcjpeg +eb " + q(tmp / "original.dcm") + " " + q(tmp / "baseline.dcm"));
    run("dcmcjpeg +el " + q(tmp / "original.dcm") + " " + q(tmp / "lossless.dcm"));
    auto lossy = volio::test::run_cli({"info", (tmp / "baseline.dcm").string()});
    ASSERT_EQ(lossy.exit_code, 0) << lossy.err;
    EXPECT_NE(lossy.out.find("lossy: lossy compression (transfer syntax JPEG Baseline"), std::string::npos) << lossy.out;
    auto lossless = volio::test::run_cli({"info", (tmp / "lossless.dcm").string()});
    ASSERT_EQ(lossless.exit_code, 0) << lossless.err;
    EXPECT_EQ(lossless.out.find("lossy"), std::string::npos) << lossless.out;
}

// The dictionary compiled into the plugin is DCMTK's: `info` on an implicit-VR
// file (whose VRs come from the dictionary) reads the same with DCMTK's own text
// dictionary (DCMDICTPATH, which the reader then uses instead), and a
// DCMDICTPATH naming no file is the internal error it was.
TEST(DicomTransferSyntax, CompiledInDictionaryIsDcmtksOwn) {
    volio::test::TempDir tmp;
    write_original({12, 1, 4}, tmp / "implicit.dcm", EXS_LittleEndianImplicit);
    const std::vector<std::string> args = {"info", "--json", (tmp / "implicit.dcm").string()};
    auto builtin = volio::test::run_cli(args);
    ASSERT_EQ(builtin.exit_code, 0) << builtin.err;
    auto text = volio::test::run_program(VOLIO_CLI, args, {"DCMDICTPATH=" DCM_DICT_DEFAULT_PATH});
    ASSERT_EQ(text.exit_code, 0) << text.err;
    EXPECT_EQ(builtin.out, text.out);
    EXPECT_NE(builtin.out.find("\"dicom.TransferSyntax\": \"Little Endian Implicit\""), std::string::npos)
        << builtin.out;
    std::string missing = "DCMDICTPATH=";
    missing += (tmp / "missing.dic").string();
    auto none = volio::test::run_program(VOLIO_CLI, args, {missing});
    EXPECT_EQ(none.exit_code, 70) << none.out;
    EXPECT_NE(none.err.find("no DICOM data dictionary"), std::string::npos) << none.err;
}

}  // namespace
