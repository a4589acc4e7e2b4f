// Text XVF (Virvo's VERSION 2.0-4.0 keyword header): the writer's exact
// layout, round trips of every type, channel count, frame count and
// compression, hand-built files (big endian, VERSION 2.0, keyword variants),
// and that open() reads only the header while frames read independently.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "codecs/endian.h"
#include "codecs/rle.h"
#include "formats/xvf/xvf.h"
#include "test_support.h"
#include "volio/format.h"
#include "volio/source.h"

namespace {

using namespace volio;
using volio::test::pattern_volume;
using volio::test::same_voxels;

std::vector<std::byte> bytes_of(std::string_view s) {
    std::vector<std::byte> b(s.size());
    std::memcpy(b.data(), s.data(), s.size());
    return b;
}

void append(std::vector<std::byte>& b, std::string_view s) {
    const auto t = bytes_of(s);
    b.insert(b.end(), t.begin(), t.end());
}

void append_be(std::vector<std::byte>& b, std::uint64_t v, int bytes) {
    for (int i = bytes - 1; i >= 0; --i) b.push_back(std::byte((v >> (8 * i)) & 0xff));
}

std::vector<std::byte> write_xvf(const Volume& v, const FormatOptions& opts = {}) {
    auto w = xvf::make_text_writer();
    EXPECT_TRUE(w->configure(opts).ok());
    MemorySink sink;
    Status st = w->write(v, sink);
    EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().to_string());
    return sink.data();
}

std::string header_text(const std::vector<std::byte>& file) {
    std::string s(reinterpret_cast<const char*>(file.data()), file.size());
    auto e = s.find("VOXELDATA\n");
    auto i = s.find("ICON ");
    return s.substr(0, std::min(e, i));
}

struct Opened {
    std::unique_ptr<Source> src;
    std::unique_ptr<Reader> reader;
    Result<Spec> spec = Error{};
};

Opened open_xvf(const std::vector<std::byte>& bytes, const Limits& lim = {}) {
    Opened o;
    o.src = memory_source(bytes, "t.xvf");
    o.reader = xvf::make_text_reader();
    o.spec = o.reader->open(*o.src, lim);
    return o;
}

Result<Volume> read_xvf(const std::vector<std::byte>& bytes) {
    Opened o = open_xvf(bytes);
    if (!o.spec.ok()) return o.spec.take_error();
    Volume v = Volume::allocate(*o.spec);
    for (std::uint64_t f = 0; f < v.spec.frames; ++f) {
        Status st = o.reader->read_frame(f, v.frames[f].bytes());
        if (!st.ok()) return st.take_error();
    }
    return v;
}

bool has_note(const Reader& r, const std::string& code) {
    for (const auto& n : r.notes())
        if (n.code == code) return true;
    return false;
}

// Runs of equal voxels in every other frame, so RLE has something to do.
void add_runs(Volume& v) {
    for (std::size_t f = 0; f < v.frames.size(); f += 2) {
        auto b = v.frames[f].bytes();
        const std::size_t bpv = v.spec.bytes_per_voxel();
        for (std::size_t i = 0; i + bpv <= b.size(); i += bpv)
            if ((i / bpv) % 16 < 12) std::memcpy(b.data() + i, b.data() + (i / bpv / 16) * 16 * bpv, bpv);
    }
}

TEST(XvfText, WriterLayoutIsVirvosVersion4) {
    Volume v = pattern_volume(3, 2, 2, 1, 2, SampleType::u16);
    v.spec.spacing = {0.5, 1.25, 0.1};
    v.spec.position = {1.5, -2, 1e-7};
    v.spec.frame_duration = 0.25;
    v.spec.channels[0].name = "density";
    for (auto& c : v.spec.channels) c.mapped = Range{-1024, 3071};
    TransferFunction tf;
    tf.colors.push_back({0.5f, Rgb{0.0f, 1.0f, 0.0f}});
    v.spec.transfer_functions = {tf, TransferFunction{}};
    const std::string h = header_text(write_xvf(v));
    const std::string endian = endian::host_is_little ? "LITTLE" : "BIG";
    EXPECT_EQ(h,
              "XVF\nVERSION 4.0\nVOXELS 3 2 2\nTIMESTEPS 1\nBPC 2\nCHANNELS 2\nDIST 0.5 1.25 0.1\n"
              "ENDIAN " + endian + "\nDTIME 0.25\nMINMAX -1024 3071\nZOOMRANGE -1024 3071\n"
              "RANGE -1024 3071\nPOS 1.5 -2 1e-07\nCHANNELNAMES density UNNAMED\nTF 0\n"
              "TF_COLOR UNNAMED 0.5 0.5 0.5 0 1 0\nTF 1\n");
}

