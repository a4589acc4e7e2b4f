// Hostile DICOM: truncated files, element lengths past the end, pixel data
// shorter than the header says, frame counts and sizes past the limits, and
// compressed frames that decode to another size. Each is refused with an
// error value naming the problem; nothing sized by the header is allocated
// before the gate.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dctk.h"

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;

struct Image {
    Uint16 rows = 16, cols = 16;
    int frames = 1;
    std::size_t pixel_words = 256;  // 16-bit words of pixel data actually written
    const char* number_of_frames = nullptr;
};

void write_image(const Image& im, const fs::path& path, E_TransferSyntax xfer = EXS_LittleEndianExplicit) {
    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    char uid[100];
    ds->putAndInsertString(DCM_SOPClassUID, UID_CTImageStorage);
    ds->putAndInsertString(DCM_SOPInstanceUID, dcmGenerateUniqueIdentifier(uid));
    ds->putAndInsertString(DCM_SeriesInstanceUID, "1.2.826.0.1.3680043.9.9999.50");
    ds->putAndInsertString(DCM_SeriesDescription, "hostile test");
    ds->putAndInsertString(DCM_Modality, "CT");
    ds->putAndInsertUint16(DCM_Rows, im.rows);
    ds->putAndInsertUint16(DCM_Columns, im.cols);
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
    ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
    ds->putAndInsertUint16(DCM_BitsAllocated, 16);
    ds->putAndInsertUint16(DCM_BitsStored, 16);
    ds->putAndInsertUint16(DCM_HighBit, 15);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
    if (im.number_of_frames) ds->putAndInsertString(DCM_NumberOfFrames, im.number_of_frames);
    else if (im.frames > 1) ds->putAndInsertString(DCM_NumberOfFrames, std::to_string(im.frames).c_str());
    std::vector<Uint16> px(im.pixel_words);
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<Uint16>(i * 7);
    ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
    ASSERT_TRUE(ff.saveFile(path.c_str(), xfer).good());
}

volio::ReadOptions as_dicom() {
    volio::ReadOptions ro;
    ro.format = "dicom";
    return ro;
}

// Opens (and, if that works, reads) bytes from memory; returns the first error.
std::optional<volio::Error> first_error(const std::vector<std::byte>& bytes, const volio::ReadOptions& ro = as_dicom()) {
    auto ov = volio::open(volio::memory_source(bytes), ro);
    if (!ov.ok()) return ov.error();
    auto v = ov->read_all();
    if (!v.ok()) return v.error();
    return std::nullopt;
}

TEST(DicomHostile, ValidFileReadsFromMemory) {
    volio::test::TempDir tmp;
    write_image({}, tmp / "ok.dcm");
    auto bytes = volio::test::read_file_bytes(tmp / "ok.dcm");
    auto ov = volio::open(volio::memory_source(bytes), as_dicom());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok());
    auto s = v->samples<std::uint16_t>(0);
    for (std::size_t i = 0; i < s.size(); ++i) ASSERT_EQ(s[i], static_cast<std::uint16_t>(i * 7));
}

TEST(DicomHostile, TruncatedFilesAreRefused) {
    volio::test::TempDir tmp;
    write_image({}, tmp / "ok.dcm");
    auto bytes = volio::test::read_file_bytes(tmp / "ok.dcm");
    for (std::size_t cut : {std::size_t{0}, std::size_t{100}, std::size_t{132}, std::size_t{140}, std::size_t{300},
                            bytes.size() / 2, bytes.size() - 200, bytes.size() - 1}) {
        SCOPED_TRACE(cut);
        std::vector<std::byte> part(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut));
        auto e = first_error(part);
        ASSERT_TRUE(e.has_value()) << "a file cut at " << cut << " of " << bytes.size() << " bytes was accepted";
        EXPECT_EQ(e->code, volio::Errc::corrupt) << e->to_string();
        EXPECT_FALSE(e->message.empty());
    }
}

TEST(DicomHostile, ElementLengthPastTheEndIsRefused) {
    volio::test::TempDir tmp;
    write_image({}, tmp / "ok.dcm");
    auto bytes = volio::test::read_file_bytes(tmp / "ok.dcm");
    // SeriesDescription (0008,103E) LO: tag, VR, 16-bit length; make the length huge.
    const unsigned char tag[] = {0x08, 0x00, 0x3E, 0x10, 'L', 'O'};
    auto it = std::search(bytes.begin(), bytes.end(), reinterpret_cast<const std::byte*>(tag),
                          reinterpret_cast<const std::byte*>(tag) + sizeof tag);
    ASSERT_NE(it, bytes.end());
    it[6] = std::byte{0xF0};
    it[7] = std::byte{0xFF};
    auto e = first_error(bytes);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->code, volio::Errc::corrupt) << e->to_string();
}

