// Sources (libvolio/src/io/source.cpp), the format registry and reader choice
// (registry.cpp, io.cpp), the zlib codec and the byte-order helpers.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "codecs/endian.h"
#include "codecs/zlib_codec.h"
#include "test_support.h"
#include "volio/format.h"
#include "volio/io.h"
#include "volio/source.h"

namespace {

namespace fs = std::filesystem;
using volio::Errc;
using volio::test::TempDir;
using volio::test::write_file_bytes;

std::vector<std::byte> B(std::initializer_list<int> v) {
    std::vector<std::byte> out;
    for (int x : v) out.push_back(std::byte(x));
    return out;
}

std::vector<std::byte> iota_bytes(std::size_t n) {
    std::vector<std::byte> b(n);
    for (std::size_t i = 0; i < n; ++i) b[i] = std::byte(i & 0xff);
    return b;
}

// 6-byte big-endian header + w*h*s voxels + `extra` trailing bytes.
std::vector<std::byte> rvf(unsigned w, unsigned h, unsigned s, std::size_t extra = 0) {
    std::vector<std::byte> b = B({int(w >> 8), int(w & 255), int(h >> 8), int(h & 255), int(s >> 8),
                                  int(s & 255)});
    for (std::size_t i = 0; i < std::size_t{w} * h * s + extra; ++i) b.push_back(std::byte(i * 3));
    return b;
}

bool contains(const std::string& hay, const std::string& needle) {
    return hay.find(needle) != std::string::npos;
}

// ---- Sources --------------------------------------------------------------

TEST(Source, OpenMissingFile) {
    TempDir tmp;
    const std::string p = (tmp / "nope.rvf").string();
    auto s = volio::open_file(p);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, Errc::cannot_open);
    EXPECT_EQ(s.error().file, p);
    EXPECT_FALSE(s.error().offset.has_value());
    EXPECT_TRUE(contains(s.error().message, std::strerror(ENOENT))) << s.error().message;
    // And through the front door.
    auto ov = volio::open(p);
    ASSERT_FALSE(ov.ok());
    EXPECT_EQ(ov.error().code, Errc::cannot_open);
}

TEST(Source, OpenADirectory) {
    TempDir tmp;
    auto s = volio::open_file(tmp.path().string());
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, Errc::cannot_open);
    EXPECT_TRUE(contains(s.error().message, "directory")) << s.error().message;
}

TEST(Source, OpenAnUnreadableFile) {
    if (::geteuid() == 0) GTEST_SKIP() << "running as root: permissions do not apply";
    TempDir tmp;
    write_file_bytes(tmp / "locked", iota_bytes(10));
    ASSERT_EQ(::chmod((tmp / "locked").c_str(), 0), 0);
    auto s = volio::open_file((tmp / "locked").string());
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, Errc::cannot_open);
    EXPECT_TRUE(contains(s.error().message, std::strerror(EACCES))) << s.error().message;
}

TEST(Source, OpenANonRegularFile) {
    auto s = volio::open_file("/dev/null");
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, Errc::cannot_open);
    EXPECT_TRUE(contains(s.error().message, "not a regular file")) << s.error().message;
}

// The same checks for a file source and a memory source over the same bytes.
class BothSources : public ::testing::TestWithParam<bool> {
protected:
    void SetUp() override {
        bytes_ = iota_bytes(10);
        if (GetParam()) {
            path_ = (tmp_ / "ten.bin").string();
            write_file_bytes(path_, bytes_);
            auto s = volio::open_file(path_);
            ASSERT_TRUE(s.ok()) << s.error().to_string();
            src_ = std::move(*s);
        } else {
            path_ = "<memory>";
            src_ = volio::memory_source(bytes_);
        }
    }
    TempDir tmp_;
    std::vector<std::byte> bytes_;
    std::string path_;
    std::unique_ptr<volio::Source> src_;
};