TEST(XvfText, RoundTripsEveryTypeChannelsFramesAndCompression) {
    for (SampleType t : {SampleType::u8, SampleType::u16, SampleType::f32})
        for (std::uint32_t ch = 1; ch <= 4; ++ch)
            for (std::uint64_t frames : {1u, 3u, 8u})
                for (const char* comp : {"rle", "none"}) {
                    SCOPED_TRACE(std::string(sample_type_name(t)) + " ch " + std::to_string(ch) + " frames " +
                                 std::to_string(frames) + " " + comp);
                    Volume v = pattern_volume(5, 4, 3, frames, ch, t, ch * 7 + static_cast<unsigned>(frames));
                    add_runs(v);
                    v.spec.spacing = {0.1, 0.2, 0.30000001};
                    v.spec.position = {-1.0 / 3, 2.0 / 3, 1e300};
                    v.spec.frame_duration = 0.1;
                    for (std::uint32_t c = 0; c < ch; ++c) v.spec.channels[c].name = c % 2 ? "" : "c" + std::to_string(c);
                    for (auto& c : v.spec.channels) {
                        if (t == SampleType::f32) c.range = Range{-0.123456789, 3.75};
                        else c.mapped = Range{-0.1, 0.7};
                    }
                    const auto file = write_xvf(v, {{"compression", comp}, {"flavor", "virvo"}});
                    Opened o = open_xvf(file);
                    ASSERT_TRUE(o.spec.ok()) << o.spec.error().to_string();
                    const Spec& s = *o.spec;
                    EXPECT_EQ(s.compression, std::string(comp) == "none" ? "none" : "rle");
                    EXPECT_EQ(s.spacing, v.spec.spacing);
                    EXPECT_EQ(s.position, v.spec.position);
                    EXPECT_EQ(s.frame_duration, v.spec.frame_duration);
                    EXPECT_EQ(s.channels, v.spec.channels);
                    auto back = read_xvf(file);
                    ASSERT_TRUE(back.ok()) << back.error().to_string();
                    EXPECT_TRUE(same_voxels(v, *back));
                    EXPECT_TRUE(o.reader->notes().empty());
                }
}

TEST(XvfText, TransferFunctionsAndIconRoundTripExactly) {
    for (SampleType type : {SampleType::u8, SampleType::u16, SampleType::f32}) {
        SCOPED_TRACE(sample_type_name(type));
        Volume v = pattern_volume(4, 4, 4, 1, 2, type);
        TransferFunction a;
        a.interpolation = ColorSpace::hsv;
        a.discrete_colors = 5;
        a.colors = {{0.0f, Rgb{0.1f, 0.2f, 0.3f}}, {1.0f, Rgb{0.9f, 0.8f, 0.7f}}};
        a.widgets.push_back({"p", Peak{0.3f, 0.05f, 0.2f, 0.7f, Rgb{1.0f, 0.5f, 0.25f}}});
        a.widgets.push_back({"r", Ramp{0.6f, 0.3f, true, 0.9f}});
        a.widgets.push_back({"d", Ramp{0.2f, 0.1f, false, 0.4f}});
        a.widgets.push_back({"b", Bell{0.8f, 0.1f, 1.7f, std::nullopt}});
        a.widgets.push_back({"s", Blank{0.45f, 0.01f}});
        Custom c;
        c.pos = 0.123f;
        c.width = 0.2f;
        c.points = {{-0.05f, 0.5f}, {0.05f, 0.25f}};
        a.widgets.push_back({"c", c});
        TransferFunction b;
        b.widgets.push_back({"", Bell{0.5f, 0.3f, virvo_bell_peak(1.0f, 0.3f), Rgb{0.0f, 0.0f, 1.0f}}});
        v.spec.transfer_functions = {a, b};
        // TF domain 0..100 (mapped range; float data: value range): the ramps' plateaus reach past it.
        for (auto& ch : v.spec.channels) (type == SampleType::f32 ? ch.range : ch.mapped) = Range{0, 100};
        v.spec.icon.size = 8;
        for (int i = 0; i < 8 * 8 * 4; ++i) v.spec.icon.rgba.push_back(static_cast<std::uint8_t>(i < 128 ? 9 : i));
        const auto file = write_xvf(v);
        Opened o = open_xvf(file);
        ASSERT_TRUE(o.spec.ok()) << o.spec.error().to_string();
        EXPECT_EQ(o.spec->transfer_functions, v.spec.transfer_functions);
        EXPECT_EQ(o.spec->icon, v.spec.icon);
        // Virvo sees pyramids: the ascending ramp's plateau runs past 100.
        const std::string text(reinterpret_cast<const char*>(file.data()), file.size());
        EXPECT_NE(text.find("# volio: ramp pos 0.6 width 0.3 ascending 1 opacity 0.9\nTF_PYRAMID r 100.375 "),
                  std::string::npos);
    }
}