TEST(DicomHostile, PixelDataShorterThanTheHeaderIsRefusedBeforeAllocation) {
    volio::test::TempDir tmp;
    Image im;
    im.rows = 64;
    im.cols = 64;  // 8192 bytes declared, 512 written
    write_image(im, tmp / "short.dcm");
    auto ov = volio::open((tmp / "short.dcm").string());
    ASSERT_FALSE(ov.ok());
    EXPECT_EQ(ov.error().code, volio::Errc::corrupt);
    EXPECT_NE(ov.error().message.find("pixel data is 512 bytes, the header needs 8192"), std::string::npos)
        << ov.error().message;
}

TEST(DicomHostile, FrameCountsAndSizesPastTheLimitsAreRefused) {
    volio::test::TempDir tmp;
    Image many;
    many.number_of_frames = "2000000000";  // one frame of data behind it
    write_image(many, tmp / "frames.dcm");
    auto a = volio::open((tmp / "frames.dcm").string());
    ASSERT_FALSE(a.ok());
    EXPECT_TRUE(a.error().code == volio::Errc::corrupt || a.error().code == volio::Errc::limit_exceeded)
        << a.error().to_string();

    Image negative;
    negative.number_of_frames = "-3";
    write_image(negative, tmp / "negative.dcm");
    auto b = volio::open((tmp / "negative.dcm").string());
    ASSERT_FALSE(b.ok());
    EXPECT_EQ(b.error().code, volio::Errc::corrupt);

    Image big;
    big.rows = big.cols = 65535;  // 8 GiB declared, 512 bytes written
    write_image(big, tmp / "big.dcm");
    auto c = volio::open((tmp / "big.dcm").string());
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(c.error().code, volio::Errc::corrupt);

    // A consistent file over the caller's limits: limit_exceeded.
    Image four;
    four.frames = 4;
    four.pixel_words = 4 * 256;
    write_image(four, tmp / "four.dcm");
    volio::ReadOptions ro;
    ro.limits.max_total_bytes = 1024;
    auto d = volio::open((tmp / "four.dcm").string(), ro);
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.error().code, volio::Errc::limit_exceeded);
    ro.limits = {};
    ro.limits.max_axis = 3;
    auto e = volio::open((tmp / "four.dcm").string(), ro);
    ASSERT_FALSE(e.ok());
    EXPECT_EQ(e.error().code, volio::Errc::limit_exceeded);
}