TEST_P(BothSources, SizeAndName) {
    EXPECT_EQ(src_->size(), 10u);
    EXPECT_EQ(src_->name(), path_);
    if (GetParam())
        EXPECT_TRUE(src_->memory().empty());
    else
        EXPECT_EQ(src_->memory().data(), bytes_.data());
}

TEST_P(BothSources, ReadExactInside) {
    std::vector<std::byte> out(4);
    ASSERT_TRUE(src_->read_exact(3, out, "middle").ok());
    EXPECT_EQ(out, B({3, 4, 5, 6}));
    std::vector<std::byte> all(10);
    ASSERT_TRUE(src_->read_exact(0, all, "all").ok());
    EXPECT_EQ(all, bytes_);
    std::vector<std::byte> none;
    EXPECT_TRUE(src_->read_exact(10, none, "nothing at the end").ok());
}

TEST_P(BothSources, ReadExactPastTheEndIsCorruptAtTheEnd) {
    std::vector<std::byte> out(8);
    volio::Status st = src_->read_exact(5, out, "voxel data of frame 2");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::corrupt);
    EXPECT_EQ(st.error().file, path_);
    EXPECT_EQ(st.error().offset, std::optional<std::uint64_t>(10));  // where the data ran out
    EXPECT_TRUE(contains(st.error().message, "voxel data of frame 2")) << st.error().message;
    EXPECT_TRUE(contains(st.error().message, "needs 8 bytes at offset 5, has 5"))
        << st.error().message;

    // Starting beyond the end.
    st = src_->read_exact(20, out, "header");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::corrupt);
    EXPECT_EQ(st.error().offset, std::optional<std::uint64_t>(20));
    EXPECT_TRUE(contains(st.error().message, "has 0")) << st.error().message;
}

TEST_P(BothSources, ReadSomeIsShortAtTheEnd) {
    std::vector<std::byte> out(8, std::byte{0xee});
    auto n = src_->read_some(6, out);
    ASSERT_TRUE(n.ok());
    EXPECT_EQ(*n, 4u);
    EXPECT_EQ(std::vector<std::byte>(out.begin(), out.begin() + 4), B({6, 7, 8, 9}));
    EXPECT_EQ(out[4], std::byte{0xee});  // nothing written past what was read
    auto z = src_->read_some(10, out);
    ASSERT_TRUE(z.ok());
    EXPECT_EQ(*z, 0u);
    auto far = src_->read_some(~std::uint64_t{0} >> 1, out);
    ASSERT_TRUE(far.ok());
    EXPECT_EQ(*far, 0u);
}

INSTANTIATE_TEST_SUITE_P(FileAndMemory, BothSources, ::testing::Bool(),
                         [](const auto& tp) { return std::string(tp.param ? "file" : "memory"); });

TEST(Source, MemorySourceName) {
    auto b = iota_bytes(3);
    EXPECT_EQ(volio::memory_source(b)->name(), "<memory>");
    EXPECT_EQ(volio::memory_source(b, "net:42")->name(), "net:42");
    auto empty = volio::memory_source({});
    EXPECT_EQ(empty->size(), 0u);
    std::vector<std::byte> one(1);
    volio::Status st = empty->read_exact(0, one, "x");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().offset, std::optional<std::uint64_t>(0));
}

TEST(Source, ErrorHelperNamesTheSource) {
    auto b = iota_bytes(3);
    auto s = volio::memory_source(b, "buf");
    volio::Error e = s->error(Errc::corrupt, 2, "bad thing");
    EXPECT_EQ(e.code, Errc::corrupt);
    EXPECT_EQ(e.file, "buf");
    EXPECT_EQ(e.to_string(), "buf: offset 2: bad thing");
}

