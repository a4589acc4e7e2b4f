// AVF (libvolio/src/formats/avf, spec/AVF.md): round trips, the writer's exact
// text, the parser's accepted spellings, its errors, and Virvo's corpus files.
#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "formats/avf/avf.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

using namespace volio;
using test::pattern_volume;
using test::same_voxels;

std::span<const std::byte> bytes_of(const std::string& s) {
    return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

std::string text_of(const MemorySink& sink) {
    return std::string(reinterpret_cast<const char*>(sink.data().data()), sink.data().size());
}

std::string write_text(const Volume& v) {
    MemorySink sink;
    Status st = avf::make_writer()->write(v, sink);
    EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().to_string());
    return text_of(sink);
}

// Reads a whole AVF text through the reader (memory source). The reader
// (and its notes) are handed back through `reader_out` when asked.
Result<Volume> read_text(const std::string& text, const Limits& limits = {},
                         std::unique_ptr<Reader>* reader_out = nullptr) {
    auto src = memory_source(bytes_of(text), "t.avf");
    auto reader = avf::make_reader();
    auto spec = reader->open(*src, limits);
    if (!spec) return spec.take_error();
    Volume v = Volume::allocate(*spec);
    for (std::uint64_t f = 0; f < spec->frames; ++f) {
        Status st = reader->read_frame(f, v.frames[f].bytes());
        if (!st) return st.take_error();
    }
    if (reader_out) *reader_out = std::move(reader);
    return v;
}

Error read_error(const std::string& text, const Limits& limits = {}) {
    auto v = read_text(text, limits);
    EXPECT_FALSE(v.ok()) << "expected an error";
    return v.ok() ? Error{} : v.error();
}

bool contains(const std::string& hay, const std::string& needle) {
    return hay.find(needle) != std::string::npos;
}

// A Source that is not in memory and hands out at most `step` bytes per read,
// so every token and comment crosses read boundaries.
class TrickleSource final : public Source {
public:
    TrickleSource(std::string text, std::size_t step) : text_(std::move(text)), step_(step) {}
    const std::string& name() const override { return name_; }
    std::uint64_t size() const override { return text_.size(); }
    Status read_exact(std::uint64_t offset, std::span<std::byte> out, const char*) const override {
        if (offset + out.size() > text_.size()) return error(Errc::corrupt, offset, "short");
        std::memcpy(out.data(), text_.data() + offset, out.size());
        return Status::success();
    }
    Result<std::size_t> read_some(std::uint64_t offset, std::span<std::byte> out) const override {
        if (offset >= text_.size()) return std::size_t{0};
        std::size_t n = std::min({out.size(), step_, text_.size() - static_cast<std::size_t>(offset)});
        std::memcpy(out.data(), text_.data() + offset, n);
        bytes_read += n;
        return n;
    }
    mutable std::uint64_t bytes_read = 0;

private:
    std::string text_, name_ = "trickle.avf";
    std::size_t step_;
};

// Records the size of every write.
class RecordingSink final : public Sink {
public:
    const std::string& name() const override { return name_; }
    Status write(std::span<const std::byte> b) override {
        sizes.push_back(b.size());
        total += b.size();
        return Status::success();
    }
    using Sink::write;
    std::uint64_t written() const override { return total; }
    std::vector<std::size_t> sizes;
    std::uint64_t total = 0;

private:
    std::string name_ = "<rec>";
};

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

// ---------------------------------------------------------------------------
// Round trips

TEST(Avf, RoundTripInMemoryAllTypesChannelsFrames) {
    for (SampleType t : {SampleType::u8, SampleType::u16, SampleType::f32})
        for (std::uint32_t ch = 1; ch <= 4; ++ch)
            for (std::uint64_t fr = 1; fr <= 4; ++fr) {
                SCOPED_TRACE(std::string(sample_type_name(t)) + " ch=" + std::to_string(ch) +
                             " frames=" + std::to_string(fr));
                Volume v = pattern_volume(7, 5, 3, fr, ch, t, ch * 10 + static_cast<std::uint32_t>(fr));
                auto back = read_text(write_text(v));
                ASSERT_TRUE(back.ok()) << back.error().to_string();
                EXPECT_TRUE(same_voxels(v, *back));
                EXPECT_EQ(back->spec.compression, "text");
            }
}

TEST(Avf, RoundTripThroughFiles) {
    test::TempDir tmp;
    for (SampleType t : {SampleType::u8, SampleType::u16, SampleType::f32}) {
        Volume v = pattern_volume(9, 4, 6, 3, 2, t, 77);
        const std::string path = (tmp / (std::string("v_") + sample_type_name(t) + ".avf")).string();
        ASSERT_TRUE(volio::write(v, path).ok());
        auto ov = volio::open(path);
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(ov->format->name, "avf");
        auto back = ov->read_all();
        ASSERT_TRUE(back.ok()) << back.error().to_string();
        EXPECT_TRUE(same_voxels(v, *back));
        EXPECT_TRUE(ov->reader->notes().empty());
    }
}

