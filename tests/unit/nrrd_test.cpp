// Nrrd files made here, each with a known voxel pattern: gzip big-endian with
// rotated space directions, detached data with line and byte skip, the text
// encodings, LIST and %d templates, the axis kinds, and what is refused by name.
#include <gtest/gtest.h>

#include <bzlib.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "codecs/zlib_codec.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::test::TempDir;

std::vector<std::byte> bytes_of(const std::string& s) {
    std::vector<std::byte> b(s.size());
    std::memcpy(b.data(), s.data(), s.size());
    return b;
}

void append(std::vector<std::byte>& a, const std::vector<std::byte>& b) { a.insert(a.end(), b.begin(), b.end()); }

// int16 big-endian samples v(i) = i * 37 - 5000.
std::vector<std::byte> be16_pattern(std::size_t n) {
    std::vector<std::byte> out(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto v = static_cast<std::uint16_t>(static_cast<std::int16_t>(static_cast<int>(i) * 37 - 5000));
        out[2 * i] = std::byte(v >> 8);
        out[2 * i + 1] = std::byte(v & 0xff);
    }
    return out;
}

volio::Result<volio::Volume> read_memory(const std::vector<std::byte>& b, volio::FormatOptions o = {}) {
    volio::ReadOptions ro;
    ro.options = std::move(o);
    auto ov = volio::open(volio::memory_source(b, "test.nrrd"), ro);
    if (!ov) return ov.take_error();
    return ov->read_all();
}

TEST(NrrdRead, GzipBigEndianWithRotatedSpaceDirections) {
    const std::size_t nx = 5, ny = 4, nz = 3;
    // x along (0,2,0) (spacing 2), y along (-1.5,0,0), z along (0,0,-0.5): a rotation with a flip.
    std::string h =
        "NRRD0004\n"
        "type: short\n"
        "dimension: 3\n"
        "space: left-posterior-superior\n"
        "sizes: 5 4 3\n"
        "space directions: (0,2,0) (-1.5,0,0) (0,0,-0.5)\n"
        "kinds: domain domain domain\n"
        "endian: big\n"
        "encoding: gzip\n"
        "space origin: (10,20,30)\n"
        "\n";
    auto file = bytes_of(h);
    append(file, volio::zlib_codec::deflate(be16_pattern(nx * ny * nz), 6, volio::zlib_codec::Wrapper::gzip));
    auto ov = volio::open(volio::memory_source(file, "g.nrrd"));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    const volio::Spec& s = ov->spec;
    EXPECT_EQ(s.dims, (std::array<std::uint64_t, 3>{5, 4, 3}));
    EXPECT_EQ(s.type, volio::SampleType::i16);
    EXPECT_EQ(s.spacing, (std::array<double, 3>{2.0, 1.5, 0.5}));
    EXPECT_EQ(s.orientation, (std::array<double, 9>{0, 1, 0, -1, 0, 0, 0, 0, -1}));
    // Centre = origin + (n-1)/2 * direction, summed over the axes.
    EXPECT_DOUBLE_EQ(s.position[0], 10 - 1.5 * 1.5);
    EXPECT_DOUBLE_EQ(s.position[1], 20 + 2.0 * 2);
    EXPECT_DOUBLE_EQ(s.position[2], 30 - 0.5 * 1);
    EXPECT_EQ(s.compression, "gzip");
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    auto samples = v->samples<std::int16_t>(0);
    for (std::size_t i = 0; i < samples.size(); ++i) ASSERT_EQ(samples[i], static_cast<int>(i) * 37 - 5000) << i;
    // Slices from the middle decode the same as the whole frame.
    std::vector<std::byte> mid(s.bytes_per_slice());
    ASSERT_TRUE(ov->reader->read_slices(0, 1, 2, mid).ok());
    EXPECT_EQ(std::memcmp(mid.data(), v->frames[0].data() + s.bytes_per_slice(), mid.size()), 0);
}

