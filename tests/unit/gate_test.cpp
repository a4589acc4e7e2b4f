// The safety gate (libvolio/src/gate/gate.cpp): every limit, the overflow
// guard, the "can the file back this up" evidence and the compression-ratio rule.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

#include "volio/limits.h"

namespace {

using volio::check_spec;
using volio::Errc;
using volio::Evidence;
using volio::Limits;
using volio::SampleType;
using volio::Status;
using volio::Spec;

constexpr std::uint64_t kMax64 = std::numeric_limits<std::uint64_t>::max();
constexpr std::uint64_t kGiB = std::uint64_t{1} << 30;

Spec make_spec(std::uint64_t x, std::uint64_t y, std::uint64_t z, std::uint64_t frames = 1,
               std::uint32_t channels = 1, SampleType type = SampleType::u8) {
    Spec s;
    s.dims = {x, y, z};
    s.frames = frames;
    s.type = type;
    s.set_channels(channels);
    s.reset_ranges();
    return s;
}

// Evidence that can back up any size (so only the limit under test can reject).
Evidence plenty() { return Evidence{kMax64, false, 0}; }

bool contains(const std::string& hay, const std::string& needle) {
    return hay.find(needle) != std::string::npos;
}

TEST(Gate, AcceptsAnOrdinaryVolume) {
    Spec s = make_spec(32, 32, 32);
    EXPECT_TRUE(check_spec(s, Limits{}, Evidence{32768, false, 6}, "f.rvf").ok());
}

TEST(Gate, ZeroAxisIsCorrupt) {
    const char* names[] = {"width", "height", "depth"};
    for (int a = 0; a < 3; ++a) {
        Spec s = make_spec(4, 4, 4);
        s.dims[a] = 0;
        Status st = check_spec(s, Limits{}, plenty(), "in.vol", 17);
        ASSERT_FALSE(st.ok()) << "axis " << a;
        EXPECT_EQ(st.error().code, Errc::corrupt);
        EXPECT_EQ(st.error().file, "in.vol");
        EXPECT_EQ(st.error().offset, std::optional<std::uint64_t>(17));
        EXPECT_TRUE(contains(st.error().message, std::string(names[a]) + " of 0"))
            << st.error().message;
    }
}

TEST(Gate, AxisOverMaxAxis) {
    Limits lim;
    lim.max_axis = 100;
    for (int a = 0; a < 3; ++a) {
        Spec s = make_spec(1, 1, 1);
        s.dims[a] = 100;
        EXPECT_TRUE(check_spec(s, lim, plenty(), "f").ok()) << "axis " << a << " at the limit";
        s.dims[a] = 101;
        Status st = check_spec(s, lim, plenty(), "f");
        ASSERT_FALSE(st.ok());
        EXPECT_EQ(st.error().code, Errc::limit_exceeded);
        EXPECT_TRUE(contains(st.error().message, "101")) << st.error().message;
        EXPECT_TRUE(contains(st.error().message, "limit of 100")) << st.error().message;
    }
}

TEST(Gate, DefaultAxisLimitIs2To20) {
    Limits lim;
    EXPECT_EQ(lim.max_axis, std::uint64_t{1} << 20);
    Spec s = make_spec(std::uint64_t{1} << 20, 1, 1);
    EXPECT_TRUE(check_spec(s, lim, plenty(), "f").ok());
    s.dims[0] = (std::uint64_t{1} << 20) + 1;
    Status st = check_spec(s, lim, plenty(), "f");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::limit_exceeded);
}

TEST(Gate, ChannelsOverMax) {
    Limits lim;
    EXPECT_EQ(lim.max_channels, 256u);
    Spec s = make_spec(2, 2, 2, 1, 256);
    EXPECT_TRUE(check_spec(s, lim, plenty(), "f").ok());
    s = make_spec(2, 2, 2, 1, 257);
    Status st = check_spec(s, lim, plenty(), "f");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::limit_exceeded);
    EXPECT_TRUE(contains(st.error().message, "257 channels")) << st.error().message;

    lim.max_channels = 3;
    EXPECT_TRUE(check_spec(make_spec(2, 2, 2, 1, 3), lim, plenty(), "f").ok());
    st = check_spec(make_spec(2, 2, 2, 1, 4), lim, plenty(), "f");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::limit_exceeded);
}

