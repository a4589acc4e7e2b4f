// The remote render protocol (spec/remote.md §2), every byte hostile: the
// first byte picks a message type (client and server messages alike), the
// rest is its payload. Whatever decodes must encode to bytes that decode to
// the same message; an intermediate image that decodes must re-encode to the
// same pixels. Decoders must fail with a corrupt or limit error, never crash.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "harness.h"
#include "remote/image_codec.h"
#include "remote/protocol.h"

namespace {

using namespace volio::render::remote;
using volio::fuzz::check;

template <class T>
void expect_error_code(const volio::Result<T>& r) {
    if (!r) check(r.error().code == volio::Errc::corrupt || r.error().code == volio::Errc::limit_exceeded, "error code");
}

void image(std::span<const std::byte> p) {
    if (p.size() < 3) return;
    const auto e = static_cast<Encoding>(static_cast<std::uint8_t>(p[0]) % 3);
    const int w = static_cast<std::uint8_t>(p[1]) % 64, h = static_cast<std::uint8_t>(p[2]) % 64;
    std::vector<float> px;
    const auto body = p.subspan(3);
    const volio::Status s = decode_image(e, body, w, h, 4096, px);
    if (!s) {
        check(s.error().code == volio::Errc::corrupt || s.error().code == volio::Errc::limit_exceeded, "image error code");
        return;
    }
    check(px.size() == static_cast<std::size_t>(w) * h * 4, "decoded size");
    const EncodedImage again = encode_smallest(px, w, h);
    std::vector<float> back;
    check(static_cast<bool>(decode_image(again.encoding, again.bytes, w, h, 4096, back)), "re-encoded image decodes");
    check(back.size() == px.size() &&
              (px.empty() || std::memcmp(back.data(), px.data(), px.size() * sizeof(float)) == 0),
          "image round trip changed the pixels");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const auto p = volio::fuzz::bytes(data + 1, size - 1);
    constexpr std::uint64_t max_bytes = 1u << 20;
    switch (data[0] % 14) {
        case 0: {
            if (p.size() >= kHeaderBytes) {
                auto h = parse_header(p.first<kHeaderBytes>());
                if (h) check(make_header(h->type, h->length) == *reinterpret_cast<const std::array<std::byte, 8>*>(p.data()),
                             "header round trip");
                else check(h.error().code == volio::Errc::corrupt, "header error code");
            }
            break;
        }
        case 1: { auto m = decode_hello(p); expect_error_code(m); if (m) check(encode(*m) == std::vector(p.begin(), p.end()), "HELLO round trip"); break; }
        case 2: { auto m = decode_auth(p); expect_error_code(m); if (m) check(encode(*m) == std::vector(p.begin(), p.end()), "AUTH round trip"); break; }
        case 3: {
            auto m = decode_spec(p, max_bytes);
            expect_error_code(m);
            if (m) check(encode_spec(*m) == std::vector(p.begin(), p.end()), "VOLUME_BEGIN round trip");
            break;
        }
        case 4: { auto m = decode_volume_path(p); expect_error_code(m); if (m) check(encode(*m) == std::vector(p.begin(), p.end()), "VOLUME_PATH round trip"); break; }
        case 5: {
            auto m = decode_tf(p);
            expect_error_code(m);
            if (m) {
                auto again = decode_tf(encode(*m));
                check(again && again->tf == m->tf, "TF round trip");
            }
            break;
        }
        case 6: {
            auto m = decode_options(p);
            expect_error_code(m);
            if (m) check(encode_options(*m) == std::vector(p.begin(), p.end()), "OPTIONS round trip");
            break;
        }
        case 7: { auto m = decode_frame(p); expect_error_code(m); if (m) check(encode(*m) == std::vector(p.begin(), p.end()), "FRAME round trip"); break; }
        case 8: { auto m = decode_challenge(p); expect_error_code(m); if (m) check(encode(*m) == std::vector(p.begin(), p.end()), "CHALLENGE round trip"); break; }
        case 9: {
            auto m = decode_volume_ready(p, max_bytes);
            expect_error_code(m);
            if (m) check(encode(*m) == std::vector(p.begin(), p.end()), "VOLUME_READY round trip");
            break;
        }
        case 10: { auto m = decode_error(p); expect_error_code(m); if (m) check(encode(*m) == std::vector(p.begin(), p.end()), "ERROR round trip"); break; }
        case 11: {
            auto m = decode_frame_result(p);
            expect_error_code(m);
            if (m) check(encode(*m) == std::vector(p.begin(), p.end()), "FRAME_RESULT round trip");
            break;
        }
        default: image(p); break;
    }
    return 0;
}