TEST(NrrdRead, DetachedWithLineAndByteSkip) {
    TempDir tmp;
    const std::size_t n = 6 * 5 * 4;
    std::vector<std::byte> data = bytes_of("line one\nline two\n");
    append(data, bytes_of("SKIPME"));  // 6 bytes of byte skip after the lines
    append(data, be16_pattern(n));
    volio::test::write_file_bytes(tmp / "vol.dat", data);
    volio::test::write_file_bytes(tmp / "vol.nhdr",
                                  bytes_of("NRRD0005\ntype: int16\ndimension: 3\nsizes: 6 5 4\nspacings: 0.5 0.25 3\n"
                                           "endian: big\nencoding: raw\nline skip: 2\nbyte skip: 6\n"
                                           "data file: vol.dat\n"));
    auto ov = volio::open((tmp / "vol.nhdr").string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.spacing, (std::array<double, 3>{0.5, 0.25, 3}));
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    auto s = v->samples<std::int16_t>(0);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(s[i], static_cast<int>(i) * 37 - 5000) << i;
    std::vector<std::byte> slices(2 * ov->spec.bytes_per_slice());
    ASSERT_TRUE(ov->reader->read_slices(0, 2, 4, slices).ok());
    EXPECT_EQ(std::memcmp(slices.data(), v->frames[0].data() + 2 * ov->spec.bytes_per_slice(), slices.size()), 0);
}

TEST(NrrdRead, AsciiHexAndBzip2GiveTheSameVoxels) {
    const std::string head = "NRRD0004\ntype: float\ndimension: 2\nsizes: 3 2\n";
    const float want[6] = {1.5f, -2.25f, 0.0f, 1e-3f, 3e7f, -0.125f};
    auto ascii = read_memory(bytes_of(head + "encoding: ascii\n\n1.5 -2.25, 0\n0.001 3e7\n  -0.125\n"));
    ASSERT_TRUE(ascii.ok()) << ascii.error().to_string();
    std::vector<std::byte> le(sizeof want);
    std::memcpy(le.data(), want, sizeof want);
    std::string hex;
    for (std::size_t i = 0; i < le.size(); ++i) {
        char b[4];
        std::snprintf(b, sizeof b, "%02X", std::to_integer<unsigned>(le[i]));
        hex += b;
        if (i % 5 == 4) hex += "\n";
    }
    auto hexv = read_memory(bytes_of(head + "endian: little\nencoding: hex\n\n" + hex + "\n"));
    ASSERT_TRUE(hexv.ok()) << hexv.error().to_string();
    std::vector<char> bz(1024);
    unsigned bz_len = static_cast<unsigned>(bz.size());
    ASSERT_EQ(BZ2_bzBuffToBuffCompress(bz.data(), &bz_len, reinterpret_cast<char*>(le.data()),
                                       static_cast<unsigned>(le.size()), 9, 0, 0), BZ_OK);
    auto file = bytes_of(head + "endian: little\nencoding: bz2\n\n");
    for (unsigned i = 0; i < bz_len; ++i) file.push_back(std::byte(static_cast<unsigned char>(bz[i])));
    auto bzv = read_memory(file);
    ASSERT_TRUE(bzv.ok()) << bzv.error().to_string();
    for (const auto* v : {&*ascii, &*hexv, &*bzv}) {
        auto s = v->samples<float>(0);
        ASSERT_EQ(s.size(), 6u);
        for (int i = 0; i < 6; ++i) EXPECT_EQ(s[i], want[i]) << i;
    }
}

TEST(NrrdRead, ConcatenatedGzipMembersContinueTheData) {
    std::vector<std::byte> a(100), b(60);
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = std::byte(i);
    for (std::size_t i = 0; i < b.size(); ++i) b[i] = std::byte(200 - i);
    auto file = bytes_of("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 5 8\nencoding: gzip\n\n");
    append(file, volio::zlib_codec::deflate(a, 6, volio::zlib_codec::Wrapper::gzip));
    append(file, volio::zlib_codec::deflate(b, 6, volio::zlib_codec::Wrapper::gzip));
    auto v = read_memory(file);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    auto s = v->samples<std::uint8_t>(0);
    for (std::size_t i = 0; i < 100; ++i) ASSERT_EQ(s[i], i);
    for (std::size_t i = 0; i < 60; ++i) ASSERT_EQ(s[100 + i], 200 - i);
    // Garbage where the second member should be is corrupt data, with the count.
    auto bad = bytes_of("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 5 8\nencoding: gzip\n\n");
    append(bad, volio::zlib_codec::deflate(a, 6, volio::zlib_codec::Wrapper::gzip));
    append(bad, bytes_of("not gzip"));
    auto r = read_memory(bad);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, volio::Errc::corrupt);
    EXPECT_NE(r.error().message.find("end after 100 of 160 bytes"), std::string::npos) << r.error().message;
}