// A pipe fed `bytes` by a thread, read by read_stream() with `limit`.
volio::Result<std::vector<std::byte>> read_piped(const std::vector<std::byte>& bytes, std::uint64_t limit) {
    int fds[2];
    if (::pipe(fds) != 0) return volio::make_error(Errc::internal, "", std::nullopt, "pipe failed");
    std::thread writer([&] {
        std::size_t done = 0;
        while (done < bytes.size()) {
            ssize_t n = ::write(fds[1], bytes.data() + done, bytes.size() - done);
            if (n <= 0) break;  // the reader stopped (EPIPE: SIGPIPE is ignored below)
            done += static_cast<std::size_t>(n);
        }
        ::close(fds[1]);
    });
    auto r = volio::read_stream(fds[0], "-", limit);
    ::close(fds[0]);
    writer.join();
    return r;
}

TEST(Source, ReadStreamReadsToTheEndWithinTheLimit) {
    ::signal(SIGPIPE, SIG_IGN);  // the writer thread of a refused read gets EPIPE
    const auto bytes = iota_bytes((std::size_t{3} << 20) + 5);  // across several 1 MiB reads
    auto all = read_piped(bytes, bytes.size());
    ASSERT_TRUE(all.ok()) << all.error().to_string();
    EXPECT_EQ(*all, bytes);
    auto empty = read_piped({}, 10);
    ASSERT_TRUE(empty.ok());
    EXPECT_TRUE(empty->empty());

    auto over = read_piped(bytes, bytes.size() - 1);
    ASSERT_FALSE(over.ok());
    EXPECT_EQ(over.error().code, Errc::limit_exceeded);
    EXPECT_EQ(over.error().file, "-");
    EXPECT_TRUE(contains(over.error().message, "more than " + std::to_string(bytes.size() - 1) + " bytes"))
        << over.error().message;
    // Refused after limit + 1 bytes, without reading the rest.
    auto small = read_piped(bytes, 100);
    ASSERT_FALSE(small.ok());
    EXPECT_EQ(small.error().code, Errc::limit_exceeded);
}

TEST(Sink, MemorySinkCollects) {
    volio::MemorySink sink("out");
    EXPECT_EQ(sink.name(), "out");
    ASSERT_TRUE(sink.write(std::string_view("ab")).ok());
    ASSERT_TRUE(sink.write(B({1, 2, 3})).ok());
    int x = 0x04030201;
    ASSERT_TRUE(sink.write(&x, 0).ok());
    EXPECT_EQ(sink.written(), 5u);
    EXPECT_EQ(sink.data(), B({'a', 'b', 1, 2, 3}));
}

// ---- Registry and reader choice ---------------------------------------------

TEST(Registry, FindFormat) {
    const volio::FormatInfo* r = volio::find_format("rvf");
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(r->name, "rvf");
    EXPECT_NE(r->make_reader, nullptr);
    EXPECT_NE(r->make_writer, nullptr);
    EXPECT_EQ(volio::find_format("RVF"), r);
    EXPECT_EQ(volio::find_format("nope"), nullptr);
    EXPECT_EQ(volio::find_format(""), nullptr);
    const volio::FormatInfo* raw = volio::find_format("raw");
    ASSERT_NE(raw, nullptr);
    EXPECT_NE(raw->make_reader, nullptr);  // stated (--raw) or guessed layouts
    EXPECT_EQ(raw->sniff, nullptr);        // never chosen by content
    EXPECT_NE(raw->make_writer, nullptr);
}

TEST(Registry, FormatsAreUniqueAndComplete) {
    std::set<std::string_view> names, exts;
    for (const volio::FormatInfo* f : volio::formats()) {
        ASSERT_NE(f, nullptr);
        EXPECT_TRUE(names.insert(f->name).second) << "duplicate format " << f->name;
        EXPECT_FALSE(f->description.empty()) << f->name;
        EXPECT_FALSE(f->holds.empty()) << f->name;
        EXPECT_TRUE(f->make_reader || f->make_writer) << f->name;
        EXPECT_EQ(volio::find_format(f->name), f);
        for (auto e : f->extensions) {
            EXPECT_TRUE(exts.insert(e).second) << "extension ." << e << " claimed twice";
            for (char c : e) EXPECT_FALSE(c >= 'A' && c <= 'Z') << "extension not lower case: " << e;
            EXPECT_NE(e.front(), '.') << e;
            EXPECT_EQ(volio::format_for_extension("x." + std::string(e)), f);
        }
    }
    EXPECT_EQ(names.count("rvf"), 1u);
    EXPECT_EQ(names.count("raw"), 1u);
}

