// The root's half of volio-render-server (server.h, spec/remote.md §1, §3).
#include "remote/server.h"

#include <chrono>
#include <cstdio>
#include <cstring>

#include "io/data_files.h"
#include "remote/auth.h"
#include "remote/image_codec.h"
#include "volio/io.h"

namespace volio::render::remote {

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

void log(const std::string& msg) {
    std::fprintf(stderr, "volio-render-server: %s\n", msg.c_str());
    std::fflush(stderr);
}

// A header "in" DIR for resolve_data_files: names resolve against DIR.
class RootSource : public Source {
public:
    explicit RootSource(const std::string& dir) : name_("--data-root " + dir), path_(dir + "/.volio-root") {}
    const std::string& name() const override { return name_; }
    std::uint64_t size() const override { return 0; }
    Status read_exact(std::uint64_t, std::span<std::byte>, const char*) const override {
        return error(Errc::internal, 0, "not readable");
    }
    Result<std::size_t> read_some(std::uint64_t, std::span<std::byte>) const override { return std::size_t{0}; }
    std::string path() const override { return path_; }

private:
    std::string name_, path_;
};

// One client's session: its volume, transfer function and options.
class Session {
public:
    Session(const ServerConfig& c, Socket& s, Cluster& cl, std::uint32_t& next_id)
        : cfg_(c), sock_(s), cluster_(cl), next_id_(next_id) {}

    // Handles one message; false when the session is over.
    bool handle(const Message& m);
    bool authenticated() const { return state_ == State::ready; }

    // Sends ERROR; false when the code ends the session.
    bool error(Code code, const std::string& reason) {
        log(std::string("client: ") + code_name(code) + ": " + reason);
        (void)send_message(sock_, Msg::error, encode(ErrorMessage{code, reason}), deadline_in(cfg_.message_s));
        return !closes_session(code);
    }

private:
    enum class State { hello, auth, ready };
    bool reply(Msg type, const std::vector<std::byte>& payload) {
        if (Status s = send_message(sock_, type, payload, deadline_in(cfg_.message_s)); !s) {
            log("client: " + s.error().message);
            return false;
        }
        return true;
    }
    bool on_hello(const Message& m);
    bool on_auth(const Message& m);
    bool on_volume_begin(const Message& m);
    bool on_volume_data(const Message& m);
    bool on_volume_path(const Message& m);
    bool on_frame(const Message& m);
    bool volume_ready();  // the upload or path is complete: share it, answer
    bool refuse_volume(const Error& e);

