// Hostile binary XVF input: forged lengths, runs, counts and sizes are
// rejected with the right code and offset, without overflow, quickly, and
// without allocating what they declare.
#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "formats/xvf/xvf.h"
#include "formats/xvf/xvf_trailer.h"
#include "test_support.h"
#include "volio/format.h"
#include "volio/source.h"

namespace {

using namespace volio;
using Bytes = std::vector<std::byte>;

struct Builder {
    Bytes b;
    Builder& u8(unsigned v) {
        b.push_back(std::byte(v));
        return *this;
    }
    Builder& u16(unsigned v) { return u8((v >> 8) & 0xff).u8(v & 0xff); }
    Builder& u32(std::uint32_t v) { return u16(v >> 16).u16(v & 0xffff); }
    Builder& f32(float v) { return u32(std::bit_cast<std::uint32_t>(v)); }
    Builder& str(const std::string& s) {
        for (char c : s) b.push_back(std::byte(c));
        return *this;
    }
    Builder& raw(std::initializer_list<int> v) {
        for (int x : v) u8(static_cast<unsigned>(x));
        return *this;
    }
    Builder& pin(std::initializer_list<float> v) {
        for (float x : v) f32(x);
        return *this;
    }
};

struct H {
    std::uint32_t w = 2, h = 2, s = 1, frames = 1;
    unsigned bpc = 1, chan = 1, comp = 0, ntf = 0, ttype = 1, icon = 0;
    unsigned header_size = 72;
};

Builder header(const H& x) {
    Builder b;
    b.str("VIRVO-XVF").u16(x.header_size).u32(x.w).u32(x.h).u32(x.s).u32(x.frames).u8(x.bpc);
    b.f32(1).f32(1).f32(1).f32(1).f32(0).f32(1).f32(0).f32(0).f32(0);
    b.u8(x.chan).u8(x.comp).u16(x.ntf).u16(x.ttype).u16(x.icon);
    return b;
}

// The same bytes with no memory view: the reader must use read_exact (the file path).
class NoMemorySource final : public Source {
public:
    explicit NoMemorySource(const Bytes& b) : inner_(memory_source(b)) {}
    const std::string& name() const override { return inner_->name(); }
    std::uint64_t size() const override { return inner_->size(); }
    Result<std::size_t> read_some(std::uint64_t o, std::span<std::byte> out) const override {
        return inner_->read_some(o, out);
    }
    Status read_exact(std::uint64_t o, std::span<std::byte> out, const char* what) const override {
        return inner_->read_exact(o, out, what);
    }

private:
    std::unique_ptr<Source> inner_;
};

struct Outcome {
    bool opened = false;
    Error error;                 // when not opened, or when a frame failed
    bool frame_failed = false;
    double seconds = 0;
};

// Opens `bytes` (memory and read_exact paths) and reads every frame; the
// memory path's outcome is returned, both must agree.
Outcome run(const Bytes& bytes, const Limits& lim = {}) {
    Outcome res[2];
    for (int path = 0; path < 2; ++path) {
        const auto t0 = std::chrono::steady_clock::now();
        std::unique_ptr<Source> src = path == 0 ? memory_source(bytes) : std::make_unique<NoMemorySource>(bytes);
        auto reader = xvf::make_binary_reader();
        auto spec = reader->open(*src, lim);
        Outcome& o = res[path];
        if (!spec.ok()) {
            o.error = spec.error();
        } else {
            o.opened = true;
            std::vector<std::byte> frame(spec->bytes_per_frame());
            for (std::uint64_t f = 0; f < spec->frames; ++f) {
                Status st = reader->read_frame(f, frame);
                if (!st.ok()) {
                    o.frame_failed = true;
                    o.error = st.error();
                    break;
                }
            }
        }
        o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    EXPECT_EQ(res[0].opened, res[1].opened);
    EXPECT_EQ(res[0].frame_failed, res[1].frame_failed);
    EXPECT_EQ(res[0].error.code, res[1].error.code);
    EXPECT_EQ(res[0].error.offset, res[1].error.offset);
    EXPECT_LT(res[0].seconds, 0.5);
    EXPECT_LT(res[1].seconds, 0.5);
    return res[0];
}

constexpr std::uint64_t kAny = ~std::uint64_t{0};

void expect_rejected(const Outcome& o, Errc code, std::uint64_t offset, const std::string& text) {
    EXPECT_TRUE(!o.opened || o.frame_failed) << "accepted";
    EXPECT_EQ(o.error.code, code) << o.error.to_string();
    if (offset != kAny) {
        EXPECT_EQ(o.error.offset, offset) << o.error.to_string();
    }
    EXPECT_NE(o.error.message.find(text), std::string::npos) << o.error.to_string();
}

#define EXPECT_REJECTED(outcome, errc, off, text)     \
    do {                                              \
        SCOPED_TRACE(text);                           \
        expect_rejected((outcome), (errc), (off), (text)); \
    } while (0)


Limits unlimited_memory() {
    Limits l;
    l.max_total_bytes = ~std::uint64_t{0};
    return l;
}

TEST(XvfBinaryHostile, RleLengthLargerThanTheFrame) {
    H x;
    x.comp = 1;  // frame of 4 bytes
    Builder b = header(x);
    b.u32(5).raw({0x84, 1, 2, 3, 4});
    EXPECT_REJECTED(run(b.b), Errc::corrupt, 72, "larger than the frame");
    // 4 GiB - 1 in a small file: the same, no allocation.
    Builder big = header(x);
    big.u32(0xffffffffu).raw({0, 1});
    EXPECT_REJECTED(run(big.b), Errc::corrupt, 72, "larger than the frame");
}

TEST(XvfBinaryHostile, RleTooShortToFillTheFrame) {
    H x;
    x.w = 64, x.h = 64, x.s = 64, x.comp = 1;  // 262144 bytes need >= 2 * 2033 RLE bytes
    Builder b = header(x);
    b.u32(2).raw({0xff, 0});
    EXPECT_REJECTED(run(b.b), Errc::corrupt, 72, "cannot decode");
}

TEST(XvfBinaryHostile, RunsOverflowingTheFrame) {
    H x;
    x.comp = 1;
    Builder repeat = header(x);
    repeat.u32(2).raw({0x83, 7});  // 5 repeats into 4 bytes
    EXPECT_REJECTED(run(repeat.b), Errc::corrupt, 76, "overflows");
    Builder literal = header(x);
    literal.u32(4).raw({0x00, 1, 0x01, 2});  // 1 + 2 literals, the second reads past L
    Outcome o = run(literal.b);
    EXPECT_REJECTED(o, Errc::corrupt, 78, "past the end");
    Builder short_ = header(x);
    short_.u32(2).raw({0x80, 7});  // 2 of 4 bytes
    EXPECT_REJECTED(run(short_.b), Errc::corrupt, kAny, "decodes to 2 bytes");
    Builder past = header(x);
    past.u32(3).raw({0x05, 1, 2});  // 6 literals from 2 bytes (L is honest, the run is not)
    EXPECT_REJECTED(run(past.b), Errc::corrupt, 76, "past the end");
}

TEST(XvfBinaryHostile, FrameLengthPastTheEnd) {
    H x;
    x.w = 16, x.comp = 1, x.frames = 3;  // frames of 32 bytes
    Builder b = header(x);
    b.u32(20);  // 20 bytes declared, 3 there
    b.raw({0x80, 1, 2});
    EXPECT_REJECTED(run(b.b), Errc::corrupt, 76, "file ends inside frame 0");
    // Many frames, each prefix fine, the file ends: found while opening.
    H y;
    y.w = 16, y.comp = 1, y.frames = 65536;
    Builder many = header(y);
    for (int i = 0; i < 1000; ++i) many.u32(2).raw({0xff, 0});
    EXPECT_REJECTED(run(many.b), Errc::corrupt, 72 + 1000 * 6, "frame 1000");
}

TEST(XvfBinaryHostile, IconOf65535Squared) {
    H x;
    x.icon = 65535;
    Builder b = header(x);
    b.raw({1, 2, 3, 4}).u8(0);  // frame, name
    EXPECT_REJECTED(run(b.b), Errc::corrupt, 70, "icon size 65535");
    H y;
    y.icon = 4096;  // allowed size, 64 MiB: RLE too short / raw truncated, before allocating
    Builder rle = header(y);
    rle.raw({1, 2, 3, 4}).u32(5).raw({0xff, 0, 0, 0, 0});
    EXPECT_REJECTED(run(rle.b), Errc::corrupt, 76, "cannot decode");
    Builder raw = header(y);
    raw.raw({1, 2, 3, 4}).u32(0).raw({1, 2, 3});
    EXPECT_REJECTED(run(raw.b), Errc::corrupt, 80, "icon");
    Builder over = header(y);
    over.raw({1, 2, 3, 4}).u32(0xfffffff0u);
    EXPECT_REJECTED(run(over.b), Errc::corrupt, 76, "larger than");
}

TEST(XvfBinaryHostile, ManyTransferFunctionsInATruncatedFile) {
    H x;
    x.ntf = 65535;
    Builder b = header(x);
    b.raw({1, 2, 3, 4}).str("tf");
    EXPECT_REJECTED(run(b.b), Errc::corrupt, 66, "65535 transfer functions");
    x.ntf = 1024;  // allowed count; the file ends inside the first one
    Builder c = header(x);
    c.raw({1, 2, 3, 4}).str("tf");
    EXPECT_REJECTED(run(c.b), Errc::corrupt, 76, "name of transfer function 0");
    // 1024 type-0 tables declared, one there.
    x.ttype = 0;
    Builder d = header(x);
    d.raw({1, 2, 3, 4}).u8(0);
    for (int i = 0; i < 1024; ++i) d.u8(i & 0xff);
    EXPECT_REJECTED(run(d.b), Errc::corrupt, kAny, "transfer function 1");
    // A pin list without its terminator.
    x.ttype = 1;
    x.ntf = 1;
    Builder e = header(x);
    e.raw({1, 2, 3, 4}).u8(0);
    for (int i = 0; i < 100; ++i) e.pin({0, 0.5f, 1, 1, 1, 0, 0, 0, 0});
    EXPECT_REJECTED(run(e.b), Errc::corrupt, kAny, "pin list of transfer function 0");
}

TEST(XvfBinaryHostile, BadPins) {
    struct Bad {
        std::vector<std::vector<float>> pins;
        std::size_t bad_pin;
        const char* text;
    };
    const std::vector<Bad> cases = {
        {{{2.5f, 0, 0, 0, 0, 0, 0, 0, 0}}, 0, "not a whole number"},
        {{{std::bit_cast<float>(0x7fc00000u), 0, 0, 0, 0, 0, 0, 0, 0}}, 0, "not a whole number"},
        {{{6, 0.1f, 1, 0, 0, 0, 0, 0, 0}}, 0, "outside a custom widget"},
        {{{5, 0.5f, 0.5f, 3, 0, 0, 0, 0, 0}, {6, 0, 1, 0, 0, 0, 0, 0, 0}}, 2, "still expects 2"},
        {{{5, 0.5f, 0.5f, 2, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0, 0, 0, 0}}, 1, "more point pins"},
        {{{5, 0.5f, 0.5f, 1e9f, 0, 0, 0, 0, 0}}, 0, "point count"},
        {{{5, 0.5f, 0.5f, -1, 0, 0, 0, 0, 0}}, 0, "point count"},
        {{{7, 0, 2, 0, 0, 0, 0, 0, 0}, {7, 1, 0, 0, 0, 0, 0, 0, 0}}, 1, "second settings"},
        {{{7, 2, 0, 0, 0, 0, 0, 0, 0}}, 0, "interpolation"},
        {{{7, 0, 2.5f, 0, 0, 0, 0, 0, 0}}, 0, "discrete"},
        {{{2, 0.5f, 1, 0.5f, 1, 0, 0, 0, 0}}, 0, "ascending flag"},
        {{{1, 0.5f, 0, 1, 1, 2, 0, 0, 0}}, 0, "has-colour flag"},
        {{{0, 0.5f, 1.5f, 0, 0, 0, 0, 0, 0}}, 0, "outside [0, 1]"},
        {{{3, 0.5f, 0.2f, 1, 1, 0, -0.5f, 0, 0}}, 0, "outside [0, 1]"},
    };
    for (const auto& c : cases) {
        H x;
        x.ntf = 1;
        Builder b = header(x);
        b.raw({1, 2, 3, 4}).str("t").u8(0);
        for (const auto& p : c.pins)
            for (float f : p) b.f32(f);
        for (int i = 0; i < 9; ++i) b.f32(-1);
        b.u8(0);
        EXPECT_REJECTED(run(b.b), Errc::corrupt, 78 + 36 * c.bad_pin, c.text);
    }
    // Unknown whole kinds are skipped (a later version's pins).
    H x;
    x.ntf = 1;
    Builder ok = header(x);
    ok.raw({1, 2, 3, 4}).str("t").u8(0).pin({42, 1, 2, 3, 4, 5, 6, 7, 8}).pin({-7, 0, 0, 0, 0, 0, 0, 0, 0});
    for (int i = 0; i < 9; ++i) ok.f32(-1);
    ok.u8(0);
    Outcome o = run(ok.b);
    EXPECT_TRUE(o.opened && !o.frame_failed) << o.error.to_string();
}

TEST(XvfBinaryHostile, HeaderSizes) {
    for (unsigned hs : {0u, 11u, 27u}) {
        Builder b;
        b.str("VIRVO-XVF").u16(hs);
        for (int i = 0; i < 100; ++i) b.u8(1);
        EXPECT_REJECTED(run(b.b), Errc::corrupt, 9, "header size " + std::to_string(hs) + " is under");
    }
    for (unsigned hs : {29u, 47u, 49u, 50u, 68u, 71u}) {
        Builder b;
        b.str("VIRVO-XVF").u16(hs);
        for (int i = 0; i < 100; ++i) b.u8(1);
        EXPECT_REJECTED(run(b.b), Errc::corrupt, 9, "header size " + std::to_string(hs));
    }
    Builder shorter = header(H{});
    shorter.b.resize(40);
    EXPECT_REJECTED(run(shorter.b), Errc::corrupt, 40, "72-byte header");
    Builder tiny;
    tiny.str("VIRVO-XV");
    EXPECT_REJECTED(run(tiny.b), Errc::corrupt, 0, "not a binary XVF");
    Builder magic_only;
    magic_only.str("VIRVO-XVF").u8(0);
    EXPECT_REJECTED(run(magic_only.b), Errc::corrupt, kAny, "header size");
    EXPECT_REJECTED(run(Bytes{}), Errc::corrupt, 0, "not a binary XVF");
}

TEST(XvfBinaryHostile, TwoToTheFortyVoxels) {
    H x;
    x.w = 16384, x.h = 8192, x.s = 8192;  // 2^40 voxels, every axis within the limit
    for (unsigned comp : {0u, 1u}) {
        x.comp = comp;
        Builder b = header(x);
        b.u32(0).raw({1, 2, 3});
        // Raw: the file cannot hold it, whatever the limits; RLE: over the memory limit, or a bomb.
        if (comp == 0) EXPECT_REJECTED(run(b.b), Errc::corrupt, 72, "truncated");
        else EXPECT_REJECTED(run(b.b), Errc::limit_exceeded, kAny, "--max-memory");
        EXPECT_REJECTED(run(b.b, unlimited_memory()), Errc::corrupt, 72,
                        comp ? "10000:1" : "truncated");
    }
    H y;
    y.w = y.h = y.s = 0xffffffffu;  // overflows 64 bits
    EXPECT_REJECTED(run(header(y).b), Errc::limit_exceeded, kAny, "limit");
    H z;
    z.frames = 0xffffffffu;
    EXPECT_REJECTED(run(header(z).b), Errc::limit_exceeded, kAny, "time steps");
    H zero;
    zero.h = 0;
    EXPECT_REJECTED(run(header(zero).b), Errc::corrupt, kAny, "height of 0");
}

TEST(XvfBinaryHostile, InvalidFields) {
    H bpc3;
    bpc3.bpc = 3;  // 3 bytes with a channel count
    EXPECT_REJECTED(run(header(bpc3).b), Errc::corrupt, 27, "bytes per channel 3");
    H bpc0;
    bpc0.bpc = 0;
    EXPECT_REJECTED(run(header(bpc0).b), Errc::corrupt, 27, "bytes per channel 0");
    H comp;
    comp.comp = 7;
    EXPECT_REJECTED(run(header(comp).b), Errc::corrupt, 65, "compression 7");
    H tt;
    tt.ntf = 1, tt.ttype = 5;
    EXPECT_REJECTED(run(header(tt).b), Errc::corrupt, 68, "type 5");
    H chan0;  // channel byte 0 in a 72-byte header: Virvo's rule, 1 byte -> 1 channel
    chan0.chan = 0;
    Builder c0 = header(chan0);
    c0.raw({1, 2, 3, 4}).u8(0);
    Outcome o = run(c0.b);
    EXPECT_TRUE(o.opened && !o.frame_failed) << o.error.to_string();
}

TEST(XvfBinaryHostile, TruncatedNamesAndTrailer) {
    H x;
    x.chan = 3;  // 2x2x1x3 = 12 bytes
    Builder b = header(x);
    for (int i = 0; i < 12; ++i) b.u8(i);
    b.str("red").u8(0).str("gre");
    EXPECT_REJECTED(run(b.b), Errc::corrupt, 88, "name of channel 1");

    H y;
    Builder base = header(y);
    base.raw({1, 2, 3, 4}).u8(0);
    const Bytes good = xvf::encode_trailer({{"physical-range", "mapping"}, {"meta.a", "b"}});
    auto with = [&](const Bytes& section) {
        Bytes f = base.b;
        f.insert(f.end(), section.begin(), section.end());
        return f;
    };
    Outcome ok = run(with(good));
    EXPECT_TRUE(ok.opened) << ok.error.to_string();
    // A damaged byte: the CRC tells.
    Bytes damaged = good;
    damaged[20] ^= std::byte{1};
    EXPECT_REJECTED(run(with(damaged)), Errc::corrupt, 77 + good.size() - 4, "damaged");
    // Counts and lengths past the end.
    Bytes count = good;
    count[8] = std::byte{0x7f};
    EXPECT_REJECTED(run(with(count)), Errc::corrupt, 77 + 8, "entries");
    Bytes klen = good;
    klen[12] = std::byte{0x7f};
    EXPECT_REJECTED(run(with(klen)), Errc::corrupt, 77 + 12, "key of");
    Bytes cut = good;
    cut.resize(cut.size() - 2);
    EXPECT_REJECTED(run(with(cut)), Errc::corrupt, kAny, "CRC-32");
    // Entries that do not fit the file.
    struct BadEntry {
        xvf::Entries entries;
        std::uint64_t offset;
        const char* text;
    };
    const std::uint64_t first = 77 + 12;  // the first entry
    const std::vector<BadEntry> bad = {
        {{{"tf.9.name", "x"}}, first, "transfer function 9"},
        {{{"channel.1.range", "0 1"}}, first, "channel 1"},
        {{{"channel.0.range", "0 x"}}, first, "needs 2 numbers"},
        {{{"spacing", "1 2"}}, first, "needs 3 numbers"},
        {{{"spacing", "1 2 3 4"}}, first, "needs 3 numbers"},
        {{{"type", "int16"}}, first, "does not fit"},
        {{{"type", "uint32"}}, first, "does not fit"},
        {{{"physical-range", "both"}}, first, "neither"},
        {{{"tf.0.table", "00"}}, first, "transfer function 0"},
        {{{"window", "1 2"}, {"window", "3 4"}}, first + 4 + 6 + 4 + 3, "twice"},
    };
    for (const auto& c : bad)
        EXPECT_REJECTED(run(with(xvf::encode_trailer(c.entries))), Errc::corrupt, c.offset, c.text);
}

// Every prefix and every single-bit flip of a rich file: an error or a
// success, never a crash, each quickly.
TEST(XvfBinaryHostile, TruncationAndBitFlipSweep) {
    Volume v = test::pattern_volume(6, 5, 4, 3, 2, SampleType::i16, 3);
    for (std::size_t i = 0; i < v.frames[1].size(); i += 3) v.frames[1].data()[i] = std::byte{0};
    TransferFunction tf;
    tf.name = "t";
    tf.colors = {{0.0f, {0, 0, 1}}, {1.0f, {1, 0, 0}}};
    tf.widgets.push_back({"w", Custom{0.5f, 0.5f, {{0.0f, 1.0f}}}});
    v.spec.transfer_functions = {tf};
    v.spec.icon.size = 4;
    v.spec.icon.rgba.assign(64, 255);
    v.spec.metadata = {{"k", "v"}};
    auto w = xvf::make_binary_writer();
    MemorySink sink;
    ASSERT_TRUE(w->write(v, sink).ok());
    const Bytes file = sink.data();
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t opened = 0;
    for (std::size_t n = 0; n < file.size(); ++n) {
        Bytes cut(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(n));
        Outcome o = run(cut);
        if (o.opened) ++opened;
        else EXPECT_NE(o.error.code, Errc::ok);
    }
    // Only the cut right after the icon (no names), right after the names, and
    // those inside the trailing section's magic (a note) open.
    EXPECT_LE(opened, 9u);
    for (std::size_t i = 0; i < file.size(); ++i) {
        Bytes flipped = file;
        flipped[i] ^= std::byte(1u << (i % 8));
        (void)run(flipped);
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
}

// The fuzz seeds (tests/fuzz/corpus/xvf_binary): valid-* read in full, bad-* are refused.
TEST(XvfBinaryHostile, FuzzSeedsBehave) {
    const auto dir = test::samples_dir().parent_path() / "tests" / "fuzz" / "corpus" / "xvf_binary";
    ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
    std::size_t valid = 0, bad = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        SCOPED_TRACE(name);
        Outcome o = run(test::read_file_bytes(e.path()));
        if (name.rfind("valid-", 0) == 0) {
            EXPECT_TRUE(o.opened && !o.frame_failed) << o.error.to_string();
            ++valid;
        } else if (name.rfind("bad-", 0) == 0) {
            EXPECT_TRUE(!o.opened || o.frame_failed);
            EXPECT_NE(o.error.code, Errc::ok);
            ++bad;
        }
    }
    EXPECT_GE(valid, 5u);
    EXPECT_GE(bad, 5u);
}

// Through a real file (pread path) as well.
TEST(XvfBinaryHostile, ThroughAFile) {
    H x;
    x.comp = 1;
    Builder b = header(x);
    b.u32(5).raw({0x84, 1, 2, 3, 4});
    test::TempDir tmp;
    test::write_file_bytes(tmp / "bad.xvf", b.b);
    auto src = open_file((tmp / "bad.xvf").string());
    ASSERT_TRUE(src.ok());
    auto reader = xvf::make_binary_reader();
    auto spec = reader->open(**src, Limits{});
    ASSERT_FALSE(spec.ok());
    EXPECT_EQ(spec.error().code, Errc::corrupt);
    EXPECT_EQ(spec.error().offset, 72u);
    EXPECT_NE(spec.error().file.find("bad.xvf"), std::string::npos);
}

}  // namespace