TEST(Registry, FormatForExtension) {
    const volio::FormatInfo* r = volio::find_format("rvf");
    EXPECT_EQ(volio::format_for_extension("a.rvf"), r);
    EXPECT_EQ(volio::format_for_extension("X.RVF"), r);
    EXPECT_EQ(volio::format_for_extension("/some/dir.d/vol.RvF"), r);
    EXPECT_EQ(volio::format_for_extension("a.b.rvf"), r);
    EXPECT_EQ(volio::format_for_extension("out.raw"), volio::find_format("raw"));
    EXPECT_EQ(volio::format_for_extension("a.rvf.unknownext"), nullptr);
    EXPECT_EQ(volio::format_for_extension("noext"), nullptr);
    EXPECT_EQ(volio::format_for_extension(".rvf"), nullptr);  // a hidden file, not an extension
    EXPECT_EQ(volio::format_for_extension("dir.rvf/file"), nullptr);
    EXPECT_EQ(volio::format_for_extension("trailingdot."), nullptr);
    EXPECT_EQ(volio::format_for_extension(""), nullptr);
}

TEST(Registry, SniffingPicksRvfByContentWhateverTheName) {
    TempDir tmp;
    const auto bytes = rvf(3, 2, 2);
    write_file_bytes(tmp / "vol.dat", bytes);
    auto ov = volio::open((tmp / "vol.dat").string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->format, volio::find_format("rvf"));
    EXPECT_EQ(ov->spec.dims, (std::array<std::uint64_t, 3>{3, 2, 2}));

    auto mem = volio::open(volio::memory_source(bytes));
    ASSERT_TRUE(mem.ok()) << mem.error().to_string();
    EXPECT_EQ(mem->format, volio::find_format("rvf"));
}

TEST(Registry, WeakSniffIsUsedWhenNothingElseFits) {
    TempDir tmp;
    write_file_bytes(tmp / "vol.zzz", rvf(2, 2, 2, 5));  // trailing bytes: only a weak match
    auto ov = volio::open((tmp / "vol.zzz").string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->format, volio::find_format("rvf"));
    ASSERT_EQ(ov->reader->notes().size(), 1u);
    EXPECT_EQ(ov->reader->notes()[0].code, "trailing-bytes");
}

TEST(Registry, ExtensionDecidesWhenTheContentSaysNothing) {
    TempDir tmp;
    write_file_bytes(tmp / "short.rvf", B({0, 1, 0}));
    auto ov = volio::open((tmp / "short.rvf").string());
    ASSERT_FALSE(ov.ok());
    EXPECT_EQ(ov.error().code, Errc::corrupt);  // the RVF reader said so, not "unknown format"
}

TEST(Registry, UnknownContentAndExtension) {
    TempDir tmp;
    write_file_bytes(tmp / "junk.xyz", std::vector<std::byte>(10, std::byte{0}));
    auto ov = volio::open((tmp / "junk.xyz").string());
    ASSERT_FALSE(ov.ok());
    EXPECT_EQ(ov.error().code, Errc::unknown_format);
    EXPECT_EQ(ov.error().file, (tmp / "junk.xyz").string());
    EXPECT_TRUE(contains(ov.error().message, "volio formats")) << ov.error().message;

    std::vector<std::byte> zeros(3, std::byte{0});
    auto mem = volio::open(volio::memory_source(zeros));
    ASSERT_FALSE(mem.ok());
    EXPECT_EQ(mem.error().code, Errc::unknown_format);

    auto empty = volio::open(volio::memory_source({}));
    ASSERT_FALSE(empty.ok());
    EXPECT_EQ(empty.error().code, Errc::unknown_format);
}