TEST(XvfText, IconOnlyWhenTheVolumeHasOne) {
    Volume v = pattern_volume(2, 2, 2, 1, 1, SampleType::u8);
    std::string text;
    {
        const auto f = write_xvf(v);
        text.assign(reinterpret_cast<const char*>(f.data()), f.size());
    }
    EXPECT_EQ(text.find("ICON"), std::string::npos);
    // A flat icon is RLE'd (u64 BE length), a noisy one stored raw (length 0).
    for (bool flat : {true, false}) {
        v.spec.icon.size = 4;
        v.spec.icon.rgba.clear();
        for (int i = 0; i < 64; ++i) v.spec.icon.rgba.push_back(static_cast<std::uint8_t>(flat ? 200 : i * 37));
        const auto f = write_xvf(v);
        const std::string s(reinterpret_cast<const char*>(f.data()), f.size());
        const auto at = s.find("ICON 4 4\n");
        ASSERT_NE(at, std::string::npos);
        const std::uint64_t len = endian::load_be64(f.data() + at + 9);
        if (flat) EXPECT_EQ(len, 5u);  // one repeat run of 16 pixels: 0x8e + RGBA
        else EXPECT_EQ(len, 0u);
        auto back = open_xvf(f);
        ASSERT_TRUE(back.spec.ok()) << back.spec.error().to_string();
        EXPECT_EQ(back.spec->icon, v.spec.icon);
    }
}

// Collects the output like a pipe: no seeking back, so frames are encoded whole.
class PipeSink final : public Sink {
public:
    const std::string& name() const override { return name_; }
    Status write(std::span<const std::byte> b) override {
        data.insert(data.end(), b.begin(), b.end());
        return Status::success();
    }
    using Sink::write;
    std::uint64_t written() const override { return data.size(); }
    std::vector<std::byte> data;

private:
    std::string name_ = "<pipe>";
};

// Frames of more than a part go out a part at a time into a seekable output;
// the file is byte for byte the one made by encoding every frame whole (the
// writer's layout before streaming): header, then per frame the u64 length and
// rle::encode of the frame, or 0 and the raw frame when the code is longer.
TEST(XvfText, StreamedFramesAreTheBytesOfWholeFrameEncoding) {
    std::vector<Volume> volumes;
    volumes.push_back(pattern_volume(128, 128, 72, 2, 1, SampleType::u8, 1));   // 1.2 MB frames
    volumes.push_back(pattern_volume(100, 90, 40, 1, 2, SampleType::u16, 2));   // 4-byte voxels, 1.4 MB
    volumes.push_back(pattern_volume(64, 64, 40, 3, 3, SampleType::f32, 3));    // 12-byte voxels, 2 MB
    volumes.push_back(pattern_volume(256, 256, 40, 1, 1, SampleType::u8, 4));   // 2.6 MB
    for (auto& v : volumes) add_runs(v);  // frame 0 (and 2) RLE; frame 1 noise, raw
    for (std::size_t k = 0; k < volumes.size(); ++k) {
        SCOPED_TRACE("volume " + std::to_string(k));
        const Volume& v = volumes[k];
        const auto streamed = write_xvf(v);
        auto w = xvf::make_text_writer();
        PipeSink pipe;
        ASSERT_TRUE(w->write(v, pipe).ok());
        EXPECT_EQ(streamed, pipe.data);
        const std::string text(reinterpret_cast<const char*>(streamed.data()), streamed.size());
        std::vector<std::byte> expected(streamed.begin(), streamed.begin() + text.find("VOXELDATA\n") + 10);
        for (std::uint64_t f = 0; f < v.spec.frames; ++f) {
            const auto raw = v.frames[f].bytes();
            auto enc = rle::encode(raw, v.spec.bytes_per_voxel(), raw.size());
            append_be(expected, enc ? enc->size() : 0, 8);
            if (enc) expected.insert(expected.end(), enc->begin(), enc->end());
            else expected.insert(expected.end(), raw.begin(), raw.end());
        }
        EXPECT_EQ(streamed, expected);
        auto back = read_xvf(streamed);
        ASSERT_TRUE(back.ok()) << back.error().to_string();
        EXPECT_TRUE(same_voxels(v, *back));
    }
}

