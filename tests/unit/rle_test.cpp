#include <gtest/gtest.h>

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

// Big inputs are encoded in parts on several cores; the cuts depend only on the
// input size, and the parts' codes in order are one stream of the input.
TEST(Rle, PartsAreOneStreamCutWhereTheSizeSays) {
    const std::size_t n = (std::size_t{13} << 20) + 2;  // 3 parts of >= 4 MiB, a multiple of 2 and 3
    std::vector<std::byte> in(n);
    std::uint32_t state = 99;
    for (std::size_t i = 0; i < n;) {
        state = state * 1664525u + 1013904223u;
        const std::size_t len = 1 + (state >> 8) % 600;  // runs that cross the cuts too
        const auto v = std::byte(state >> 24);
        for (std::size_t k = 0; k < len && i < n; ++k, ++i) in[i] = (state & 1) ? v : std::byte(i * 7);
    }
    for (std::size_t sym : {1u, 2u, 3u}) {
        auto code = volio::rle::encode_parts(in, sym, n);
        ASSERT_TRUE(code.has_value()) << sym;
        ASSERT_EQ(code->sizes.size(), 3u);
        std::vector<std::byte> whole;
        const std::size_t symbols = n / sym;
        for (std::size_t p = 0; p < 3; ++p) {
            // Part p is exactly the encoding of symbols [symbols*p/3, symbols*(p+1)/3).
            const std::size_t b = symbols * p / 3 * sym, e = symbols * (p + 1) / 3 * sym;
            auto alone = volio::rle::encode(std::span(in).subspan(b, e - b), sym, n);
            ASSERT_TRUE(alone.has_value());
            auto piece = code->piece(p);
            ASSERT_EQ(std::vector<std::byte>(piece.begin(), piece.end()), *alone) << sym << " part " << p;
            whole.insert(whole.end(), piece.begin(), piece.end());
        }
        EXPECT_EQ(whole.size(), code->total);
        EXPECT_EQ(dec(whole, sym, n), in) << sym;
    }
}

TEST(Rle, PartsRefuseSmallOrIncompressibleInput) {
    std::vector<std::byte> small((std::size_t{8} << 20) - 1, std::byte{5});
    EXPECT_FALSE(volio::rle::encode_parts(small, 1, small.size()).has_value());  // fewer than two parts
    std::vector<std::byte> noise(std::size_t{8} << 20);
    std::uint32_t state = 7;
    for (auto& b : noise) b = std::byte((state = state * 1664525u + 1013904223u) >> 24);
    EXPECT_FALSE(volio::rle::encode_parts(noise, 1, noise.size() - 1).has_value());  // store raw
    std::vector<std::byte> flat(std::size_t{8} << 20, std::byte{1});
    auto code = volio::rle::encode_parts(flat, 1, flat.size());
    ASSERT_TRUE(code.has_value());
    // 4 MiB of one value per part: 32768 full packets of 129 repeats = 2 bytes each, then the rest.
    const std::size_t part = std::size_t{4} << 20;
    const std::size_t per_part = part / 129 * 2 + (part % 129 ? 2 : 0);
    EXPECT_EQ(code->total, 2 * per_part);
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