TEST(Gate, ZeroChannelsIsCorrupt) {
    Spec s = make_spec(2, 2, 2);
    s.channels.clear();
    Status st = check_spec(s, Limits{}, plenty(), "f");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::corrupt);
}

TEST(Gate, FramesOverMax) {
    Limits lim;
    EXPECT_EQ(lim.max_frames, 65536u);
    EXPECT_TRUE(check_spec(make_spec(1, 1, 1, 65536), lim, plenty(), "f").ok());
    Status st = check_spec(make_spec(1, 1, 1, 65537), lim, plenty(), "f");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::limit_exceeded);
    EXPECT_TRUE(contains(st.error().message, "65537 time steps")) << st.error().message;

    st = check_spec(make_spec(1, 1, 1, std::uint64_t{1} << 31), lim, plenty(), "f");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::limit_exceeded);
}

TEST(Gate, ZeroFramesIsCorrupt) {
    Status st = check_spec(make_spec(1, 1, 1, 0), Limits{}, plenty(), "f");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::corrupt);
}

TEST(Gate, TotalOverMaxTotalBytesNamesMaxMemory) {
    Limits lim;
    lim.max_total_bytes = 3000;
    // 5 x 10 x 5 voxels, 2 channels of uint16, 3 frames = 3000 bytes: at the limit.
    EXPECT_TRUE(check_spec(make_spec(5, 10, 5, 3, 2, SampleType::u16), lim, plenty(), "f").ok());
    Status st = check_spec(make_spec(5, 10, 5, 4, 2, SampleType::u16), lim, plenty(), "big.xvf", 3);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::limit_exceeded);
    EXPECT_EQ(st.error().file, "big.xvf");
    EXPECT_EQ(st.error().offset, std::optional<std::uint64_t>(3));
    EXPECT_TRUE(contains(st.error().message, "--max-memory")) << st.error().message;
    EXPECT_TRUE(contains(st.error().message, "3.9 KiB")) << st.error().message;  // 4000 bytes
}

TEST(Gate, HeaderOnlyLiftsTheMemoryLimitAndNothingElse) {
    Limits lim;
    lim.max_total_bytes = 1000;
    lim.header_only = true;
    const Spec big = make_spec(100, 100, 100);  // 1e6 bytes
    EXPECT_TRUE(check_spec(big, lim, plenty(), "f").ok());
    // check_memory says what a full read would meet, whatever header_only says.
    Status m = volio::check_memory(big, lim, "big.rvf", 6);
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.error().code, Errc::limit_exceeded);
    EXPECT_EQ(m.error().file, "big.rvf");
    EXPECT_EQ(m.error().offset, std::optional<std::uint64_t>(6));
    EXPECT_EQ(m.error().message, "volume needs 976.6 KiB, over the memory limit of 1000 B (raise it with --max-memory)");
    EXPECT_TRUE(volio::check_memory(make_spec(10, 10, 10), lim, "f").ok());
    // The header's sanity is still checked: what the file can hold, axes, counts, overflow.
    Status cut = check_spec(big, lim, Evidence{999, false, 6}, "f");
    ASSERT_FALSE(cut.ok());
    EXPECT_EQ(cut.error().code, Errc::corrupt);
    lim.max_axis = 64;
    Status axis = check_spec(big, lim, plenty(), "f");
    ASSERT_FALSE(axis.ok());
    EXPECT_EQ(axis.error().code, Errc::limit_exceeded);
    EXPECT_TRUE(contains(axis.error().message, "per axis")) << axis.error().message;
    lim.max_axis = kMax64;
    Status frames = check_spec(make_spec(1, 1, 1, lim.max_frames + 1), lim, plenty(), "f");
    ASSERT_FALSE(frames.ok());
    EXPECT_TRUE(contains(frames.error().message, "time steps")) << frames.error().message;
    Status wrap = check_spec(make_spec(std::uint64_t{1} << 32, std::uint64_t{1} << 32, std::uint64_t{1} << 1, 1, 1,
                                       SampleType::f64),
                             lim, plenty(), "f");
    ASSERT_FALSE(wrap.ok());
    EXPECT_EQ(wrap.error().code, Errc::limit_exceeded);
    EXPECT_EQ(wrap.error().message, "volume needs more than 16 EiB");
}

