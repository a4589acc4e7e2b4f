// Hostile NIfTI input: wrong sizeof_hdr, missing magic, dims that overflow or
// are negative, vox_offset inside the header or beyond the file, truncated
// data (plain and gzipped), types the model cannot hold, extensions skipped in
// a gzip stream past the header limit, pairs without their data file: each
// refused before any allocation sized by the header, with the right code.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "codecs/zlib_codec.h"
#include "formats/nifti/nifti.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::Errc;
using volio::nifti::Header;
using volio::test::TempDir;

// A valid little-endian 4x3x2 uint8 .nii (header, 4 extension bytes, data).
Header small_header(int version = 1) {
    Header h;
    h.version = version;
    h.dim = {3, 4, 3, 2, 1, 1, 1, 1};
    h.pixdim = {1, 1, 1, 1, 0, 0, 0, 0};
    h.datatype = volio::nifti::dt_uint8;
    h.bitpix = 8;
    h.vox_offset = version == 1 ? 352 : 544;
    h.scl_slope = 1;
    return h;
}

std::vector<std::byte> file_of(const Header& h, std::size_t data_bytes = 24) {
    std::vector<std::byte> f = volio::nifti::encode_header(h);
    f.resize(f.size() + 4 + data_bytes, std::byte{7});
    std::memset(f.data() + (h.version == 1 ? 348 : 540), 0, 4);
    return f;
}

volio::Error open_error(const std::vector<std::byte>& bytes, const std::string& name = "h.nii",
                        volio::Limits lim = {}) {
    volio::ReadOptions ro;
    ro.limits = lim;
    auto ov = volio::open(volio::memory_source(bytes, name), ro);
    if (ov) {
        auto v = ov->read_all();
        if (v) {
            volio::Error ok;
            ok.code = Errc::ok;
            return ok;
        }
        return v.error();
    }
    return ov.error();
}

TEST(NiftiHostile, TheValidFileReads) {
    for (int version : {1, 2}) {
        auto e = open_error(file_of(small_header(version)));
        EXPECT_EQ(e.code, Errc::ok) << e.message;
    }
}

TEST(NiftiHostile, WrongSizeofHdr) {
    auto f = file_of(small_header());
    const std::int32_t bad = 349;
    std::memcpy(f.data(), &bad, 4);
    auto e = open_error(f);
    EXPECT_EQ(e.code, Errc::corrupt) << e.message;
    EXPECT_NE(e.message.find("sizeof_hdr"), std::string::npos) << e.message;
}

TEST(NiftiHostile, NoMagicIsAnalyze) {
    auto f = file_of(small_header());
    std::memset(f.data() + 344, 0, 4);
    auto e = open_error(f);
    EXPECT_EQ(e.code, Errc::unsupported) << e.message;
    EXPECT_NE(e.message.find("Analyze"), std::string::npos) << e.message;
}

TEST(NiftiHostile, DimsOverflowAndHugeDims) {
    Header h = small_header();
    h.dim = {5, 32767, 32767, 32767, 32767, 32767, 1, 1};
    EXPECT_EQ(open_error(file_of(h)).code, Errc::limit_exceeded);
    Header h2 = small_header(2);
    const std::int64_t big = std::int64_t{1} << 62;
    h2.dim = {4, big, big, big, big, 1, 1, 1};
    EXPECT_EQ(open_error(file_of(h2)).code, Errc::limit_exceeded);
    Header h3 = small_header(2);
    h3.dim = {5, 2, 2, 2, 1, std::int64_t{1} << 40, 1, 1};  // components
    EXPECT_EQ(open_error(file_of(h3)).code, Errc::limit_exceeded);
}

TEST(NiftiHostile, NegativeOrZeroDimsAndBadDimCount) {
    for (std::int64_t d : {std::int64_t{-4}, std::int64_t{0}}) {
        Header h = small_header();
        h.dim[2] = d;
        auto e = open_error(file_of(h));
        EXPECT_EQ(e.code, Errc::corrupt) << e.message;
        EXPECT_NE(e.message.find("dim[2]"), std::string::npos) << e.message;
    }
    for (std::int64_t n : {std::int64_t{0}, std::int64_t{8}, std::int64_t{-1}}) {
        Header h = small_header();
        h.dim[0] = n;
        EXPECT_EQ(open_error(file_of(h)).code, Errc::corrupt);
    }
    Header h = small_header();
    h.dim = {6, 2, 2, 2, 1, 1, 3, 1};
    EXPECT_EQ(open_error(file_of(h)).code, Errc::unsupported);
}

