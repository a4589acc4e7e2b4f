// Binary XVF ("VIRVO-XVF"): round trips of every sample type, channel count,
// frame count and compression; transfer functions of every kind; icons,
// names and the trailing section; hand-built old headers; Virvo's
// softpyramid.xvf; the worked example of spec/XVF.md.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "codecs/endian.h"
#include "codecs/rle.h"
#include "formats/xvf/xvf.h"
#include "formats/xvf/xvf_pins.h"
#include "formats/xvf/xvf_trailer.h"
#include "test_support.h"
#include "volio/format.h"
#include "volio/icon.h"
#include "volio/io.h"
#include "volio/source.h"

namespace {

using namespace volio;
using Bytes = std::vector<std::byte>;

// ---- helpers ---------------------------------------------------------------

Bytes write_xvf(const Volume& v, const FormatOptions& opts = {}) {
    auto w = xvf::make_binary_writer();
    Status c = w->configure(opts);
    EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().to_string());
    Status a = w->accepts(v.spec);
    EXPECT_TRUE(a.ok()) << (a.ok() ? "" : a.error().to_string());
    MemorySink sink;
    Status st = w->write(v, sink);
    EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().to_string());
    return sink.data();
}

struct Opened {
    std::unique_ptr<Source> src;
    std::unique_ptr<Reader> reader;
    Result<Spec> spec = Error{};
};

Opened open_xvf(const Bytes& b, const Limits& lim = {}) {
    Opened o;
    o.src = memory_source(b);
    o.reader = xvf::make_binary_reader();
    o.spec = o.reader->open(*o.src, lim);
    return o;
}

Volume read_xvf(const Bytes& b, std::vector<Note>* notes = nullptr) {
    auto o = open_xvf(b);
    if (!o.spec.ok()) {
        ADD_FAILURE() << o.spec.error().to_string();
        return {};
    }
    Volume v = Volume::allocate(*o.spec);
    for (std::uint64_t f = 0; f < v.spec.frames; ++f) {
        Status st = o.reader->read_frame(f, v.frames[f].bytes());
        EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().to_string());
    }
    if (notes) *notes = o.reader->notes();
    return v;
}

std::uint16_t be16(const Bytes& b, std::size_t at) { return endian::load_be16(b.data() + at); }
std::uint32_t be32(const Bytes& b, std::size_t at) { return endian::load_be32(b.data() + at); }
float bef(const Bytes& b, std::size_t at) { return endian::load_be_f32(b.data() + at); }
unsigned u8(const Bytes& b, std::size_t at) { return std::to_integer<unsigned>(b[at]); }

bool bits_eq(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Everything of the model except `compression` (how the reader found the data).
::testing::AssertionResult same_spec(const Spec& a, const Spec& b) {
    auto fail = [] { return ::testing::AssertionFailure(); };
    if (a.dims != b.dims) return fail() << "dims";
    if (a.frames != b.frames) return fail() << "frames";
    if (a.type != b.type) return fail() << "type " << sample_type_name(a.type) << " vs " << sample_type_name(b.type);
    if (a.channels.size() != b.channels.size()) return fail() << "channel count";
    for (std::size_t c = 0; c < a.channels.size(); ++c) {
        const auto &x = a.channels[c], &y = b.channels[c];
        if (x.name != y.name) return fail() << "channel " << c << " name '" << x.name << "' vs '" << y.name << "'";
        if (!bits_eq(x.range.min, y.range.min) || !bits_eq(x.range.max, y.range.max))
            return fail() << "channel " << c << " range " << x.range.min << ".." << x.range.max << " vs "
                          << y.range.min << ".." << y.range.max;
        if (!bits_eq(x.mapped.min, y.mapped.min) || !bits_eq(x.mapped.max, y.mapped.max))
            return fail() << "channel " << c << " mapped " << x.mapped.min << ".." << x.mapped.max << " vs "
                          << y.mapped.min << ".." << y.mapped.max;
    }
    for (int i = 0; i < 3; ++i) {
        if (!bits_eq(a.spacing[i], b.spacing[i])) return fail() << "spacing " << i;
        if (!bits_eq(a.position[i], b.position[i])) return fail() << "position " << i;
    }
    for (int i = 0; i < 9; ++i)
        if (!bits_eq(a.orientation[i], b.orientation[i])) return fail() << "orientation " << i;
    if (!bits_eq(a.frame_duration, b.frame_duration)) return fail() << "frame duration";
    if (a.transfer_functions != b.transfer_functions) return fail() << "transfer functions";
    if (!(a.icon == b.icon)) return fail() << "icon";
    if (a.rescale != b.rescale) return fail() << "rescale";
    if (a.window != b.window) return fail() << "window";
    if (a.metadata != b.metadata) return fail() << "metadata";
    return ::testing::AssertionSuccess();
}

// Zero background with a smooth blob: RLE has something to do.
Volume blob_volume(std::uint64_t nx, std::uint64_t ny, std::uint64_t nz, std::uint64_t frames,
                   std::uint32_t channels, SampleType type) {
    Spec s;
    s.dims = {nx, ny, nz};
    s.frames = frames;
    s.type = type;
    s.channels.clear();
    s.set_channels(channels);
    Volume v = Volume::allocate(s);
    const std::size_t ss = sample_size(type);
    for (std::uint64_t f = 0; f < frames; ++f) {
        std::byte* p = v.frames[f].data();
        std::memset(p, 0, v.frames[f].size());
        for (std::uint64_t z = 0; z < nz; ++z)
            for (std::uint64_t y = 0; y < ny; ++y)
                for (std::uint64_t x = 0; x < nx; ++x) {
                    if (x < nx / 3 || x > 2 * nx / 3) continue;
                    for (std::uint32_t c = 0; c < channels; ++c) {
                        const std::uint64_t i = ((z * ny + y) * nx + x) * channels + c;
                        const unsigned val = static_cast<unsigned>(10 + x + 3 * y + 7 * z + 11 * c + 13 * f);
                        switch (type) {
                            case SampleType::f32: {
                                float fv = static_cast<float>(val) * 0.37f - 5.0f;
                                std::memcpy(p + i * ss, &fv, 4);
                                break;
                            }
                            case SampleType::u16:
                            case SampleType::i16: {
                                std::uint16_t u = static_cast<std::uint16_t>(val * 257u);
                                std::memcpy(p + i * ss, &u, 2);
                                break;
                            }
                            default: p[i] = std::byte(val & 0xff); break;
                        }
                    }
                }
    }
    return v;
}

Volume u8_volume(std::vector<int> voxels, std::uint64_t nx, std::uint64_t ny, std::uint64_t nz) {
    Spec s;
    s.dims = {nx, ny, nz};
    Volume v = Volume::allocate(s);
    for (std::size_t i = 0; i < voxels.size(); ++i) v.frames[0].data()[i] = std::byte(voxels[i]);
    return v;
}

// Offset of the first byte after the frames of a file volio wrote (72-byte header).
std::size_t after_frames(const Bytes& b, const Spec& s) {
    std::size_t at = 72;
    for (std::uint64_t f = 0; f < s.frames; ++f) {
        if (u8(b, 65) == 1) {
            const std::uint32_t len = be32(b, at);
            at += 4 + (len ? len : s.bytes_per_frame());
        } else {
            at += s.bytes_per_frame();
        }
    }
    return at;
}

std::string bytes_as_string(const Bytes& b) { return std::string(reinterpret_cast<const char*>(b.data()), b.size()); }

// Byte-by-byte builder for hand-made files.
struct Builder {
    Bytes b;
    Builder& raw(std::initializer_list<int> v) {
        for (int x : v) b.push_back(std::byte(x));
        return *this;
    }
    Builder& u8(unsigned v) {
        b.push_back(std::byte(v));
        return *this;
    }
    Builder& u16(unsigned v) { return u8(v >> 8).u8(v & 0xff); }
    Builder& u32(std::uint32_t v) { return u16(v >> 16).u16(v & 0xffff); }
    Builder& f32(float v) { return u32(std::bit_cast<std::uint32_t>(v)); }
    Builder& str(const std::string& s) {
        for (char c : s) b.push_back(std::byte(c));
        return *this;
    }
    Builder& cstr(const std::string& s) { return str(s).u8(0); }
    Builder& magic(unsigned header_size) { return str("VIRVO-XVF").u16(header_size); }
    Builder& pin(std::initializer_list<float> v) {
        for (float x : v) f32(x);
        return *this;
    }
    Builder& end_pins() {
        for (int i = 0; i < 9; ++i) f32(-1.0f);
        return *this;
    }
};

// ---- round trips -----------------------------------------------------------

struct Case {
    SampleType type;
    std::uint32_t channels;
    std::uint64_t frames;
    bool rle;
};

class XvfBinaryRoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(XvfBinaryRoundTrip, BitExact) {
    const Case c = GetParam();
    for (int kind = 0; kind < 2; ++kind) {
        Volume v = kind == 0 ? test::pattern_volume(5, 4, 3, c.frames, c.channels, c.type, 7)
                             : blob_volume(9, 4, 3, c.frames, c.channels, c.type);
        Bytes file = write_xvf(v, {{"compression", c.rle ? "rle" : "none"}});
        ASSERT_GE(file.size(), 72u);
        EXPECT_EQ(u8(file, 27), sample_size(c.type));
        EXPECT_EQ(u8(file, 64), c.channels);
        EXPECT_EQ(u8(file, 65), c.rle ? 1u : 0u);
        EXPECT_EQ(be32(file, 23), c.frames);
        Volume back = read_xvf(file);
        EXPECT_TRUE(test::same_voxels(v, back));
        EXPECT_TRUE(same_spec(v.spec, back.spec));
        EXPECT_EQ(back.spec.compression, c.rle ? "rle" : "none");
        if (kind == 1 && c.rle) {
            // The blob compresses: frame 0 is stored as RLE (a non-zero length).
            EXPECT_GT(be32(file, 72), 0u);
            EXPECT_LT(be32(file, 72), v.spec.bytes_per_frame());
        }
    }
}

std::vector<Case> all_cases() {
    std::vector<Case> out;
    for (SampleType t : {SampleType::u8, SampleType::i8, SampleType::u16, SampleType::i16, SampleType::f32})
        for (std::uint32_t ch : {1u, 2u, 3u, 4u})
            for (std::uint64_t fr : {1u, 2u, 8u})
                for (bool rle : {false, true}) out.push_back({t, ch, fr, rle});
    return out;
}

INSTANTIATE_TEST_SUITE_P(All, XvfBinaryRoundTrip, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<Case>& i) {
                             return std::string(sample_type_name(i.param.type)) + "_c" +
                                    std::to_string(i.param.channels) + "_f" + std::to_string(i.param.frames) +
                                    (i.param.rle ? "_rle" : "_raw");
                         });