TEST(Avf, FloatSpecialsRoundTripBitExact) {
    const float specials[] = {std::numeric_limits<float>::quiet_NaN(),
                              -std::numeric_limits<float>::quiet_NaN(),
                              std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(),
                              std::numeric_limits<float>::denorm_min(),
                              -std::numeric_limits<float>::denorm_min(),
                              1e-40f,
                              std::numeric_limits<float>::min(),
                              std::numeric_limits<float>::max(),
                              -std::numeric_limits<float>::max(),
                              -0.0f,
                              0.0f,
                              0.1f,
                              16777217.0f,
                              3.14159274f,
                              -1.0e-10f};
    constexpr std::size_t n = sizeof specials / sizeof specials[0];
    Spec s;
    s.dims = {n, 1, 1};
    s.type = SampleType::f32;
    s.set_channels(1);
    s.reset_ranges();
    Volume v = Volume::allocate(s);
    std::memcpy(v.frames[0].data(), specials, sizeof specials);
    const std::string text = write_text(v);
    EXPECT_TRUE(contains(text, "\nnan -nan inf -inf 1e-45 -1e-45 "));
    EXPECT_TRUE(contains(text, " -0 0 0.1 "));
    auto back = read_text(text);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    auto got = back->samples<float>(0);
    for (std::size_t i = 0; i < n; ++i)
        EXPECT_EQ(bits(got[i]), bits(specials[i])) << "sample " << i;
}

TEST(Avf, HeaderFactsRoundTrip) {
    Volume v = pattern_volume(3, 2, 2, 2, 2, SampleType::u16, 5);
    v.spec.spacing = {0.5, 1.25, 3.0};
    v.spec.position = {1.5, -2.0, 1e-7};
    v.spec.frame_duration = 0.1;
    for (auto& c : v.spec.channels) c.mapped = Range{-1.0, 2.5};
    auto back = read_text(write_text(v));
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    const Spec& s = back->spec;
    EXPECT_EQ(s.dims, (std::array<std::uint64_t, 3>{3, 2, 2}));
    EXPECT_EQ(s.frames, 2u);
    EXPECT_EQ(s.type, SampleType::u16);
    EXPECT_EQ(s.spacing, (std::array<double, 3>{0.5, 1.25, 3.0}));
    EXPECT_EQ(s.position, (std::array<double, 3>{1.5, -2.0, 1e-7}));
    EXPECT_EQ(s.frame_duration, 0.1);
    ASSERT_EQ(s.channels.size(), 2u);
    for (const auto& c : s.channels) {
        EXPECT_EQ(c.mapped, (Range{-1.0, 2.5}));
        EXPECT_EQ(c.range, (Range{0.0, 65535.0}));
    }

    // Float data: MIN/MAX are the value range.
    Volume f = pattern_volume(2, 2, 2, 1, 1, SampleType::f32, 6);
    f.spec.channels[0].range = Range{-2.49602, 1.0 / 3.0};
    auto fb = read_text(write_text(f));
    ASSERT_TRUE(fb.ok()) << fb.error().to_string();
    EXPECT_EQ(fb->spec.channels[0].range, (Range{-2.49602, 1.0 / 3.0}));
    EXPECT_EQ(fb->spec.channels[0].mapped, (Range{0.0, 1.0}));
}

// ---------------------------------------------------------------------------
// The writer's exact text

TEST(Avf, WriterEmitsVirvoHeaderAndRows) {
    Spec s;
    s.dims = {3, 2, 2};
    s.type = SampleType::u8;
    s.set_channels(1);
    s.reset_ranges();
    s.spacing = {0.5, 1, 2};
    s.position = {1.5, -2, 3};
    s.frame_duration = 0.25;
    Volume v = Volume::allocate(s);
    for (std::size_t i = 0; i < 12; ++i) v.samples<std::uint8_t>(0)[i] = static_cast<std::uint8_t>(i * 23);
    EXPECT_EQ(write_text(v),
              "WIDTH 3\nHEIGHT 2\nSLICES 2\nFRAMES 1\nMIN 0\nMAX 1\n"
              "XDIST 0.5\nYDIST 1\nZDIST 2\nXPOS 1.5\nYPOS -2\nZPOS 3\nTIME 0.25\nBPC 1\nCHANNELS 1\n"
              "# Slice 0\n0 23 46\n69 92 115\n# Slice 1\n138 161 184\n207 230 253\n");
}

