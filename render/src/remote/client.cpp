// The client of volio-render-server (volio/remote.h, spec/remote.md §3): it
// sends what changed since the last frame, then warps the intermediate image
// the server returns with the local renderer's own warp.
#include <chrono>
#include <cstring>
#include <deque>

#include "remote/auth.h"
#include "remote/image_codec.h"
#include "remote/net.h"
#include "remote/protocol.h"
#include "remote/section.h"
#include "volio/remote.h"

namespace volio::render {

using namespace remote;

struct RemoteRenderer::Impl {
    RemoteOptions opt;
    std::string name;  // HOST:PORT, for messages
    Socket sock;
    std::uint32_t volume_id = 0;
    std::optional<Spec> spec;
    std::optional<TransferFunction> sent_tf;
    std::vector<std::byte> sent_options;
    std::uint64_t sequence = 0;
    struct Pending {
        std::uint64_t sequence;
        int threads;
        Clock::time_point sent;
    };
    std::deque<Pending> pending;
    Intermediate im;

    Error fail(Errc code, const std::string& msg) const { return make_error(code, name, std::nullopt, msg); }
    Error fail(const Error& e) const { return make_error(e.code, name, std::nullopt, e.message); }

    Status send(Msg type, std::span<const std::byte> payload) {
        if (!sock.open()) return fail(Errc::cannot_open, "the connection is closed");
        if (Status s = send_message(sock, type, payload, deadline_in(opt.timeout_s)); !s) {
            sock.close();
            return fail(s.error());
        }
        return Status::success();
    }
    // The next message; an ERROR becomes this error (closing the connection
    // when the server closes it).
    Result<Message> recv(Msg want) {
        if (!sock.open()) return fail(Errc::cannot_open, "the connection is closed");
        auto m = recv_message(sock, deadline_in(opt.timeout_s), opt.timeout_s, [&](Msg) -> std::uint64_t {
            return std::min<std::uint64_t>(0xffffffffu, opt.max_memory + 4096);
        });
        if (!m) {
            sock.close();
            return fail(m.error());
        }
        if (m->header.type == Msg::error) {
            auto e = decode_error(m->payload);
            if (!e) {
                sock.close();
                return fail(e.error());
            }
            if (closes_session(e->code)) sock.close();
            const Errc c = e->code == Code::bad_request ? Errc::usage
                           : e->code == Code::limit    ? Errc::limit_exceeded
                           : e->code == Code::protocol ? Errc::corrupt
                                                       : Errc::cannot_open;
            return fail(c, "server: " + e->reason + " (" + code_name(e->code) + ")");
        }
        if (m->header.type != want) {
            sock.close();
            return fail(Errc::corrupt, std::string("expected ") + msg_name(want) + ", got " + msg_name(m->header.type));
        }
        return m;
    }
};

RemoteRenderer::RemoteRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RemoteRenderer::~RemoteRenderer() {
    if (impl_ && impl_->sock.open()) (void)send_message(impl_->sock, Msg::bye, {}, deadline_in(1));
}

Result<std::unique_ptr<RemoteRenderer>> RemoteRenderer::connect(const RemoteOptions& options) {
    auto ep = parse_endpoint(options.endpoint, "--remote");
    if (!ep) return ep.take_error();
    auto impl = std::make_unique<Impl>();
    impl->opt = options;
    impl->name = options.endpoint;
    auto s = connect_to(*ep, options.timeout_s);
    if (!s) return impl->fail(s.error());
    impl->sock = std::move(*s);
    if (Status st = impl->send(Msg::hello, encode(Hello{})); !st) return st.error();
    auto m = impl->recv(Msg::challenge);
    if (!m) return m.take_error();
    auto c = decode_challenge(m->payload);
    if (!c) return impl->fail(c.error());
    if (c->version != kVersion)
        return impl->fail(Errc::cannot_open, "the server speaks protocol version " + std::to_string(c->version) +
                                                 ", this client " + std::to_string(kVersion));
    Auth a;
    if (c->token_required) {
        if (!options.token) return impl->fail(Errc::cannot_open, "the server wants a token (--token-file)");
        const auto mac = auth_mac(*options.token, c->nonce);
        a.mac.assign(mac.begin(), mac.end());
    }
    if (Status st = impl->send(Msg::auth, encode(a)); !st) return st.error();
    if (auto r = impl->recv(Msg::ready); !r) return r.take_error();
    return std::unique_ptr<RemoteRenderer>(new RemoteRenderer(std::move(impl)));
}

Status RemoteRenderer::upload(const Volume& v) {
    Impl& d = *impl_;
    if (Status s = d.send(Msg::volume_begin, encode_spec(v.spec)); !s) return s;
    constexpr std::size_t chunk = 8u << 20;  // below the server's default --max-message
    for (const FrameBuffer& f : v.frames)
        for (std::size_t at = 0; at < f.size(); at += chunk)
            if (Status s = d.send(Msg::volume_data, f.bytes().subspan(at, std::min(chunk, f.size() - at))); !s) return s;
    auto m = d.recv(Msg::volume_ready);
    if (!m) return m.error();
    auto r = decode_volume_ready(m->payload, d.opt.max_memory);
    if (!r) return d.fail(r.error());
    d.volume_id = r->id;
    d.spec = v.spec;
    return Status::success();
}

Result<Spec> RemoteRenderer::open_path(const std::string& path, std::uint64_t frame) {
    Impl& d = *impl_;
    if (Status s = d.send(Msg::volume_path, encode(VolumePath{path, frame})); !s) return s.error();
    auto m = d.recv(Msg::volume_ready);
    if (!m) return m.take_error();
    auto r = decode_volume_ready(m->payload, d.opt.max_memory);
    if (!r) return d.fail(r.error());
    d.volume_id = r->id;
    d.spec = r->spec;
    return r->spec;
}

Status RemoteRenderer::send(const Options& o) {
    Impl& d = *impl_;
    if (!d.spec) return d.fail(Errc::usage, "no volume: upload one or open a path first");
    if (Status s = check_remote_options(*d.spec, o); !s) return s;
    if (!d.sent_tf || !(*d.sent_tf == o.tf)) {
        if (Status s = d.send(Msg::tf, encode(TfMessage{o.tf})); !s) return s;
        d.sent_tf = o.tf;
    }
    std::vector<std::byte> opts = encode_options(o);
    if (opts != d.sent_options) {
        if (Status s = d.send(Msg::options, opts); !s) return s;
        d.sent_options = std::move(opts);
    }
    FrameRequest f;
    f.volume_id = d.volume_id;
    f.sequence = ++d.sequence;
    f.frame = o.frame;
    f.camera = o.camera;
    const auto t0 = Clock::now();
    if (Status s = d.send(Msg::frame, encode(f)); !s) return s;
    d.pending.push_back({f.sequence, o.threads, t0});
    return Status::success();
}

Result<Image> RemoteRenderer::receive(RemoteTimes* times) {
    Impl& d = *impl_;
    if (d.pending.empty()) return d.fail(Errc::usage, "no frame was sent");
    const Impl::Pending p = d.pending.front();
    d.pending.pop_front();
    auto m = d.recv(Msg::frame_result);
    if (!m) return m.take_error();
    const auto t_received = Clock::now();
    auto r = decode_frame_result(m->payload);
    if (!r) return d.fail(r.error());
    if (r->sequence != p.sequence)
        return d.fail(Errc::corrupt, "a result for frame " + std::to_string(r->sequence) + ", expected " +
                                         std::to_string(p.sequence));
    Image img;
    img.width = r->width;
    img.height = r->height;
    if (!r->setup.blank) {
        if (Status s = decode_image(r->encoding, r->image, r->iw, r->ih, d.opt.max_memory / 16, d.im.rgba); !s)
            return d.fail(s.error());
        d.im.w = r->iw;
        d.im.h = r->ih;
    }
    const auto t_decoded = Clock::now();
    warp_frame(d.im, r->setup, p.threads, img);
    const auto t_done = Clock::now();
    if (times) {
        auto ms = [](Clock::duration x) { return std::chrono::duration<double, std::milli>(x).count(); };
        RemoteTimes& t = *times;
        t.composite_ms = r->times.composite_ms;
        t.gather_ms = r->times.gather_ms;
        t.encode_ms = r->times.encode_ms;
        t.transfer_ms = std::max(0.0, ms(t_received - p.sent) - t.composite_ms - t.gather_ms - t.encode_ms);
        t.decode_ms = ms(t_decoded - t_received);
        t.warp_ms = ms(t_done - t_decoded);
        t.frame_ms = ms(t_done - p.sent);
        t.encoded_bytes = r->image.size();
        t.raw_bytes = static_cast<std::uint64_t>(r->iw) * r->ih * 16;
        t.encoding = r->setup.blank ? "blank" : encoding_name(r->encoding);
        t.ranks = static_cast<int>(r->ranks);
    }
    return img;
}

Result<Image> RemoteRenderer::render(const Options& o, RemoteTimes* times) {
    if (Status s = send(o); !s) return s.error();
    return receive(times);
}

}  // namespace volio::render