TEST(XvfBinary, BigFramesAreEncodedInParts) {
    // 10 MiB frames take the parted encoder (several cores); the file still
    // holds one RLE stream per frame and reads back bit-exact.
    Volume v = blob_volume(256, 256, 160, 2, 1, SampleType::u8);
    Bytes file = write_xvf(v, {{"compression", "rle"}});
    const std::uint32_t len0 = be32(file, 72);
    EXPECT_GT(len0, 0u);
    EXPECT_LT(len0, v.spec.bytes_per_frame());
    std::size_t bad = 0;
    std::vector<std::byte> frame(v.spec.bytes_per_frame());
    ASSERT_FALSE(rle::decode(std::span(file).subspan(76, len0), 1, frame, bad).has_value());
    EXPECT_TRUE(std::equal(frame.begin(), frame.end(), v.frames[0].bytes().begin()));
    Volume back = read_xvf(file);
    EXPECT_TRUE(test::same_voxels(v, back));

    // From a file the code is read and decoded a chunk (1 MiB) at a time.
    ASSERT_GT(len0, 2u << 20);
    test::TempDir tmp;
    const std::string path = (tmp / "big.xvf").string();
    {
        std::ofstream f(path, std::ios::binary);
        f.write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
    }
    auto from_file = volio::read(path);
    ASSERT_TRUE(from_file.ok()) << from_file.error().to_string();
    EXPECT_TRUE(test::same_voxels(v, *from_file));
    // A control byte 2.5 MiB into the code turned into a long literal: the
    // same error at the same offset from a file (chunks) as from memory.
    Bytes broken = file;
    std::size_t at = 76;
    while (at < 76 + (5u << 19)) {
        const unsigned ctl = std::to_integer<unsigned>(broken[at]);
        at += ctl < 128 ? 2 + ctl : 2;
    }
    broken[at] = std::byte{0x7f};
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(broken.data()), static_cast<std::streamsize>(broken.size()));
    }
    auto mem = open_xvf(broken);
    ASSERT_TRUE(mem.spec.ok());
    std::vector<std::byte> frame_back(v.spec.bytes_per_frame());
    Status mem_st = mem.reader->read_frame(0, frame_back);
    ASSERT_FALSE(mem_st.ok());
    auto bad_file = volio::read(path);
    ASSERT_FALSE(bad_file.ok());
    EXPECT_EQ(bad_file.error().code, Errc::corrupt);
    EXPECT_EQ(bad_file.error().offset, mem_st.error().offset);
    EXPECT_EQ(bad_file.error().message, mem_st.error().message);
}

// Frames of 16-bit and signed samples are turned big-endian (and offset) a part
// at a time, not copied whole first: the bytes are exactly those of the whole
// frame converted, RLE-coded part by part, stored raw, or stored uncompressed.
TEST(XvfBinary, BigSignedFramesAreConvertedAPartAtATime) {
    Volume v = test::pattern_volume(256, 128, 24, 1, 3, SampleType::i16, 9);  // 4.5 MiB, 6-byte voxels
    auto* p = reinterpret_cast<std::int16_t*>(v.frames[0].bytes().data());
    const std::size_t n = v.frames[0].bytes().size() / 2;
    for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::int16_t>((i / 700) % 2 ? -3000 + int(i % 7) : int(i / 4000));
    // The frame as the file holds it: big-endian, offset by 32768.
    Bytes want(2 * n);
    for (std::size_t i = 0; i < n; ++i) endian::store_be16(want.data() + 2 * i, static_cast<std::uint16_t>(p[i] + 32768));
    Bytes file = write_xvf(v, {{"compression", "rle"}});
    const std::uint32_t len0 = be32(file, 72);
    ASSERT_GT(len0, 0u);
    Bytes code;
    const std::size_t part = rle::kPartBytes / 6 * 6;
    for (std::size_t b = 0; b < want.size(); b += part) {
        auto alone = rle::encode(std::span(want).subspan(b, std::min(part, want.size() - b)), 6, want.size());
        ASSERT_TRUE(alone.has_value());
        code.insert(code.end(), alone->begin(), alone->end());
    }
    ASSERT_EQ(len0, code.size());
    EXPECT_TRUE(std::equal(code.begin(), code.end(), file.begin() + 76));
    EXPECT_TRUE(test::same_voxels(v, read_xvf(file)));
    // Uncompressed: the converted bytes themselves.
    Bytes raw = write_xvf(v, {{"compression", "none"}});
    ASSERT_GE(raw.size(), 72 + want.size());
    EXPECT_TRUE(std::equal(want.begin(), want.end(), raw.begin() + 72));
    EXPECT_TRUE(test::same_voxels(v, read_xvf(raw)));
    // Noise: the streamed code outgrows the frame and it is stored raw, converted.
    std::uint32_t state = 5;
    for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::int16_t>((state = state * 1664525u + 1013904223u) >> 16);
    for (std::size_t i = 0; i < n; ++i) endian::store_be16(want.data() + 2 * i, static_cast<std::uint16_t>(p[i] + 32768));
    Bytes noisy = write_xvf(v, {{"compression", "rle"}});
    EXPECT_EQ(be32(noisy, 72), 0u);
    EXPECT_TRUE(std::equal(want.begin(), want.end(), noisy.begin() + 76));
    EXPECT_TRUE(test::same_voxels(v, read_xvf(noisy)));
}