TEST(Registry, ForcedFormat) {
    const auto bytes = rvf(2, 2, 2, 1);
    volio::ReadOptions opts;
    opts.format = "RVF";
    auto ov = volio::open(volio::memory_source(bytes), opts);
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->format, volio::find_format("rvf"));

    opts.format = "nope";
    auto bad = volio::open(volio::memory_source(bytes), opts);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, Errc::usage);
    EXPECT_TRUE(contains(bad.error().message, "'nope'")) << bad.error().message;

    opts.format = "raw";  // no layout stated, and no shape fits the size to guess one
    auto wo = volio::open(volio::memory_source(bytes), opts);
    ASSERT_FALSE(wo.ok());
    EXPECT_EQ(wo.error().code, Errc::unknown_format);
}

TEST(Registry, WriterFor) {
    auto w = volio::writer_for("x.RVF", {});
    ASSERT_TRUE(w.ok());
    EXPECT_EQ(*w, volio::find_format("rvf"));
    auto unk = volio::writer_for("x.unknownext", {});
    ASSERT_FALSE(unk.ok());
    EXPECT_EQ(unk.error().code, Errc::unknown_format);
    EXPECT_TRUE(contains(unk.error().message, "--format")) << unk.error().message;
    volio::WriteOptions o;
    o.format = "nope";
    auto bad = volio::writer_for("x.rvf", o);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, Errc::usage);
    o.format = "raw";
    auto raw = volio::writer_for("x.rvf", o);  // the named format wins over the extension
    ASSERT_TRUE(raw.ok());
    EXPECT_EQ(*raw, volio::find_format("raw"));
}

TEST(Registry, ReadFramesRangeChecks) {
    const auto bytes = rvf(2, 2, 2);
    auto ov = volio::open(volio::memory_source(bytes));
    ASSERT_TRUE(ov.ok());
    auto v = ov->read_frames(0, 1);
    ASSERT_TRUE(v.ok());
    EXPECT_EQ(v->frames.size(), 1u);
    for (auto [first, count] : {std::pair<std::uint64_t, std::uint64_t>{0, 0}, {1, 1}, {0, 2},
                                {~std::uint64_t{0}, 1}}) {
        auto r = ov->read_frames(first, count);
        ASSERT_FALSE(r.ok()) << first << " " << count;
        EXPECT_EQ(r.error().code, Errc::usage);
    }
    std::uint64_t calls = 0;
    auto p = ov->read_frames(0, 1, [&](std::uint64_t done) { calls = done; });
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(calls, 1u);
}

// ---- zlib codec -------------------------------------------------------------

std::vector<std::byte> compressible(std::size_t n) {
    std::vector<std::byte> b(n);
    for (std::size_t i = 0; i < n; ++i) b[i] = std::byte((i * 7 % 13) + (i / 4096));
    return b;
}

TEST(Zlib, RoundTripZlibAndGzip) {
    namespace z = volio::zlib_codec;
    for (std::size_t n : {std::size_t{1}, std::size_t{1000}, std::size_t{3} << 20}) {
        const auto in = compressible(n);
        for (auto w : {z::Wrapper::zlib, z::Wrapper::gzip}) {
            const auto packed = z::deflate(in, 6, w);
            EXPECT_LT(packed.size(), n + 64);
            std::vector<std::byte> out(n);
            auto err = z::inflate_exact(packed, out, w);
            EXPECT_FALSE(err.has_value()) << *err;
            EXPECT_EQ(out, in);
            std::vector<std::byte> out2(n);
            err = z::inflate_exact(packed, out2, z::Wrapper::automatic);
            EXPECT_FALSE(err.has_value()) << *err;
            EXPECT_EQ(out2, in);
        }
    }
    // The zlib header of level 6 is 78 9C; gzip starts with 1F 8B.
    auto zl = z::deflate(compressible(10));
    auto gz = z::deflate(compressible(10), 6, z::Wrapper::gzip);
    EXPECT_EQ(zl[0], std::byte{0x78});
    EXPECT_EQ(zl[1], std::byte{0x9c});
    EXPECT_EQ(gz[0], std::byte{0x1f});
    EXPECT_EQ(gz[1], std::byte{0x8b});
}

