#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "codecs/rle.h"

namespace {

std::vector<std::byte> B(std::initializer_list<int> v) {
    std::vector<std::byte> out;
    for (int x : v) out.push_back(std::byte(x));
    return out;
}

std::vector<std::byte> enc(const std::vector<std::byte>& in, std::size_t sym) {
    auto e = volio::rle::encode(in, sym, in.size() * 2 + 16);
    EXPECT_TRUE(e.has_value());
    return e.value_or(std::vector<std::byte>{});
}

std::vector<std::byte> dec(const std::vector<std::byte>& in, std::size_t sym, std::size_t n) {
    std::vector<std::byte> out(n);
    std::size_t bad = 0;
    auto err = volio::rle::decode(in, sym, out, bad);
    EXPECT_FALSE(err.has_value()) << *err;
    return out;
}

// The test vectors of the Virvo RLE (reference/virvo-formats.md §2.4).
TEST(Rle, VirvoVectorSymbol1) {
    auto in = B({7, 7, 7, 1, 2, 3, 9, 9});
    EXPECT_EQ(enc(in, 1), B({0x81, 7, 2, 1, 2, 3, 0x80, 9}));
    EXPECT_EQ(dec(B({0x81, 7, 2, 1, 2, 3, 0x80, 9}), 1, 8), in);
}

TEST(Rle, VirvoVector300Zeros) {
    std::vector<std::byte> in(300, std::byte{0});
    EXPECT_EQ(enc(in, 1), B({0xFF, 0, 0xFF, 0, 0xA8, 0}));
    EXPECT_EQ(dec(B({0xFF, 0, 0xFF, 0, 0xA8, 0}), 1, 300), in);
}

TEST(Rle, VirvoVectorSymbol2) {
    auto in = B({1, 2, 1, 2, 1, 2, 3, 4});
    EXPECT_EQ(enc(in, 2), B({0x81, 1, 2, 0x00, 3, 4}));
    EXPECT_EQ(dec(B({0x81, 1, 2, 0x00, 3, 4}), 2, 8), in);
}

TEST(Rle, LongLiteralRunsSplitAt128) {
    std::vector<std::byte> in;
    for (int i = 0; i < 300; ++i) in.push_back(std::byte(i % 251));
    auto e = enc(in, 1);
    ASSERT_EQ(e.size(), 300u + 3u);  // 128 + 128 + 44 literals, 3 control bytes
    EXPECT_EQ(e[0], std::byte{127});
    EXPECT_EQ(e[129], std::byte{127});
    EXPECT_EQ(e[258], std::byte{43});
    EXPECT_EQ(dec(e, 1, 300), in);
}

TEST(Rle, EncodeRefusesWhenLargerThanLimit) {
    std::vector<std::byte> in;
    for (int i = 0; i < 100; ++i) in.push_back(std::byte(i));
    EXPECT_FALSE(volio::rle::encode(in, 1, in.size()).has_value());
}

TEST(Rle, DecodeRejectsLiteralPastInput) {
    std::vector<std::byte> out(10);
    std::size_t bad = 99;
    auto err = volio::rle::decode(B({0x05, 1, 2}), 1, out, bad);
    ASSERT_TRUE(err.has_value());
    EXPECT_EQ(bad, 0u);
    EXPECT_NE(err->find("past the end"), std::string::npos);
}

TEST(Rle, DecodeRejectsRunOverflowingFrame) {
    std::vector<std::byte> out(4);
    std::size_t bad = 99;
    auto err = volio::rle::decode(B({0x01, 1, 2, 0xFF, 3}), 1, out, bad);
    ASSERT_TRUE(err.has_value());
    EXPECT_EQ(bad, 3u);
    EXPECT_NE(err->find("overflows"), std::string::npos);
}

TEST(Rle, DecodeRejectsShortOutput) {
    std::vector<std::byte> out(10);
    std::size_t bad = 0;
    auto err = volio::rle::decode(B({0x81, 7}), 1, out, bad);
    ASSERT_TRUE(err.has_value());
    EXPECT_NE(err->find("3 bytes"), std::string::npos);
}

TEST(Rle, DecodeRejectsRepeatWithoutSymbol) {
    std::vector<std::byte> out(8);
    std::size_t bad = 0;
    EXPECT_TRUE(volio::rle::decode(B({0x81, 1}), 4, out, bad).has_value());
}

}  // namespace

