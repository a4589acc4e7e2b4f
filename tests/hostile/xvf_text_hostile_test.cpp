// Hostile text XVF: forged lengths, runs, icons, header sizes and truncations
// are each a clear error within half a second, through a file and through
// memory, without allocating what the header claims.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "formats/xvf/xvf.h"
#include "test_support.h"
#include "volio/source.h"


namespace {

using namespace volio;
using volio::test::TempDir;
using volio::test::write_file_bytes;

std::vector<std::byte> bytes_of(std::string_view s) {
    std::vector<std::byte> b(s.size());
    std::memcpy(b.data(), s.data(), s.size());
    return b;
}

void append_be(std::vector<std::byte>& b, std::uint64_t v, int bytes = 8) {
    for (int i = bytes - 1; i >= 0; --i) b.push_back(std::byte((v >> (8 * i)) & 0xff));
}

void append(std::vector<std::byte>& b, std::initializer_list<int> v) {
    for (int x : v) b.push_back(std::byte(x));
}

struct Outcome {
    Error error;        // of open() or, when it opened, of the first failing read_frame()
    bool opened = false;
    double seconds = 0;
};

Outcome run(const Source& src, const Limits& lim) {
    Outcome o;
    const auto t0 = std::chrono::steady_clock::now();
    auto r = xvf::make_text_reader();
    auto s = r->open(src, lim);
    if (!s.ok()) {
        o.error = s.error();
    } else {
        o.opened = true;
        std::vector<std::byte> out(s->bytes_per_frame());
        o.error = Error{Errc::ok, "", std::nullopt, ""};
        for (std::uint64_t f = 0; f < s->frames; ++f) {
            Status st = r->read_frame(f, out);
            if (!st.ok()) {
                o.error = st.error();
                break;
            }
        }
    }
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return o;
}

// The file through a file source and through memory: both must fail with
// `code`, a message holding `words`, in under half a second.
void expect_rejected(const std::vector<std::byte>& bytes, Errc code, const std::string& words,
                     const Limits& lim = {}) {
    TempDir tmp;
    write_file_bytes(tmp / "x.xvf", bytes);
    auto file = open_file((tmp / "x.xvf").string());
    ASSERT_TRUE(file.ok());
    auto mem = memory_source(bytes);
    for (const Source* src : {file->get(), mem.get()}) {
        Outcome o = run(*src, lim);
        EXPECT_EQ(o.error.code, code) << src->name() << ": " << o.error.to_string();
        EXPECT_NE(o.error.message.find(words), std::string::npos) << o.error.to_string();
        EXPECT_LT(o.seconds, 0.5) << src->name();
    }
}

std::vector<std::byte> header(const std::string& h) { return bytes_of("XVF\nVERSION 4.0\n" + h); }

TEST(XvfTextHostile, RleLengthLargerThanTheFrame) {
    auto b = header("VOXELS 4 4 4\nVOXELDATA\n");
    append_be(b, 65);  // the frame is 64 bytes
    b.resize(b.size() + 65, std::byte{0});
    expect_rejected(b, Errc::corrupt, "larger than the frame");
}

TEST(XvfTextHostile, RunsOverflowingTheFrame) {
    auto b = header("VOXELS 4 1 1\nVOXELDATA\n");
    append_be(b, 4);
    append(b, {0x80, 7, 0x80, 7});  // 2 + 2 voxels: fine
    auto over = header("VOXELS 4 1 1\nVOXELDATA\n");
    append_be(over, 4);
    append(over, {0x81, 7, 0x80, 7});  // 3 + 2 voxels into a frame of 4
    expect_rejected(over, Errc::corrupt, "overflows the frame");
    auto lit = header("VOXELS 4 1 1\nVOXELDATA\n");
    append_be(lit, 3);
    append(lit, {0x05, 1, 2});  // 6 literal voxels into 4
    expect_rejected(lit, Errc::corrupt, "reads past the end");
    TempDir tmp;
    auto ok = memory_source(b);
    EXPECT_EQ(run(*ok, Limits{}).error.code, Errc::ok);
}

TEST(XvfTextHostile, RunsReadingPastTheirInput) {
    // A literal run claiming 128 voxels with 2 bytes of input; the next frame's
    // bytes must not be taken for them.
    auto b = header("VOXELS 128 1 1\nTIMESTEPS 2\nVOXELDATA\n");
    append_be(b, 2);
    append(b, {0x7f, 1});
    append_be(b, 0);
    b.resize(b.size() + 128, std::byte{9});
    expect_rejected(b, Errc::corrupt, "reads past the end");
    // Too short: decodes to fewer voxels than the frame has.
    auto s = header("VOXELS 8 1 1\nVOXELDATA\n");
    append_be(s, 2);
    append(s, {0x80, 1});
    expect_rejected(s, Errc::corrupt, "decodes to 2 bytes");
}

TEST(XvfTextHostile, HugeIcons) {
    auto big = header("VOXELS 1 1 1\nICON 65535 65535\n");
    append_be(big, 0);
    expect_rejected(big, Errc::limit_exceeded, "icon of 65535 x 65535");
    // Within the side limit, but the file holds no such icon.
    auto raw = header("VOXELS 1 1 1\nICON 4096 4096\n");
    append_be(raw, 0);
    raw.resize(raw.size() + 1000);
    expect_rejected(raw, Errc::corrupt, "raw icon needs 67108864 bytes");
    auto rle = header("VOXELS 1 1 1\nICON 4096 4096\n");
    append_be(rle, 10);
    rle.resize(rle.size() + 1000);
    expect_rejected(rle, Errc::corrupt, "cannot expand");
    auto past = header("VOXELS 1 1 1\nICON 64 64\n");
    append_be(past, 5000);
    past.resize(past.size() + 100);
    expect_rejected(past, Errc::corrupt, "only 100 follow");
    auto longer = header("VOXELS 1 1 1\nICON 2 2\n");
    append_be(longer, 17);
    longer.resize(longer.size() + 100);
    expect_rejected(longer, Errc::corrupt, "larger than the icon");
    auto bad = header("VOXELS 1 1 1\nICON 2 2\n");
    append_be(bad, 5);
    append(bad, {0x84, 1, 2, 3, 4});  // 6 pixels into 4
    expect_rejected(bad, Errc::corrupt, "RLE icon");
}

TEST(XvfTextHostile, HugeLine) {
    // In memory: 64 MiB without a line end.
    std::vector<std::byte> b = bytes_of("XVF\nVOXELS ");
    b.resize(std::size_t{64} << 20, std::byte{'1'});
    expect_rejected(b, Errc::corrupt, "longer than 65536 bytes");
    // A sparse file of 4 GiB whose second line never ends.
    TempDir tmp;
    const std::string p = (tmp / "huge.xvf").string();
    int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0);
    const char head[] = "XVF\nVERSION 4.0 ";
    ASSERT_EQ(::write(fd, head, sizeof head - 1), static_cast<ssize_t>(sizeof head - 1));
    if (::ftruncate(fd, off_t{4} << 30) != 0) {
        ::close(fd);
        GTEST_SKIP() << "no sparse files here";
    }
    ::close(fd);
    auto src = open_file(p);
    ASSERT_TRUE(src.ok());
    Outcome o = run(**src, Limits{});
    EXPECT_EQ(o.error.code, Errc::corrupt) << o.error.to_string();
    EXPECT_NE(o.error.message.find("line 2 is longer"), std::string::npos) << o.error.to_string();
    EXPECT_LT(o.seconds, 0.5);
}

