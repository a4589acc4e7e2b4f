// The remote render protocol (spec/remote.md §2): messages round-trip, every
// malformed payload is refused with an offset, the image encodings are exact
// and their decoder checks every count, HMAC matches an independent
// computation, and the scanline sections split as the spec says.
#include <gtest/gtest.h>

#include <cstring>

#include "remote/auth.h"
#include "remote/image_codec.h"
#include "remote/protocol.h"
#include "remote/section.h"
#include "volio/test_volumes.h"

namespace volio::render::remote {
namespace {

std::vector<std::byte> bytes_of(std::initializer_list<int> v) {
    std::vector<std::byte> b;
    for (int x : v) b.push_back(static_cast<std::byte>(x));
    return b;
}

TEST(RemoteProtocol, HeaderIsTypeFlagsLength) {
    const auto h = make_header(Msg::frame, 0x01020304);
    EXPECT_EQ(std::vector(h.begin(), h.end()), bytes_of({8, 0, 0, 0, 4, 3, 2, 1}));
    auto p = parse_header(h);
    ASSERT_TRUE(p);
    EXPECT_EQ(p->type, Msg::frame);
    EXPECT_EQ(p->length, 0x01020304u);
    const auto flags = bytes_of({8, 0, 1, 0, 0, 0, 0, 0});
    auto f = parse_header(std::span<const std::byte, 8>(flags.data(), 8));
    ASSERT_FALSE(f);
    EXPECT_EQ(f.error().code, Errc::corrupt);
    EXPECT_NE(f.error().message.find("flags 1"), std::string::npos) << f.error().message;
    for (int t : {0, 10, 63, 69, 0xffff}) {
        const auto u = bytes_of({t & 0xff, t >> 8, 0, 0, 0, 0, 0, 0});
        EXPECT_FALSE(parse_header(std::span<const std::byte, 8>(u.data(), 8))) << t;
    }
    EXPECT_EQ(max_payload(Msg::hello, 0), 12u);
    EXPECT_EQ(max_payload(Msg::volume_data, 777), 777u);
    EXPECT_EQ(max_payload(Msg::frame_result, 777), 0u);  // never from a client
}

Options sample_options() {
    Options o;
    o.mode = Mode::preintegrated;
    o.width = 123;
    o.height = 45;
    o.channel = 0;
    o.ert_threshold = 0.95;
    o.empty_space_skipping = false;
    o.clip = ClipPlane{{0.6, 0.8, 0}, -0.25, false};
    o.probe = Probe{{-1, -2, -3}, {4, 5, 6}};
    o.quality = 1.25;
    o.preint_bilinear = false;
    o.threads = 3;
    o.preint_table_size = 64;
    return o;
}

TEST(RemoteProtocol, MessagesRoundTrip) {
    const Options o = sample_options();
    auto d = decode_options(encode_options(o));
    ASSERT_TRUE(d) << d.error().to_string();
    EXPECT_EQ(d->mode, o.mode);
    EXPECT_EQ(d->width, 123);
    EXPECT_EQ(d->height, 45);
    EXPECT_EQ(d->ert_threshold, 0.95);
    EXPECT_FALSE(d->empty_space_skipping);
    ASSERT_TRUE(d->clip && d->probe);
    EXPECT_EQ(d->clip->normal, o.clip->normal);
    EXPECT_EQ(d->clip->offset, -0.25);
    EXPECT_EQ(d->probe->max, o.probe->max);
    EXPECT_EQ(d->quality, 1.25);
    EXPECT_FALSE(d->preint_bilinear);
    EXPECT_EQ(d->threads, 3);
    EXPECT_EQ(d->preint_table_size, 64);

    FrameRequest f;
    f.volume_id = 7;
    f.sequence = 99;
    f.frame = 2;
    f.camera.azimuth_deg = 33.5;
    f.camera.distance = 400;
    f.camera.fov_deg = 25;
    auto fd = decode_frame(encode(f));
    ASSERT_TRUE(fd);
    EXPECT_EQ(fd->volume_id, 7u);
    EXPECT_EQ(fd->sequence, 99u);
    EXPECT_EQ(fd->camera.azimuth_deg, 33.5);
    EXPECT_EQ(fd->camera.distance, 400.0);

    Spec s;
    s.dims = {5, 6, 7};
    s.type = SampleType::u16;
    s.set_channels(2);
    s.channels[1].mapped = {-3, 9};
    s.spacing = {1, 2.5, 0.5};
    auto sd = decode_spec(encode_spec(s), 1u << 20);
    ASSERT_TRUE(sd) << sd.error().to_string();
    EXPECT_EQ(sd->dims, s.dims);
    EXPECT_EQ(sd->type, SampleType::u16);
    EXPECT_EQ(sd->channels[1].mapped, s.channels[1].mapped);
    EXPECT_EQ(sd->spacing, s.spacing);
    // Beyond the memory bound: limit_exceeded before anything is allocated.
    auto big = decode_spec(encode_spec(s), 100);
    ASSERT_FALSE(big);
    EXPECT_EQ(big.error().code, Errc::limit_exceeded);

    ErrorMessage e{Code::busy, "the server is serving another client"};
    auto ed = decode_error(encode(e));
    ASSERT_TRUE(ed);
    EXPECT_EQ(ed->code, Code::busy);
    EXPECT_EQ(ed->reason, e.reason);
}

TEST(RemoteProtocol, TransferFunctionsRoundTripExactly) {
    for (const TransferFunction& tf : {marschner_lobb_tf(), steep_tf(), blob_tf()}) {
        auto d = decode_tf(encode(TfMessage{tf}));
        ASSERT_TRUE(d) << d.error().to_string();
        EXPECT_TRUE(d->tf.widgets == tf.widgets && d->tf.colors == tf.colors) << tf.name;
    }
    TransferFunction table;
    table.table = {0, 0, 0, 0, 255, 128, 1, 200};
    auto d = decode_tf(encode(TfMessage{table}));
    ASSERT_TRUE(d);
    EXPECT_EQ(d->tf.table, table.table);
}

TEST(RemoteProtocol, EveryTruncationAndExtraByteIsRefused) {
    FrameRequest f;
    f.camera.distance = 300;
    using Check = bool (*)(const std::vector<std::byte>&);
    const std::vector<std::pair<std::vector<std::byte>, Check>> good = {
        {encode(Hello{}), [](const std::vector<std::byte>& b) { return static_cast<bool>(decode_hello(b)); }},
        {encode_options(sample_options()), [](const std::vector<std::byte>& b) { return static_cast<bool>(decode_options(b)); }},
        {encode(f), [](const std::vector<std::byte>& b) { return static_cast<bool>(decode_frame(b)); }},
        {encode(VolumePath{"a/b.nrrd", 1}), [](const std::vector<std::byte>& b) { return static_cast<bool>(decode_volume_path(b)); }},
        {encode_spec(marschner_lobb(4).spec), [](const std::vector<std::byte>& b) { return static_cast<bool>(decode_spec(b, 1u << 20)); }},
        {encode(ErrorMessage{Code::auth, "no"}), [](const std::vector<std::byte>& b) { return static_cast<bool>(decode_error(b)); }},
    };
    for (const auto& [g, decodes] : good) {
        ASSERT_TRUE(decodes(g));
        for (std::size_t n = 0; n <= g.size(); ++n) {
            std::vector<std::byte> cut(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(n));
            if (n == g.size()) cut.push_back(std::byte{0});  // one byte too many
            EXPECT_FALSE(decodes(cut)) << "length " << n << " of " << g.size();
        }
    }
    // A flag of 2, a mode of 3, a non-finite number: refused with the offset.
    auto o = encode_options(sample_options());
    o[0] = std::byte{3};
    auto bad_mode = decode_options(o);
    ASSERT_FALSE(bad_mode);
    EXPECT_EQ(bad_mode.error().offset, 0u);
    o = encode_options(sample_options());
    o[21] = std::byte{2};  // empty-space skipping: after mode, w, h, channel, ert
    auto bad_flag = decode_options(o);
    ASSERT_FALSE(bad_flag);
    EXPECT_EQ(bad_flag.error().offset, 21u);
    EXPECT_NE(bad_flag.error().message.find("a flag of 2"), std::string::npos);
    o = encode_options(sample_options());
    const double inf = std::numeric_limits<double>::infinity();
    std::memcpy(o.data() + 13, &inf, 8);  // the ert threshold
    auto bad_num = decode_options(o);
    ASSERT_FALSE(bad_num);
    EXPECT_EQ(bad_num.error().offset, 13u);
    // HELLO without the magic.
    auto h = encode(Hello{});
    h[0] = std::byte{'X'};
    EXPECT_FALSE(decode_hello(h));
    // An AUTH HMAC of 5 bytes.
    EXPECT_FALSE(decode_auth(bytes_of({5, 1, 2, 3, 4, 5})));
    // A string longer than its bound is refused before it is read.
    Writer w;
    w.u32(kMaxPath + 1);
    EXPECT_FALSE(decode_volume_path(w.data()));
}

// A 5x4 image: two lit pixels at (1, 1) and (3, 2), the rest zero.
std::vector<float> sparse_image() {
    std::vector<float> px(5 * 4 * 4, 0.0f);
    for (int c = 0; c < 4; ++c) {
        px[(1 * 5 + 1) * 4 + c] = 0.25f * (c + 1);
        px[(2 * 5 + 3) * 4 + c] = 0.5f;
    }
    return px;
}

TEST(RemoteImageCodec, EncodingsHaveTheSpecifiedSizesAndDecodeExactly) {
    const auto px = sparse_image();
    // none: 20 pixels of 16 bytes.
    EXPECT_EQ(encode_image(px, 5, 4, Encoding::none).size(), 320u);
    // rle: repeat 6 zeros, literal 1, repeat 7 zeros, literal 1, repeat 5 zeros.
    EXPECT_EQ(encode_image(px, 5, 4, Encoding::rle).size(), 5 * 4 + 5 * 16u);
    // window (1, 1) .. (3, 2): literal 1, repeat 4 zeros, literal 1: 16 + 3 * 4 + 3 * 16.
    EXPECT_EQ(encode_image(px, 5, 4, Encoding::window).size(), 16 + 12 + 48u);
    const EncodedImage best = encode_smallest(px, 5, 4);
    EXPECT_EQ(best.encoding, Encoding::window);
    for (Encoding e : {Encoding::none, Encoding::rle, Encoding::window}) {
        std::vector<float> back;
        ASSERT_TRUE(decode_image(e, encode_image(px, 5, 4, e), 5, 4, 1000, back)) << encoding_name(e);
        EXPECT_EQ(std::memcmp(back.data(), px.data(), px.size() * 4), 0) << encoding_name(e);
    }
    // -0.0 is not empty: it survives.
    std::vector<float> neg(4 * 4, 0.0f);
    neg[5] = -0.0f;
    std::vector<float> back;
    ASSERT_TRUE(decode_image(Encoding::window, encode_image(neg, 2, 2, Encoding::window), 2, 2, 100, back));
    EXPECT_TRUE(std::signbit(back[5]));
    // Noise: nothing repeats, none is the smallest.
    std::vector<float> noise(64 * 4);
    for (std::size_t i = 0; i < noise.size(); ++i) noise[i] = static_cast<float>(i) + 0.5f;
    EXPECT_EQ(encode_smallest(noise, 8, 8).encoding, Encoding::none);
    // An empty image: an empty window, 16 bytes.
    std::vector<float> zero(64 * 4, 0.0f);
    const EncodedImage z = encode_smallest(zero, 8, 8);
    EXPECT_EQ(z.encoding, Encoding::window);
    EXPECT_EQ(z.bytes.size(), 16u);
}

TEST(RemoteImageCodec, HostileRunsAreRefused) {
    std::vector<float> out;
    auto run = [](std::uint32_t c) { return bytes_of({int(c & 0xff), int((c >> 8) & 0xff), int((c >> 16) & 0xff), int(c >> 24)}); };
    // A run of 0, a run past the image, a repeat without its pixel, bytes after the runs.
    EXPECT_FALSE(decode_image(Encoding::rle, run(0), 2, 2, 100, out));
    auto over = run(0x80000005u);
    over.resize(over.size() + 16);
    auto r = decode_image(Encoding::rle, over, 2, 2, 100, out);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("a run of 5 pixels where 4 are left"), std::string::npos) << r.error().message;
    EXPECT_FALSE(decode_image(Encoding::rle, run(0x80000004u), 2, 2, 100, out));
    auto extra = run(0x80000004u);
    extra.resize(extra.size() + 17);
    EXPECT_FALSE(decode_image(Encoding::rle, extra, 2, 2, 100, out));
    // A window outside the image.
    Writer w;
    for (int v : {0, 0, 2, 0}) w.i32(v);
    EXPECT_FALSE(decode_image(Encoding::window, w.data(), 2, 2, 100, out));
    // A huge image is refused before it is allocated.
    auto lim = decode_image(Encoding::rle, run(0x80000010u), 65536, 65536, 1000, out);
    ASSERT_FALSE(lim);
    EXPECT_EQ(lim.error().code, Errc::limit_exceeded);
    // none: the exact size only.
    EXPECT_FALSE(decode_image(Encoding::none, std::vector<std::byte>(63), 2, 2, 100, out));
}

TEST(RemoteAuth, HmacIsSha256OverContextAndNonce) {
    std::array<std::uint8_t, kNonceBytes> nonce{};
    for (std::size_t i = 0; i < nonce.size(); ++i) nonce[i] = static_cast<std::uint8_t>(i);
    const std::string token = "0123456789abcdef-token";
    const auto mac = auth_mac(token, nonce);
    char hex[65];
    for (std::size_t i = 0; i < mac.size(); ++i) std::snprintf(hex + 2 * i, 3, "%02x", mac[i]);
    // Python: hmac.new(token, b"volio-render-server auth v1" + bytes(range(32)), sha256)
    EXPECT_STREQ(hex, "abdf0197e945f10b8390e44f6961d7bb23b0a2afdc444a3a4cc703eb10e6e28c");
    EXPECT_TRUE(mac_matches(token, nonce, mac));
    auto wrong = mac;
    wrong[31] ^= 1;
    EXPECT_FALSE(mac_matches(token, nonce, wrong));
    EXPECT_FALSE(mac_matches(token, nonce, std::span(mac).first(31)));
    EXPECT_FALSE(mac_matches("0123456789abcdef-tokeN", nonce, mac));
    auto n1 = make_nonce(), n2 = make_nonce();
    ASSERT_TRUE(n1 && n2);
    EXPECT_NE(*n1, *n2);
}

TEST(RemoteSections, RootTakesFewerRowsAndTheSectionsTile) {
    EXPECT_EQ(section_of(30, 0, 1, 0.5).end, 30);
    const RowSection a = section_of(30, 0, 2, 0.5), b = section_of(30, 1, 2, 0.5);
    EXPECT_EQ(a.first, 0);
    EXPECT_EQ(a.end, 10);
    EXPECT_EQ(b.first, 10);
    EXPECT_EQ(b.end, 30);
    // 4 ranks, weights 0.5, 1, 1, 1: edges round(30 * {0.5, 1.5, 2.5} / 3.5) = 4, 13, 21.
    const int want[5] = {0, 4, 13, 21, 30};
    for (int r = 0; r < 4; ++r) {
        EXPECT_EQ(section_of(30, r, 4, 0.5).first, want[r]) << r;
        EXPECT_EQ(section_of(30, r, 4, 0.5).end, want[r + 1]) << r;
    }
}

}  // namespace
}  // namespace volio::render::remote