TEST(Gate, DefaultMaxTotalBytesIsCappedAt32GiB) {
    std::uint64_t d = Limits::default_max_total_bytes();
    EXPECT_GT(d, 0u);
    EXPECT_LE(d, std::uint64_t{32} << 30);
    EXPECT_EQ(Limits{}.max_total_bytes, d);
}

TEST(Gate, SixtyFourBitOverflowIsRejectedWithoutWrapping) {
    Limits lim;
    lim.max_axis = kMax64;
    lim.max_total_bytes = kMax64;
    lim.max_channels = std::numeric_limits<std::uint32_t>::max();
    lim.max_frames = kMax64;
    // Evidence that could back anything, compressed or not: only the overflow guard can reject.
    const Evidence any_raw{kMax64, false, 0}, any_packed{kMax64, true, 0};

    // Products that wrap to small numbers (2^32 * 2^32 = 2^64 -> 0 when unchecked).
    const Spec cases[] = {
        make_spec(std::uint64_t{1} << 32, std::uint64_t{1} << 32, 1),
        make_spec(kMax64, kMax64, kMax64),
        make_spec(std::uint64_t{1} << 21, std::uint64_t{1} << 21, std::uint64_t{1} << 21, 1, 256),
        make_spec(std::uint64_t{1} << 31, std::uint64_t{1} << 31, 1, 1, 1, SampleType::f64),
        make_spec(std::uint64_t{1} << 20, std::uint64_t{1} << 20, std::uint64_t{1} << 20, 1 << 16,
                  1, SampleType::f64),
        make_spec(1, 1, 1, kMax64, 2),
    };
    for (const Spec& s : cases) {
        for (const Evidence& ev : {any_raw, any_packed}) {
            Status st = check_spec(s, lim, ev, "f");
            ASSERT_FALSE(st.ok()) << s.dims[0] << "x" << s.dims[1] << "x" << s.dims[2] << " x "
                                  << s.frames << " frames";
            EXPECT_EQ(st.error().code, Errc::limit_exceeded);
            EXPECT_TRUE(contains(st.error().message, "more than 16 EiB")) << st.error().message;
        }
    }
    // The largest product that still fits is accepted.
    EXPECT_TRUE(check_spec(make_spec(std::uint64_t{1} << 31, std::uint64_t{1} << 31,
                                     std::uint64_t{1} << 1, 1, 1, SampleType::u8),
                           lim, any_raw, "f")
                    .ok());
}

TEST(Gate, DeclaredBytesBeyondAvailableIsCorruptAtDataOffset) {
    Spec s = make_spec(10, 10, 10);  // 1000 bytes
    EXPECT_TRUE(check_spec(s, Limits{}, Evidence{1000, false, 6}, "f.rvf").ok());
    EXPECT_TRUE(check_spec(s, Limits{}, Evidence{5000, false, 6}, "f.rvf").ok());
    Status st = check_spec(s, Limits{}, Evidence{999, false, 6}, "f.rvf", 0);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::corrupt);
    EXPECT_EQ(st.error().file, "f.rvf");
    EXPECT_EQ(st.error().offset, std::optional<std::uint64_t>(6));
    EXPECT_TRUE(contains(st.error().message, "1000 bytes")) << st.error().message;
    EXPECT_TRUE(contains(st.error().message, "only 999 bytes")) << st.error().message;

    // Several frames and channels all count.
    Spec m = make_spec(4, 4, 4, 3, 2, SampleType::f32);  // 64 * 2 * 4 * 3 = 1536
    EXPECT_TRUE(check_spec(m, Limits{}, Evidence{1536, false, 100}, "m").ok());
    st = check_spec(m, Limits{}, Evidence{1535, false, 100}, "m");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::corrupt);
    EXPECT_EQ(st.error().offset, std::optional<std::uint64_t>(100));
}