TEST(Avf, WriterFramesAndChannels) {
    Spec s;
    s.dims = {2, 1, 1};
    s.frames = 2;
    s.type = SampleType::u16;
    s.set_channels(2);
    s.reset_ranges();
    Volume v = Volume::allocate(s);
    const std::uint16_t a[] = {0, 65535, 1, 256}, b[] = {7, 8, 9, 10};
    std::memcpy(v.frames[0].data(), a, sizeof a);
    std::memcpy(v.frames[1].data(), b, sizeof b);
    const std::string text = write_text(v);
    EXPECT_TRUE(contains(text, "FRAMES 2\n"));
    EXPECT_TRUE(contains(text, "BPC 2\nCHANNELS 2\n# Frame 0, slice 0\n0 65535 1 256\n"
                               "# Frame 1, slice 0\n7 8 9 10\n"));
    EXPECT_EQ(text.substr(text.size() - 9), "7 8 9 10\n");
}

TEST(Avf, WriterRefusesOtherTypes) {
    auto w = avf::make_writer();
    for (SampleType t : {SampleType::i8, SampleType::i16, SampleType::u32, SampleType::i32,
                         SampleType::f64}) {
        Volume v = pattern_volume(2, 2, 2, 1, 1, t);
        Status st = w->accepts(v.spec);
        ASSERT_FALSE(st.ok());
        EXPECT_EQ(st.error().code, Errc::unsupported);
        EXPECT_TRUE(contains(st.error().message, "--type")) << st.error().message;
        EXPECT_TRUE(contains(st.error().message, sample_type_name(t)));
        MemorySink sink;
        EXPECT_FALSE(w->write(v, sink).ok());
        EXPECT_EQ(sink.written(), 0u);
    }
    Volume v = pattern_volume(2, 2, 2, 1, 1, SampleType::i16);
    EXPECT_EQ(w->accepts(v.spec).error().message,
              "AVF holds uint8, uint16 and float32 samples, the volume is int16: convert with "
              "--type uint16 (and --range MIN MAX)");
    for (SampleType t : {SampleType::u8, SampleType::u16, SampleType::f32})
        EXPECT_TRUE(w->accepts(pattern_volume(2, 2, 2, 1, 1, t).spec).ok());
}

TEST(Avf, WriterBigVolumeGoesOutInChunks) {
    // ~3.7 MB of text: handed over in writes of 1 MiB (plus less than one
    // value), the last one shorter; still exact.
    Volume v = pattern_volume(128, 128, 64, 1, 1, SampleType::u8, 3);
    RecordingSink rec;
    ASSERT_TRUE(avf::make_writer()->write(v, rec).ok());
    ASSERT_EQ(rec.sizes.size(), rec.total / (std::size_t{1} << 20) + 1);
    for (std::size_t i = 0; i + 1 < rec.sizes.size(); ++i) {
        EXPECT_GE(rec.sizes[i], std::size_t{1} << 20);
        EXPECT_LE(rec.sizes[i], (std::size_t{1} << 20) + 16);
    }
    const std::string text = write_text(v);
    EXPECT_EQ(text.size(), rec.total);
    auto back = read_text(text);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(same_voxels(v, *back));
}

// ---------------------------------------------------------------------------
// What the parser accepts

TEST(Avf, EqualsSignsLowercaseCommentsCrlf) {
    const std::string text =
        "# made by hand\r\n"
        "width=4 Height = 1\r\n"
        "slices= 1 # a comment after a value\r\n"
        "#WIDTH 99 (commented out)\r\n"
        "bpc=1 channels=1 min=0 max=2\r\n"
        "1 2#three\r\n"
        "  # and one on its own line\r\n"
        "\t3\r\n4\r\n";
    auto v = read_text(text);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(v->spec.dims, (std::array<std::uint64_t, 3>{4, 1, 1}));
    EXPECT_EQ(v->spec.frames, 1u);  // FRAMES missing: 1
    EXPECT_EQ(v->spec.channels[0].mapped, (Range{0.0, 2.0}));
    auto s = v->samples<std::uint8_t>(0);
    EXPECT_EQ(std::vector<std::uint8_t>(s.begin(), s.end()), (std::vector<std::uint8_t>{1, 2, 3, 4}));
}

TEST(Avf, LegacyFormatScalar8AndData) {
    const std::string text =
        "WIDTH 3\nHEIGHT 2\nSLICES 1\nFORMAT scalar8\nDATA\n"
        "0 0.5 1\n"
        "-3 2 0.999\n";
    auto v = read_text(text);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    EXPECT_EQ(v->spec.type, SampleType::u8);
    EXPECT_EQ(v->spec.channels.size(), 1u);
    auto s = v->samples<std::uint8_t>(0);
    // clamp(v, 0, 1) * 255.99, truncated: 0, 127, 255, 0, 255, 255
    EXPECT_EQ(std::vector<std::uint8_t>(s.begin(), s.end()),
              (std::vector<std::uint8_t>{0, 127, 255, 0, 255, 255}));

    EXPECT_EQ(read_error("WIDTH 1 HEIGHT 1 SLICES 1 FORMAT SCALAR16 DATA 0").message,
              "FORMAT 'SCALAR16' is not supported (SCALAR8 is the only one)");
    EXPECT_EQ(read_error("WIDTH 1 HEIGHT 1 SLICES 1 FORMAT SCALAR8 DATA nan").offset, 46u);
}