TEST(Zlib, EmptyRoundTrip) {
    namespace z = volio::zlib_codec;
    auto packed = z::deflate({});
    std::vector<std::byte> out;
    EXPECT_FALSE(z::inflate_exact(packed, out).has_value());
}

TEST(Zlib, WrongWrapperIsAnError) {
    namespace z = volio::zlib_codec;
    const auto in = compressible(100);
    std::vector<std::byte> out(100);
    auto err = z::inflate_exact(z::deflate(in, 6, z::Wrapper::gzip), out, z::Wrapper::zlib);
    ASSERT_TRUE(err.has_value());
    EXPECT_TRUE(contains(*err, "incorrect header check")) << *err;
}

TEST(Zlib, TruncatedStream) {
    namespace z = volio::zlib_codec;
    const auto in = iota_bytes(5000);
    const auto packed = z::deflate(in);
    for (std::size_t keep : {std::size_t{0}, std::size_t{2}, packed.size() / 2, packed.size() - 1}) {
        std::vector<std::byte> cut(packed.begin(), packed.begin() + static_cast<std::ptrdiff_t>(keep));
        std::vector<std::byte> out(5000);
        auto err = z::inflate_exact(cut, out);
        ASSERT_TRUE(err.has_value()) << "kept " << keep;
        EXPECT_TRUE(contains(*err, "truncated")) << *err;
        EXPECT_TRUE(contains(*err, "of 5000 bytes")) << *err;
    }
}

TEST(Zlib, MoreDataThanDeclared) {
    namespace z = volio::zlib_codec;
    const auto packed = z::deflate(iota_bytes(1000));
    for (std::size_t declared : {std::size_t{0}, std::size_t{1}, std::size_t{999}}) {
        std::vector<std::byte> out(declared);
        auto err = z::inflate_exact(packed, out);
        ASSERT_TRUE(err.has_value()) << declared;
        EXPECT_TRUE(contains(*err, "more than the declared " + std::to_string(declared) + " bytes"))
            << *err;
    }
}

TEST(Zlib, LessDataThanDeclared) {
    namespace z = volio::zlib_codec;
    const auto packed = z::deflate(iota_bytes(1000));
    std::vector<std::byte> out(1001);
    auto err = z::inflate_exact(packed, out);
    ASSERT_TRUE(err.has_value());
    EXPECT_TRUE(contains(*err, "ends after 1000 of 1001 bytes")) << *err;
}

TEST(Zlib, CorruptBytes) {
    namespace z = volio::zlib_codec;
    const auto in = compressible(20000);
    const auto packed = z::deflate(in);
    // Header damage.
    auto bad = packed;
    bad[0] = std::byte{0x00};
    std::vector<std::byte> out(in.size());
    auto err = z::inflate_exact(bad, out);
    ASSERT_TRUE(err.has_value());
    EXPECT_TRUE(contains(*err, "zlib: ")) << *err;
    // Damage inside the stream: whatever zlib says, it must be an error (the
    // Adler-32 check catches what the decoder does not).
    int errors = 0;
    for (std::size_t pos = 2; pos < packed.size(); pos += 7) {
        auto c = packed;
        c[pos] ^= std::byte{0x5a};
        std::vector<std::byte> o(in.size());
        auto e = z::inflate_exact(c, o);
        if (e) ++errors;
        else
            EXPECT_EQ(o, in) << "corruption at " << pos << " decoded to different bytes without error";
    }
    EXPECT_GT(errors, 0);
    // Checksum damage alone.
    auto tail = packed;
    tail.back() ^= std::byte{1};
    err = z::inflate_exact(tail, out);
    ASSERT_TRUE(err.has_value());
    EXPECT_TRUE(contains(*err, "incorrect data check")) << *err;
}