TEST(XvfTextHostile, HeaderLongerThanTheLimit) {
    std::string h = "XVF\n";
    while (h.size() < (std::size_t{3} << 20)) h += "# a comment line, many of them\n";
    h += "VOXELS 1 1 1\nVOXELDATA\n";
    auto b = bytes_of(h);
    append_be(b, 0);
    b.push_back(std::byte{0});
    expect_rejected(b, Errc::limit_exceeded, "header-size limit");
    Limits more;
    more.max_header_bytes = std::uint64_t{4} << 20;
    auto mem = memory_source(b);
    EXPECT_EQ(run(*mem, more).error.code, Errc::ok);
}

TEST(XvfTextHostile, HeaderClaimingTwoToTheFortyVoxels) {
    auto b = header("VOXELS 1048576 1048576 1\nVOXELDATA\n");
    append_be(b, 10);
    b.resize(b.size() + 10);
    expect_rejected(b, Errc::limit_exceeded, "memory limit");
    // With no memory limit: the 10 RLE bytes cannot hold it.
    Limits unlimited;
    unlimited.max_total_bytes = ~std::uint64_t{0};
    expect_rejected(b, Errc::corrupt, "10000:1", unlimited);
    // An axis over the limit, and a product that overflows 64 bits.
    expect_rejected(header("VOXELS 1099511627776 1 1\nVOXELDATA\n"), Errc::limit_exceeded, "over the limit");
    Limits axes = unlimited;
    axes.max_axis = ~std::uint64_t{0};
    expect_rejected(header("VOXELS 4294967296 4294967296 4294967296\nVOXELDATA\n"), Errc::limit_exceeded,
                    "more than 16 EiB", axes);
}

