// The remote render protocol (protocol.h, spec/remote.md §2).
#include "remote/protocol.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "volio/limits.h"
#include "volio/tf_io.h"

namespace volio::render::remote {

namespace {

Error corrupt(std::string msg) { return make_error(Errc::corrupt, "", std::nullopt, std::move(msg)); }

}  // namespace

const char* msg_name(Msg m) {
    switch (m) {
        case Msg::hello: return "HELLO";
        case Msg::auth: return "AUTH";
        case Msg::volume_begin: return "VOLUME_BEGIN";
        case Msg::volume_data: return "VOLUME_DATA";
        case Msg::volume_path: return "VOLUME_PATH";
        case Msg::tf: return "TF";
        case Msg::options: return "OPTIONS";
        case Msg::frame: return "FRAME";
        case Msg::bye: return "BYE";
        case Msg::challenge: return "CHALLENGE";
        case Msg::ready: return "READY";
        case Msg::volume_ready: return "VOLUME_READY";
        case Msg::frame_result: return "FRAME_RESULT";
        case Msg::error: return "ERROR";
    }
    return "?";
}

const char* code_name(Code c) {
    switch (c) {
        case Code::protocol: return "protocol";
        case Code::too_large: return "too_large";
        case Code::version: return "version";
        case Code::auth: return "auth";
        case Code::busy: return "busy";
        case Code::timeout: return "timeout";
        case Code::no_volume: return "no_volume";
        case Code::bad_request: return "bad_request";
        case Code::limit: return "limit";
        case Code::refused_path: return "refused_path";
        case Code::cannot_open: return "cannot_open";
        case Code::internal: return "internal";
    }
    return "?";
}

const char* encoding_name(Encoding e) {
    switch (e) {
        case Encoding::none: return "none";
        case Encoding::rle: return "rle";
        case Encoding::window: return "window";
    }
    return "?";
}

std::uint32_t max_payload(Msg m, std::uint32_t max_data) {
    switch (m) {
        case Msg::hello: return 12;
        case Msg::auth: return 1 + kMacBytes;
        case Msg::volume_begin: return 64 * 1024;
        case Msg::volume_data: return max_data;
        case Msg::volume_path: return 4 + kMaxPath + 8;
        case Msg::tf: return 1024 * 1024;
        case Msg::options: return 4096;
        case Msg::frame: return 4096;
        case Msg::bye: return 0;
        default: return 0;  // not a client message
    }
}

Result<Header> parse_header(std::span<const std::byte, kHeaderBytes> b) {
    auto byte = [&](int i) { return static_cast<std::uint32_t>(b[static_cast<std::size_t>(i)]); };
    const std::uint32_t type = byte(0) | byte(1) << 8, flags = byte(2) | byte(3) << 8;
    const std::uint32_t length = byte(4) | byte(5) << 8 | byte(6) << 16 | byte(7) << 24;
    if (flags != 0) return corrupt("message header: flags " + std::to_string(flags) + " (must be 0)");
    const Msg m = static_cast<Msg>(type);
    if ((type < 1 || type > 9) && (type < 64 || type > 68))
        return corrupt("message header: unknown type " + std::to_string(type));
    return Header{m, length};
}

std::array<std::byte, kHeaderBytes> make_header(Msg type, std::uint32_t length) {
    const auto t = static_cast<std::uint16_t>(type);
    return {static_cast<std::byte>(t & 0xff), static_cast<std::byte>(t >> 8), std::byte{0}, std::byte{0},
            static_cast<std::byte>(length & 0xff), static_cast<std::byte>((length >> 8) & 0xff),
            static_cast<std::byte>((length >> 16) & 0xff), static_cast<std::byte>(length >> 24)};
}

// --- Writer / Reader ----------------------------------------------------------

void Writer::u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
}
void Writer::u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
}
void Writer::u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
}
void Writer::f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
void Writer::str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes(std::as_bytes(std::span(s.data(), s.size())));
}

void Reader::fail(const std::string& why) { fail_at(pos_, why); }
void Reader::fail_at(std::size_t offset, const std::string& why) {
    if (!error_) error_ = make_error(Errc::corrupt, "", offset, what_ + ": " + why);
}

bool Reader::need(std::size_t n) {
    if (error_) return false;
    if (in_.size() - pos_ < n) {
        fail("ends after " + std::to_string(in_.size()) + " bytes, " + std::to_string(n) + " more needed");
        return false;
    }
    return true;
}

