#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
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

// Big inputs are encoded in parts on all cores; the cuts depend only on the
// sizes, and the parts' codes in order are one stream of the input.
std::vector<std::vector<std::byte>> parts_of(const std::vector<std::byte>& in, std::size_t sym, std::size_t max_out,
                                             std::optional<std::size_t>& total, std::size_t stop_after = 0) {
    std::vector<std::vector<std::byte>> pieces;
    total = volio::rle::encode_parts(in, sym, max_out, [&](std::span<const std::byte> piece) {
        pieces.emplace_back(piece.begin(), piece.end());
        return stop_after == 0 || pieces.size() < stop_after;
    });
    return pieces;
}

TEST(Rle, PartsAreOneStreamCutWhereTheSizeSays) {
    const std::size_t n = (std::size_t{13} << 20) + 2;  // a multiple of 2 and 3
    std::vector<std::byte> in(n);
    std::uint32_t state = 99;
    for (std::size_t i = 0; i < n;) {
        state = state * 1664525u + 1013904223u;
        const std::size_t len = 1 + (state >> 8) % 600;  // runs that cross the cuts too
        const auto v = std::byte(state >> 24);
        for (std::size_t k = 0; k < len && i < n; ++k, ++i) in[i] = (state & 1) ? v : std::byte(i * 7);
    }
    for (std::size_t sym : {1u, 2u, 3u}) {
        std::optional<std::size_t> total;
        auto pieces = parts_of(in, sym, n, total);
        ASSERT_TRUE(total.has_value()) << sym;
        const std::size_t part = volio::rle::kPartBytes / sym * sym;
        ASSERT_EQ(pieces.size(), (n + part - 1) / part) << sym;
        std::vector<std::byte> whole;
        for (std::size_t p = 0; p < pieces.size(); ++p) {
            // Part p is exactly the encoding of input bytes [p*part, (p+1)*part).
            const std::size_t b = p * part, e = std::min(n, b + part);
            auto alone = volio::rle::encode(std::span(in).subspan(b, e - b), sym, n);
            ASSERT_TRUE(alone.has_value());
            ASSERT_EQ(pieces[p], *alone) << sym << " part " << p;
            whole.insert(whole.end(), pieces[p].begin(), pieces[p].end());
        }
        EXPECT_EQ(whole.size(), *total);
        EXPECT_EQ(dec(whole, sym, n), in) << sym;
    }
}

// With a prepare step each part is converted on its encoding thread: the code
// equals that of the input converted whole beforehand.
TEST(Rle, PartsPreparedOnTheEncoderEqualTheConvertedInput) {
    std::vector<std::byte> in(6 * 900001);  // 5.2 MiB of 6-byte symbols: 6 parts
    std::uint32_t state = 3;
    for (std::size_t i = 0; i < in.size(); ++i)
        in[i] = (i / 999) % 9 ? std::byte(i / 5000) : std::byte((state = state * 1664525u + 1013904223u) >> 24);
    std::vector<std::byte> swapped = in;
    for (std::size_t i = 0; i + 1 < swapped.size(); i += 2) std::swap(swapped[i], swapped[i + 1]);
    std::optional<std::size_t> want_total;
    const auto want = parts_of(swapped, 6, in.size(), want_total);
    ASSERT_TRUE(want_total.has_value());
    std::vector<std::vector<std::byte>> got;
    const auto total = volio::rle::encode_parts(
        in, 6, in.size(),
        [&](std::span<const std::byte> piece) {
            got.emplace_back(piece.begin(), piece.end());
            return true;
        },
        [](std::span<const std::byte> part, std::byte* out) {
            for (std::size_t i = 0; i + 1 < part.size(); i += 2) {
                out[i] = part[i + 1];
                out[i + 1] = part[i];
            }
        });
    EXPECT_EQ(total, want_total);
    EXPECT_EQ(got, want);
}

TEST(Rle, PartsStopWhenTheCodeGrowsTooLargeOrEmitFails) {
    std::vector<std::byte> noise(std::size_t{8} << 20);
    std::uint32_t state = 7;
    for (auto& b : noise) b = std::byte((state = state * 1664525u + 1013904223u) >> 24);
    std::optional<std::size_t> total;
    auto pieces = parts_of(noise, 1, noise.size() - 1, total);
    EXPECT_FALSE(total.has_value());  // store raw
    EXPECT_LT(pieces.size(), 8u);     // stopped at the part that crossed the limit
    std::vector<std::byte> flat(std::size_t{8} << 20, std::byte{1});
    parts_of(flat, 1, flat.size(), total, 3);
    EXPECT_FALSE(total.has_value());  // emit said stop after the third part
    pieces = parts_of(flat, 1, flat.size(), total);
    ASSERT_TRUE(total.has_value());
    ASSERT_EQ(pieces.size(), 8u);
    // 1 MiB of one value per part: 8128 full packets of 129 repeats (2 bytes each), then 64 repeats.
    const std::size_t part = volio::rle::kPartBytes;
    EXPECT_EQ(part / 129, 8128u);
    EXPECT_EQ(*total, 8 * (8128 * 2 + 2));
}