// A truncated file must be reported as truncated (corrupt) even when what it
// declares is also over the memory limit: the file cannot hold the voxels, so
// telling the user to raise --max-memory would send them the wrong way.
TEST(Gate, TruncationIsReportedBeforeTheMemoryLimit) {
    Limits lim;
    lim.max_total_bytes = 1000;
    Spec s = make_spec(100, 100, 100);  // 10^6 bytes, over the limit and over the evidence
    Status st = check_spec(s, lim, Evidence{0, false, 6}, "short.rvf");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::corrupt) << st.error().message;
    EXPECT_EQ(st.error().offset, std::optional<std::uint64_t>(6));
    // Still over the limit when the file does hold it.
    st = check_spec(s, lim, Evidence{1000000, false, 6}, "full.rvf");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::limit_exceeded);
}

TEST(Gate, CompressedRatioRuleAbove1GiB) {
    Limits lim;
    lim.max_axis = kMax64;
    lim.max_total_bytes = kMax64;
    // 1250 x 1000 x 1000 = 1.25e9 bytes > 1 GiB; exactly 10000:1 from 125000 bytes.
    Spec s = make_spec(1250, 1000, 1000);
    EXPECT_TRUE(check_spec(s, lim, Evidence{125000, true, 40}, "c").ok());
    Status st = check_spec(s, lim, Evidence{124999, true, 40}, "c");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::corrupt);
    EXPECT_EQ(st.error().offset, std::optional<std::uint64_t>(40));
    EXPECT_TRUE(contains(st.error().message, "10000:1")) << st.error().message;
    EXPECT_FALSE(check_spec(s, lim, Evidence{0, true, 40}, "c").ok());

    // One byte over 1 GiB from one compressed byte: rejected.
    Spec just_over = make_spec(kGiB + 1, 1, 1);
    st = check_spec(just_over, lim, Evidence{1, true, 0}, "c");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::corrupt);
}

TEST(Gate, CompressedAtOrUnder1GiBIsNeverRejectedForRatio) {
    Limits lim;
    lim.max_axis = kMax64;
    lim.max_total_bytes = kMax64;
    for (const Spec& s : {make_spec(kGiB, 1, 1), make_spec(1024, 1024, 1024),
                          make_spec(1024, 1024, 1023), make_spec(1, 1, 1)}) {
        Status st = check_spec(s, lim, Evidence{0, true, 0}, "c");
        EXPECT_TRUE(st.ok()) << s.dims[0] << "x" << s.dims[1] << "x" << s.dims[2] << ": "
                             << st.error().message;
    }
    // Uncompressed, the same 1 GiB from nothing is of course rejected.
    Status st = check_spec(make_spec(kGiB, 1, 1), lim, Evidence{0, false, 0}, "c");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::corrupt);
}

TEST(Gate, CheckedMul) {
    std::uint64_t out = 123;
    EXPECT_TRUE(volio::checked_mul(0, kMax64, out));
    EXPECT_EQ(out, 0u);
    EXPECT_TRUE(volio::checked_mul(1, kMax64, out));
    EXPECT_EQ(out, kMax64);
    EXPECT_TRUE(volio::checked_mul(std::uint64_t{1} << 32, (std::uint64_t{1} << 32) - 1, out));
    EXPECT_EQ(out, (std::uint64_t{1} << 32) * ((std::uint64_t{1} << 32) - 1));
    EXPECT_FALSE(volio::checked_mul(std::uint64_t{1} << 32, std::uint64_t{1} << 32, out));
    EXPECT_FALSE(volio::checked_mul(kMax64, 2, out));
    EXPECT_TRUE(volio::checked_mul(65535, 65535, out));
    EXPECT_EQ(out, 4294836225u);
    // 46341^2 overflows a signed 32-bit int, not 64 bits.
    EXPECT_TRUE(volio::checked_mul(46341, 46341, out));
    EXPECT_EQ(out, 2147488281u);
}

TEST(Gate, CheckedAdd) {
    std::uint64_t out = 123;
    EXPECT_TRUE(volio::checked_add(kMax64 - 1, 1, out));
    EXPECT_EQ(out, kMax64);
    EXPECT_FALSE(volio::checked_add(kMax64, 1, out));
    EXPECT_FALSE(volio::checked_add(kMax64, kMax64, out));
    EXPECT_TRUE(volio::checked_add(0, 0, out));
    EXPECT_EQ(out, 0u);
    EXPECT_TRUE(volio::checked_add(6, 32768, out));
    EXPECT_EQ(out, 32774u);
}

}  // namespace