TEST(XvfBinary, BigIncompressibleFrameFallsBackToRawInAFile) {
    // Streamed parts grow past the frame's size: the file is cut back and the
    // frame stored raw (length prefix 0), in a real file (AtomicFile).
    test::TempDir tmp;
    Volume v = test::pattern_volume(256, 128, 96, 1, 1, SampleType::u8, 5);
    std::uint32_t state = 11;
    for (auto& b : v.frames[0].bytes()) b = std::byte((state = state * 1664525u + 1013904223u) >> 24);
    const std::string path = (tmp / "noise.xvf").string();
    WriteOptions wo;
    wo.options = {{"compression", "rle"}};
    ASSERT_TRUE(volio::write(v, path, wo).ok());
    Bytes file = test::read_file_bytes(path);
    EXPECT_EQ(be32(file, 72), 0u);
    ASSERT_GE(file.size(), 76 + v.spec.bytes_per_frame());
    EXPECT_TRUE(std::equal(v.frames[0].bytes().begin(), v.frames[0].bytes().end(), file.begin() + 76));
    auto back = volio::read(path);
    ASSERT_TRUE(back.ok());
    EXPECT_TRUE(test::same_voxels(v, *back));
}

TEST(XvfBinary, FloatSpecialsExact) {
    const std::uint32_t bits[] = {0x7fc00001u, 0xffc12345u, 0x7f800001u, 0x7fbfffffu, 0x80000000u,
                                  0x00000000u, 0x7f800000u, 0xff800000u, 0x00000001u, 0x3f800000u,
                                  0x7fc00001u, 0x7fc00001u};
    Spec s;
    s.dims = {std::size(bits), 1, 1};
    s.type = SampleType::f32;
    s.reset_ranges();
    s.channels[0].range = {-2.5, 1e30};
    Volume v = Volume::allocate(s);
    std::memcpy(v.frames[0].data(), bits, sizeof bits);
    for (const char* comp : {"rle", "none"}) {
        Bytes file = write_xvf(v, {{"compression", comp}});
        // Big-endian float32 in the file.
        if (std::string(comp) == "none") {
            for (std::size_t i = 0; i < std::size(bits); ++i) EXPECT_EQ(be32(file, 72 + 4 * i), bits[i]) << i;
        }
        // The float range is the header's physical range.
        EXPECT_EQ(bef(file, 44), -2.5f);
        EXPECT_EQ(bef(file, 48), 1e30f);
        Volume back = read_xvf(file);
        ASSERT_EQ(back.frames.size(), 1u);
        EXPECT_EQ(std::memcmp(back.frames[0].data(), bits, sizeof bits), 0) << comp;
        EXPECT_TRUE(same_spec(v.spec, back.spec));
    }
}

TEST(XvfBinary, SignedStoredWithOffset) {
    Spec s;
    s.dims = {5, 1, 1};
    s.type = SampleType::i16;
    s.reset_ranges();
    s.channels[0].mapped = {-32768, 32767};  // physical = HU
    Volume v = Volume::allocate(s);
    const std::int16_t hu[] = {-32768, -1024, 0, 3071, 32767};
    std::memcpy(v.frames[0].data(), hu, sizeof hu);
    Bytes file = write_xvf(v, {{"compression", "none"}});
    EXPECT_EQ(u8(file, 27), 2u);
    const std::uint16_t stored[] = {0x0000, 0x7c00, 0x8000, 0x8bff, 0xffff};
    for (int i = 0; i < 5; ++i) EXPECT_EQ(be16(file, 72 + 2 * i), stored[i]) << i;
    // A Virvo reader maps stored 0..65535 onto -32768..32767: the same physical values.
    EXPECT_EQ(bef(file, 44), -32768.0f);
    EXPECT_EQ(bef(file, 48), 32767.0f);
    Volume back = read_xvf(file);
    EXPECT_EQ(back.spec.type, SampleType::i16);
    EXPECT_TRUE(test::same_voxels(v, back));
    EXPECT_TRUE(same_spec(v.spec, back.spec));
    EXPECT_NE(bytes_as_string(file).find("int16"), std::string::npos);

    Spec s8;
    s8.dims = {3, 1, 1};
    s8.type = SampleType::i8;
    s8.reset_ranges();
    Volume v8 = Volume::allocate(s8);
    const std::int8_t vals[] = {-128, 0, 127};
    std::memcpy(v8.frames[0].data(), vals, 3);
    Bytes f8 = write_xvf(v8, {{"compression", "none"}});
    EXPECT_EQ(u8(f8, 72), 0x00u);
    EXPECT_EQ(u8(f8, 73), 0x80u);
    EXPECT_EQ(u8(f8, 74), 0xffu);
    Volume b8 = read_xvf(f8);
    EXPECT_EQ(b8.spec.type, SampleType::i8);
    EXPECT_TRUE(test::same_voxels(v8, b8));
    EXPECT_TRUE(same_spec(v8.spec, b8.spec));
}

TEST(XvfBinary, PlainVolumeHasNoTrailingSection) {
    Volume v = u8_volume({1, 2, 3, 4, 5, 6, 7, 8}, 2, 2, 2);
    v.spec.channels[0].name = "density";
    Bytes file = write_xvf(v, {{"compression", "none"}});
    // header, 8 voxels, no TF, no icon, the name: nothing else.
    EXPECT_EQ(file.size(), 72u + 8u + 8u);
    EXPECT_EQ(bytes_as_string(file).substr(80), std::string("density\0", 8));
    EXPECT_EQ(be16(file, 9), 72u);
    EXPECT_EQ(be16(file, 66), 0u);  // no TFs
    EXPECT_EQ(be16(file, 68), 1u);  // TF type 1 when there are none
    EXPECT_EQ(be16(file, 70), 0u);  // no icon
    std::vector<Note> notes;
    Volume back = read_xvf(file, &notes);
    EXPECT_TRUE(notes.empty());
    EXPECT_EQ(back.spec.channels[0].name, "density");
    EXPECT_TRUE(same_spec(v.spec, back.spec));
}

// ---- transfer functions ----------------------------------------------------