// Virvo stores RLE when it is not longer than the raw frame: a tie is RLE.
// Pairs of equal bytes, each pair unlike the next, encode to exactly their size.
TEST(XvfText, RleWhenNotLongerThanRaw) {
    for (std::uint64_t ny : {4u, 1030u}) {  // whole, and streamed (1 MiB + a bit)
        SCOPED_TRACE(ny);
        Volume v = pattern_volume(1024, ny, 1, 1, 1, SampleType::u8);
        auto b = v.frames[0].bytes();
        for (std::size_t i = 0; i < b.size(); ++i) b[i] = std::byte((i / 2) % 251);
        const auto f = write_xvf(v);
        const std::string s(reinterpret_cast<const char*>(f.data()), f.size());
        const auto at = s.find("VOXELDATA\n") + 10;
        EXPECT_EQ(endian::load_be64(f.data() + at), b.size());
        ASSERT_EQ(f.size(), at + 8 + b.size());
        EXPECT_EQ(f[at + 8], std::byte{128});  // a repeat of two
        auto back = read_xvf(f);
        ASSERT_TRUE(back.ok()) << back.error().to_string();
        EXPECT_TRUE(same_voxels(v, *back));
    }
}

TEST(XvfText, RawWhenRleIsLonger) {
    Volume v = pattern_volume(16, 16, 4, 2, 1, SampleType::u8);  // noise
    const auto f = write_xvf(v);
    const std::string s(reinterpret_cast<const char*>(f.data()), f.size());
    const auto at = s.find("VOXELDATA\n") + 10;
    EXPECT_EQ(endian::load_be64(f.data() + at), 0u);
    EXPECT_EQ(f.size(), at + 2 * (8 + 1024));
}

// Builds a text XVF by hand: header lines, then frames with the given prefix width.
std::vector<std::byte> hand_file(const std::string& header, const std::vector<std::vector<std::byte>>& frames,
                                 int prefix = 8, bool rle = false, std::size_t symbol = 1) {
    std::vector<std::byte> b = bytes_of(header);
    append(b, "VOXELDATA\n");
    for (const auto& fr : frames) {
        if (rle) {
            auto enc = rle::encode(fr, symbol, fr.size());
            append_be(b, enc->size(), prefix);
            b.insert(b.end(), enc->begin(), enc->end());
        } else {
            append_be(b, 0, prefix);
            b.insert(b.end(), fr.begin(), fr.end());
        }
    }
    return b;
}