TEST(Avf, DataKeywordAndFirstNumberEndTheHeader) {
    // DATA may be followed by anything number-like; without DATA the first number ends it.
    auto a = read_text("WIDTH 2 HEIGHT 1 SLICES 1 DATA 5 6");
    ASSERT_TRUE(a.ok()) << a.error().to_string();
    EXPECT_EQ(a->samples<std::uint8_t>(0)[1], 6);
    // A float file may begin its data with nan or inf.
    auto b = read_text("WIDTH 3 HEIGHT 1 SLICES 1 BPC 4 NaN -inf +2.5");
    ASSERT_TRUE(b.ok()) << b.error().to_string();
    auto f = b->samples<float>(0);
    EXPECT_TRUE(std::isnan(f[0]));
    EXPECT_EQ(f[1], -std::numeric_limits<float>::infinity());
    EXPECT_EQ(f[2], 2.5f);
}

TEST(Avf, IntegerSpellings) {
    auto v = read_text("WIDTH 6 HEIGHT 1.0 SLICES +1 BPC 2 007 +8 9.0 1e2 -0 65535");
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    auto s = v->samples<std::uint16_t>(0);
    EXPECT_EQ(std::vector<std::uint16_t>(s.begin(), s.end()),
              (std::vector<std::uint16_t>{7, 8, 9, 100, 0, 65535}));
}

TEST(Avf, FloatOutOfRangeSpellings) {
    auto v = read_text("WIDTH 3 HEIGHT 1 SLICES 1 BPC 4 1e-50 -1e-400 0.000000000000000000000000000000000000000000000001");
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    auto f = v->samples<float>(0);
    EXPECT_EQ(bits(f[0]), 0u);
    EXPECT_EQ(bits(f[1]), 0x80000000u);
    EXPECT_EQ(bits(f[2]), 0u);
    Error e = read_error("WIDTH 2 HEIGHT 1 SLICES 1 BPC 4 1 1e39");
    EXPECT_EQ(e.code, Errc::corrupt);
    EXPECT_EQ(e.offset, 34u);
    EXPECT_EQ(e.message, "value '1e39' is beyond the float32 range");
}

TEST(Avf, TrailingDataIsANote) {
    std::unique_ptr<Reader> r;
    auto v = read_text("WIDTH 2 HEIGHT 1 SLICES 1 1 2 3 4\n", {}, &r);
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    ASSERT_EQ(r->notes().size(), 1u);
    EXPECT_EQ(r->notes()[0].code, "trailing-data");
    EXPECT_EQ(r->notes()[0].offset, 30u);

    // Comments and white space after the last value are not trailing data.
    std::unique_ptr<Reader> r2;
    ASSERT_TRUE(read_text("WIDTH 2 HEIGHT 1 SLICES 1 1 2 \n# end\n\n", {}, &r2).ok());
    EXPECT_TRUE(r2->notes().empty());
}

TEST(Avf, FramesReadInAnyOrder) {
    Volume v = pattern_volume(4, 3, 2, 4, 1, SampleType::u8, 9);
    const std::string text = write_text(v);
    auto src = memory_source(bytes_of(text));
    auto r = avf::make_reader();
    auto spec = r->open(*src, {});
    ASSERT_TRUE(spec.ok());
    FrameBuffer buf(spec->bytes_per_frame());
    for (std::uint64_t f : {3u, 1u, 0u, 2u, 3u}) {
        ASSERT_TRUE(r->read_frame(f, buf.bytes()).ok());
        EXPECT_EQ(std::memcmp(buf.data(), v.frames[f].data(), buf.size()), 0) << "frame " << f;
    }
    // A slice range comes from the frame.
    FrameBuffer slice(spec->bytes_per_slice());
    ASSERT_TRUE(r->read_slices(2, 1, 2, slice.bytes()).ok());
    EXPECT_EQ(std::memcmp(slice.data(), v.frames[2].data() + spec->bytes_per_slice(), slice.size()), 0);
}

