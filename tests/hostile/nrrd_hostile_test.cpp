// Hostile Nrrd input: data file names that escape the header's folder, devices
// and FIFOs, printf-shaped templates, huge LISTs, compression bombs and
// truncated files are refused quickly, with a clear error and the right code.
#include <gtest/gtest.h>

#include <bzlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <string>
#include <vector>

#include "codecs/zlib_codec.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::Errc;
using volio::test::TempDir;

std::vector<std::byte> bytes_of(const std::string& s) {
    std::vector<std::byte> b(s.size());
    std::memcpy(b.data(), s.data(), s.size());
    return b;
}

const std::string kHead = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n";

struct Timed {
    volio::Result<volio::OpenedVolume> r = volio::Error{};
    double seconds = 0;
};

Timed open_timed(const fs::path& p, volio::FormatOptions o = {}, volio::Limits lim = {}) {
    volio::ReadOptions ro;
    ro.options = std::move(o);
    ro.limits = lim;
    const auto t0 = std::chrono::steady_clock::now();
    Timed t{volio::open(p.string(), ro)};
    t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return t;
}

void expect_refused(const Timed& t, Errc code, const std::string& words) {
    ASSERT_FALSE(t.r.ok());
    EXPECT_EQ(t.r.error().code, code) << t.r.error().to_string();
    EXPECT_NE(t.r.error().message.find(words), std::string::npos) << t.r.error().message;
    EXPECT_LT(t.seconds, 1.0);
}

// A folder with the header in sub/ and 64 bytes of data both inside and outside it.
struct Layout {
    TempDir tmp;
    fs::path sub = tmp / "sub";
    Layout() {
        fs::create_directories(sub);
        volio::test::write_file_bytes(tmp / "outside.raw", std::vector<std::byte>(64, std::byte{9}));
        volio::test::write_file_bytes(sub / "inside.raw", std::vector<std::byte>(64, std::byte{1}));
    }
    fs::path header(const std::string& data_line) {
        const fs::path p = sub / "h.nhdr";
        volio::test::write_file_bytes(p, bytes_of(kHead + data_line + "\n"));
        return p;
    }
};

TEST(NrrdHostile, DataFilesOutsideTheHeadersFolderAreRefused) {
    Layout L;
    ASSERT_TRUE(open_timed(L.header("data file: inside.raw")).r.ok());
    expect_refused(open_timed(L.header("data file: " + (L.tmp / "outside.raw").string())), Errc::unsupported,
                   "absolute path");
    expect_refused(open_timed(L.header("data file: ../outside.raw")), Errc::unsupported, "'..'");
    expect_refused(open_timed(L.header("data file: a/../../outside.raw")), Errc::unsupported, "'..'");
    fs::create_symlink(L.tmp / "outside.raw", L.sub / "link.raw");
    expect_refused(open_timed(L.header("data file: link.raw")), Errc::unsupported, "outside the header's folder");
    // A link to a folder outside, then a name under it.
    fs::create_directory_symlink(L.tmp.path(), L.sub / "up");
    expect_refused(open_timed(L.header("data file: up/outside.raw")), Errc::unsupported, "outside the header's folder");
    // The error names the option; with it, all of these read the outside bytes.
    const std::vector<std::string> lines{"data file: ../outside.raw", "data file: link.raw",
                                         "data file: up/outside.raw", "data file: " + (L.tmp / "outside.raw").string()};
    for (const std::string& line : lines) {
        SCOPED_TRACE(line);
        auto t = open_timed(L.header(line), {{"allow-external-data", "1"}});
        ASSERT_TRUE(t.r.ok()) << t.r.error().to_string();
        auto v = t.r->read_all();
        ASSERT_TRUE(v.ok());
        EXPECT_EQ(v->samples<std::uint8_t>(0)[63], 9);
    }
    auto plain = open_timed(L.header("data file: link.raw"));
    ASSERT_FALSE(plain.r.ok());
    EXPECT_NE(plain.r.error().message.find("--allow-external-data"), std::string::npos);
}

TEST(NrrdHostile, DevicesAndFifosAreRefusedWithoutBlocking) {
    Layout L;
    expect_refused(open_timed(L.header("data file: /dev/zero")), Errc::unsupported, "absolute path");
    expect_refused(open_timed(L.header("data file: /dev/zero"), {{"allow-external-data", "1"}}), Errc::unsupported,
                   "device");
    fs::create_symlink("/dev/zero", L.sub / "zero.raw");
    expect_refused(open_timed(L.header("data file: zero.raw")), Errc::unsupported, "device");
    ASSERT_EQ(::mkfifo((L.sub / "pipe.raw").c_str(), 0600), 0);
    expect_refused(open_timed(L.header("data file: pipe.raw")), Errc::unsupported, "FIFO");
    expect_refused(open_timed(L.header("data file: pipe.raw"), {{"allow-external-data", "1"}}), Errc::unsupported,
                   "FIFO");
    fs::create_directory(L.sub / "dir.raw");
    expect_refused(open_timed(L.header("data file: dir.raw")), Errc::unsupported, "folder");
}