namespace {

// The word-at-a-time 8-bit encoder gives the same bytes as the generic one
// (symbol size 1 through the generic path is reached with a 1-byte symbol
// disguised as no fast path: compare against a reference written here).
std::vector<std::byte> reference_encode(const std::vector<std::byte>& p) {
    std::vector<std::byte> out;
    std::size_t i = 0, n = p.size();
    while (i < n) {
        std::size_t run = 1;
        while (i + run < n && run < 129 && p[i + run] == p[i]) ++run;
        if (run >= 2) {
            out.push_back(std::byte(126 + run));
            out.push_back(p[i]);
            i += run;
            continue;
        }
        std::size_t len = 1;
        while (i + len < n && len < 128 && !(i + len + 1 < n && p[i + len] == p[i + len + 1])) ++len;
        out.push_back(std::byte(len - 1));
        out.insert(out.end(), p.begin() + static_cast<long>(i), p.begin() + static_cast<long>(i + len));
        i += len;
    }
    return out;
}

TEST(Rle, FastByteEncoderMatchesTheReference) {
    std::uint32_t state = 12345;
    auto rnd = [&] { return state = state * 1664525u + 1013904223u; };
    for (int trial = 0; trial < 400; ++trial) {
        std::size_t n = rnd() % 700;
        std::vector<std::byte> in;
        while (in.size() < n) {
            // Mix runs of every length (1..300) and literal stretches.
            std::size_t len = 1 + rnd() % (trial % 3 == 0 ? 300 : 12);
            auto v = std::byte(rnd() % (trial % 2 ? 3 : 256));
            bool literal = rnd() % 2;
            for (std::size_t k = 0; k < len && in.size() < n; ++k)
                in.push_back(literal ? std::byte(rnd() % 256) : v);
        }
        auto fast = volio::rle::encode(in, 1, in.size() * 2 + 16);
        ASSERT_TRUE(fast.has_value());
        ASSERT_EQ(*fast, reference_encode(in)) << "trial " << trial << " n " << n;
        std::vector<std::byte> back(in.size());
        std::size_t bad = 0;
        ASSERT_FALSE(volio::rle::decode(*fast, 1, back, bad).has_value());
        ASSERT_EQ(back, in);
    }
}

}  // namespace

namespace {

// The same reference for 16-bit symbols (the word-at-a-time literal scan of encode_impl<2>).
std::vector<std::byte> reference_encode16(const std::vector<std::uint16_t>& p) {
    std::vector<std::byte> out;
    auto put = [&](std::uint16_t v) {
        std::byte b[2];
        std::memcpy(b, &v, 2);
        out.push_back(b[0]);
        out.push_back(b[1]);
    };
    std::size_t i = 0, n = p.size();
    while (i < n) {
        std::size_t run = 1;
        while (i + run < n && run < 129 && p[i + run] == p[i]) ++run;
        if (run >= 2) {
            out.push_back(std::byte(126 + run));
            put(p[i]);
            i += run;
            continue;
        }
        std::size_t len = 1;
        while (i + len < n && len < 128 && !(i + len + 1 < n && p[i + len] == p[i + len + 1])) ++len;
        out.push_back(std::byte(len - 1));
        for (std::size_t k = i; k < i + len; ++k) put(p[k]);
        i += len;
    }
    return out;
}

TEST(Rle, FastWordEncoderMatchesTheReference) {
    std::uint32_t state = 999;
    auto rnd = [&] { return state = state * 1664525u + 1013904223u; };
    for (int trial = 0; trial < 400; ++trial) {
        std::size_t n = rnd() % 700;
        std::vector<std::uint16_t> in;
        while (in.size() < n) {
            // Runs of every length, literal stretches, and values equal in one byte only.
            std::size_t len = 1 + rnd() % (trial % 3 == 0 ? 300 : 12);
            auto v = static_cast<std::uint16_t>(rnd() % (trial % 2 ? 3 : 65536));
            bool literal = rnd() % 2;
            for (std::size_t k = 0; k < len && in.size() < n; ++k)
                in.push_back(literal ? static_cast<std::uint16_t>((rnd() % 4) << (trial % 4 == 1 ? 8 : 0)) : v);
        }
        std::vector<std::byte> bytes(in.size() * 2);
        if (!in.empty()) std::memcpy(bytes.data(), in.data(), bytes.size());
        auto fast = volio::rle::encode(bytes, 2, bytes.size() * 2 + 16);
        ASSERT_TRUE(fast.has_value());
        ASSERT_EQ(*fast, reference_encode16(in)) << "trial " << trial << " n " << n;
        std::vector<std::byte> back(bytes.size());
        std::size_t bad = 0;
        ASSERT_FALSE(volio::rle::decode(*fast, 2, back, bad).has_value());
        ASSERT_EQ(back, bytes);
    }
}

}  // namespace