std::vector<TransferFunction> every_kind_of_tf() {
    std::vector<TransferFunction> out;
    TransferFunction peaks;
    peaks.name = "peaks";
    peaks.widgets.push_back({"plain peak", Peak{0.25f, 0.0f, 0.2f, 0.8f, std::nullopt}});
    peaks.widgets.push_back({"", Peak{0.5f, 0.1f, 0.3f, 1.0f, Rgb{1.0f, 0.5f, 0.0f}}});
    out.push_back(peaks);
    TransferFunction ramps;
    ramps.name = "ramps";
    ramps.widgets.push_back({"up", Ramp{0.3f, 0.2f, true, 0.7f}});
    ramps.widgets.push_back({"down", Ramp{0.8f, 0.1f, false, 1.0f}});
    out.push_back(ramps);
    TransferFunction bells;
    bells.name = "bells and a blank";
    bells.widgets.push_back({"", Bell{0.4f, 0.2f, 1.5f, std::nullopt}});
    bells.widgets.push_back({"green", Bell{0.6f, 0.1f, 0.9f, Rgb{0.0f, 1.0f, 0.0f}}});
    bells.widgets.push_back({"gap", Blank{0.5f, 0.05f}});
    out.push_back(bells);
    TransferFunction custom;
    custom.name = "custom + colours, hsv, discrete";
    custom.colors = {{0.0f, {0.0f, 0.0f, 1.0f}}, {0.5f, {0.0f, 1.0f, 0.0f}}, {1.0f, {1.0f, 0.0f, 0.0f}}};
    custom.interpolation = ColorSpace::hsv;
    custom.discrete_colors = 8;
    custom.widgets.push_back({"", Custom{0.5f, 0.6f, {{-0.2f, 0.3f}, {0.0f, 1.0f}, {0.1f, 0.5f}}}});
    custom.widgets.push_back({"empty custom", Custom{0.1f, 0.05f, {}}});
    out.push_back(custom);
    TransferFunction blank;  // nothing at all
    blank.name = "";
    out.push_back(blank);
    TransferFunction only_discrete;
    only_discrete.name = "settings only";
    only_discrete.discrete_colors = 3;
    out.push_back(only_discrete);
    return out;
}

TEST(XvfBinary, TransferFunctionsOfEveryKind) {
    Volume v = u8_volume({0, 10, 20, 30}, 2, 2, 1);
    v.spec.transfer_functions = every_kind_of_tf();
    Bytes file = write_xvf(v);
    EXPECT_EQ(be16(file, 66), v.spec.transfer_functions.size());
    EXPECT_EQ(be16(file, 68), 1u);
    Volume back = read_xvf(file);
    ASSERT_EQ(back.spec.transfer_functions.size(), v.spec.transfer_functions.size());
    for (std::size_t i = 0; i < v.spec.transfer_functions.size(); ++i)
        EXPECT_EQ(back.spec.transfer_functions[i], v.spec.transfer_functions[i]) << i;
    // Widget names are not in pin lists: they come from the trailing section.
    const std::string text = bytes_as_string(file);
    EXPECT_NE(text.find("tf.0.widget.0.name"), std::string::npos);
    EXPECT_NE(text.find("plain peak"), std::string::npos);
}

TEST(XvfBinary, PinListBytes) {
    Volume v = u8_volume({0, 0, 0, 0}, 4, 1, 1);
    TransferFunction tf;
    tf.name = "r";
    tf.interpolation = ColorSpace::hsv;
    tf.discrete_colors = 8;
    tf.colors = {{0.25f, {1.0f, 0.5f, 0.0f}}};
    tf.widgets.push_back({"", Ramp{0.5f, 1.0f, false, 0.75f}});
    tf.widgets.push_back({"", Custom{0.5f, 0.5f, {{0.125f, 1.0f}}}});
    v.spec.transfer_functions = {tf};
    Bytes file = write_xvf(v, {{"compression", "none"}});
    std::size_t at = after_frames(file, v.spec);
    EXPECT_EQ(file[at], std::byte{'r'});
    EXPECT_EQ(file[at + 1], std::byte{0});
    at += 2;
    const std::vector<std::vector<float>> pins = {
        {7, 1, 8, 0, 0, 0, 0, 0, 0},          // settings: HSV, 8 bands
        {0, 0.25f, 1, 0.5f, 0, 0, 0, 0, 0},    // colour pin
        {2, 0.5f, 1, 0, 0.75f, 0, 0, 0, 0},    // ramp, descending
        {5, 0.5f, 0.5f, 1, 0, 0, 0, 0, 0},     // custom, 1 point
        {6, 0.125f, 1, 0, 0, 0, 0, 0, 0},      // its point
        {-1, -1, -1, -1, -1, -1, -1, -1, -1},  // end
    };
    for (const auto& p : pins)
        for (float x : p) {
            EXPECT_EQ(bef(file, at), x) << "at " << at;
            at += 4;
        }
    // Then the channel name (empty) and nothing else.
    EXPECT_EQ(file.size(), at + 1);
    Volume back = read_xvf(file);
    EXPECT_TRUE(same_spec(v.spec, back.spec));
}

std::vector<std::uint8_t> test_table(std::size_t n, int seed) {
    std::vector<std::uint8_t> t(4 * n);
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<std::uint8_t>((i * (7 + seed)) ^ (i >> 5));
    return t;
}

TEST(XvfBinary, TablesAreTypeZeroPlanar) {
    for (SampleType type : {SampleType::u8, SampleType::u16, SampleType::f32}) {
        const std::size_t n = type == SampleType::u16 ? 4096 : 256;
        Spec s;
        s.dims = {2, 1, 1};
        s.type = type;
        s.reset_ranges();
        Volume v = Volume::allocate(s);
        std::memset(v.frames[0].data(), 0, v.frames[0].size());
        TransferFunction a, b;
        a.name = "table a";
        a.table = test_table(n, 0);
        b.name = "table b";
        b.table = test_table(n, 3);
        v.spec.transfer_functions = {a, b};
        Bytes file = write_xvf(v);
        EXPECT_EQ(be16(file, 66), 2u);
        EXPECT_EQ(be16(file, 68), 0u);
        std::size_t at = after_frames(file, v.spec);
        EXPECT_EQ(bytes_as_string(file).substr(at, 8), std::string("table a\0", 8));
        at += 8;
        for (std::size_t c = 0; c < 4; ++c)
            for (std::size_t i = 0; i < n; i += 37) EXPECT_EQ(u8(file, at + c * n + i), a.table[4 * i + c]);
        Volume back = read_xvf(file);
        EXPECT_TRUE(same_spec(v.spec, back.spec));
        EXPECT_EQ(bytes_as_string(file).find("VOLIO-KV"), std::string::npos) << "no trailing section needed";
    }
}

TEST(XvfBinary, TransferFunctionsTheHeaderTypeCannotHold) {
    Volume v = u8_volume({0, 0}, 2, 1, 1);
    TransferFunction pins = every_kind_of_tf()[0];
    TransferFunction table;
    table.name = "a table among pin lists";
    table.table = test_table(256, 1);
    TransferFunction odd_size;  // 100 entries: no type-0 size
    odd_size.name = "odd";
    odd_size.table = test_table(100, 2);
    TransferFunction bright;  // colour outside [0, 1]: TF.md's rule for pin lists
    bright.name = "hdr";
    bright.colors = {{0.5f, {2.0f, 0.5f, -0.25f}}};
    bright.widgets.push_back({"", Peak{0.5f, 0.0f, 0.5f, 1.0f, Rgb{1.5f, 0, 0}}});
    TransferFunction huge_discrete;
    huge_discrete.name = "many bands";
    huge_discrete.discrete_colors = 0xfffffff1u;
    TransferFunction nul_name;
    nul_name.name = std::string("a\0b", 3);
    TransferFunction both;  // a table that also keeps widgets
    both.name = "both";
    both.table = test_table(256, 4);
    both.widgets.push_back({"w", Blank{0.5f, 0.25f}});
    v.spec.transfer_functions = {pins, table, odd_size, bright, huge_discrete, nul_name, both};
    Bytes file = write_xvf(v);
    EXPECT_EQ(be16(file, 68), 1u);
    Volume back = read_xvf(file);
    ASSERT_EQ(back.spec.transfer_functions.size(), 7u);
    for (std::size_t i = 0; i < 7; ++i)
        EXPECT_EQ(back.spec.transfer_functions[i], v.spec.transfer_functions[i]) << i;

    // All tables, one of the wrong size: type 0, the odd one baked in the header and exact in the section.
    v.spec.transfer_functions = {table, odd_size};
    file = write_xvf(v);
    EXPECT_EQ(be16(file, 68), 0u);
    back = read_xvf(file);
    EXPECT_TRUE(same_spec(v.spec, back.spec));
}