TEST(Avf, SliceRangesDecodeOnlyThoseSlices) {
    Volume v = pattern_volume(3, 2, 5, 3, 2, SampleType::u16, 12);
    const std::string text = write_text(v);
    auto src = memory_source(bytes_of(text));
    auto r = avf::make_reader();
    auto spec = r->open(*src, {});
    ASSERT_TRUE(spec.ok());
    const std::uint64_t slice = spec->bytes_per_slice();
    for (auto [f, z0, z1] : {std::array<std::uint64_t, 3>{2, 1, 4}, {0, 0, 1}, {1, 4, 5}, {2, 0, 5}, {1, 2, 2}}) {
        std::vector<std::byte> buf((z1 - z0) * slice);
        ASSERT_TRUE(r->read_slices(f, z0, z1, buf).ok()) << f << " " << z0 << " " << z1;
        // (an empty range leaves buf.data() null, which memcmp must not see)
        EXPECT_TRUE(std::equal(buf.begin(), buf.end(), v.frames[f].data() + z0 * slice))
            << f << " " << z0 << " " << z1;
    }
    // Slices after z1 are not looked at.
    const std::string bad = "WIDTH 2 HEIGHT 1 SLICES 3 1 2 3 4 x y";
    auto bsrc = memory_source(bytes_of(bad));
    auto br = avf::make_reader();
    ASSERT_TRUE(br->open(*bsrc, {}).ok());
    std::vector<std::byte> two(4);
    ASSERT_TRUE(br->read_slices(0, 0, 2, two).ok());
    EXPECT_EQ(two, (std::vector<std::byte>{std::byte{1}, std::byte{2}, std::byte{3}, std::byte{4}}));
    std::vector<std::byte> third(2);
    Status st = br->read_slices(0, 2, 3, third);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().message, "'x' is not a number (frame 0, value index 4)");
    // A bad range is the caller's bug.
    EXPECT_EQ(br->read_slices(0, 2, 4, third).error().code, Errc::internal);
}

TEST(Avf, OpenReadsOnlyTheHeaderChunk) {
    // A 2.5 MB file: open() reads one 64 KiB block, not the data text.
    Volume v = pattern_volume(128, 128, 40, 1, 1, SampleType::u8, 8);
    TrickleSource src(write_text(v), std::size_t{1} << 30);
    auto r = avf::make_reader();
    ASSERT_TRUE(r->open(src, {}).ok());
    EXPECT_EQ(src.bytes_read, 64u * 1024u);
    FrameBuffer buf(v.spec.bytes_per_frame());
    ASSERT_TRUE(r->read_frame(0, buf.bytes()).ok());
    EXPECT_EQ(std::memcmp(buf.data(), v.frames[0].data(), buf.size()), 0);
}

TEST(Avf, OpenDoesNotParseTheData) {
    // Garbage after the first value is not seen by open().
    const std::string text = "WIDTH 2 HEIGHT 2 SLICES 1 1 x y z";
    auto src = memory_source(bytes_of(text));
    auto r = avf::make_reader();
    auto spec = r->open(*src, {});
    ASSERT_TRUE(spec.ok()) << spec.error().to_string();
    FrameBuffer buf(spec->bytes_per_frame());
    Status st = r->read_frame(0, buf.bytes());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().offset, 28u);
}

TEST(Avf, ChunkBoundariesEverywhere) {
    // A source that is not in memory and returns a few bytes per read: every
    // token, comment and line break crosses a read boundary.
    Volume v = pattern_volume(5, 4, 3, 2, 3, SampleType::f32, 21);
    std::string text = write_text(v);
    text.insert(0, "# a comment of some length before the header starts\n");
    for (std::size_t step : {1u, 2u, 3u, 7u, 64u}) {
        TrickleSource src(text, step);
        auto r = avf::make_reader();
        auto spec = r->open(src, {});
        ASSERT_TRUE(spec.ok()) << spec.error().to_string();
        Volume back = Volume::allocate(*spec);
        for (std::uint64_t f : {1u, 0u})
            ASSERT_TRUE(r->read_frame(f, back.frames[f].bytes()).ok()) << "step " << step;
        EXPECT_TRUE(same_voxels(v, back)) << "step " << step;
    }
}

TEST(Avf, FileSourceLargerThanOneChunk) {
    // ~9 MB of text: three 4 MiB reads, with a comment across one of them.
    Volume v = pattern_volume(256, 256, 36, 1, 1, SampleType::u8, 4);
    std::string text = write_text(v);
    const std::size_t at = text.find('\n', (std::size_t{4} << 20) - 100);
    text.insert(at + 1, "# " + std::string(300, 'c') + "\n");
    test::TempDir tmp;
    const auto path = tmp / "big.avf";
    test::write_file_bytes(path, std::vector<std::byte>(bytes_of(text).begin(), bytes_of(text).end()));
    auto back = volio::read(path.string());
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(same_voxels(v, *back));
}

// ---------------------------------------------------------------------------
// Errors

TEST(Avf, UnknownKeywordNamesItAndItsOffset) {
    Error e = read_error("WIDTH 2\nHEIGHT 2\nDEPTH 2\n1 2 3 4");
    EXPECT_EQ(e.code, Errc::corrupt);
    EXPECT_EQ(e.file, "t.avf");
    EXPECT_EQ(e.offset, 17u);
    EXPECT_EQ(e.message, "unknown keyword 'DEPTH' in the header");
}