std::uint8_t Reader::u8() {
    if (!need(1)) return 0;
    return static_cast<std::uint8_t>(in_[pos_++]);
}
bool Reader::boolean() {
    const std::size_t at = pos_;
    const std::uint8_t v = u8();
    if (v > 1 && !error_) error_ = make_error(Errc::corrupt, "", at, what_ + ": a flag of " + std::to_string(v) + " (0 or 1)");
    return v == 1;
}
std::uint16_t Reader::u16() {
    if (!need(2)) return 0;
    std::uint16_t v = 0;
    for (int i = 0; i < 2; ++i) v = static_cast<std::uint16_t>(v | static_cast<std::uint16_t>(in_[pos_++]) << (8 * i));
    return v;
}
std::uint32_t Reader::u32() {
    if (!need(4)) return 0;
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(in_[pos_++]) << (8 * i);
    return v;
}
std::uint64_t Reader::u64() {
    if (!need(8)) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(in_[pos_++]) << (8 * i);
    return v;
}
double Reader::f64() { return std::bit_cast<double>(u64()); }
double Reader::finite() {
    const std::size_t at = pos_;
    const double v = f64();
    if (!std::isfinite(v) && !error_) error_ = make_error(Errc::corrupt, "", at, what_ + ": a number that is not finite");
    return std::isfinite(v) ? v : 0.0;
}
std::string Reader::str(std::uint32_t max) {
    const std::size_t at = pos_;
    const std::uint32_t n = u32();
    if (error_) return {};
    if (n > max) {
        error_ = make_error(Errc::corrupt, "", at,
                            what_ + ": a string of " + std::to_string(n) + " bytes (at most " + std::to_string(max) + ")");
        return {};
    }
    const auto b = bytes(n);
    return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}
std::span<const std::byte> Reader::bytes(std::size_t n) {
    if (!need(n)) return {};
    const auto s = in_.subspan(pos_, n);
    pos_ += n;
    return s;
}
std::span<const std::byte> Reader::rest() { return bytes(in_.size() - pos_); }
Status Reader::finish() {
    if (!error_ && pos_ != in_.size())
        fail(std::to_string(in_.size() - pos_) + " bytes left over");
    if (error_) return *error_;
    return Status::success();
}

// --- messages -----------------------------------------------------------------

namespace {

void put_camera(Writer& w, const Camera& c) {
    w.f64(c.azimuth_deg);
    w.f64(c.elevation_deg);
    w.f64(c.roll_deg);
    w.f64(c.scale);
    w.boolean(c.distance.has_value());
    if (c.distance) w.f64(*c.distance);
    w.f64(c.fov_deg);
}

Camera get_camera(Reader& r) {
    Camera c;
    c.azimuth_deg = r.finite();
    c.elevation_deg = r.finite();
    c.roll_deg = r.finite();
    c.scale = r.finite();
    if (r.boolean()) c.distance = r.finite();
    c.fov_deg = r.finite();
    if (c.scale < 0) r.fail("a negative scale");
    if (c.distance && (c.fov_deg <= 0 || c.fov_deg >= 180)) r.fail("a field of view outside (0, 180) degrees");
    return c;
}

void put_spec(Writer& w, const Spec& s) {
    for (auto d : s.dims) w.u64(d);
    w.u64(s.frames);
    w.u8(static_cast<std::uint8_t>(s.type));
    w.u32(s.channel_count());
    for (const Channel& c : s.channels) {
        w.f64(c.range.min);
        w.f64(c.range.max);
        w.f64(c.mapped.min);
        w.f64(c.mapped.max);
    }
    for (double v : s.spacing) w.f64(v);
}

Result<Spec> get_spec(Reader& r, std::uint64_t max_bytes) {
    Spec s;
    for (auto& d : s.dims) d = r.u64();
    s.frames = r.u64();
    const std::uint8_t type = r.u8();
    if (type > static_cast<std::uint8_t>(SampleType::f64)) r.fail("sample type " + std::to_string(type) + " (0..7)");
    s.type = static_cast<SampleType>(type <= 7 ? type : 0);
    const std::uint32_t channels = r.u32();
    if (r.ok() && (channels < 1 || channels > 256)) r.fail(std::to_string(channels) + " channels (1..256)");
    if (!r.ok()) {
        if (Status st = r.finish(); !st) return st.error();
    }
    s.channels.assign(channels, Channel{});
    for (Channel& c : s.channels) {
        c.range.min = r.finite();
        c.range.max = r.finite();
        c.mapped.min = r.finite();
        c.mapped.max = r.finite();
    }
    for (double& v : s.spacing) v = r.f64();  // not finite or not positive: 1 mm (spec/render.md)
    if (Status st = r.finish(); !st) return st.error();
    Limits lim;
    lim.max_total_bytes = max_bytes;
    Evidence ev;
    ev.available_bytes = ~std::uint64_t{0};  // the bytes follow in VOLUME_DATA, counted there
    if (Status st = check_spec(s, lim, ev, ""); !st) return st.error();
    return s;
}

void put_setup(Writer& w, const WarpSetup& s) {
    for (double v : s.m) w.f64(v);
    w.boolean(s.footprint.has_value());
    if (s.footprint) {
        const Footprint& f = *s.footprint;
        w.f64(f.q);
        w.f64(f.a0);
        w.f64(f.b0);
        w.f64(f.sa);
        w.f64(f.sb);
        w.i32(f.na);
        w.i32(f.nb);
        w.i32(f.nc);
    }
}

}  // namespace