TEST(XvfText, BigEndianFilesAreConvertedToHostOrder) {
    // uint16 1..8 and float32 values stored big endian, with ENDIAN BIG and with no ENDIAN line.
    // Pairs of equal values, so that RLE shrinks the frames too.
    std::vector<std::byte> be16, be32;
    auto u16_at = [](int i) { return (i / 2 + 1) * 257 + 1; };
    for (int i = 0; i < 8; ++i) append_be(be16, static_cast<std::uint64_t>(u16_at(i)), 2);
    const float fv[8] = {0.5f, 0.5f, 3e-5f, 3e-5f, -0.0f, -0.0f, 0.1f, 0.1f};
    for (float x : fv) append_be(be32, std::bit_cast<std::uint32_t>(x), 4);
    for (const char* endian : {"ENDIAN BIG\n", "", "endian big\n"}) {
        for (bool rle : {false, true}) {
            auto f16 = hand_file(std::string("XVF\nVERSION 4.0\nVOXELS 2 2 2\nBPC 2\n") + endian, {be16}, 8, rle, 2);
            auto v16 = read_xvf(f16);
            ASSERT_TRUE(v16.ok()) << v16.error().to_string();
            auto s16 = v16->samples<std::uint16_t>(0);
            for (int i = 0; i < 8; ++i) EXPECT_EQ(s16[i], u16_at(i));
            auto f32 = hand_file(std::string("XVF\nVOXELS 2 2 2\nBPC 4\n") + endian, {be32}, 8, rle, 4);
            auto v32 = read_xvf(f32);
            ASSERT_TRUE(v32.ok()) << v32.error().to_string();
            auto s32 = v32->samples<float>(0);
            for (int i = 0; i < 8; ++i) EXPECT_EQ(std::bit_cast<std::uint32_t>(s32[i]), std::bit_cast<std::uint32_t>(fv[i]));
        }
    }
    // The same values little endian with ENDIAN LITTLE.
    std::vector<std::byte> le16;
    for (int i = 1; i <= 8; ++i) {
        le16.push_back(std::byte((i * 257 + 1) & 0xff));
        le16.push_back(std::byte((i * 257 + 1) >> 8));
    }
    auto v = read_xvf(hand_file("XVF\nVOXELS 2 2 2\nBPC 2\nENDIAN LITTLE\n", {le16}));
    ASSERT_TRUE(v.ok());
    EXPECT_EQ(v->samples<std::uint16_t>(0)[7], 8 * 257 + 1);
}

TEST(XvfText, Version2HasU32LengthsForFramesAndIcon) {
    std::vector<std::byte> b = bytes_of("XVF\nVERSION 2.0\nVOXELS 4 1 1\nTIMESTEPS 2\nICON 1 1\n");
    append_be(b, 0, 4);  // raw icon
    for (int i = 0; i < 4; ++i) b.push_back(std::byte(10 + i));
    append(b, "VOXELDATA\n");
    append_be(b, 0, 4);
    for (int i = 0; i < 4; ++i) b.push_back(std::byte(i));
    append_be(b, 2, 4);  // RLE: 4 x 9
    b.push_back(std::byte(0x82));
    b.push_back(std::byte(9));
    auto v = read_xvf(b);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(v->spec.icon.rgba, (std::vector<std::uint8_t>{10, 11, 12, 13}));
    EXPECT_EQ(v->samples<std::uint8_t>(0)[3], 3);
    EXPECT_EQ(v->samples<std::uint8_t>(1)[0], 9);
    // Any other version has u64 lengths; no VERSION line means 4.0.
    for (const char* ver : {"VERSION 3.0\n", "VERSION 4.0\n", ""}) {
        std::vector<std::byte> f = bytes_of(std::string("XVF\n") + ver + "VOXELS 2 1 1\nVOXELDATA\n");
        append_be(f, 0, 8);
        f.push_back(std::byte(1));
        f.push_back(std::byte(2));
        auto r = read_xvf(f);
        ASSERT_TRUE(r.ok()) << ver << r.error().to_string();
        EXPECT_EQ(r->samples<std::uint8_t>(0)[1], 2);
    }
}