TEST(XvfTextHostile, SmallClaimsLargerThanRleCanExpand) {
    // 1 GiB from 100 bytes: under the gate's ratio rule, over RLE's 129:1.
    auto b = header("VOXELS 1024 1024 1024\nVOXELDATA\n");
    append_be(b, 100);
    b.resize(b.size() + 100);
    Limits unlimited;
    unlimited.max_total_bytes = ~std::uint64_t{0};
    expect_rejected(b, Errc::corrupt, "cannot expand", unlimited);
}

TEST(XvfTextHostile, TruncatedFrames) {
    auto raw = header("VOXELS 8 8 8\nTIMESTEPS 3\nVOXELDATA\n");
    for (int f = 0; f < 2; ++f) {
        append_be(raw, 0);
        raw.resize(raw.size() + 512, std::byte{1});
    }
    auto no_prefix = raw;
    expect_rejected(no_prefix, Errc::corrupt, "before the length of frame 2");
    auto partial_prefix = raw;
    append(partial_prefix, {0, 0, 0});
    expect_rejected(partial_prefix, Errc::corrupt, "before the length of frame 2");
    auto short_raw = raw;
    append_be(short_raw, 0);
    short_raw.resize(short_raw.size() + 511);
    expect_rejected(short_raw, Errc::corrupt, "raw frame 2 needs 512 bytes, only 511 follow");
    auto short_rle = raw;
    append_be(short_rle, 300);
    short_rle.resize(short_rle.size() + 299);
    expect_rejected(short_rle, Errc::corrupt, "frame 2: 300 bytes of RLE data, only 299 follow");
    // Many time steps claimed, few present.
    auto many = header("VOXELS 1 1 1\nTIMESTEPS 65536\nVOXELDATA\n");
    append_be(many, 0);
    many.push_back(std::byte{0});
    expect_rejected(many, Errc::corrupt, "before the length of frame 1");
}

TEST(XvfTextHostile, CustomWidgetClaimingABillionPoints) {
    auto b = header("VOXELS 1 1 1\nTF 0\nTF_CUSTOM c 0.5 1 1 1000000000\n0 0 0 0\nVOXELDATA\n");
    append_be(b, 0);
    b.push_back(std::byte{0});
    expect_rejected(b, Errc::corrupt, "point lines");
}

TEST(XvfTextHostile, AllocatesNothingTheHeaderClaims) {
    // A forged header under a capped address space: any allocation sized by
    // it would fail.
#ifdef VOLIO_TEST_ASAN
    GTEST_SKIP() << "RLIMIT_AS cannot be used under AddressSanitizer";
#else
    auto icon = header("VOXELS 1 1 1\nICON 16384 16384\n");
    append_be(icon, 1);
    append(icon, {0});
    auto vox = header("VOXELS 65536 65536 64\nVOXELDATA\n");
    append_be(vox, 1000);
    vox.resize(vox.size() + 1000);
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        if (!volio::test::cap_address_space(std::size_t{64} << 20)) ::_exit(91);
        Limits unlimited;
        unlimited.max_total_bytes = ~std::uint64_t{0};
        auto a = memory_source(icon);
        if (run(*a, unlimited).error.code != Errc::corrupt) ::_exit(1);
        auto b = memory_source(vox);
        if (run(*b, unlimited).error.code != Errc::corrupt) ::_exit(2);
        ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "child killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 0);
#endif
}

}  // namespace