// Compress with dcmtk's tools, then claim a larger image than the frames hold.
TEST(DicomHostile, CompressedFramesOfTheWrongSizeAreRefused) {
    if (std::system("command -v dcmcjpls >/dev/null 2>&1 && command -v dcmcrle >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "dcmtk command-line tools (dcmcjpls, dcmcrle) not installed";
    volio::test::TempDir tmp;
    write_image({}, tmp / "native.dcm");
    for (const char* tool : {"dcmcrle", "dcmcjpls"}) {
        SCOPED_TRACE(tool);
        const fs::path packed = tmp / (std::string(tool) + ".dcm");
        const std::string cmd = std::string(tool) + " '" + (tmp / "native.dcm").string() + "' '" + packed.string() + "'";
        ASSERT_EQ(std::system(cmd.c_str()), 0);
        ASSERT_TRUE(volio::read(packed.string()).ok());
        DcmFileFormat ff;
        ASSERT_TRUE(ff.loadFile(packed.c_str()).good());
        ff.getDataset()->putAndInsertUint16(DCM_Rows, 32);
        const fs::path lying = tmp / (std::string(tool) + "_rows32.dcm");
        ASSERT_TRUE(ff.saveFile(lying.c_str(), EXS_Unknown).good());
        auto ov = volio::open(lying.string());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();  // headers are fine; the frames are not
        auto v = ov->read_all();
        ASSERT_FALSE(v.ok()) << "a 16-row frame decoded as 32 rows";
        EXPECT_EQ(v.error().code, volio::Errc::corrupt);
    }
}

TEST(DicomHostile, Jpeg2000FrameOfTheWrongSizeIsRefused) {
    VOLIO_REQUIRE_CORPUS();
    const fs::path src = volio::test::corpus_dir() / "real" / "dicom" / "mr_small_ts" / "MR_small_jp2klossless.dcm";
    volio::test::TempDir tmp;
    DcmFileFormat ff;
    ASSERT_TRUE(ff.loadFile(src.c_str()).good());
    ff.getDataset()->putAndInsertUint16(DCM_Columns, 65);
    ASSERT_TRUE(ff.saveFile((tmp / "j2k.dcm").c_str(), EXS_Unknown).good());
    auto ov = volio::open((tmp / "j2k.dcm").string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    auto v = ov->read_all();
    ASSERT_FALSE(v.ok());
    EXPECT_EQ(v.error().code, volio::Errc::corrupt);
    EXPECT_NE(v.error().message.find("codestream is 64x64"), std::string::npos) << v.error().message;
}

// A ~200-byte file whose PixelData length field claims 4 GB: explicit VR little
// endian, or the same dataset deflated. (tests/fuzz/corpus/dicom/huge-length*
// are these files behind the fuzz target's option byte.)
std::vector<std::byte> huge_length_file(bool deflated) {
    std::string b;
    auto u16 = [&](unsigned v) { b += static_cast<char>(v & 0xff), b += static_cast<char>(v >> 8 & 0xff); };
    auto u32 = [&](std::uint32_t v) { u16(v & 0xffff), u16(v >> 16); };
    auto short_el = [&](unsigned g, unsigned e, const char* vr, const std::string& v) {
        u16(g), u16(e), b += vr, u16(static_cast<unsigned>(v.size())), b += v;
    };
    const std::string ts = deflated ? "1.2.840.10008.1.2.1.99" : std::string("1.2.840.10008.1.2.1") + '\0';
    b.assign(128, '\0');
    b += "DICM";
    short_el(2, 0, "UL", std::string("\x1e\0\0\0", 4));
    short_el(2, 0x10, "UI", ts);
    b.replace(140, 4, std::string{static_cast<char>(8 + ts.size()), 0, 0, 0});  // group length
    const std::size_t dataset = b.size();
    short_el(0x28, 0x10, "US", std::string("\4\0", 2));
    short_el(0x28, 0x11, "US", std::string("\4\0", 2));
    u16(0x7fe0), u16(0x10), b += std::string("OB\0\0", 4), u32(0xEE6B2800u), b += std::string(8, '\0');
    if (deflated) {
        std::string raw = b.substr(dataset), z(raw.size() + 64, '\0');
        z_stream s{};
        EXPECT_EQ(deflateInit2(&s, 9, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY), Z_OK);
        s.next_in = reinterpret_cast<Bytef*>(raw.data());
        s.avail_in = static_cast<uInt>(raw.size());
        s.next_out = reinterpret_cast<Bytef*>(z.data());
        s.avail_out = static_cast<uInt>(z.size());
        EXPECT_EQ(deflate(&s, Z_FINISH), Z_STREAM_END);
        z.resize(s.total_out);
        deflateEnd(&s);
        b = b.substr(0, dataset) + z;
    }
    std::vector<std::byte> out(b.size());
    std::memcpy(out.data(), b.data(), b.size());
    return out;
}

// Issue 15: from memory, DCMTK allocated the 4 GB the length claims before it
// found the bytes missing (and so from any deflated file). Now memory is read as
// a file is (long values skipped, so checked, before they are loaded), deflated
// data are inflated first: a clear error for both, from memory and from a file.
TEST(DicomHostile, ElementLengthPastTheEndAllocatesNothingFromMemoryOrFile) {
    volio::test::TempDir tmp;
    for (bool deflated : {false, true}) {
        SCOPED_TRACE(deflated ? "deflated" : "explicit little endian");
        const auto bytes = huge_length_file(deflated);
        const fs::path p = tmp / (deflated ? "deflated.dcm" : "plain.dcm");
        volio::test::write_file_bytes(p, bytes);
        auto from_memory = volio::open(volio::memory_source(bytes), as_dicom());
        auto from_file = volio::open(p.string());
        for (auto* r : {&from_memory, &from_file}) {
            ASSERT_FALSE(r->ok());
            EXPECT_EQ(r->error().code, volio::Errc::corrupt) << r->error().to_string();
            EXPECT_NE(r->error().message.find("an element runs past the end of the data"), std::string::npos)
                << r->error().message;
        }
    }
}

// The same in a child whose address space is capped: a 4 GB allocation would
// fail there and change the error. Not under ASan (its shadow memory needs a
// huge address space).
TEST(DicomHostile, ElementLengthPastTheEndUnderAddressSpaceLimit) {
#ifdef VOLIO_TEST_ASAN
    GTEST_SKIP() << "RLIMIT_AS cannot be used under AddressSanitizer";
#else
    volio::test::TempDir tmp;
    const auto plain = huge_length_file(false), deflated = huge_length_file(true);
    volio::test::write_file_bytes(tmp / "deflated.dcm", deflated);
    (void)volio::open(volio::memory_source(plain), as_dicom());  // DCMTK and its dictionary loaded before the cap
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        if (!volio::test::cap_address_space(std::size_t{256} << 20)) ::_exit(91);
        auto ok = [](const volio::Result<volio::OpenedVolume>& r) {
            return !r.ok() && r.error().message.find("runs past the end") != std::string::npos;
        };
        if (!ok(volio::open(volio::memory_source(plain), as_dicom()))) ::_exit(1);
        if (!ok(volio::open(volio::memory_source(deflated), as_dicom()))) ::_exit(2);
        if (!ok(volio::open((tmp / "deflated.dcm").string()))) ::_exit(3);
        ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "child killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 0) << "1-3: an input gave another error under the cap (an allocation failed?)";
#endif
}

TEST(DicomHostile, NotDicomIsNotClaimed) {
    std::vector<std::byte> junk(300, std::byte{0x41});
    auto e = first_error(junk);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->code, volio::Errc::corrupt);
    auto sniffed = volio::open(volio::memory_source(junk));
    ASSERT_FALSE(sniffed.ok() && sniffed->format->name == std::string("dicom"));
}

}  // namespace