TEST(XvfText, KeywordsCommentsAndDefaults) {
    const auto f = hand_file(
        "XVF  # extended volume file\n"
        "voxels 2 1 1   # lower case works\n"
        "Channels 3\n"
        "\n"
        "MinMax 0 10\n"
        "RANGE 2 4\n"
        "ChannelNames Red UNNAMED blue\n"
        "ZOOMRANGE 0 10\n"
        "VOL_ORG 7\n"
        "12 34\n"
        "DIST 0.5 0.25 2\r\n"
        "POS 1 2 3\n"
        "DTIME -0.5\n",
        {std::vector<std::byte>(6, std::byte{1})});
    Opened o = open_xvf(f);
    ASSERT_TRUE(o.spec.ok()) << o.spec.error().to_string();
    const Spec& s = *o.spec;
    EXPECT_EQ(s.frames, 1u);
    EXPECT_EQ(s.type, SampleType::u8);
    ASSERT_EQ(s.channels.size(), 3u);
    EXPECT_EQ(s.channels[0].name, "Red");
    EXPECT_EQ(s.channels[1].name, "");
    EXPECT_EQ(s.channels[2].name, "blue");
    for (const auto& c : s.channels) {
        EXPECT_EQ(c.mapped, (Range{0, 10}));
        // RANGE 2..4 in mapped units = samples 51..102.
        EXPECT_EQ(c.range, (Range{51, 102}));
    }
    EXPECT_EQ(s.spacing, (std::array<double, 3>{0.5, 0.25, 2}));
    EXPECT_EQ(s.position, (std::array<double, 3>{1, 2, 3}));
    EXPECT_EQ(s.frame_duration, -0.5);
    EXPECT_TRUE(s.transfer_functions.empty());
    EXPECT_TRUE(has_note(*o.reader, "unknown-keyword"));  // VOL_ORG
    EXPECT_TRUE(has_note(*o.reader, "not-a-keyword"));    // 12 34
    EXPECT_EQ(o.reader->notes().size(), 2u);              // ZOOMRANGE is silent
}

TEST(XvfText, FloatDataKeepsRangeAndMapping) {
    const auto f = hand_file("XVF\nVOXELS 1 1 1\nBPC 4\nMINMAX 0 1\nRANGE -2.49602 2.49541\nENDIAN LITTLE\n",
                             {std::vector<std::byte>(4, std::byte{0})});
    Opened o = open_xvf(f);
    ASSERT_TRUE(o.spec.ok());
    EXPECT_EQ(o.spec->type, SampleType::f32);
    EXPECT_EQ(o.spec->channels[0].range, (Range{-2.49602, 2.49541}));
    EXPECT_EQ(o.spec->channels[0].mapped, (Range{0, 1}));
}

TEST(XvfText, WidgetsWithoutTfLineGoToTf0) {
    const auto f = hand_file(
        "XVF\nVERSION 2.0\nVOXELS 1 1 1\n"
        "TF_COLOR c 0 0.5 0.5 1 0 0\n"
        "TF_PYRAMID p 0.5 0.5 0.5 0.4 1 1 0.2 1 1 1 1 1 0 1\n"
        "TF_SKIP s 0.5 0.5 0.5 0.1 1 1\n",
        {std::vector<std::byte>(1, std::byte{0})}, 4);
    Opened o = open_xvf(f);
    ASSERT_TRUE(o.spec.ok()) << o.spec.error().to_string();
    ASSERT_EQ(o.spec->transfer_functions.size(), 1u);
    EXPECT_EQ(o.spec->transfer_functions[0].colors.size(), 1u);
    EXPECT_EQ(o.spec->transfer_functions[0].widgets.size(), 2u);
}

TEST(XvfText, TfNumbersMustFollowInOrder) {
    auto ok = open_xvf(hand_file("XVF\nVOXELS 1 1 1\nTF 0\nTF 1\nTF 1\nTF_SKIP s 0 0 0 1 1 1\n",
                                 {std::vector<std::byte>(1)}));
    ASSERT_TRUE(ok.spec.ok());
    EXPECT_EQ(ok.spec->transfer_functions.size(), 2u);
    auto bad = open_xvf(hand_file("XVF\nVOXELS 1 1 1\nTF 0\nTF 3\n", {std::vector<std::byte>(1)}));
    ASSERT_FALSE(bad.spec.ok());
    EXPECT_EQ(bad.spec.error().code, Errc::corrupt);
    EXPECT_NE(bad.spec.error().message.find("line 4"), std::string::npos) << bad.spec.error().message;
}