TEST(NrrdRead, ListAndTemplateDataFiles) {
    TempDir tmp;
    // 3 slices of 4x2 uint8, one file each; slice k holds 10*k + i.
    for (int k = 0; k < 3; ++k) {
        std::vector<std::byte> sl(8);
        for (int i = 0; i < 8; ++i) sl[i] = std::byte(10 * k + i);
        const std::string list_name = std::string("s").append(std::to_string(k + 1)).append(".raw");
        const std::string tmpl_name = std::string("t0").append(std::to_string(2 * k)).append(".raw");
        volio::test::write_file_bytes(tmp / list_name, sl);
        volio::test::write_file_bytes(tmp / tmpl_name, sl);
    }
    const std::string head = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 2 3\nencoding: raw\n";
    volio::test::write_file_bytes(tmp / "list.nhdr", bytes_of(head + "data file: LIST\ns1.raw\ns2.raw\ns3.raw\n"));
    volio::test::write_file_bytes(tmp / "tmpl.nhdr", bytes_of(head + "data file: t%02d.raw 0 4 2\n"));
    volio::test::write_file_bytes(tmp / "down.nhdr", bytes_of(head + "data file: t%02d.raw 4 0 -2 2\n"));
    for (const char* name : {"list.nhdr", "tmpl.nhdr", "down.nhdr"}) {
        SCOPED_TRACE(name);
        auto v = volio::read((tmp / name).string());
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        auto s = v->samples<std::uint8_t>(0);
        const bool down = std::string(name) == "down.nhdr";
        for (int k = 0; k < 3; ++k)
            for (int i = 0; i < 8; ++i) ASSERT_EQ(s[8 * k + i], 10 * (down ? 2 - k : k) + i);
    }
    volio::test::write_file_bytes(tmp / "few.nhdr", bytes_of(head + "data file: LIST\ns1.raw\ns2.raw\n"));
    auto few = volio::open((tmp / "few.nhdr").string());
    ASSERT_FALSE(few.ok());
    EXPECT_EQ(few.error().code, volio::Errc::corrupt);
}

TEST(NrrdRead, CompressedFramesInAnyOrderAndGzipPieces) {
    // 3 time steps of 4x4x2 uint8, gzip: frames read out of order restart the stream.
    std::vector<std::byte> data(96);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = std::byte(i * 5 + 1);
    auto file = bytes_of("NRRD0004\ntype: uint8\ndimension: 4\nsizes: 4 4 2 3\nkinds: domain domain domain time\n"
                         "encoding: gzip\n\n");
    append(file, volio::zlib_codec::deflate(data, 6, volio::zlib_codec::Wrapper::gzip));
    auto ov = volio::open(volio::memory_source(file, "t.nrrd"));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    ASSERT_EQ(ov->spec.frames, 3u);
    std::vector<std::byte> frame(32);
    for (std::uint64_t f : {2u, 0u, 1u, 1u, 2u}) {
        ASSERT_TRUE(ov->read_frame(f, frame).ok());
        EXPECT_EQ(std::memcmp(frame.data(), data.data() + 32 * f, 32), 0) << "frame " << f;
    }
    // The same bytes as a 4x4x6 volume in six gzip data files, one slice each (a %d template).
    TempDir tmp;
    const std::string head = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 6\nencoding: gzip\n";
    for (int k = 0; k < 6; ++k) {
        std::vector<std::byte> part(data.begin() + 16 * k, data.begin() + 16 * (k + 1));
        volio::test::write_file_bytes(tmp / std::string("p").append(std::to_string(k)).append(".gz"),
                                      volio::zlib_codec::deflate(part, 6, volio::zlib_codec::Wrapper::gzip));
    }
    volio::test::write_file_bytes(tmp / "p.nhdr", bytes_of(head + "data file: p%d.gz 0 5 1\n"));
    auto v = volio::read((tmp / "p.nhdr").string());
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(std::memcmp(v->frames[0].data(), data.data(), 96), 0);
}