std::vector<std::byte> encode(const Hello& m) {
    Writer w;
    for (char c : kMagic) w.u8(static_cast<std::uint8_t>(c));
    w.u32(m.version);
    return std::move(w.data());
}

Result<Hello> decode_hello(std::span<const std::byte> p) {
    Reader r(p, "HELLO");
    const auto magic = r.bytes(kMagic.size());
    if (r.ok() && std::memcmp(magic.data(), kMagic.data(), kMagic.size()) != 0)
        r.fail("not a volio render client (no 'volio-rs' magic)");
    Hello h;
    h.version = r.u32();
    if (Status st = r.finish(); !st) return st.error();
    return h;
}

std::vector<std::byte> encode(const Challenge& m) {
    Writer w;
    w.u32(m.version);
    w.boolean(m.token_required);
    w.bytes(std::as_bytes(std::span(m.nonce)));
    return std::move(w.data());
}

Result<Challenge> decode_challenge(std::span<const std::byte> p) {
    Reader r(p, "CHALLENGE");
    Challenge c;
    c.version = r.u32();
    c.token_required = r.boolean();
    const auto n = r.bytes(kNonceBytes);
    if (r.ok()) std::memcpy(c.nonce.data(), n.data(), kNonceBytes);
    if (Status st = r.finish(); !st) return st.error();
    return c;
}

std::vector<std::byte> encode(const Auth& m) {
    Writer w;
    w.u8(static_cast<std::uint8_t>(m.mac.size()));
    w.bytes(std::as_bytes(std::span(m.mac)));
    return std::move(w.data());
}

Result<Auth> decode_auth(std::span<const std::byte> p) {
    Reader r(p, "AUTH");
    const std::uint8_t n = r.u8();
    if (r.ok() && n != 0 && n != kMacBytes) r.fail("an HMAC of " + std::to_string(n) + " bytes (0 or 32)");
    Auth a;
    const auto b = r.bytes(r.ok() ? n : 0);
    const auto* u = reinterpret_cast<const std::uint8_t*>(b.data());
    a.mac.assign(u, u + b.size());
    if (Status st = r.finish(); !st) return st.error();
    return a;
}

std::vector<std::byte> encode_spec(const Spec& spec) {
    Writer w;
    put_spec(w, spec);
    return std::move(w.data());
}

Result<Spec> decode_spec(std::span<const std::byte> p, std::uint64_t max_bytes) {
    Reader r(p, "VOLUME_BEGIN");
    return get_spec(r, max_bytes);
}

std::vector<std::byte> encode(const VolumePath& m) {
    Writer w;
    w.str(m.path);
    w.u64(m.frame);
    return std::move(w.data());
}

Result<VolumePath> decode_volume_path(std::span<const std::byte> p) {
    Reader r(p, "VOLUME_PATH");
    VolumePath v;
    v.path = r.str(kMaxPath);
    v.frame = r.u64();
    if (Status st = r.finish(); !st) return st.error();
    return v;
}

std::vector<std::byte> encode(const TfMessage& m) {
    Writer w;
    w.str(format_vtf(m.tf));
    w.u32(static_cast<std::uint32_t>(m.tf.table_entries()));
    w.bytes(std::as_bytes(std::span(m.tf.table)));
    return std::move(w.data());
}