    const ServerConfig& cfg_;
    Socket& sock_;
    Cluster& cluster_;
    std::uint32_t& next_id_;
    State state_ = State::hello;
    std::array<std::uint8_t, kNonceBytes> nonce_{};
    // The volume, and its upload while VOLUME_DATA comes in.
    std::unique_ptr<Volume> volume_;
    std::unique_ptr<SectionRenderer> renderer_;
    std::uint32_t volume_id_ = 0;
    std::unique_ptr<Volume> upload_;
    std::uint64_t upload_done_ = 0, upload_total_ = 0;
    bool discarding_ = false;  // VOLUME_DATA of a refused upload
    TransferFunction tf_;
    Options options_;
};

bool Session::handle(const Message& m) {
    const Msg t = m.header.type;
    if (state_ == State::hello) {
        if (t != Msg::hello) return error(Code::protocol, std::string("expected HELLO, got ") + msg_name(t));
        return on_hello(m);
    }
    if (state_ == State::auth) {
        if (t != Msg::auth) return error(Code::protocol, std::string("expected AUTH, got ") + msg_name(t));
        return on_auth(m);
    }
    if (t != Msg::volume_data) discarding_ = false;
    if (upload_ && t != Msg::volume_data)
        return error(Code::protocol, std::string(msg_name(t)) + " in the middle of an upload (" +
                                         std::to_string(upload_done_) + " of " + std::to_string(upload_total_) + " bytes)");
    switch (t) {
        case Msg::volume_begin: return on_volume_begin(m);
        case Msg::volume_data: return on_volume_data(m);
        case Msg::volume_path: return on_volume_path(m);
        case Msg::tf: {
            auto tf = decode_tf(m.payload);
            if (!tf) return error(Code::protocol, tf.error().to_string());
            tf_ = std::move(tf->tf);
            return true;
        }
        case Msg::options: {
            auto o = decode_options(m.payload, options_);
            if (!o) return error(Code::protocol, o.error().to_string());
            options_ = *o;
            return true;
        }
        case Msg::frame: return on_frame(m);
        case Msg::bye: return false;
        default: return error(Code::protocol, std::string(msg_name(t)) + " is not a client message");
    }
}

bool Session::on_hello(const Message& m) {
    auto h = decode_hello(m.payload);
    if (!h) return error(Code::protocol, h.error().to_string());
    if (h->version != kVersion)
        return error(Code::version, "protocol version " + std::to_string(h->version) + ", this server speaks " +
                                        std::to_string(kVersion));
    auto n = make_nonce();
    if (!n) {  // no nonce, no session: say why, then end it whatever the code
        error(Code::internal, n.error().message);
        return false;
    }
    nonce_ = *n;
    Challenge c;
    c.token_required = cfg_.token.has_value();
    c.nonce = nonce_;
    state_ = State::auth;
    return reply(Msg::challenge, encode(c));
}

bool Session::on_auth(const Message& m) {
    auto a = decode_auth(m.payload);
    if (!a) return error(Code::protocol, a.error().to_string());
    if (cfg_.token && !mac_matches(*cfg_.token, nonce_, a->mac))
        return error(Code::auth, a->mac.empty() ? "this server wants a token" : "wrong token");
    state_ = State::ready;
    return reply(Msg::ready, {});
}

bool Session::refuse_volume(const Error& e) {
    const Code c = e.code == Errc::limit_exceeded ? Code::limit
                   : e.code == Errc::unsupported  ? Code::refused_path
                   : e.code == Errc::usage        ? Code::bad_request
                                                  : Code::cannot_open;
    return error(c, e.to_string());
}

bool Session::on_volume_begin(const Message& m) {
    auto spec = decode_spec(m.payload, cfg_.max_memory);
    if (!spec) {
        if (spec.error().code != Errc::limit_exceeded) return error(Code::protocol, spec.error().to_string());
        discarding_ = true;  // the client sends the data regardless: dropped unread
        return error(Code::limit, spec.error().message + " (--max-memory)");
    }
    // The new volume replaces the old one: free that first.
    renderer_.reset();
    volume_.reset();
    volume_id_ = 0;
    try {
        upload_ = std::make_unique<Volume>(Volume::allocate(*spec));
    } catch (const std::bad_alloc&) {
        discarding_ = true;
        return error(Code::limit, "cannot allocate " + std::to_string(spec->bytes_per_frame() * spec->frames) + " bytes");
    }
    upload_done_ = 0;
    upload_total_ = spec->bytes_per_frame() * spec->frames;
    return true;
}

bool Session::on_volume_data(const Message& m) {
    if (discarding_) return true;
    if (!upload_) return error(Code::protocol, "VOLUME_DATA without VOLUME_BEGIN");
    if (m.payload.size() > upload_total_ - upload_done_)
        return error(Code::protocol, "VOLUME_DATA past the volume's " + std::to_string(upload_total_) + " bytes");
    // Into the frame buffers, across their boundaries.
    std::size_t at = 0;
    const std::uint64_t per_frame = upload_->spec.bytes_per_frame();
    while (at < m.payload.size()) {
        const std::uint64_t f = upload_done_ / per_frame, off = upload_done_ % per_frame;
        const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(per_frame - off, m.payload.size() - at));
        std::memcpy(upload_->frames[f].data() + off, m.payload.data() + at, n);
        at += n;
        upload_done_ += n;
    }
    if (upload_done_ < upload_total_) return true;
    volume_ = std::move(upload_);
    return volume_ready();
}

bool Session::on_volume_path(const Message& m) {
    auto p = decode_volume_path(m.payload);
    if (!p) return error(Code::protocol, p.error().to_string());
    if (!cfg_.data_root) return error(Code::refused_path, "this server names no --data-root: upload the volume");
    renderer_.reset();
    volume_.reset();
    volume_id_ = 0;
    const RootSource root(*cfg_.data_root);
    auto files = resolve_data_files({p->path}, root, false, "volume");
    if (!files) return refuse_volume(files.error());
    ReadOptions ro;
    ro.limits.max_total_bytes = cfg_.max_memory;
    auto opened = volio::open(files->front().path, ro);
    if (!opened) return refuse_volume(opened.error());
    if (p->frame >= opened->spec.frames)
        return error(Code::bad_request, "time step " + std::to_string(p->frame) + ": the volume has " +
                                            std::to_string(opened->spec.frames));
    auto v = opened->read_frames(p->frame, 1);
    if (!v) return refuse_volume(v.error());
    volume_ = std::make_unique<Volume>(std::move(*v));
    return volume_ready();
}

bool Session::volume_ready() {
    if (Status s = cluster_.share(*volume_); !s) {  // the ranks lack the volume: the session cannot go on
        error(Code::internal, s.error().to_string());
        return false;
    }
    renderer_ = std::make_unique<SectionRenderer>(*volume_);
    volume_id_ = ++next_id_;
    return reply(Msg::volume_ready, encode(VolumeReady{volume_id_, volume_->spec}));
}