// ---- icon, names, everything else -------------------------------------------

TEST(XvfBinary, IconsRawAndRle) {
    Volume v = u8_volume({0, 50, 100, 150, 200, 250, 25, 75}, 2, 2, 2);
    for (std::uint32_t size : {1u, 4u, 16u}) {
        for (int noisy = 0; noisy < 2; ++noisy) {
            v.spec.icon.size = size;
            v.spec.icon.rgba.assign(std::size_t{size} * size * 4, 0);
            for (std::size_t i = 0; i < v.spec.icon.rgba.size(); ++i)
                v.spec.icon.rgba[i] = noisy ? static_cast<std::uint8_t>(i * 37 + i / 7) : (i % 4 == 3 ? 255 : 9);
            Bytes file = write_xvf(v);
            EXPECT_EQ(be16(file, 70), size);
            const std::size_t at = after_frames(file, v.spec);
            const std::uint32_t len = be32(file, at);
            if (noisy || size == 1) {
                EXPECT_EQ(len, 0u) << "stored raw";
            } else {
                EXPECT_GT(len, 0u);
            }
            if (len == 0) {
                EXPECT_EQ(std::memcmp(file.data() + at + 4, v.spec.icon.rgba.data(), v.spec.icon.rgba.size()), 0);
            }
            Volume back = read_xvf(file);
            EXPECT_EQ(back.spec.icon, v.spec.icon);
        }
    }
}

TEST(XvfBinary, ChannelNames) {
    Volume v = test::pattern_volume(2, 2, 1, 1, 3, SampleType::u8);
    v.spec.channels[0].name = "red";
    v.spec.channels[1].name = "";
    v.spec.channels[2].name = std::string("b\0lue", 5);  // cannot be NUL-terminated: the section holds it
    Bytes file = write_xvf(v, {{"compression", "none"}});
    const std::size_t at = after_frames(file, v.spec);
    EXPECT_EQ(bytes_as_string(file).substr(at, 6), std::string("red\0\0\0", 6));
    Volume back = read_xvf(file);
    EXPECT_EQ(back.spec.channels[0].name, "red");
    EXPECT_EQ(back.spec.channels[1].name, "");
    EXPECT_EQ(back.spec.channels[2].name, std::string("b\0lue", 5));
}

TEST(XvfBinary, NothingLost) {
    Volume v = test::pattern_volume(3, 2, 2, 2, 2, SampleType::i16);
    Spec& s = v.spec;
    s.spacing = {0.1, 0.25, 3.3};
    s.position = {1.5, -2.0, 1e-3};
    s.orientation = {0, 1, 0, -1, 0, 0, 0, 0, 1};
    s.frame_duration = 0.04;
    s.rescale = Rescale{1.0, -1024.0};
    s.window = Window{40.0, 400.0};
    s.metadata = {{"Modality", "CT"}, {"PatientName", "Anon^Y"}, {"dup", "1"}, {"dup", "2"}, {"", "empty key"}};
    s.channels[0].mapped = {-1024.5, 3071.25};
    s.channels[0].range = {-1000, 2000};
    s.channels[1].mapped = {0.1, 0.7};
    s.channels[1].range = {-5, 5};
    s.channels[1].name = "second";
    s.transfer_functions = every_kind_of_tf();
    s.icon.size = 2;
    s.icon.rgba = {1, 2, 3, 255, 1, 2, 3, 255, 9, 9, 9, 255, 0, 0, 0, 0};
    for (const char* comp : {"rle", "none"}) {
        Bytes file = write_xvf(v, {{"compression", comp}});
        const std::string text = bytes_as_string(file);
        EXPECT_NE(text.find("VOLIO-KV"), std::string::npos);
        EXPECT_NE(text.find("meta.Modality"), std::string::npos);
        EXPECT_NE(text.find("orientation"), std::string::npos);
        std::vector<Note> notes;
        Volume back = read_xvf(file, &notes);
        EXPECT_TRUE(notes.empty());
        EXPECT_TRUE(test::same_voxels(v, back));
        EXPECT_TRUE(same_spec(v.spec, back.spec));
        // The header holds what it can (float32), for readers that know only the header.
        EXPECT_EQ(bef(file, 28), 0.1f);
        EXPECT_EQ(bef(file, 40), 0.04f);
        EXPECT_EQ(bef(file, 44), -1024.5f);
        EXPECT_EQ(bef(file, 48), 3071.25f);
    }
}

TEST(XvfBinary, TrailerKeysAndNumbers) {
    EXPECT_EQ(xvf::number_text(0.1), "0.1");
    EXPECT_EQ(xvf::number_text(-0.0), "-0");
    EXPECT_EQ(xvf::number_text(1e300), "1e+300");
    EXPECT_EQ(xvf::number_text(-INFINITY), "-inf");
    Volume v = u8_volume({1}, 1, 1, 1);
    v.spec.spacing = {0.1, 1, 1};
    v.spec.metadata = {{"k", "v"}};
    Bytes file = write_xvf(v, {{"compression", "none"}});
    // header, 1 voxel, "\0" name, then the section.
    const std::size_t at = 72 + 1 + 1;
    EXPECT_EQ(bytes_as_string(file).substr(at, 8), "VOLIO-KV");
    EXPECT_EQ(be32(file, at + 8), 3u);  // physical-range, spacing, meta.k
    xvf::Entries want = {{"physical-range", "mapping"}, {"spacing", "0.1 1 1"}, {"meta.k", "v"}};
    const Bytes expect = xvf::encode_trailer(want);
    ASSERT_EQ(file.size(), at + expect.size());
    EXPECT_EQ(std::memcmp(file.data() + at, expect.data(), expect.size()), 0);
    // The CRC-32 covers everything before it.
    EXPECT_EQ(be32(file, file.size() - 4),
              xvf::crc32(0, std::span<const std::byte>(file.data() + at, expect.size() - 4)));
}

TEST(XvfBinary, UnknownTrailerKeyIsANote) {
    Volume v = u8_volume({1, 2}, 2, 1, 1);
    Bytes file = write_xvf(v, {{"compression", "none"}});
    const Bytes kv = xvf::encode_trailer({{"physical-range", "mapping"}, {"future.thing", "42"}});
    file.insert(file.end(), kv.begin(), kv.end());
    std::vector<Note> notes;
    Volume back = read_xvf(file, &notes);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_EQ(notes[0].code, "unknown-key");
    EXPECT_NE(notes[0].message.find("future.thing"), std::string::npos);
}