Result<TfMessage> decode_tf(std::span<const std::byte> p) {
    Reader r(p, "TF");
    const std::string text = r.str(max_payload(Msg::tf, 0));
    const std::uint32_t entries = r.u32();
    if (r.ok() && (entries == 1 || entries > 65536)) r.fail(std::to_string(entries) + " table entries (0 or 2..65536)");
    const auto table = r.bytes(r.ok() ? std::size_t{entries} * 4 : 0);
    if (Status st = r.finish(); !st) return st.error();
    TfMessage m;
    if (entries > 0) {
        const auto* u = reinterpret_cast<const std::uint8_t*>(table.data());
        m.tf.table.assign(u, u + table.size());
        if (!text.empty()) return corrupt("TF: a lookup table with widget lines");
        return m;
    }
    auto tfs = parse_vtf(text, "TF");
    if (!tfs) {
        Error e = tfs.take_error();
        e.code = Errc::corrupt;
        e.file.clear();
        e.message = "TF: " + e.message;
        return e;
    }
    if (tfs->size() != 1) return corrupt("TF: " + std::to_string(tfs->size()) + " transfer functions (one)");
    m.tf = std::move(tfs->front());
    return m;
}

std::vector<std::byte> encode_options(const Options& o) {
    Writer w;
    w.u8(o.mode == Mode::preintegrated ? 1 : o.mode == Mode::mip ? 2 : o.mode == Mode::shearwarp ? 0 : 255);
    w.i32(o.width);
    w.i32(o.height);
    w.u32(o.channel);
    w.f64(o.ert_threshold);
    w.boolean(o.empty_space_skipping);
    w.boolean(o.clip.has_value());
    if (o.clip) {
        for (double v : o.clip->normal) w.f64(v);
        w.f64(o.clip->offset);
        w.boolean(o.clip->opaque);
    }
    w.boolean(o.probe.has_value());
    if (o.probe) {
        for (double v : o.probe->min) w.f64(v);
        for (double v : o.probe->max) w.f64(v);
    }
    w.f64(o.quality);
    w.boolean(o.preint_bilinear);
    w.i32(o.threads);
    w.i32(o.preint_table_size);
    return std::move(w.data());
}

Result<Options> decode_options(std::span<const std::byte> p, Options o) {
    Reader r(p, "OPTIONS");
    const std::uint8_t mode = r.u8();
    if (r.ok() && mode > 2) r.fail_at(0, "render mode " + std::to_string(mode) + " (0 shearwarp, 1 preint, 2 mip)");
    o.mode = mode == 1 ? Mode::preintegrated : mode == 2 ? Mode::mip : Mode::shearwarp;
    o.width = r.i32();
    o.height = r.i32();
    o.channel = r.u32();
    o.ert_threshold = r.finite();
    o.empty_space_skipping = r.boolean();
    o.clip.reset();
    if (r.boolean()) {
        ClipPlane c;
        for (double& v : c.normal) v = r.finite();
        c.offset = r.finite();
        c.opaque = r.boolean();
        o.clip = c;
    }
    o.probe.reset();
    if (r.boolean()) {
        Probe b;
        for (double& v : b.min) v = r.finite();
        for (double& v : b.max) v = r.finite();
        o.probe = b;
    }
    o.quality = r.finite();
    o.preint_bilinear = r.boolean();
    o.threads = r.i32();
    o.preint_table_size = r.i32();
    if (r.ok() && (o.ert_threshold <= 0 || o.ert_threshold > 1)) r.fail("an early-ray-termination opacity outside (0, 1]");
    if (r.ok() && (o.quality < 0 || o.quality > 16)) r.fail("a quality outside 0..16");
    if (r.ok() && (o.threads < 0 || o.threads > 1024)) r.fail("a thread count outside 0..1024");
    if (r.ok() && (o.preint_table_size < 2 || o.preint_table_size > 4096))
        r.fail("a pre-integration table size outside 2..4096");
    if (Status st = r.finish(); !st) return st.error();
    return o;
}

std::vector<std::byte> encode(const FrameRequest& m) {
    Writer w;
    w.u32(m.volume_id);
    w.u64(m.sequence);
    w.u64(m.frame);
    put_camera(w, m.camera);
    return std::move(w.data());
}