TEST(NiftiHostile, VoxOffsetBeyondTheFileOrInsideTheHeader) {
    Header h = small_header();
    h.vox_offset = 1 << 20;
    auto e = open_error(file_of(h));
    EXPECT_NE(e.code, Errc::ok);
    EXPECT_TRUE(e.code == Errc::corrupt || e.code == Errc::limit_exceeded) << e.message;
    h.vox_offset = 100;
    e = open_error(file_of(h));
    EXPECT_EQ(e.code, Errc::corrupt) << e.message;
    EXPECT_NE(e.message.find("inside"), std::string::npos) << e.message;
    // NIfTI-1 holds vox_offset as a float: a fraction or a NaN is no offset.
    auto f = file_of(small_header());
    const float frac = 352.5f;
    std::memcpy(f.data() + 108, &frac, 4);
    EXPECT_EQ(open_error(f).code, Errc::corrupt);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(f.data() + 108, &nan, 4);
    EXPECT_EQ(open_error(f).code, Errc::corrupt);
}

TEST(NiftiHostile, TruncatedDataPlainAndGzipped) {
    auto f = file_of(small_header(), 10);  // 24 bytes declared
    EXPECT_EQ(open_error(f).code, Errc::corrupt);
    auto z = volio::zlib_codec::deflate(f, 6, volio::zlib_codec::Wrapper::gzip);
    auto e = open_error(z, "h.nii.gz");
    EXPECT_EQ(e.code, Errc::corrupt) << e.message;
    // A gzip stream cut short.
    auto full = volio::zlib_codec::deflate(file_of(small_header()), 6, volio::zlib_codec::Wrapper::gzip);
    full.resize(full.size() - 12);
    EXPECT_EQ(open_error(full, "h.nii.gz").code, Errc::corrupt);
}

TEST(NiftiHostile, TypesTheModelCannotHoldNameTheTypes) {
    for (int dt : {int{volio::nifti::dt_complex64}, int{volio::nifti::dt_int64}, int{volio::nifti::dt_float128}, 1, 3}) {
        Header h = small_header();
        h.datatype = dt;
        auto e = open_error(file_of(h));
        EXPECT_EQ(e.code, Errc::unsupported) << dt;
        EXPECT_NE(e.message.find("--type"), std::string::npos) << e.message;
    }
    Header h = small_header();
    h.bitpix = 16;  // uint8 says 8
    EXPECT_EQ(open_error(file_of(h)).code, Errc::corrupt);
}

TEST(NiftiHostile, GzippedExtensionsPastTheHeaderLimit) {
    Header h = small_header();
    h.vox_offset = 4096;
    auto f = file_of(h, 4096 - 352 + 24);
    auto z = volio::zlib_codec::deflate(f, 6, volio::zlib_codec::Wrapper::gzip);
    volio::Limits lim;
    lim.max_header_bytes = 1024;
    EXPECT_EQ(open_error(z, "h.nii.gz", lim).code, Errc::limit_exceeded);
    EXPECT_EQ(open_error(z, "h.nii.gz").code, Errc::ok);  // within the default limit
}

TEST(NiftiHostile, PairWithoutItsDataOrWithAFifo) {
    TempDir dir;
    Header h = small_header();
    h.pair = true;
    h.vox_offset = 0;
    volio::test::write_file_bytes(dir / "p.hdr", volio::nifti::encode_header(h));
    auto r = volio::read((dir / "p.hdr").string());
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::cannot_open) << r.error().message;
    ASSERT_EQ(::mkfifo((dir / "p.img").c_str(), 0600), 0);
    r = volio::read((dir / "p.hdr").string());
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("FIFO"), std::string::npos) << r.error().message;
    // A pair header read from memory cannot reach its data.
    auto e = open_error(volio::nifti::encode_header(h), "p.hdr");
    EXPECT_EQ(e.code, Errc::cannot_open) << e.message;
}

}  // namespace
