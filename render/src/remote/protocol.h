// The remote render protocol's messages (spec/remote.md §2): their bounds,
// encoders and decoders. A decoder treats every byte as hostile: it reads
// within the payload only, checks every enumeration, count and flag, and
// returns an error (corrupt: malformed; limit_exceeded: a length above its
// bound) instead of trusting any of them. Internal header.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/warp.h"
#include "volio/error.h"
#include "volio/render.h"
#include "volio/volume.h"

namespace volio::render::remote {

inline constexpr std::uint32_t kVersion = 1;
inline constexpr std::string_view kMagic = "volio-rs";
inline constexpr std::string_view kAuthContext = "volio-render-server auth v1";
inline constexpr std::size_t kHeaderBytes = 8;
inline constexpr std::size_t kNonceBytes = 32;
inline constexpr std::size_t kMacBytes = 32;
inline constexpr std::uint32_t kMaxReason = 4096;
inline constexpr std::uint32_t kMaxPath = 1024;
inline constexpr int kMaxIntermediateSide = 65536;

enum class Msg : std::uint16_t {
    hello = 1,
    auth = 2,
    volume_begin = 3,
    volume_data = 4,
    volume_path = 5,
    tf = 6,
    options = 7,
    frame = 8,
    bye = 9,
    challenge = 64,
    ready = 65,
    volume_ready = 66,
    frame_result = 67,
    error = 68,
};
const char* msg_name(Msg m);

// ERROR codes; 7 and up leave the session open.
enum class Code : std::uint16_t {
    protocol = 1,
    too_large = 2,
    version = 3,
    auth = 4,
    busy = 5,
    timeout = 6,
    no_volume = 7,
    bad_request = 8,
    limit = 9,
    refused_path = 10,
    cannot_open = 11,
    internal = 12,
};
const char* code_name(Code c);
inline bool closes_session(Code c) { return static_cast<int>(c) < 7; }

struct Header {
    Msg type = Msg::bye;
    std::uint32_t length = 0;
};
// The most payload bytes a message of type `m` may carry from a client;
// `max_data` bounds VOLUME_DATA. Server messages: no fixed bound (0).
std::uint32_t max_payload(Msg m, std::uint32_t max_data);
// The 8 header bytes. Errors: an unknown type or non-zero flags (corrupt).
Result<Header> parse_header(std::span<const std::byte, kHeaderBytes> bytes);
std::array<std::byte, kHeaderBytes> make_header(Msg type, std::uint32_t length);

// Little-endian writer of a payload.
class Writer {
public:
    void u8(std::uint8_t v) { out_.push_back(static_cast<std::byte>(v)); }
    void boolean(bool v) { u8(v ? 1 : 0); }
    void u16(std::uint16_t v);
    void u32(std::uint32_t v);
    void u64(std::uint64_t v);
    void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
    void f64(double v);
    void str(std::string_view s);
    void bytes(std::span<const std::byte> b) { out_.insert(out_.end(), b.begin(), b.end()); }
    std::vector<std::byte>& data() { return out_; }

private:
    std::vector<std::byte> out_;
};

// Reader of one payload: every read checks what is left; the first failure
// sticks and finish() reports it with its offset.
class Reader {
public:
    Reader(std::span<const std::byte> in, std::string what) : in_(in), what_(std::move(what)) {}
    std::uint8_t u8();
    bool boolean();
    std::uint16_t u16();
    std::uint32_t u32();
    std::uint64_t u64();
    std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
    double f64();
    double finite();  // an f64 that must be finite
    std::string str(std::uint32_t max);
    std::span<const std::byte> bytes(std::size_t n);
    std::span<const std::byte> rest();
    void fail(const std::string& why);  // the first failure wins (at the current offset)
    void fail_at(std::size_t offset, const std::string& why);
    bool ok() const { return !error_; }
    std::size_t offset() const { return pos_; }
    // Success when every byte was read and nothing failed.
    Status finish();

private:
    bool need(std::size_t n);
    std::span<const std::byte> in_;
    std::string what_;
    std::size_t pos_ = 0;
    std::optional<Error> error_;
};

// --- messages ---------------------------------------------------------------

struct Hello {
    std::uint32_t version = kVersion;
};
struct Challenge {
    std::uint32_t version = kVersion;
    bool token_required = false;
    std::array<std::uint8_t, kNonceBytes> nonce{};
};
struct Auth {
    std::vector<std::uint8_t> mac;  // empty or kMacBytes
};
struct VolumePath {
    std::string path;
    std::uint64_t frame = 0;
};
struct TfMessage {
    TransferFunction tf;
};
struct FrameRequest {
    std::uint32_t volume_id = 0;
    std::uint64_t sequence = 0;
    std::uint64_t frame = 0;
    Camera camera;
};
struct VolumeReady {
    std::uint32_t id = 0;
    Spec spec;
};
struct ErrorMessage {
    Code code = Code::internal;
    std::string reason;
};
struct FrameTimes {
    double composite_ms = 0, gather_ms = 0, encode_ms = 0;
};
enum class Encoding : std::uint8_t { none = 0, rle = 1, window = 2 };
const char* encoding_name(Encoding e);
struct FrameResult {
    std::uint64_t sequence = 0;
    int width = 0, height = 0;  // the output image
    WarpSetup setup;            // blank, warp matrix, footprint (rows unused)
    int iw = 0, ih = 0;         // the intermediate image
    FrameTimes times;
    std::uint32_t ranks = 1;
    Encoding encoding = Encoding::none;
    std::vector<std::byte> image;  // encoded
};

std::vector<std::byte> encode(const Hello& m);
std::vector<std::byte> encode(const Challenge& m);
std::vector<std::byte> encode(const Auth& m);
std::vector<std::byte> encode_spec(const Spec& spec);  // VOLUME_BEGIN
std::vector<std::byte> encode(const VolumePath& m);
std::vector<std::byte> encode(const TfMessage& m);
std::vector<std::byte> encode_options(const Options& o);  // OPTIONS: all but camera, frame, tf
std::vector<std::byte> encode(const FrameRequest& m);
std::vector<std::byte> encode(const VolumeReady& m);
std::vector<std::byte> encode(const ErrorMessage& m);
std::vector<std::byte> encode(const FrameResult& m);

Result<Hello> decode_hello(std::span<const std::byte> p);
Result<Challenge> decode_challenge(std::span<const std::byte> p);
Result<Auth> decode_auth(std::span<const std::byte> p);
// A spec that passes the gate against `max_bytes` (limit_exceeded beyond it).
Result<Spec> decode_spec(std::span<const std::byte> p, std::uint64_t max_bytes);
Result<VolumePath> decode_volume_path(std::span<const std::byte> p);
Result<TfMessage> decode_tf(std::span<const std::byte> p);
// The fields OPTIONS carries, over `base` (camera, frame and tf kept).
Result<Options> decode_options(std::span<const std::byte> p, Options base = {});
Result<FrameRequest> decode_frame(std::span<const std::byte> p);
Result<VolumeReady> decode_volume_ready(std::span<const std::byte> p, std::uint64_t max_bytes);
Result<ErrorMessage> decode_error(std::span<const std::byte> p);
Result<FrameResult> decode_frame_result(std::span<const std::byte> p);

}  // namespace volio::render::remote