TEST(NrrdHostile, TemplatesAreNotPrintfFormats) {
    Layout L;
    expect_refused(open_timed(L.header("data file: x%n.raw 1 4 1 2")), Errc::corrupt, "only %d");
    expect_refused(open_timed(L.header("data file: x%s.raw 1 4 1 2")), Errc::corrupt, "only %d");
    expect_refused(open_timed(L.header("data file: %d%d.raw 1 4 1 2")), Errc::corrupt, "more than one");
    expect_refused(open_timed(L.header("data file: x%999999999d.raw 1 4 1 2")), Errc::corrupt, "only %d");
    expect_refused(open_timed(L.header("data file: x%d.raw 1 4 0 2")), Errc::corrupt, "STEP");
    expect_refused(open_timed(L.header("data file: x%d.raw 0 1000000000 1 2")), Errc::limit_exceeded, "files");
    expect_refused(open_timed(L.header("data file: ../x%d.raw 1 4 1 2")), Errc::unsupported, "'..'");
}

TEST(NrrdHostile, HugeListsAndOddNamesAreRefusedQuickly) {
    Layout L;
    std::string list = kHead + "data file: LIST\n";
    for (int i = 0; i < 1000000; ++i) list += "inside.raw\n";
    volio::test::write_file_bytes(L.sub / "list.nhdr", bytes_of(list));
    // Over the data-file cap (the header limit would stop it a little later), also with that limit raised.
    expect_refused(open_timed(L.sub / "list.nhdr"), Errc::limit_exceeded, "more than 65536");
    volio::Limits big;
    big.max_header_bytes = std::uint64_t{64} << 20;
    expect_refused(open_timed(L.sub / "list.nhdr", {}, big), Errc::limit_exceeded, "more than 65536");
    expect_refused(open_timed(L.header("data file: " + std::string(4096, 'a'))), Errc::corrupt, "characters");
    expect_refused(open_timed(L.header("data file: -")), Errc::unsupported, "standard input");
    expect_refused(open_timed(L.header("data file: missing.raw")), Errc::cannot_open, "cannot open");
    // A detached header from memory cannot reach files at all.
    const auto mem = bytes_of(kHead + "data file: inside.raw\n");
    auto r = volio::open(volio::memory_source(mem, "h.nhdr"));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::cannot_open);
}

std::vector<std::byte> nrrd_with(const std::string& sizes, const char* encoding, const std::vector<std::byte>& data,
                                 const std::string& extra = "") {
    auto f = bytes_of("NRRD0004\ntype: uint8\ndimension: 3\nsizes: " + sizes + "\nencoding: " + encoding + "\n" + extra +
                      "\n");
    f.insert(f.end(), data.begin(), data.end());
    return f;
}

std::vector<std::byte> bzip2_of(const std::vector<std::byte>& in) {
    std::vector<char> out(in.size() + in.size() / 100 + 1024);
    unsigned n = static_cast<unsigned>(out.size());
    BZ2_bzBuffToBuffCompress(out.data(), &n, const_cast<char*>(reinterpret_cast<const char*>(in.data())),
                             static_cast<unsigned>(in.size()), 9, 0, 0);
    std::vector<std::byte> b(n);
    std::memcpy(b.data(), out.data(), n);
    return b;
}

Timed open_memory(const std::vector<std::byte>& bytes, volio::Limits lim = {}) {
    volio::ReadOptions ro;
    ro.limits = lim;
    const auto t0 = std::chrono::steady_clock::now();
    Timed t{volio::open(volio::memory_source(bytes, "bomb.nrrd"), ro)};
    t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return t;
}