TEST(XvfText, HeaderErrors) {
    auto err = [](const std::string& header) {
        auto o = open_xvf(hand_file(header, {std::vector<std::byte>(64)}));
        EXPECT_FALSE(o.spec.ok()) << header;
        return o.spec.ok() ? Error{} : o.spec.error();
    };
    EXPECT_NE(err("XVF\nBPC 1\n").message.find("no VOXELS"), std::string::npos);
    EXPECT_NE(err("XVF\nVOXELS 2 2 2\nBPC 3\n").message.find("BPC 3"), std::string::npos);
    EXPECT_EQ(err("XVF\nVOXELS 2 2 2\nBPC 8\n").code, Errc::corrupt);
    EXPECT_NE(err("XVF\nVOXELS 2 2\n").message.find("VOXELS needs 3"), std::string::npos);
    EXPECT_NE(err("XVF\nVOXELS 2 -2 2\n").message.find("whole number"), std::string::npos);
    EXPECT_NE(err("XVF\nVOXELS 2 2 2\nDIST 1 x 1\n").message.find("not a finite number"), std::string::npos);
    EXPECT_EQ(err("XVF\nVERSION 5.0\nVOXELS 2 2 2\n").code, Errc::unsupported);
    EXPECT_EQ(err("XVF\nVOXELS 2 2 2\nCHANNELS 0\n").code, Errc::corrupt);
    EXPECT_EQ(err("XVF\nVOXELS 2 2 2\nCHANNELS 100000\n").code, Errc::limit_exceeded);
    EXPECT_EQ(err("XVF\nVOXELS 2 2 2\nTIMESTEPS 0\n").code, Errc::corrupt);
    EXPECT_EQ(err("XVF\nVOXELS 0 2 2\n").code, Errc::corrupt);
    EXPECT_NE(err("XVF\nVOXELS 2 2 2\nTF_BELL b 1 2\n").message.find("TF_BELL"), std::string::npos);
    auto not_xvf = open_xvf(bytes_of("VIRVO-XVF\0\0"));
    ASSERT_FALSE(not_xvf.spec.ok());
    EXPECT_EQ(not_xvf.spec.error().code, Errc::corrupt);
    auto no_data = open_xvf(bytes_of("XVF\nVOXELS 1 1 1\n"));
    ASSERT_FALSE(no_data.spec.ok());
    EXPECT_NE(no_data.spec.error().message.find("without a VOXELDATA"), std::string::npos);
}

TEST(XvfText, TrailingBytesAreANote) {
    auto f = hand_file("XVF\nVOXELS 1 1 1\n", {std::vector<std::byte>(1)});
    f.push_back(std::byte{0});
    Opened o = open_xvf(f);
    ASSERT_TRUE(o.spec.ok());
    EXPECT_TRUE(has_note(*o.reader, "trailing-bytes"));
}

// A source that records which bytes were read and offers no memory view.
class RecordingSource final : public Source {
public:
    explicit RecordingSource(std::vector<std::byte> b) : inner_(), bytes_(std::move(b)) {
        inner_ = memory_source(bytes_, "rec.xvf");
    }
    const std::string& name() const override { return inner_->name(); }
    std::uint64_t size() const override { return inner_->size(); }
    Status read_exact(std::uint64_t off, std::span<std::byte> out, const char* what) const override {
        record(off, out.size());
        return inner_->read_exact(off, out, what);
    }
    Result<std::size_t> read_some(std::uint64_t off, std::span<std::byte> out) const override {
        record(off, out.size());
        return inner_->read_some(off, out);
    }
    void clear() { ranges_.clear(); }
    // Bytes read inside [a, b).
    std::uint64_t read_in(std::uint64_t a, std::uint64_t b) const {
        std::uint64_t n = 0;
        for (auto [o, len] : ranges_) {
            const std::uint64_t lo = std::max(o, a), hi = std::min(o + len, b);
            if (hi > lo) n += hi - lo;
        }
        return n;
    }

private:
    void record(std::uint64_t off, std::size_t n) const { ranges_.push_back({off, n}); }
    std::unique_ptr<Source> inner_;
    std::vector<std::byte> bytes_;
    mutable std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges_;
};