// ---- byte order -------------------------------------------------------------

TEST(Endian, SwapSamples) {
    namespace e = volio::endian;
    auto b = B({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16});
    auto s1 = b;
    e::swap_samples(s1, 1);
    EXPECT_EQ(s1, b);
    auto s2 = b;
    e::swap_samples(s2, 2);
    EXPECT_EQ(s2, B({2, 1, 4, 3, 6, 5, 8, 7, 10, 9, 12, 11, 14, 13, 16, 15}));
    auto s4 = b;
    e::swap_samples(s4, 4);
    EXPECT_EQ(s4, B({4, 3, 2, 1, 8, 7, 6, 5, 12, 11, 10, 9, 16, 15, 14, 13}));
    auto s8 = b;
    e::swap_samples(s8, 8);
    EXPECT_EQ(s8, B({8, 7, 6, 5, 4, 3, 2, 1, 16, 15, 14, 13, 12, 11, 10, 9}));
    // Any other size reverses each sample.
    auto s3 = B({1, 2, 3, 4, 5, 6});
    e::swap_samples(s3, 3);
    EXPECT_EQ(s3, B({3, 2, 1, 6, 5, 4}));
    // Twice is the identity.
    for (std::size_t ss : {2u, 4u, 8u}) {
        auto t = b;
        e::swap_samples(t, ss);
        e::swap_samples(t, ss);
        EXPECT_EQ(t, b) << ss;
    }
    // A partial sample at the end is left alone.
    auto odd = B({1, 2, 3, 4, 5});
    e::swap_samples(odd, 2);
    EXPECT_EQ(odd, B({2, 1, 4, 3, 5}));
    // Unaligned start.
    auto un = B({0, 1, 2, 3, 4});
    e::swap_samples(std::span<std::byte>(un).subspan(1), 4);
    EXPECT_EQ(un, B({0, 4, 3, 2, 1}));
}

TEST(Endian, LoadsAndStores) {
    namespace e = volio::endian;
    auto b = B({0x12, 0x34, 0x56, 0x78, 0x9a, 0xbc, 0xde, 0xf0});
    EXPECT_EQ(e::load_be16(b.data()), 0x1234u);
    EXPECT_EQ(e::load_be32(b.data()), 0x12345678u);
    EXPECT_EQ(e::load_be64(b.data()), 0x123456789abcdef0ull);
    std::vector<std::byte> o(8);
    e::store_be16(o.data(), 0xfffe);
    EXPECT_EQ(o[0], std::byte{0xff});
    EXPECT_EQ(o[1], std::byte{0xfe});
    e::store_be32(o.data(), 0x01020304);
    EXPECT_EQ(std::vector<std::byte>(o.begin(), o.begin() + 4), B({1, 2, 3, 4}));
    e::store_be64(o.data(), 0x0102030405060708ull);
    EXPECT_EQ(o, B({1, 2, 3, 4, 5, 6, 7, 8}));
    e::store_be_f32(o.data(), 1.0f);
    EXPECT_EQ(std::vector<std::byte>(o.begin(), o.begin() + 4), B({0x3f, 0x80, 0, 0}));
    EXPECT_EQ(e::load_be_f32(o.data()), 1.0f);

    // host_to_little / little_to_host: a no-op on little-endian hosts, a swap otherwise.
    auto h = B({1, 2, 3, 4});
    e::host_to_little(h, 2);
    EXPECT_EQ(h, e::host_is_little ? B({1, 2, 3, 4}) : B({2, 1, 4, 3}));
    auto g = B({1, 2, 3, 4});
    e::host_to_big(g, 2);
    EXPECT_EQ(g, e::host_is_little ? B({2, 1, 4, 3}) : B({1, 2, 3, 4}));
    std::uint16_t one = 1;
    EXPECT_EQ(e::host_is_little, *reinterpret_cast<unsigned char*>(&one) == 1);
}

}  // namespace