TEST(XvfBinary, TrailingBytesNote) {
    Volume v = u8_volume({1, 2}, 2, 1, 1);
    Bytes file = write_xvf(v, {{"compression", "none"}});
    const std::size_t end = file.size();
    for (int i = 0; i < 5; ++i) file.push_back(std::byte{0xAB});
    std::vector<Note> notes;
    Volume back = read_xvf(file, &notes);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_EQ(notes[0].code, "trailing-bytes");
    EXPECT_EQ(notes[0].offset, end);
    EXPECT_TRUE(test::same_voxels(v, back));
}

// ---- random access and header-only ------------------------------------------

// A source that logs every byte range read (and hides its memory view, so the
// reader must go through read_exact/read_some).
class LoggingSource final : public Source {
public:
    explicit LoggingSource(const Bytes& b) : b_(b) {}
    const std::string& name() const override { return name_; }
    std::uint64_t size() const override { return b_.size(); }
    Result<std::size_t> read_some(std::uint64_t off, std::span<std::byte> out) const override {
        if (off >= b_.size()) return std::size_t{0};
        const std::size_t n = std::min<std::uint64_t>(out.size(), b_.size() - off);
        std::memcpy(out.data(), b_.data() + off, n);
        reads.push_back({off, n});
        return n;
    }
    Status read_exact(std::uint64_t off, std::span<std::byte> out, const char* what) const override {
        auto n = read_some(off, out);
        if (*n != out.size()) return error(Errc::corrupt, off, std::string("short ") + what);
        return Status::success();
    }
    mutable std::vector<std::pair<std::uint64_t, std::uint64_t>> reads;

private:
    const Bytes& b_;
    std::string name_ = "<logging>";
};

TEST(XvfBinary, OpenReadsNoVoxelsAndFramesAreIndependent) {
    for (const char* comp : {"rle", "none"}) {
        Volume v = blob_volume(20, 10, 6, 8, 2, SampleType::u16);
        v.spec.transfer_functions = every_kind_of_tf();
        v.spec.icon.size = 4;
        v.spec.icon.rgba.assign(64, 200);
        Bytes file = write_xvf(v, {{"compression", comp}});
        // Where each frame's data lies.
        std::vector<std::pair<std::uint64_t, std::uint64_t>> data;
        std::uint64_t at = 72;
        for (std::uint64_t f = 0; f < 8; ++f) {
            std::uint64_t n = v.spec.bytes_per_frame();
            if (std::string(comp) == "rle") {
                const std::uint32_t len = be32(file, at);
                at += 4;
                if (len) n = len;
            }
            data.push_back({at, at + n});
            at += n;
        }
        auto overlaps = [](std::pair<std::uint64_t, std::uint64_t> r, std::pair<std::uint64_t, std::uint64_t> d) {
            return r.first < d.second && d.first < r.first + r.second;
        };
        LoggingSource src(file);
        auto reader = xvf::make_binary_reader();
        auto spec = reader->open(src, Limits{});
        ASSERT_TRUE(spec.ok()) << spec.error().to_string();
        for (const auto& r : src.reads)
            for (std::uint64_t f = 0; f < 8; ++f)
                EXPECT_FALSE(overlaps(r, data[f])) << comp << ": open() read " << r.second << " bytes at " << r.first
                                                   << ", inside frame " << f;
        // Frame k alone = frame k of a full read; only frame k's bytes are read.
        Volume all = read_xvf(file);
        for (std::uint64_t k : {5u, 0u, 7u, 3u}) {
            src.reads.clear();
            FrameBuffer one(v.spec.bytes_per_frame());
            ASSERT_TRUE(reader->read_frame(k, one.bytes()).ok());
            EXPECT_EQ(std::memcmp(one.data(), all.frames[k].data(), one.size()), 0) << k;
            EXPECT_EQ(std::memcmp(one.data(), v.frames[k].data(), one.size()), 0) << k;
            for (const auto& r : src.reads)
                for (std::uint64_t f = 0; f < 8; ++f)
                    if (f != k) {
                        EXPECT_FALSE(overlaps(r, data[f])) << "reading frame " << k << " touched frame " << f;
                    }
        }
        // Slices of a frame equal the frame's bytes.
        const std::uint64_t slice = v.spec.bytes_per_slice();
        FrameBuffer part(2 * slice);
        ASSERT_TRUE(reader->read_slices(6, 2, 4, part.bytes()).ok());
        EXPECT_EQ(std::memcmp(part.data(), v.frames[6].data() + 2 * slice, part.size()), 0);
    }
}

// ---- writer options and refusals ---------------------------------------------

TEST(XvfBinary, AcceptsRefusesWithTypeHint) {
    auto w = xvf::make_binary_writer();
    for (SampleType t : {SampleType::u32, SampleType::i32, SampleType::f64}) {
        Spec s;
        s.type = t;
        s.dims = {2, 2, 2};
        s.reset_ranges();
        Status st = w->accepts(s);
        ASSERT_FALSE(st.ok()) << sample_type_name(t);
        EXPECT_EQ(st.error().code, Errc::unsupported);
        EXPECT_NE(st.error().message.find("--type"), std::string::npos) << st.error().message;
        EXPECT_NE(st.error().message.find(sample_type_name(t)), std::string::npos) << st.error().message;
    }
    for (SampleType t : {SampleType::u8, SampleType::i8, SampleType::u16, SampleType::i16, SampleType::f32}) {
        Spec s;
        s.type = t;
        s.dims = {2, 2, 2};
        EXPECT_TRUE(w->accepts(s).ok()) << sample_type_name(t);
    }
    Spec many;
    many.dims = {1, 1, 1};
    many.set_channels(256);
    Status st = w->accepts(many);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("--channel"), std::string::npos);
}

TEST(XvfBinary, ConfigureOptions) {
    auto w = xvf::make_binary_writer();
    EXPECT_TRUE(w->configure({}).ok());
    EXPECT_TRUE(w->configure({{"flavor", "binary"}}).ok());
    EXPECT_TRUE(w->configure({{"compression", "none"}, {"compression", "rle"}}).ok());
    Status st = w->configure({{"level", "9"}});
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::usage);
    EXPECT_NE(st.error().message.find("level"), std::string::npos);
    st = w->configure({{"compression", "zip"}});
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::usage);
    EXPECT_NE(st.error().message.find("zip"), std::string::npos);
    st = w->configure({{"flavor", "text"}});
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::usage);

    Volume v = u8_volume(std::vector<int>(64, 5), 4, 4, 4);
    Bytes def = write_xvf(v);
    EXPECT_EQ(u8(def, 65), 1u) << "RLE by default";
    Bytes raw = write_xvf(v, {{"compression", "none"}});
    EXPECT_EQ(u8(raw, 65), 0u);
    EXPECT_EQ(raw.size(), 72u + 64u + 1u);
}

// ---- RLE in the frames --------------------------------------------------------

