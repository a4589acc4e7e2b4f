// The server's root half in one process (SoloCluster; the MPI ranks are
// remote_mpi_test.cpp): frames bit-identical to the local renderer, and every
// fault of spec/remote.md §1 answered with its error while the server keeps
// serving. Every wait is bounded by the client's and the server's time-outs.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <thread>

#include "remote/net.h"
#include "remote/server.h"
#include "volio/io.h"
#include "volio/remote.h"
#include "volio/render_modes.h"
#include "volio/test_volumes.h"

namespace volio::render::remote {
namespace {

namespace fs = std::filesystem;

class Running {
public:
    explicit Running(ServerConfig c) {
        auto s = Server::open(c);
        EXPECT_TRUE(s) << s.error().to_string();
        if (!s) return;
        server_ = std::move(*s);
        thread_ = std::thread([this] { server_->serve(cluster_, stop_); });
    }
    ~Running() {
        stop_ = true;
        if (thread_.joinable()) thread_.join();
    }
    std::string endpoint() const { return "127.0.0.1:" + std::to_string(server_ ? server_->port() : 0); }
    Endpoint ep() const { return {"127.0.0.1", server_ ? server_->port() : std::uint16_t{0}}; }

private:
    std::unique_ptr<Server> server_;
    SoloCluster cluster_;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

Options view(Mode m) {
    Options o;
    o.mode = m;
    o.width = 36;
    o.height = 30;
    o.tf = marschner_lobb_tf();
    o.camera.azimuth_deg = 31;
    o.camera.elevation_deg = 12;
    o.threads = 2;
    return o;
}

bool same_bits(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height && a.rgba.size() == b.rgba.size() &&
           std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * 4) == 0;
}

RemoteOptions remote_options(const Running& r) {
    RemoteOptions ro;
    ro.endpoint = r.endpoint();
    ro.timeout_s = 20;
    return ro;
}

// A raw connection: the bytes a hostile client sends, and the one reply.
struct Raw {
    Socket s;
    explicit Raw(const Running& r) {
        auto c = connect_to(r.ep(), 5);
        EXPECT_TRUE(c);
        if (c) s = std::move(*c);
    }
    void send(Msg t, const std::vector<std::byte>& p) { ASSERT_TRUE(send_message(s, t, p, deadline_in(5))); }
    void send_bytes(const std::vector<std::byte>& b) { ASSERT_TRUE(send_all(s, b, deadline_in(5))); }
    void handshake() {
        send(Msg::hello, encode(Hello{}));
        expect(Msg::challenge);
        send(Msg::auth, encode(Auth{}));
        expect(Msg::ready);
    }
    Message expect(Msg t) {
        auto m = recv_message(s, deadline_in(20), 20, [](Msg) { return 1u << 24; });
        EXPECT_TRUE(m) << (m ? "" : m.error().to_string());
        if (!m) return {};
        EXPECT_EQ(m->header.type, t) << msg_name(m->header.type);
        return *m;
    }
    // An ERROR with this code and a reason containing `why`.
    void expect_error(Code code, const std::string& why) {
        Message m = expect(Msg::error);
        auto e = decode_error(m.payload);
        ASSERT_TRUE(e);
        EXPECT_EQ(e->code, code) << e->reason;
        EXPECT_NE(e->reason.find(why), std::string::npos) << e->reason;
    }
    bool closed_by_peer() {
        std::byte b[1];
        return !recv_all(s, b, deadline_in(20), "anything");
    }
};

std::vector<std::byte> raw_bytes(std::initializer_list<int> v) {
    std::vector<std::byte> b;
    for (int x : v) b.push_back(static_cast<std::byte>(x));
    return b;
}

TEST(RemoteServer, FramesAreTheLocalImagesAndFaultsLeaveItServing) {
    ServerConfig c;
    c.max_memory = 1u << 20;
    Running server(c);
    const Volume v = marschner_lobb(18);
    Renderer local(v);
    {
        auto a = RemoteRenderer::connect(remote_options(server));
        ASSERT_TRUE(a) << a.error().to_string();
        ASSERT_TRUE((*a)->upload(v));
        for (Mode m : {Mode::shearwarp, Mode::preintegrated, Mode::mip}) {
            Options o = view(m);
            RemoteTimes t;
            auto img = (*a)->render(o, &t);
            ASSERT_TRUE(img) << img.error().to_string();
            auto want = local.render(o);
            ASSERT_TRUE(want);
            EXPECT_TRUE(same_bits(*img, *want)) << mode_info(m).name;
            EXPECT_EQ(t.ranks, 1);
            EXPECT_LT(t.encoded_bytes, t.raw_bytes);
            o.camera.distance = 60;  // perspective
            auto p = (*a)->render(o);
            ASSERT_TRUE(p) << p.error().to_string();
            auto pw = local.render(o);
            ASSERT_TRUE(pw);
            EXPECT_TRUE(same_bits(*p, *pw)) << "perspective " << mode_info(m).name;
        }
        // Pipelined: two views out, two images back in order.
        Options o1 = view(Mode::shearwarp), o2 = o1;
        o2.camera.azimuth_deg += 40;
        ASSERT_TRUE((*a)->send(o1));
        ASSERT_TRUE((*a)->send(o2));
        auto i1 = (*a)->receive(), i2 = (*a)->receive();
        ASSERT_TRUE(i1 && i2);
        EXPECT_TRUE(same_bits(*i1, *local.render(o1)));
        EXPECT_TRUE(same_bits(*i2, *local.render(o2)));
        // What the server does not draw remotely: a usage error, the session goes on.
        Options ref = view(Mode::reference);
        auto r = (*a)->render(ref);
        ASSERT_FALSE(r);
        EXPECT_EQ(r.error().code, Errc::usage);
        // A second client while the first is served: told busy.
        auto b = RemoteRenderer::connect(remote_options(server));
        ASSERT_FALSE(b);
        EXPECT_NE(b.error().message.find("busy"), std::string::npos) << b.error().message;
        EXPECT_TRUE((*a)->render(view(Mode::mip)));  // the first keeps its session
    }
    {  // an unknown message type
        Raw r(server);
        r.send_bytes(raw_bytes({77, 0, 0, 0, 0, 0, 0, 0}));
        r.expect_error(Code::protocol, "unknown type 77");
        EXPECT_TRUE(r.closed_by_peer());
    }
    {  // an oversized message: refused before its payload is read
        Raw r(server);
        r.send_bytes(raw_bytes({1, 0, 0, 0, 0, 0, 1, 0}));  // HELLO of 65536 bytes
        r.expect_error(Code::too_large, "HELLO of 65536 bytes (at most 12)");
        EXPECT_TRUE(r.closed_by_peer());
    }
    {  // a volume above --max-memory: limit, its data dropped, the session open
        Raw r(server);
        r.handshake();
        Spec s;
        s.dims = {128, 128, 128};
        r.send(Msg::volume_begin, encode_spec(s));
        r.send(Msg::volume_data, std::vector<std::byte>(1000));
        r.expect_error(Code::limit, "--max-memory");
        r.send(Msg::frame, encode(FrameRequest{}));
        r.expect_error(Code::no_volume, "volume 0 is not this connection's (none)");
        // a frame before HELLO on another connection; malformed options here
        r.send(Msg::options, raw_bytes({9}));
        r.expect_error(Code::protocol, "OPTIONS");
        EXPECT_TRUE(r.closed_by_peer());
    }
    {  // a client that leaves in the middle of a message
        Raw r(server);
        r.send_bytes(raw_bytes({1, 0, 0}));
    }
    {  // and one that leaves in the middle of a frame it asked for
        auto d = RemoteRenderer::connect(remote_options(server));
        ASSERT_TRUE(d);
        ASSERT_TRUE((*d)->upload(v));
        ASSERT_TRUE((*d)->send(view(Mode::preintegrated)));
    }
    auto again = RemoteRenderer::connect(remote_options(server));
    ASSERT_TRUE(again) << again.error().to_string();
    ASSERT_TRUE((*again)->upload(v));
    auto img = (*again)->render(view(Mode::shearwarp));
    ASSERT_TRUE(img) << img.error().to_string();
    EXPECT_TRUE(same_bits(*img, *local.render(view(Mode::shearwarp))));
}

TEST(RemoteServer, TokenIsProvedNeverSent) {
    ServerConfig c;
    c.token = "correct horse battery staple";
    Running server(c);
    RemoteOptions ro = remote_options(server);
    auto none = RemoteRenderer::connect(ro);
    ASSERT_FALSE(none);
    EXPECT_NE(none.error().message.find("wants a token"), std::string::npos) << none.error().message;
    ro.token = "correct horse battery stapler";
    auto wrong = RemoteRenderer::connect(ro);
    ASSERT_FALSE(wrong);
    EXPECT_NE(wrong.error().message.find("wrong token (auth)"), std::string::npos) << wrong.error().message;
    {  // an AUTH without an HMAC when one is wanted
        Raw r(server);
        r.send(Msg::hello, encode(Hello{}));
        auto ch = decode_challenge(r.expect(Msg::challenge).payload);
        ASSERT_TRUE(ch);
        EXPECT_TRUE(ch->token_required);
        r.send(Msg::auth, encode(Auth{}));
        r.expect_error(Code::auth, "wants a token");
    }
    ro.token = c.token;
    auto right = RemoteRenderer::connect(ro);
    ASSERT_TRUE(right) << right.error().to_string();
    const Volume v = marschner_lobb(10);
    ASSERT_TRUE((*right)->upload(v));
    EXPECT_TRUE((*right)->render(view(Mode::mip)));
}

TEST(RemoteServer, IdleAndHalfSentMessagesTimeOut) {
    ServerConfig c;
    c.idle_s = 0.3;
    c.message_s = 0.3;
    Running server(c);
    {
        Raw r(server);
        r.send_bytes(raw_bytes({1, 0, 0}));  // three bytes of a header, then nothing
        r.expect_error(Code::timeout, "--message-timeout");
    }
    {
        Raw r(server);
        r.handshake();
        r.expect_error(Code::timeout, "--idle-timeout");
    }
}

TEST(RemoteServer, StartingChecksTheAddress) {
    ServerConfig c;
    c.listen = {"0.0.0.0", 0};
    auto s = Server::open(c);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, Errc::usage);
    EXPECT_NE(s.error().message.find("needs --token-file"), std::string::npos);
    ServerConfig a;
    auto first = Server::open(a);
    ASSERT_TRUE(first);
    a.listen.port = (*first)->port();
    auto second = Server::open(a);
    ASSERT_FALSE(second);
    EXPECT_NE(second.error().message.find("cannot listen: Address already in use"), std::string::npos)
        << second.error().message;
}

TEST(RemoteServer, DataRootPathsResolveInsideOnly) {
    const fs::path dir = fs::temp_directory_path() / ("volio-remote-root-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "root" / "sub");
    const Volume v = marschner_lobb(12);
    ASSERT_TRUE(write(v, (dir / "root" / "sub" / "ml.rvf").string()));
    ASSERT_TRUE(write(v, (dir / "outside.rvf").string()));
    fs::create_symlink(dir / "outside.rvf", dir / "root" / "link.rvf");
    ServerConfig c;
    c.data_root = (dir / "root").string();
    Running server(c);
    auto r = RemoteRenderer::connect(remote_options(server));
    ASSERT_TRUE(r);
    auto spec = (*r)->open_path("sub/ml.rvf", 0);
    ASSERT_TRUE(spec) << spec.error().to_string();
    EXPECT_EQ(spec->dims, v.spec.dims);
    Renderer local(v);
    auto img = (*r)->render(view(Mode::shearwarp));
    ASSERT_TRUE(img) << img.error().to_string();
    EXPECT_TRUE(same_bits(*img, *local.render(view(Mode::shearwarp))));
    for (const char* bad : {"../outside.rvf", "link.rvf", "/etc/passwd", "sub"}) {
        auto e = (*r)->open_path(bad, 0);
        ASSERT_FALSE(e) << bad;
        EXPECT_NE(e.error().message.find("(refused_path)"), std::string::npos) << bad << ": " << e.error().message;
    }
    auto missing = (*r)->open_path("nothing.rvf", 0);
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("(cannot_open)"), std::string::npos) << missing.error().message;
    fs::remove_all(dir);
}

}  // namespace
}  // namespace volio::render::remote