// A stream fed in pieces of every size decodes as in one piece, errors at the same offsets.
TEST(Rle, DecoderTakesTheStreamInPieces) {
    std::vector<std::byte> in(5000);
    std::uint32_t state = 3;
    for (std::size_t i = 0; i < in.size(); ++i) {
        state = state * 1664525u + 1013904223u;
        in[i] = (state >> 28) < 9 ? std::byte(i / 97) : std::byte(state >> 24);
    }
    for (std::size_t sym : {1u, 2u, 4u}) {
        auto code = enc(in, sym);
        for (std::size_t piece : {1u, 2u, 7u, 130u, 600u, 100000u}) {
            std::vector<std::byte> out(in.size());
            volio::rle::Decoder d(sym, out);
            std::vector<std::byte> held;
            std::size_t pos = 0, bad = 0;
            bool ok = true;
            while (ok) {
                const std::size_t n = std::min(piece, code.size() - pos);
                held.insert(held.end(), code.begin() + pos, code.begin() + pos + n);
                pos += n;
                const bool last = pos == code.size();
                std::size_t used = 0;
                auto err = d.feed(held, last, used, bad);
                ASSERT_FALSE(err.has_value()) << *err << " sym " << sym << " piece " << piece;
                ASSERT_LE(held.size() - used, d.max_packet());
                held.erase(held.begin(), held.begin() + used);
                if (last) ok = false;
            }
            EXPECT_EQ(out, in) << sym << " " << piece;
        }
    }
    // Truncated: the error names the offset of the cut packet in the whole stream.
    auto code = enc(in, 1);
    code.resize(code.size() - 1);
    std::vector<std::byte> out(in.size());
    std::size_t whole_bad = 0;
    auto whole_err = volio::rle::decode(code, 1, out, whole_bad);
    ASSERT_TRUE(whole_err.has_value());
    volio::rle::Decoder d(1, out);
    std::size_t used = 0, bad = 0;
    ASSERT_FALSE(d.feed(std::span(code).first(1000), false, used, bad).has_value());
    auto err = d.feed(std::span(code).subspan(used), true, used, bad);
    ASSERT_TRUE(err.has_value());
    EXPECT_EQ(*err, *whole_err);
    EXPECT_EQ(bad, whole_bad);
}

}  // namespace

namespace {

// The word-at-a-time encoders (8-bit, and the 16-bit literal scan of
// encode_impl<2>) give the same bytes as this plain reference, written here
// over symbols of type T stored in host order.
template <class T>
std::vector<std::byte> reference_encode(const std::vector<T>& p) {
    std::vector<std::byte> out;
    auto put = [&](const T& v) {
        const auto* b = reinterpret_cast<const std::byte*>(&v);
        out.insert(out.end(), b, b + sizeof(T));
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
        ASSERT_EQ(*fast, reference_encode(in)) << "trial " << trial << " n " << n;
        std::vector<std::byte> back(bytes.size());
        std::size_t bad = 0;
        ASSERT_FALSE(volio::rle::decode(*fast, 2, back, bad).has_value());
        ASSERT_EQ(back, bytes);
    }
}

// Streamed in parts, the code is byte for byte the whole-input encoding: runs
// and literals that cross a cut are not split, whatever the part size.
TEST(Rle, StreamedIsTheWholeEncodingByteForByte) {
    std::vector<std::byte> in(3 * 4 * 20000);  // a multiple of 1, 2, 3 and 4
    std::uint32_t state = 7;
    for (std::size_t i = 0; i < in.size();) {
        state = state * 1664525u + 1013904223u;
        const std::size_t len = 1 + (state >> 8) % 700;  // repeats past 129, literals past 128, pairs
        const auto v = std::byte(state >> 24);
        const int kind = (state >> 4) % 3;
        for (std::size_t k = 0; k < len && i < in.size(); ++k, ++i)
            in[i] = kind == 0 ? v : kind == 1 ? std::byte((i * 131) >> 3) : std::byte(i / 2);
    }
    for (std::size_t sym : {1u, 2u, 3u, 4u})
        for (std::size_t part : {std::size_t{1}, std::size_t{777}, std::size_t{4096}, std::size_t{65536}}) {
            SCOPED_TRACE("symbol " + std::to_string(sym) + ", parts of " + std::to_string(part) + " bytes");
            auto whole = volio::rle::encode(in, sym, in.size() * 2);
            ASSERT_TRUE(whole.has_value());
            std::vector<std::byte> streamed;
            std::size_t pieces = 0;
            auto n = volio::rle::encode_streamed(
                in, sym, in.size() * 2,
                [&](std::span<const std::byte> p) {
                    streamed.insert(streamed.end(), p.begin(), p.end());
                    ++pieces;
                    return true;
                },
                part);
            ASSERT_TRUE(n.has_value());
            EXPECT_EQ(*n, whole->size());
            EXPECT_EQ(streamed, *whole);
            EXPECT_GT(pieces, part < 10000 ? 10u : 0u);
            // The size limit is the whole code's: at its size it fits, one byte less it does not.
            auto ignore = [](std::span<const std::byte>) { return true; };
            EXPECT_TRUE(volio::rle::encode_streamed(in, sym, whole->size(), ignore, part).has_value());
            EXPECT_FALSE(volio::rle::encode_streamed(in, sym, whole->size() - 1, ignore, part).has_value());
        }
    // A refusing emit stops the stream.
    std::size_t calls = 0;
    EXPECT_FALSE(volio::rle::encode_streamed(
                     in, 1, in.size() * 2, [&](std::span<const std::byte>) { return ++calls < 2; }, 1000)
                     .has_value());
    EXPECT_EQ(calls, 2u);
}

}  // namespace