TEST(Avf, ValueOutOfRange) {
    Error e = read_error("WIDTH 3 HEIGHT 1 SLICES 1\n1 256 3");
    EXPECT_EQ(e.code, Errc::corrupt);
    EXPECT_EQ(e.offset, 28u);
    EXPECT_EQ(e.message, "value '256' is not an integer in 0..255 (BPC 1)");
    Error e16 = read_error("WIDTH 2 HEIGHT 1 SLICES 1 BPC 2 65536 1");
    EXPECT_EQ(e16.offset, 32u);
    EXPECT_EQ(e16.message, "value '65536' is not an integer in 0..65535 (BPC 2)");
    EXPECT_EQ(read_error("WIDTH 2 HEIGHT 1 SLICES 1 -1 1").message,
              "value '-1' is not an integer in 0..255 (BPC 1)");
    EXPECT_EQ(read_error("WIDTH 2 HEIGHT 1 SLICES 1 1.5 1").message,
              "value '1.5' is not an integer in 0..255 (BPC 1)");
}

TEST(Avf, NonNumber) {
    Error e = read_error("WIDTH 3 HEIGHT 1 SLICES 1 1 2 x3");
    EXPECT_EQ(e.code, Errc::corrupt);
    EXPECT_EQ(e.offset, 30u);
    EXPECT_EQ(e.message, "'x3' is not a number (frame 0, value index 2)");
    EXPECT_EQ(read_error("WIDTH 1 HEIGHT 1 SLICES 1 BPC 4 0x10").message,
              "'0x10' is not a number (frame 0, value index 0)");
}

TEST(Avf, TooFewValues) {
    const std::string text = "WIDTH 2 HEIGHT 2 SLICES 1 FRAMES 2\n1 2 3 4\n5 6 7 # the end\n";
    Error e = read_error(text);
    EXPECT_EQ(e.code, Errc::corrupt);
    EXPECT_EQ(e.message, "file ends after 7 of 8 values");
    EXPECT_EQ(e.offset, text.size());
    // When the text cannot even hold the values, open() says so.
    Error early = read_error("WIDTH 2 HEIGHT 2 SLICES 1 FRAMES 2\n1 2 3 4\n5 6 7\n");
    EXPECT_EQ(early.offset, 35u);
    EXPECT_EQ(early.message, "header declares 8 values but only 14 bytes of text follow");
}

TEST(Avf, MinGreaterThanMax) {
    Error e = read_error("WIDTH 1 HEIGHT 1 SLICES 1 MIN 5 MAX 1 0");
    EXPECT_EQ(e.code, Errc::corrupt);
    EXPECT_EQ(e.offset, 36u);
    EXPECT_EQ(e.message, "MIN 5 is greater than MAX 1");
    EXPECT_EQ(read_error("WIDTH 1 HEIGHT 1 SLICES 1 MIN nan 0").message, "MIN nan is greater than MAX 1");
}

TEST(Avf, HugeHeaderRejectedFast) {
    // 2^40 voxels declared in a few dozen bytes.
    const std::string text = "WIDTH 1048576 HEIGHT 1048576 SLICES 1 BPC 4 CHANNELS 1\n0 1 2";
    ASSERT_LE(text.size(), 64u);
    auto t0 = std::chrono::steady_clock::now();
    Error e = read_error(text);
    auto dt = std::chrono::steady_clock::now() - t0;
    EXPECT_LT(dt, std::chrono::milliseconds(100));
    EXPECT_EQ(e.code, Errc::corrupt);
    EXPECT_EQ(e.offset, 55u);
    EXPECT_EQ(e.message, "header declares 1099511627776 values but only 5 bytes of text follow");
    // Beyond 64 bits.
    EXPECT_EQ(read_error("WIDTH 4294967296 HEIGHT 4294967296 SLICES 2 1").message,
              "header declares more than 18446744073709551615 values but only 1 bytes of text follow");
    // With the text present, the gate's axis limit applies.
    Limits small;
    small.max_axis = 2;
    EXPECT_EQ(read_error("WIDTH 3 HEIGHT 1 SLICES 1 1 2 3", small).code, Errc::limit_exceeded);
}

TEST(Avf, AbsurdChannels) {
    Error e = read_error("WIDTH 1 HEIGHT 1 SLICES 1 CHANNELS 1000000000000 1");
    EXPECT_EQ(e.code, Errc::limit_exceeded);
    EXPECT_EQ(e.offset, 35u);
    EXPECT_EQ(e.message, "header declares 1000000000000 channels, over the limit of 256");
    EXPECT_EQ(read_error("WIDTH 1 HEIGHT 1 SLICES 1 CHANNELS 0 1").message, "header declares 0 channels");
    EXPECT_EQ(read_error("WIDTH 1 HEIGHT 1 SLICES 1 CHANNELS 99999999999999999999999 1").message,
              "CHANNELS needs a whole number, found '99999999999999999999999'");
}