TEST(XvfText, OpenReadsNoVoxelsAndFramesAreIndependent) {
    for (const char* comp : {"rle", "none"}) {
        Volume v = pattern_volume(64, 64, 16, 4, 1, SampleType::u8);
        add_runs(v);
        const auto file = write_xvf(v, {{"compression", comp}});
        const std::string text(reinterpret_cast<const char*>(file.data()), file.size());
        const std::uint64_t data = text.find("VOXELDATA\n") + 10;
        // Where each frame's bytes are: walk the prefixes here too.
        std::vector<std::pair<std::uint64_t, std::uint64_t>> at;
        for (std::uint64_t p = data, f = 0; f < 4; ++f) {
            std::uint64_t len = endian::load_be64(file.data() + p);
            std::uint64_t n = len ? len : v.spec.bytes_per_frame();
            at.push_back({p + 8, p + 8 + n});
            p += 8 + n;
        }
        RecordingSource src(file);
        auto r = xvf::make_text_reader();
        auto s = r->open(src, Limits{});
        ASSERT_TRUE(s.ok()) << s.error().to_string();
        // The header is read in small chunks: little beyond it, nothing of later frames.
        EXPECT_LE(src.read_in(at[0].first, at[0].second), 1024u) << comp;
        for (std::size_t f = 1; f < 4; ++f) EXPECT_EQ(src.read_in(at[f].first, at[f].second), 0u) << comp;
        std::vector<std::byte> out(s->bytes_per_frame());
        for (std::uint64_t k = 0; k < 4; ++k) {
            src.clear();
            ASSERT_TRUE(r->read_frame(k, out).ok());
            EXPECT_EQ(0, std::memcmp(out.data(), v.frames[k].data(), out.size()));
            for (std::uint64_t f = 0; f < 4; ++f)
                if (f != k) {
                    EXPECT_EQ(src.read_in(at[f].first, at[f].second), 0u) << "frame " << k << " read frame " << f;
                }
        }
        // Slices: raw frames read only what is asked.
        std::vector<std::byte> slices(2 * s->bytes_per_slice());
        src.clear();
        ASSERT_TRUE(r->read_slices(3, 5, 7, slices).ok());
        EXPECT_EQ(0, std::memcmp(slices.data(), v.frames[3].data() + 5 * s->bytes_per_slice(), slices.size()));
    }
}

TEST(XvfText, ConfigureOptions) {
    auto w = xvf::make_text_writer();
    EXPECT_TRUE(w->configure({{"compression", "rle"}, {"flavor", "virvo"}, {"compression", "none"}}).ok());
    Status bad_key = w->configure({{"level", "9"}});
    ASSERT_FALSE(bad_key.ok());
    EXPECT_EQ(bad_key.error().code, Errc::usage);
    EXPECT_NE(bad_key.error().message.find("level"), std::string::npos);
    Status bad_value = w->configure({{"compression", "zlib"}});
    ASSERT_FALSE(bad_value.ok());
    EXPECT_EQ(bad_value.error().code, Errc::usage);
    EXPECT_NE(bad_value.error().message.find("zlib"), std::string::npos);
    EXPECT_EQ(w->configure({{"flavor", "volio"}}).error().code, Errc::usage);
}

TEST(XvfText, AcceptsOnlyVirvoTypesAndWidgetTfs) {
    auto w = xvf::make_text_writer();
    for (SampleType t : all_sample_types) {
        Spec s = pattern_volume(1, 1, 1, 1, 1, t).spec;
        Status st = w->accepts(s);
        if (t == SampleType::u8 || t == SampleType::u16 || t == SampleType::f32) {
            EXPECT_TRUE(st.ok()) << sample_type_name(t);
        } else {
            ASSERT_FALSE(st.ok()) << sample_type_name(t);
            EXPECT_EQ(st.error().code, Errc::unsupported);
            EXPECT_NE(st.error().message.find("--type"), std::string::npos);
        }
    }
    Spec s = pattern_volume(1, 1, 1, 1, 1, SampleType::u8).spec;
    TransferFunction table;
    table.table.assign(1024, 1);
    s.transfer_functions = {TransferFunction{}, table};
    Status st = w->accepts(s);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::unsupported);
    EXPECT_NE(st.error().message.find("--tf-clear"), std::string::npos);
    // Numbers Virvo (and volio) could not read back.
    Spec nan = pattern_volume(1, 1, 1, 1, 1, SampleType::u8).spec;
    nan.spacing[1] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(w->accepts(nan).error().code, Errc::unsupported);
    Spec inf_tf = pattern_volume(1, 1, 1, 1, 1, SampleType::u8).spec;
    TransferFunction t;
    t.widgets.push_back({"", Blank{std::numeric_limits<float>::infinity(), 0.1f}});
    inf_tf.transfer_functions = {t};
    EXPECT_EQ(w->accepts(inf_tf).error().code, Errc::unsupported);
}

}  // namespace