TEST(XvfBinary, VirvoRleVectorsInFrameBytes) {
    // 07 07 07 01 02 03 09 09 and 300 zeros, in one frame (8 voxels alone would
    // not get smaller, and such a frame is stored raw).
    std::vector<int> vox = {7, 7, 7, 1, 2, 3, 9, 9};
    vox.resize(308, 0);
    Bytes file = write_xvf(u8_volume(vox, 308, 1, 1));
    const std::vector<int> expect = {0x81, 7, 2, 1, 2, 3, 0x80, 9, 0xFF, 0, 0xFF, 0, 0xA8, 0};
    ASSERT_EQ(be32(file, 72), expect.size());
    for (std::size_t i = 0; i < expect.size(); ++i) EXPECT_EQ(u8(file, 76 + i), unsigned(expect[i])) << i;

    Bytes zeros = write_xvf(u8_volume(std::vector<int>(300, 0), 300, 1, 1));
    ASSERT_EQ(be32(zeros, 72), 6u);
    const int z[] = {0xFF, 0, 0xFF, 0, 0xA8, 0};
    for (int i = 0; i < 6; ++i) EXPECT_EQ(u8(zeros, 76 + i), unsigned(z[i]));

    // Symbol size 2: BE 01 02 01 02 01 02 03 04 -> 81 01 02 00 03 04.
    Spec s;
    s.dims = {4, 1, 1};
    s.type = SampleType::u16;
    s.reset_ranges();
    Volume v16 = Volume::allocate(s);
    const std::uint16_t vals[] = {0x0102, 0x0102, 0x0102, 0x0304};
    std::memcpy(v16.frames[0].data(), vals, sizeof vals);
    Bytes f16 = write_xvf(v16);
    ASSERT_EQ(be32(f16, 72), 6u);
    const int e16[] = {0x81, 0x01, 0x02, 0x00, 0x03, 0x04};
    for (int i = 0; i < 6; ++i) EXPECT_EQ(u8(f16, 76 + i), unsigned(e16[i]));
    EXPECT_TRUE(test::same_voxels(v16, read_xvf(f16)));

    // The 8 voxels alone: RLE would be 8 bytes, not smaller: stored raw with L = 0.
    Bytes eight = write_xvf(u8_volume({7, 7, 7, 1, 2, 3, 9, 9}, 8, 1, 1));
    EXPECT_EQ(be32(eight, 72), 0u);
    EXPECT_EQ(u8(eight, 76), 7u);
    EXPECT_EQ(u8(eight, 83), 9u);
}

// ---- hand-built old headers ----------------------------------------------------

TEST(XvfBinary, Header28) {
    Builder b;
    b.magic(28).u32(2).u32(2).u32(1).u32(1).u8(32);  // 32 bits, no channel count: RGBA 8-bit
    for (int i = 0; i < 16; ++i) b.u8(i * 3);
    Volume v = read_xvf(b.b);
    EXPECT_EQ(v.spec.dims, (std::array<std::uint64_t, 3>{2, 2, 1}));
    EXPECT_EQ(v.spec.type, SampleType::u8);
    EXPECT_EQ(v.spec.channel_count(), 4u);
    EXPECT_EQ(v.spec.compression, "none");
    EXPECT_TRUE(v.spec.transfer_functions.empty());
    EXPECT_EQ(v.spec.spacing, (std::array<double, 3>{1, 1, 1}));
    ASSERT_EQ(v.frames.size(), 1u);
    for (int i = 0; i < 16; ++i) EXPECT_EQ(std::to_integer<int>(v.frames[0].data()[i]), i * 3);

    Builder b16;
    b16.magic(28).u32(3).u32(1).u32(1).u32(2).u8(16);  // 16 bits: uint16, 1 channel, 2 frames
    b16.u16(1).u16(0x1234).u16(0xffff).u16(7).u16(8).u16(9);
    Volume v16 = read_xvf(b16.b);
    EXPECT_EQ(v16.spec.type, SampleType::u16);
    EXPECT_EQ(v16.spec.channel_count(), 1u);
    ASSERT_EQ(v16.frames.size(), 2u);
    EXPECT_EQ(v16.samples<std::uint16_t>(0)[1], 0x1234);
    EXPECT_EQ(v16.samples<std::uint16_t>(1)[2], 9);
}

TEST(XvfBinary, Header48DtIsNotTheCompressionFlag) {
    const float dt = std::bit_cast<float>(0x3f800001u);  // last byte 01: Virvo would take it for RLE
    Builder b;
    b.magic(48).u32(3).u32(1).u32(1).u32(2).u8(8);       // 8 bits
    b.f32(0.5f).f32(1.0f).f32(2.0f).f32(dt);             // dist, dt (40..43)
    b.u16(1).u16(0);                                     // 1 TF (44), type 0 (46)
    ASSERT_EQ(b.b.size(), 48u);
    ASSERT_EQ(u8(b.b, 43), 1u);
    b.raw({10, 20, 30, 40, 50, 60});                     // 2 raw frames
    b.cstr("T");
    for (int c = 0; c < 4; ++c)
        for (int i = 0; i < 256; ++i) b.u8((i + 60 * c) & 0xff);
    Volume v = read_xvf(b.b);
    EXPECT_EQ(v.spec.compression, "none");
    EXPECT_EQ(v.spec.frame_duration, static_cast<double>(dt));
    EXPECT_EQ(v.spec.spacing, (std::array<double, 3>{0.5, 1, 2}));
    EXPECT_EQ(v.spec.type, SampleType::u8);
    ASSERT_EQ(v.frames.size(), 2u);
    EXPECT_EQ(std::to_integer<int>(v.frames[0].data()[2]), 30);
    EXPECT_EQ(std::to_integer<int>(v.frames[1].data()[0]), 40);
    ASSERT_EQ(v.spec.transfer_functions.size(), 1u);
    const auto& t = v.spec.transfer_functions[0];
    EXPECT_EQ(t.name, "T");
    ASSERT_EQ(t.table.size(), 1024u);
    EXPECT_EQ(t.table[4 * 5 + 0], 5);
    EXPECT_EQ(t.table[4 * 5 + 1], 65);
    EXPECT_EQ(t.table[4 * 5 + 3], (5 + 180) & 0xff);
}

TEST(XvfBinary, Header69) {
    Builder b;
    b.magic(69).u32(2).u32(1).u32(1).u32(1).u8(24);      // 24 bits, no channel count: RGB
    b.f32(1).f32(1).f32(1).f32(0.5f);                    // dist, dt
    b.f32(-1.0f).f32(2.0f);                              // physical range (mapping of channel 0)
    b.f32(1).f32(2).f32(3);                              // position
    b.u8(1);                                             // compression (64): RLE
    b.u16(1).u16(1);                                     // 1 TF (65), pins (67)
    ASSERT_EQ(b.b.size(), 69u);
    b.u32(4).raw({0x80, 10, 11, 12});                    // one RLE frame: 2 x (10, 11, 12)
    b.cstr("c").pin({0, 0.5f, 1, 0, 0, 0, 0, 0, 0}).end_pins();
    Volume v = read_xvf(b.b);
    EXPECT_EQ(v.spec.channel_count(), 3u);
    EXPECT_EQ(v.spec.type, SampleType::u8);
    EXPECT_EQ(v.spec.compression, "rle");
    EXPECT_EQ(v.spec.channels[0].mapped, (Range{-1, 2}));
    EXPECT_EQ(v.spec.channels[1].mapped, (Range{0, 1}));
    EXPECT_EQ(v.spec.position, (std::array<double, 3>{1, 2, 3}));
    EXPECT_EQ(v.spec.frame_duration, 0.5);
    const int want[] = {10, 11, 12, 10, 11, 12};
    for (int i = 0; i < 6; ++i) EXPECT_EQ(std::to_integer<int>(v.frames[0].data()[i]), want[i]);
    ASSERT_EQ(v.spec.transfer_functions.size(), 1u);
    ASSERT_EQ(v.spec.transfer_functions[0].colors.size(), 1u);
    EXPECT_EQ(v.spec.transfer_functions[0].colors[0], (ColorPin{0.5f, Rgb{1, 0, 0}}));
}