TEST(NrrdHostile, CompressionBombsAreRefusedBeforeAllocating) {
    const std::vector<std::byte> zeros(1 << 20);
    const auto gz = volio::zlib_codec::deflate(zeros, 9, volio::zlib_codec::Wrapper::gzip);
    const auto bz = bzip2_of(zeros);
    // Tiny files declaring > 4 GiB: refused by the gate (memory limit), nothing allocated.
    for (const char* enc : {"gzip", "bzip2"}) {
        SCOPED_TRACE(enc);
        auto f = nrrd_with("65536 65536 64", enc, std::vector<std::byte>(8, std::byte{0x1f}));  // 256 GiB
        EXPECT_LE(f.size(), 100u);
        expect_refused(open_memory(f), Errc::limit_exceeded, "memory limit");
        // Within the memory limit but more than 10000:1 from what the file holds.
        volio::Limits lim;
        lim.max_total_bytes = std::uint64_t{1} << 39;
        expect_refused(open_memory(f, lim), Errc::corrupt, "decompression bomb");
    }
    // A stream that decodes to far more than the header declares: only the declared
    // bytes are decoded; the surplus is noted, not expanded.
    for (const auto* data : {&gz, &bz}) {
        auto f = nrrd_with("16 16 4", data == &gz ? "gzip" : "bzip2", *data);
        auto t = open_memory(f);
        ASSERT_TRUE(t.r.ok()) << t.r.error().to_string();
        auto v = t.r->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        ASSERT_EQ(t.r->reader->notes().size(), 1u);
        EXPECT_EQ(t.r->reader->notes()[0].code, "trailing-data");
    }
    // A positive byte skip into compressed data is bounded like a header.
    expect_refused(open_memory(nrrd_with("16 16 4", "bzip2", bz, "byte skip: 1000000000000\n")),
                   Errc::limit_exceeded, "byte skip");
    // Byte skip -1 must decode everything to find the end: capped at the data plus the header limit.
    volio::Limits small;
    small.max_header_bytes = 4096;
    auto f = nrrd_with("16 16 4", "gzip", gz, "byte skip: -1\n");
    auto t = open_memory(f, small);
    ASSERT_TRUE(t.r.ok()) << t.r.error().to_string();
    auto v = t.r->read_all();
    ASSERT_FALSE(v.ok());
    EXPECT_EQ(v.error().code, Errc::limit_exceeded);
    EXPECT_NE(v.error().message.find("byte skip -1"), std::string::npos) << v.error().message;
}

TEST(NrrdHostile, TruncatedFilesAreCorruptWithTheCount) {
    std::vector<std::byte> data(64);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = std::byte(i * 7);
    // Raw: the gate sees the shortfall.
    expect_refused(open_memory(nrrd_with("4 4 4", "raw", std::vector<std::byte>(data.begin(), data.begin() + 40))),
                   Errc::corrupt, "truncated");
    // Refused when opened (the gate: too few bytes for the text) or when read (the decoder).
    auto read_fails = [](const std::vector<std::byte>& f, const std::string& words) {
        auto t = open_memory(f);
        volio::Error e;
        if (t.r.ok()) {
            auto v = t.r->read_all();
            ASSERT_FALSE(v.ok());
            e = v.error();
        } else {
            e = t.r.error();
        }
        EXPECT_EQ(e.code, Errc::corrupt);
        EXPECT_NE(e.message.find(words), std::string::npos) << e.message;
    };
    auto gz = volio::zlib_codec::deflate(data, 6, volio::zlib_codec::Wrapper::gzip);
    gz.resize(gz.size() / 2);
    read_fails(nrrd_with("4 4 4", "gzip", gz), "truncated");
    auto bz = bzip2_of(data);
    bz.resize(bz.size() / 2);
    read_fails(nrrd_with("4 4 4", "bzip2", bz), "truncated");
    read_fails(nrrd_with("4 4 4", "ascii", bytes_of("1 2 3 4 5")), "truncated");
    read_fails(nrrd_with("1 1 8", "ascii", bytes_of("1 2 3 4 5           ")), "after 5 values");
    read_fails(nrrd_with("4 4 4", "ascii", bytes_of("1 2 300 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64")), "does not fit");
    read_fails(nrrd_with("1 1 2", "hex", bytes_of("0g0f")), "character 'g'");
    read_fails(nrrd_with("1 1 2", "hex", bytes_of("0f\n\n\n")), "after 1 bytes");
    read_fails(nrrd_with("4 4 4", "raw", data, "line skip: 2\n"), "line skip");
    // A header cut before its blank line, and other broken headers.
    for (const std::string& h : {std::string("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4"),
                                 std::string("NRRD0004\ntype: uint8\nsizes: 4 4 4\n\n"),
                                 std::string("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4\nencoding: raw\n\n"),
                                 std::string("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 0 4\nencoding: raw\n\n"),
                                 std::string("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n"
                                             "sizes: 4 4 4\n\n"),
                                 std::string("NRRD0004\ntype: float\ndimension: 1\nsizes: 1\nspacings: 1\n"
                                             "space dimension: 3\nspace directions: (1,0,0)\nencoding: raw\n\n")}) {
        SCOPED_TRACE(h);
        auto t = open_memory(bytes_of(h));
        ASSERT_FALSE(t.r.ok());
        EXPECT_EQ(t.r.error().code, Errc::corrupt) << t.r.error().to_string();
    }
}

}  // namespace
