// The root's half of volio-render-server (spec/remote.md): it listens,
// serves one client at a time (others are told the server is busy), checks
// every message, keeps the client's volume, and has the ranks behind it (a
// Cluster) composite each frame before it encodes and sends it. MPI-free:
// the MPI ranks are server/'s Cluster; tests drive it with SoloCluster.
// Internal header.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "remote/net.h"
#include "volio/limits.h"
#include "remote/section.h"

namespace volio::render::remote {

struct ServerConfig {
    Endpoint listen{"127.0.0.1", 0};
    std::optional<std::string> token;      // the token clients must prove they hold
    std::optional<std::string> data_root;  // VOLUME_PATH resolves under it
    std::uint64_t max_memory = Limits::default_max_total_bytes();
    std::uint32_t max_message = 16u << 20;  // VOLUME_DATA
    double idle_s = 300, message_s = 10;
    double root_share = 0.5;
};

// The ranks a server drives; the root is the caller's process.
class Cluster {
public:
    virtual ~Cluster() = default;
    virtual int ranks() const = 0;
    // Every other rank takes a copy of `volume` (the root keeps this one).
    virtual Status share(const Volume& volume) = 0;
    // Every rank composites its section of the frame (section_of with
    // `root_share`); the root's `root` holds the whole image after it.
    virtual Result<WarpSetup> frame(const Options& o, double root_share, SectionRenderer& root, FrameTimes& times) = 0;
};

// One process, no other ranks.
class SoloCluster : public Cluster {
public:
    int ranks() const override { return 1; }
    Status share(const Volume&) override { return Status::success(); }
    Result<WarpSetup> frame(const Options& o, double root_share, SectionRenderer& root, FrameTimes& times) override;
};

class Server {
public:
    // Checks the configuration (a non-loopback address needs a token) and binds.
    static Result<std::unique_ptr<Server>> open(const ServerConfig& config);
    std::uint16_t port() const { return port_; }
    // Serves clients until `stop` is set (looked at every 100 ms).
    void serve(Cluster& cluster, const std::atomic<bool>& stop);

private:
    Server(const ServerConfig& c, Socket s, std::uint16_t port) : config_(c), listener_(std::move(s)), port_(port) {}
    void session(Socket client, Cluster& cluster, const std::atomic<bool>& stop);
    ServerConfig config_;
    Socket listener_;
    std::uint16_t port_ = 0;
};

}  // namespace volio::render::remote