TEST(Avf, HeaderErrors) {
    EXPECT_EQ(read_error("HEIGHT 1 SLICES 1 0").message,
              "header has no WIDTH (WIDTH, HEIGHT and SLICES are required)");
    EXPECT_EQ(read_error("").message, "header has no WIDTH (WIDTH, HEIGHT and SLICES are required)");
    EXPECT_EQ(read_error("WIDTH 1 HEIGHT 1 SLICES 1 BPC 3 0").message, "BPC must be 1, 2 or 4, found '3'");
    EXPECT_EQ(read_error("WIDTH -2 HEIGHT 1 SLICES 1 0").message, "WIDTH needs a whole number, found '-2'");
    EXPECT_EQ(read_error("WIDTH 1 HEIGHT 1 SLICES 1 XDIST abc 0").message, "XDIST needs a number, found 'abc'");
    Error end = read_error("WIDTH 1 HEIGHT 1 SLICES");
    EXPECT_EQ(end.message, "file ends after SLICES (a value must follow)");
    EXPECT_EQ(end.offset, 23u);
    EXPECT_EQ(read_error("WIDTH 0 HEIGHT 1 SLICES 1 0").message, "header declares a width of 0");
    EXPECT_EQ(read_error("WIDTH 1 HEIGHT 1 SLICES 1 FRAMES 0 0").message, "header declares 0 time steps");
    EXPECT_EQ(read_error("WIDTH 1 HEIGHT 1 SLICES 1 FORMAT SCALAR8 BPC 2 0").message,
              "FORMAT SCALAR8 holds 8-bit values, the header also says BPC 2");
    Error tok = read_error("WIDTH 1 HEIGHT 1 SLICES 1 " + std::string(5000, '7'));
    EXPECT_EQ(tok.offset, 26u);
    EXPECT_TRUE(contains(tok.message, "token longer than 4096 bytes")) << tok.message;
}

TEST(Avf, HeaderLongerThanTheLimit) {
    Limits l;
    l.max_header_bytes = 64;
    const std::string text = "WIDTH 1\n# " + std::string(100, 'x') + "\nHEIGHT 1 SLICES 1 0";
    Error e = read_error(text, l);
    EXPECT_EQ(e.code, Errc::limit_exceeded);
    EXPECT_EQ(e.message, "header is longer than 64 bytes, the limit for text headers");
    // A long comment that never ends is cut short, not scanned to the end.
    Limits big;
    big.max_header_bytes = 1000;
    const std::string endless = "# " + std::string(std::size_t{8} << 20, 'x');
    TrickleSource src(endless, std::size_t{1} << 20);
    auto r = avf::make_reader();
    auto spec = r->open(src, big);
    ASSERT_FALSE(spec.ok());
    EXPECT_EQ(spec.error().code, Errc::limit_exceeded);
    EXPECT_EQ(spec.error().offset, 1000u);
    EXPECT_EQ(src.bytes_read, 1000u + avf::kMaxToken + 1);
    // Within the limit all is well.
    EXPECT_TRUE(read_text(text).ok());
}

// ---------------------------------------------------------------------------
// Sniffing

TEST(Avf, Sniffer) {
    auto sniff = [](const std::string& s) { return avf::sniff(bytes_of(s), s.size()); };
    EXPECT_EQ(sniff("WIDTH 32\n"), 90);
    EXPECT_EQ(sniff("  # comment\n\nwidth=4"), 90);
    EXPECT_EQ(sniff("Slices\t3"), 90);
    EXPECT_EQ(sniff("FORMAT SCALAR8"), 90);
    EXPECT_EQ(sniff("WIDTHS 3"), 0);
    EXPECT_EQ(sniff("WIDTH"), 0);
    EXPECT_EQ(sniff("NRRD0004\n"), 0);
    EXPECT_EQ(sniff("# only a comment"), 0);
    EXPECT_EQ(sniff(std::string("\x00\x20\x00\x20\x00\x20", 6)), 0);
    EXPECT_EQ(sniff(""), 0);
}

// ---------------------------------------------------------------------------
// Virvo's corpus

struct CorpusCase {
    const char* file;
    std::array<std::uint64_t, 3> dims;
    std::uint64_t frames;
    std::uint32_t channels;
    std::array<double, 3> spacing, position;
    double dt;
    const char* sha;  // MANIFEST "decoded SHA-256"
};

const CorpusCase kCorpus[] = {
    {"checkercube.avf", {32, 32, 32}, 1, 1, {1, 1, 1}, {0, 0, 0}, 1,
     "88cfd91c43992bbd3a99cd01c2dfb50fc471522f6ddc60b6d0c2413481b26f96"},
    {"sphere8.avf", {32, 32, 32}, 1, 1, {0.5, 1, 2}, {1.5, -2, 3}, 0.25,
     "6339f691363f742498a52dbd11a7154a123869c221c01cd9a82e3055daf7a536"},
    {"aniso8.avf", {48, 40, 24}, 1, 1, {1, 1, 1}, {0, 0, 0}, 1,
     "42f608be628a021d02e2eea7a3878d35f015dfdb6fa05ec29dd51f3f6e4fa550"},
    {"anim4.avf", {32, 32, 16}, 4, 1, {1, 1, 1}, {0, 0, 0}, 0.5,
     "880d310ce41ce68341f67a8f8123b40779bf08a3ed3d78d5aaa399f063d0e9c9"},
    {"animflat4.avf", {32, 32, 16}, 4, 1, {1, 1, 1}, {0, 0, 0}, 0.5,
     "724c55938aeebd97405d846db152efb538145586d371b836d09fb405e153dd2d"},
    {"rgb8.avf", {24, 20, 16}, 1, 3, {1, 1, 1}, {0, 0, 0}, 1,
     "96e6e318cafe79778bc246a1563b6609cd18dac14918cf25f5c6af07c823208b"},
    {"rgba8.avf", {24, 20, 16}, 1, 4, {1, 1, 1}, {0, 0, 0}, 1,
     "17cc1eaa9ad2f089eedb711f9de6cd2928c491e72060ff313b3c3ad17f92474e"},
    {"rt_sphere8_tf.avf", {32, 32, 32}, 1, 1, {0.5, 1, 2}, {1.5, -2, 3}, 0.25,
     "6339f691363f742498a52dbd11a7154a123869c221c01cd9a82e3055daf7a536"},
};

