// Hostile RVF input: forged headers are rejected quickly, without allocating
// what they declare, with the right code; through files and memory alike.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"


namespace {

namespace fs = std::filesystem;
using volio::Errc;
using volio::test::TempDir;
using volio::test::write_file_bytes;

std::vector<std::byte> rvf_header(unsigned w, unsigned h, unsigned s) {
    return {std::byte(w >> 8), std::byte(w & 0xff), std::byte(h >> 8), std::byte(h & 0xff),
            std::byte(s >> 8), std::byte(s & 0xff)};
}

std::vector<std::byte> rvf_file(unsigned w, unsigned h, unsigned s, std::size_t voxels) {
    std::vector<std::byte> b(6 + voxels, std::byte{7});
    const auto head = rvf_header(w, h, s);
    for (std::size_t i = 0; i < 6; ++i) b[i] = head[i];
    return b;
}

// Opens `bytes` as a file named x.rvf and as a memory buffer (format forced,
// since sniffing rightly refuses a file that cannot be RVF); both results.
struct Both {
    volio::Result<volio::OpenedVolume> file = volio::Error{};
    volio::Result<volio::OpenedVolume> memory = volio::Error{};
    double seconds = 0;  // both opens together (not the writing of the file)
};

Both open_both(const std::vector<std::byte>& bytes, const volio::Limits& lim, TempDir& tmp,
               std::vector<std::byte>& keep) {
    write_file_bytes(tmp / "x.rvf", bytes);
    volio::ReadOptions o;
    o.limits = lim;
    Both r;
    keep = bytes;
    const auto t0 = std::chrono::steady_clock::now();
    r.file = volio::open((tmp / "x.rvf").string(), o);
    o.format = "rvf";
    r.memory = volio::open(volio::memory_source(keep), o);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

long max_rss_kib() {
    struct rusage ru {};
    ::getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss;
}

volio::Limits unlimited_memory() {
    volio::Limits l;
    l.max_total_bytes = ~std::uint64_t{0};
    return l;
}

// A 6-byte file claiming 65535^3 voxels (256 TiB): rejected at once as
// truncated (the file cannot hold it), in well under a second, without
// allocating. With the default memory limit the file is still truncated:
// that is what the user must be told, not to raise --max-memory.
TEST(RvfHostile, HugeDimsInSixBytes) {
    TempDir tmp;
    const auto bytes = rvf_header(65535, 65535, 65535);
    const long rss0 = max_rss_kib();
    for (const volio::Limits& lim : {unlimited_memory(), volio::Limits{}}) {
        std::vector<std::byte> keep;
        Both r = open_both(bytes, lim, tmp, keep);
        EXPECT_LT(r.seconds, 0.5);
        for (auto* res : {&r.file, &r.memory}) {
            ASSERT_FALSE(res->ok());
            EXPECT_EQ(res->error().code, Errc::corrupt) << res->error().to_string();
            EXPECT_EQ(res->error().offset, std::optional<std::uint64_t>(6)) << res->error().to_string();
            EXPECT_NE(res->error().message.find("281462092005375 bytes"), std::string::npos)
                << res->error().message;
        }
    }
    EXPECT_LT(max_rss_kib() - rss0, 64 * 1024) << "peak RSS grew by " << (max_rss_kib() - rss0) << " KiB";
}

// The same in a child whose address space is capped: any allocation sized by
// the header would fail (and abort). Not under ASan, whose shadow memory needs
// a huge address space.
TEST(RvfHostile, HugeDimsAllocateNothingUnderAddressSpaceLimit) {
#ifdef VOLIO_TEST_ASAN
    GTEST_SKIP() << "RLIMIT_AS cannot be used under AddressSanitizer";
#else
    TempDir tmp;
    const fs::path p = tmp / "huge.rvf";
    write_file_bytes(p, rvf_header(65535, 65535, 65535));
    std::vector<std::byte> mem46341 = rvf_header(46341, 46341, 1);
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        // What is mapped now + 64 MiB.
        if (!volio::test::cap_address_space(std::size_t{64} << 20)) ::_exit(91);
        volio::ReadOptions o;
        o.limits = unlimited_memory();
        auto a = volio::open(p.string(), o);
        if (a.ok() || a.error().code != Errc::corrupt) ::_exit(1);
        o.format = "rvf";
        auto b = volio::open(volio::memory_source(mem46341), o);
        if (b.ok() || b.error().code != Errc::corrupt) ::_exit(2);
        auto c = volio::open(p.string());  // default limits
        if (c.ok()) ::_exit(3);
        ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "child killed by signal " << WTERMSIG(status)
                                   << " (an allocation sized by the header?)";
    EXPECT_EQ(WEXITSTATUS(status), 0);
#endif
}

TEST(RvfHostile, IntMaxEdgeAndOtherForgedSizes) {
    TempDir tmp;
    struct Case { unsigned w, h, s; std::size_t voxels; };
    for (Case c : {Case{46341, 46341, 1, 0}, Case{46341, 46341, 1, 1000}, Case{65535, 65535, 1, 16},
                   Case{1, 1, 65535, 65534}, Case{256, 256, 256, 256 * 256 * 256 - 1}}) {
        std::vector<std::byte> keep;
        Both r = open_both(rvf_file(c.w, c.h, c.s, c.voxels), unlimited_memory(), tmp, keep);
        EXPECT_LT(r.seconds, 0.5);
        for (auto* res : {&r.file, &r.memory}) {
            ASSERT_FALSE(res->ok()) << c.w << "x" << c.h << "x" << c.s;
            EXPECT_EQ(res->error().code, Errc::corrupt);
            EXPECT_EQ(res->error().offset, std::optional<std::uint64_t>(6));
            EXPECT_NE(res->error().message.find("only " + std::to_string(c.voxels) + " bytes follow"),
                      std::string::npos)
                << res->error().message;
        }
    }
}

TEST(RvfHostile, FilesShorterThanTheHeader) {
    TempDir tmp;
    for (std::size_t n = 0; n < 6; ++n) {
        std::vector<std::byte> b(n, std::byte{0x01});
        std::vector<std::byte> keep;
        Both r = open_both(b, volio::Limits{}, tmp, keep);
        for (auto* res : {&r.file, &r.memory}) {
            ASSERT_FALSE(res->ok()) << n << " bytes";
            EXPECT_EQ(res->error().code, Errc::corrupt) << n;
            EXPECT_EQ(res->error().offset, std::optional<std::uint64_t>(0));
            EXPECT_NE(res->error().message.find("file has " + std::to_string(n) + " bytes"),
                      std::string::npos)
                << res->error().message;
            EXPECT_NE(res->error().message.find("needs 6"), std::string::npos) << res->error().message;
        }
        EXPECT_EQ(r.file.error().file, (tmp / "x.rvf").string());
        EXPECT_EQ(r.memory.error().file, "<memory>");
    }
}

TEST(RvfHostile, ZeroDimensions) {
    TempDir tmp;
    struct Case { unsigned w, h, s; const char* axis; };
    for (Case c : {Case{0, 4, 4, "width"}, Case{4, 0, 4, "height"}, Case{4, 4, 0, "depth"},
                   Case{0, 0, 0, "width"}}) {
        std::vector<std::byte> keep;
        Both r = open_both(rvf_file(c.w, c.h, c.s, 16), volio::Limits{}, tmp, keep);
        for (auto* res : {&r.file, &r.memory}) {
            ASSERT_FALSE(res->ok()) << c.axis;
            EXPECT_EQ(res->error().code, Errc::corrupt);
            EXPECT_NE(res->error().message.find(std::string(c.axis) + " of 0"), std::string::npos)
                << res->error().message;
        }
    }
}

TEST(RvfHostile, AxisLimit) {
    TempDir tmp;
    volio::Limits lim;
    lim.max_axis = 100;
    std::vector<std::byte> keep;
    Both r = open_both(rvf_file(200, 1, 1, 200), lim, tmp, keep);
    for (auto* res : {&r.file, &r.memory}) {
        ASSERT_FALSE(res->ok());
        EXPECT_EQ(res->error().code, Errc::limit_exceeded);
        EXPECT_NE(res->error().message.find("width of 200"), std::string::npos) << res->error().message;
        EXPECT_NE(res->error().message.find("limit of 100"), std::string::npos) << res->error().message;
    }
    // At the limit it opens.
    Both ok = open_both(rvf_file(100, 1, 1, 100), lim, tmp, keep);
    EXPECT_TRUE(ok.file.ok());
    EXPECT_TRUE(ok.memory.ok());
}

TEST(RvfHostile, MemoryLimitNamesMaxMemory) {
    TempDir tmp;
    volio::Limits lim;
    lim.max_total_bytes = 1000;
    std::vector<std::byte> keep;
    Both r = open_both(rvf_file(20, 10, 10, 2000), lim, tmp, keep);  // complete file, 2000 bytes
    for (auto* res : {&r.file, &r.memory}) {
        ASSERT_FALSE(res->ok());
        EXPECT_EQ(res->error().code, Errc::limit_exceeded);
        EXPECT_NE(res->error().message.find("--max-memory"), std::string::npos) << res->error().message;
    }
    Both ok = open_both(rvf_file(10, 10, 10, 1000), lim, tmp, keep);
    EXPECT_TRUE(ok.file.ok());
    EXPECT_TRUE(ok.memory.ok());
}

// A file that shrinks after open(): reading the voxels is a clean corrupt error.
TEST(RvfHostile, FileTruncatedAfterOpen) {
    TempDir tmp;
    const fs::path p = tmp / "shrink.rvf";
    write_file_bytes(p, rvf_file(10, 10, 10, 1000));
    auto ov = volio::open(p.string());
    ASSERT_TRUE(ov.ok());
    fs::resize_file(p, 500);
    auto v = ov->read_all();
    ASSERT_FALSE(v.ok());
    EXPECT_EQ(v.error().code, Errc::corrupt);
    EXPECT_EQ(v.error().offset, std::optional<std::uint64_t>(500));
}

// Every header of a 1x1x1 .. 4x4x4 grid against files of every length up to
// the exact one: each is either accepted (exact or longer) or corrupt.
TEST(RvfHostile, AllSmallHeadersAgainstAllShortLengths) {
    for (unsigned w = 1; w <= 4; ++w)
        for (unsigned h = 1; h <= 4; ++h)
            for (unsigned s = 1; s <= 4; ++s) {
                const std::size_t n = std::size_t{w} * h * s;
                for (std::size_t have = 0; have <= n + 1; ++have) {
                    auto b = rvf_file(w, h, s, have);
                    volio::ReadOptions o;
                    o.format = "rvf";
                    auto r = volio::open(volio::memory_source(b), o);
                    if (have >= n) {
                        ASSERT_TRUE(r.ok()) << w << "x" << h << "x" << s << " with " << have;
                        EXPECT_EQ(r->reader->notes().size(), have > n ? 1u : 0u);
                        auto v = r->read_all();
                        ASSERT_TRUE(v.ok());
                    } else {
                        ASSERT_FALSE(r.ok());
                        EXPECT_EQ(r.error().code, Errc::corrupt);
                    }
                }
            }
}

}  // namespace