TEST(XvfBinary, Header70AndLonger) {
    for (unsigned hs : {70u, 72u, 80u}) {
        Builder b;
        b.magic(hs).u32(2).u32(1).u32(1).u32(1).u8(2);   // 2 bytes per channel
        b.f32(0.25f).f32(0.5f).f32(1).f32(2);            // dist, dt
        b.f32(-1024).f32(3071);                          // physical range
        b.f32(0).f32(0).f32(0);
        b.u8(2).u8(0).u16(0).u16(1);                     // 2 channels, raw, no TF, pins
        if (hs >= 72) b.u16(0);                          // no icon
        while (b.b.size() < hs) b.u8(0xEE);              // a newer writer's fields: skipped
        b.u16(1).u16(2).u16(0xfffe).u16(0x8000);
        if (hs == 80) b.cstr("lo").cstr("hi");
        std::vector<Note> notes;
        Volume v = read_xvf(b.b, &notes);
        EXPECT_TRUE(notes.empty()) << hs;
        EXPECT_EQ(v.spec.type, SampleType::u16) << hs;
        EXPECT_EQ(v.spec.channel_count(), 2u);
        EXPECT_EQ(v.spec.channels[0].mapped, (Range{-1024, 3071}));
        EXPECT_EQ(v.spec.frame_duration, 2.0);
        EXPECT_EQ(v.spec.spacing[0], 0.25);
        const auto smp = v.samples<std::uint16_t>(0);
        ASSERT_EQ(smp.size(), 4u);
        EXPECT_EQ(smp[0], 1);
        EXPECT_EQ(smp[1], 2);
        EXPECT_EQ(smp[2], 0xfffe);
        EXPECT_EQ(smp[3], 0x8000);
        if (hs == 80) {
            EXPECT_EQ(v.spec.channels[0].name, "lo");
            EXPECT_EQ(v.spec.channels[1].name, "hi");
        }
    }
}

// ---- Virvo's own file ------------------------------------------------------------

TEST(XvfBinary, SoftPyramidFromVirvo) {
    VOLIO_REQUIRE_CORPUS();
    const auto path = test::corpus_dir() / "virvo" / "input" / "softpyramid.xvf";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " missing";
    Bytes file = test::read_file_bytes(path);
    ASSERT_EQ(file.size(), 33861u);
    std::vector<Note> notes;
    Volume v = read_xvf(file, &notes);
    EXPECT_TRUE(notes.empty());
    EXPECT_EQ(v.spec.dims, (std::array<std::uint64_t, 3>{32, 32, 32}));
    EXPECT_EQ(v.spec.type, SampleType::u8);
    EXPECT_EQ(v.spec.channel_count(), 1u);
    EXPECT_EQ(v.spec.frames, 1u);
    EXPECT_EQ(v.spec.compression, "none");
    EXPECT_EQ(v.spec.frame_duration, 1.0);
    EXPECT_EQ(test::volume_sha256(v), "5c85dcf8e61d43e3188727569dae635f8c91cd9de3409b7852aa18419a41181f");
    ASSERT_EQ(v.spec.transfer_functions.size(), 1u);
    const auto& tf = v.spec.transfer_functions[0];
    EXPECT_EQ(tf.name, "Transfer Function #1");
    ASSERT_EQ(tf.table.size(), 1024u);
    // virvo-formats.md §2.3: index: R G B A
    const int rows[][5] = {{0, 0, 0, 255, 0},       {32, 0, 127, 255, 32},   {63, 0, 251, 255, 63},
                           {64, 0, 255, 255, 64},   {65, 0, 255, 251, 65},   {96, 0, 255, 127, 96},
                           {127, 0, 255, 3, 127},   {128, 0, 255, 0, 128},   {129, 3, 255, 0, 129},
                           {160, 127, 255, 0, 160}, {191, 251, 255, 0, 191}, {192, 255, 255, 0, 192},
                           {193, 255, 251, 0, 193}, {224, 255, 127, 0, 224}, {255, 255, 3, 0, 255}};
    for (const auto& r : rows)
        for (int c = 0; c < 4; ++c) EXPECT_EQ(tf.table[4 * r[0] + c], r[c + 1]) << "entry " << r[0] << " comp " << c;
    EXPECT_EQ(tf.table[4 * 13 + 3], 10) << "the anomaly stored in the file";
    for (int i = 0; i < 256; ++i)
        if (i != 13) {
            EXPECT_EQ(tf.table[4 * i + 3], i);
        }

    // Written again by volio and read back: the same voxels and table.
    Volume again = read_xvf(write_xvf(v));
    EXPECT_EQ(test::volume_sha256(again), test::volume_sha256(v));
    EXPECT_TRUE(same_spec(v.spec, again.spec));
}

// ---- the worked example of spec/XVF.md ---------------------------------------------

Bytes spec_example_bytes() {
    const auto path = test::samples_dir().parent_path() / "spec" / "XVF.md";
    std::ifstream in(path);
    EXPECT_TRUE(in.good()) << path;
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    const std::string begin = "<!-- worked-example-hex -->";
    auto a = text.find(begin);
    EXPECT_NE(a, std::string::npos);
    if (a == std::string::npos) return {};
    a = text.find("```", a);
    a = text.find('\n', a) + 1;
    const auto e = text.find("```", a);
    std::istringstream lines(text.substr(a, e - a));
    Bytes out;
    std::string line;
    while (std::getline(lines, line)) {
        std::istringstream tok(line);
        std::string offset, t;
        tok >> offset;  // the line's offset
        EXPECT_EQ(std::stoul(offset, nullptr, 16), out.size()) << line;
        while (tok >> t) {
            if (t.size() != 2 || !std::isxdigit(static_cast<unsigned char>(t[0])) ||
                !std::isxdigit(static_cast<unsigned char>(t[1])))
                break;  // the ASCII column
            out.push_back(std::byte(std::stoul(t, nullptr, 16)));
        }
    }
    return out;
}

// The volume of the example: 3x2x1 int16 CT numbers, a ramp TF, a 2x2 icon.
Volume spec_example_volume() {
    Spec s;
    s.dims = {3, 2, 1};
    s.type = SampleType::i16;
    s.reset_ranges();
    s.channels[0].name = "CT";
    s.channels[0].mapped = {-32768, 32767};
    s.spacing = {0.5, 0.5, 2.0};
    TransferFunction tf;
    tf.name = "bone";
    tf.widgets.push_back({"", Ramp{300.0f, 200.0f, true, 1.0f}});
    s.transfer_functions = {tf};
    Volume v = Volume::allocate(s);
    const std::int16_t hu[] = {-1024, -1024, -1024, 0, 100, 100};
    std::memcpy(v.frames[0].data(), hu, sizeof hu);
    auto icon = make_icon(v, 2);
    EXPECT_TRUE(icon.ok());
    if (icon.ok()) v.spec.icon = *icon;
    return v;
}

TEST(XvfBinary, SpecWorkedExample) {
    Volume v = spec_example_volume();
    EXPECT_EQ(v.spec.icon.rgba, (std::vector<std::uint8_t>{128, 128, 128, 255, 128, 128, 128, 255, 0, 0, 0, 255, 0, 0, 0, 255}));
    const Bytes written = write_xvf(v);
    const Bytes documented = spec_example_bytes();
    EXPECT_EQ(written.size(), documented.size());
    EXPECT_TRUE(written == documented) << "spec/XVF.md's worked example differs from the writer's output";
    Volume back = read_xvf(documented);
    EXPECT_TRUE(test::same_voxels(v, back));
    EXPECT_TRUE(same_spec(v.spec, back.spec));
}

}  // namespace