TEST(AvfCorpus, EightBitFilesDecodeToTheManifest) {
    VOLIO_REQUIRE_CORPUS();
    for (const auto& c : kCorpus) {
        SCOPED_TRACE(c.file);
        auto ov = volio::open((test::corpus_dir() / "virvo" / c.file).string());
        ASSERT_TRUE(ov.ok()) << ov.error().to_string();
        EXPECT_EQ(ov->format->name, "avf");
        const Spec& s = ov->spec;
        EXPECT_EQ(s.dims, c.dims);
        EXPECT_EQ(s.frames, c.frames);
        EXPECT_EQ(s.channels.size(), c.channels);
        EXPECT_EQ(s.type, SampleType::u8);
        EXPECT_EQ(s.spacing, c.spacing);
        EXPECT_EQ(s.position, c.position);
        EXPECT_EQ(s.frame_duration, c.dt);
        for (const auto& ch : s.channels) EXPECT_EQ(ch.mapped, (Range{0, 1}));
        auto v = ov->read_all();
        ASSERT_TRUE(v.ok()) << v.error().to_string();
        EXPECT_EQ(test::volume_sha256(*v), c.sha);
        EXPECT_TRUE(ov->reader->notes().empty());
    }
}

TEST(AvfCorpus, Ramp16HoldsVirvosMisalignedValues) {
    VOLIO_REQUIRE_CORPUS();
    const auto dir = test::corpus_dir() / "virvo";
    auto ov = volio::open((dir / "ramp16.avf").string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.dims, (std::array<std::uint64_t, 3>{40, 32, 24}));
    EXPECT_EQ(ov->spec.type, SampleType::u16);
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    // Virvo's reader misread it (MANIFEST b3c44881...): we read what the file says instead.
    EXPECT_NE(test::volume_sha256(*v),
              "b3c44881f26e3b511a29ad5560f6f91d5ebd825b68a4c0a4181b0e1c3135b61f");
    // What the file says: Virvo's writer printed the 16-bit word at byte i of
    // the real data (ramp16.dat, little-endian) as value i.
    auto dat = test::read_file_bytes(dir / "ramp16.dat");
    ASSERT_EQ(dat.size(), 61440u);
    auto s = v->samples<std::uint16_t>(0);
    ASSERT_EQ(s.size(), 30720u);
    for (std::size_t i = 0; i < s.size(); ++i) {
        const unsigned want = std::to_integer<unsigned>(dat[i]) | std::to_integer<unsigned>(dat[i + 1]) << 8;
        ASSERT_EQ(s[i], want) << "value " << i;
    }
}

TEST(AvfCorpus, Float32WithNansReads) {
    VOLIO_REQUIRE_CORPUS();
    const auto dir = test::corpus_dir() / "virvo";
    auto ov = volio::open((dir / "float32.avf").string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    EXPECT_EQ(ov->spec.dims, (std::array<std::uint64_t, 3>{24, 24, 24}));
    EXPECT_EQ(ov->spec.type, SampleType::f32);
    EXPECT_EQ(ov->spec.channels[0].range, (Range{-2.49602, 2.49541}));
    auto v = ov->read_all();
    ASSERT_TRUE(v.ok()) << v.error().to_string();
    // Value i is the float at byte i of the real data, printed with 6 digits.
    auto dat = test::read_file_bytes(dir / "float32.dat");
    ASSERT_EQ(dat.size(), 55296u);
    auto s = v->samples<float>(0);
    std::size_t nans = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        float want;
        std::memcpy(&want, dat.data() + i, 4);
        if (std::isnan(want)) {
            ASSERT_TRUE(std::isnan(s[i])) << "value " << i;
            EXPECT_EQ(std::signbit(s[i]), std::signbit(want)) << "value " << i;
            ++nans;
        } else {
            ASSERT_NEAR(s[i], want, std::fabs(want) * 5e-6f) << "value " << i;
        }
    }
    EXPECT_GT(nans, 0u);
}

}  // namespace