TEST(NrrdRead, KindsChooseChannelsAndTimeSteps) {
    // RGB-color first: 3 interleaved channels, then 2 time steps.
    std::vector<std::byte> file = bytes_of(
        "NRRD0005\ntype: uint8\ndimension: 5\nsizes: 3 2 2 1 2\nkinds: RGB-color domain domain domain time\n"
        "spacings: nan 1 1 1 0.25\nencoding: raw\n\n");
    for (int i = 0; i < 24; ++i) file.push_back(std::byte(i));
    auto ov = volio::open(volio::memory_source(file, "k.nrrd"));
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.channel_count(), 3u);
    EXPECT_EQ(ov->spec.frames, 2u);
    EXPECT_EQ(ov->spec.dims, (std::array<std::uint64_t, 3>{2, 2, 1}));
    EXPECT_EQ(ov->spec.frame_duration, 0.25);
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok());
    EXPECT_EQ(v->samples<std::uint8_t>(1)[0], 12);

    // A trailing `list` axis (a DWI-like series): planar channels, interleaved on read.
    std::vector<std::byte> planar = bytes_of(
        "NRRD0005\ntype: uint8\ndimension: 4\nsizes: 2 1 1 3\nkinds: space space space list\nencoding: raw\n\n");
    for (int i = 0; i < 6; ++i) planar.push_back(std::byte(i));  // c0: 0 1, c1: 2 3, c2: 4 5
    auto pv = read_memory(planar);
    ASSERT_TRUE(pv.ok()) << pv.error().to_string();
    EXPECT_EQ(pv->spec.channel_count(), 3u);
    auto s = pv->samples<std::uint8_t>(0);
    EXPECT_EQ(std::vector<int>(s.begin(), s.end()), (std::vector<int>{0, 2, 4, 1, 3, 5}));

    // A 4th domain axis without kinds is time.
    std::vector<std::byte> four = bytes_of("NRRD0004\ntype: uint8\ndimension: 4\nsizes: 1 1 2 3\nencoding: raw\n\n");
    for (int i = 0; i < 6; ++i) four.push_back(std::byte(i));
    auto fv = read_memory(four);
    ASSERT_TRUE(fv.ok());
    EXPECT_EQ(fv->spec.frames, 3u);
    EXPECT_EQ(fv->spec.dims[2], 2u);
}

TEST(NrrdRead, WhatTheModelCannotHoldIsRefusedByName) {
    for (const char* t : {"int64", "unsigned long long", "uint64_t"}) {
        auto r = read_memory(bytes_of(std::string("NRRD0004\ntype: ") + t +
                                      "\ndimension: 1\nsizes: 1\nendian: little\nencoding: raw\n\n12345678"));
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, volio::Errc::unsupported);
        EXPECT_NE(r.error().message.find(t), std::string::npos) << r.error().message;
        EXPECT_NE(r.error().message.find("64-bit"), std::string::npos);
    }
    auto block = read_memory(bytes_of("NRRD0004\ntype: block\nblock size: 4\ndimension: 1\nsizes: 1\nencoding: raw\n\nabcd"));
    ASSERT_FALSE(block.ok());
    EXPECT_EQ(block.error().code, volio::Errc::unsupported);
    auto six = read_memory(bytes_of("NRRD0004\ntype: uint8\ndimension: 6\nsizes: 1 1 1 1 1 1\nencoding: raw\n\nx"));
    ASSERT_FALSE(six.ok());
    EXPECT_EQ(six.error().code, volio::Errc::unsupported);
    auto zrl = read_memory(bytes_of("NRRD0004\ntype: uint8\ndimension: 1\nsizes: 1\nencoding: zrl\n\nx"));
    ASSERT_FALSE(zrl.ok());
    EXPECT_EQ(zrl.error().code, volio::Errc::unsupported);
}

TEST(NrrdRead, EndianOverrideAndMissingEndian) {
    auto file = bytes_of("NRRD0004\ntype: uint16\ndimension: 1\nsizes: 2\nencoding: raw\n\n");
    file.push_back(std::byte{1});
    file.push_back(std::byte{2});
    file.push_back(std::byte{3});
    file.push_back(std::byte{4});
    auto ov = volio::open(volio::memory_source(file, "e.nrrd"));
    ASSERT_TRUE(ov.ok());
    ASSERT_EQ(ov->reader->notes().size(), 1u);
    EXPECT_EQ(ov->reader->notes()[0].code, "endian-missing");
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok());
    EXPECT_EQ(v->samples<std::uint16_t>(0)[0], 0x0201);
    auto big = read_memory(file, {{"nrrd-endian", "big"}});
    ASSERT_TRUE(big.ok());
    EXPECT_EQ(big->samples<std::uint16_t>(0)[1], 0x0304);
    auto bad = read_memory(file, {{"nrrd-endian", "middle"}});
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, volio::Errc::usage);
}

}  // namespace