Result<FrameRequest> decode_frame(std::span<const std::byte> p) {
    Reader r(p, "FRAME");
    FrameRequest f;
    f.volume_id = r.u32();
    f.sequence = r.u64();
    f.frame = r.u64();
    f.camera = get_camera(r);
    if (Status st = r.finish(); !st) return st.error();
    return f;
}

std::vector<std::byte> encode(const VolumeReady& m) {
    Writer w;
    w.u32(m.id);
    put_spec(w, m.spec);
    return std::move(w.data());
}

Result<VolumeReady> decode_volume_ready(std::span<const std::byte> p, std::uint64_t max_bytes) {
    Reader r(p, "VOLUME_READY");
    VolumeReady v;
    v.id = r.u32();
    auto spec = get_spec(r, max_bytes);
    if (!spec) return spec.take_error();
    v.spec = std::move(*spec);
    return v;
}

std::vector<std::byte> encode(const ErrorMessage& m) {
    Writer w;
    w.u16(static_cast<std::uint16_t>(m.code));
    w.str(m.reason.substr(0, kMaxReason));
    return std::move(w.data());
}

Result<ErrorMessage> decode_error(std::span<const std::byte> p) {
    Reader r(p, "ERROR");
    const std::uint16_t code = r.u16();
    if (r.ok() && (code < 1 || code > 12)) r.fail("error code " + std::to_string(code) + " (1..12)");
    ErrorMessage e;
    e.code = static_cast<Code>(code);
    e.reason = r.str(kMaxReason);
    if (Status st = r.finish(); !st) return st.error();
    return e;
}

std::vector<std::byte> encode(const FrameResult& m) {
    Writer w;
    w.u64(m.sequence);
    w.i32(m.width);
    w.i32(m.height);
    w.boolean(m.setup.blank);
    if (!m.setup.blank) {
        w.i32(m.iw);
        w.i32(m.ih);
        put_setup(w, m.setup);
    }
    w.f64(m.times.composite_ms);
    w.f64(m.times.gather_ms);
    w.f64(m.times.encode_ms);
    w.u32(m.ranks);
    if (!m.setup.blank) {
        w.u8(static_cast<std::uint8_t>(m.encoding));
        w.u64(m.image.size());
        w.bytes(m.image);
    }
    return std::move(w.data());
}

Result<FrameResult> decode_frame_result(std::span<const std::byte> p) {
    Reader r(p, "FRAME_RESULT");
    FrameResult m;
    m.sequence = r.u64();
    m.width = r.i32();
    m.height = r.i32();
    if (r.ok() && (m.width < 1 || m.height < 1 || m.width > 16384 || m.height > 16384))
        r.fail("an image of " + std::to_string(m.width) + "x" + std::to_string(m.height) + " pixels");
    m.setup.blank = r.boolean();
    if (!m.setup.blank) {
        m.iw = r.i32();
        m.ih = r.i32();
        if (r.ok() && (m.iw < 0 || m.ih < 0 || m.iw > kMaxIntermediateSide || m.ih > kMaxIntermediateSide))
            r.fail("an intermediate image of " + std::to_string(m.iw) + "x" + std::to_string(m.ih) + " pixels");
        for (double& v : m.setup.m) v = r.finite();
        if (r.boolean()) {
            Footprint f;
            f.q = r.finite();
            f.a0 = r.finite();
            f.b0 = r.finite();
            f.sa = r.finite();
            f.sb = r.finite();
            f.na = r.i32();
            f.nb = r.i32();
            f.nc = r.i32();
            if (r.ok() && (f.q <= 0 || f.na < 1 || f.nb < 1 || f.nc < 1)) r.fail("a footprint of no extent");
            m.setup.footprint = f;
        }
    }
    m.times.composite_ms = r.f64();
    m.times.gather_ms = r.f64();
    m.times.encode_ms = r.f64();
    m.ranks = r.u32();
    if (!m.setup.blank) {
        const std::uint8_t enc = r.u8();
        if (r.ok() && enc > 2) r.fail("image encoding " + std::to_string(enc) + " (0..2)");
        m.encoding = static_cast<Encoding>(enc);
        const std::uint64_t n = r.u64();
        const auto b = r.bytes(r.ok() && n <= p.size() ? n : p.size() + 1);
        m.image.assign(b.begin(), b.end());
    }
    if (Status st = r.finish(); !st) return st.error();
    return m;
}

}  // namespace volio::render::remote