bool Session::on_frame(const Message& m) {
    auto f = decode_frame(m.payload);
    if (!f) return error(Code::protocol, f.error().to_string());
    if (!volume_ || f->volume_id != volume_id_)
        return error(Code::no_volume, "volume " + std::to_string(f->volume_id) + " is not this connection's (" +
                                          (volume_ ? "volume " + std::to_string(volume_id_) : std::string("none")) + ")");
    Options o = options_;
    o.camera = f->camera;
    o.frame = f->frame;
    o.tf = tf_;
    o.stats = nullptr;
    const std::uint64_t vbytes = volume_->spec.bytes_per_frame() * volume_->spec.frames;
    o.memory_budget = cfg_.max_memory > vbytes ? cfg_.max_memory - vbytes : 1;
    if (o.frame >= volume_->spec.frames)
        return error(Code::bad_request, "time step " + std::to_string(o.frame) + ": the volume has " +
                                            std::to_string(volume_->spec.frames));
    if (Status s = check_remote_options(volume_->spec, o); !s) return error(Code::bad_request, s.error().message);
    FrameTimes times;
    auto setup = cluster_.frame(o, cfg_.root_share, *renderer_, times);
    if (!setup) return error(setup.error().code == Errc::usage ? Code::bad_request : Code::internal, setup.error().message);
    FrameResult r;
    r.sequence = f->sequence;
    r.width = o.width;
    r.height = o.height;
    r.setup = *setup;
    r.times = times;
    r.ranks = static_cast<std::uint32_t>(cluster_.ranks());
    if (!setup->blank) {
        const Intermediate& im = renderer_->intermediate();
        const auto t0 = Clock::now();
        EncodedImage e = encode_smallest(im.rgba, im.w, im.h);
        r.times.encode_ms = ms_since(t0);
        r.iw = im.w;
        r.ih = im.h;
        r.encoding = e.encoding;
        r.image = std::move(e.bytes);
    }
    return reply(Msg::frame_result, encode(r));
}

}  // namespace

Result<WarpSetup> SoloCluster::frame(const Options& o, double, SectionRenderer& root, FrameTimes& times) {
    const auto t0 = Clock::now();
    auto s = root.composite(o, {});
    times.composite_ms = ms_since(t0);
    return s;
}

Result<std::unique_ptr<Server>> Server::open(const ServerConfig& c) {
    if (!is_loopback(c.listen.host) && !c.token)
        return make_error(Errc::usage, "", std::nullopt,
                          "--listen " + c.listen.host + ": an address other than loopback needs --token-file");
    std::uint16_t port = 0;
    auto s = listen_on(c.listen, port);
    if (!s) return s.take_error();
    return std::unique_ptr<Server>(new Server(c, std::move(*s), port));
}

void Server::serve(Cluster& cluster, const std::atomic<bool>& stop) {
    while (!stop) {
        if (!readable(listener_, 100)) continue;
        Socket client = accept_from(listener_);
        if (client.open()) session(std::move(client), cluster, stop);
    }
}

void Server::session(Socket client, Cluster& cluster, const std::atomic<bool>& stop) {
    static std::uint32_t next_id = 0;
    Session s(config_, client, cluster, next_id);
    auto idle_until = deadline_in(config_.idle_s);
    while (!stop) {
        // The client's messages (and its end) first: a client that left is
        // gone before one that connects after it is told the server is busy.
        if (!readable(client, 0)) {
            if (readable(listener_, 0)) {
                Socket other = accept_from(listener_);
                if (other.open()) {
                    log("a second client: busy");
                    (void)send_message(other, Msg::error,
                                       encode(ErrorMessage{Code::busy, "the server is serving another client"}), deadline_in(1));
                }
                continue;
            }
            if (Clock::now() >= idle_until) {
                s.error(Code::timeout, "no message for " + std::to_string(config_.idle_s) + " s (--idle-timeout)");
                return;
            }
            if (!readable(client, 50)) continue;
        }
        // Until authenticated, no message may be large (VOLUME_DATA is refused).
        const bool ready = s.authenticated();
        auto m = recv_message(client, deadline_in(config_.message_s), config_.message_s, [&](Msg t) -> std::uint64_t {
            return ready || t == Msg::hello || t == Msg::auth ? max_payload(t, config_.max_message) : 0;
        });
        if (!m) {
            const Error& e = m.error();
            if (e.code == Errc::limit_exceeded) s.error(Code::too_large, e.message);
            else if (e.code == Errc::corrupt) s.error(Code::protocol, e.message);
            else if (e.message.rfind("timed out", 0) == 0) s.error(Code::timeout, e.message + " (--message-timeout)");
            else log("client: " + e.message);
            return;
        }
        if (!s.handle(*m)) return;
        idle_until = deadline_in(config_.idle_s);
    }
}

}  // namespace volio::render::remote
