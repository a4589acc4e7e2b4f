// volio-render-server: mpirun -np N volio-render-server [--listen ADDR:PORT] ...
// The root (rank 0) serves the clients (render/src/remote/server.cpp); every
// rank composites its section of each frame (mpi_cluster.cpp). spec/remote.md.
#include <mpi.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "mpi_cluster.h"
#include "volio/remote.h"

namespace {

using namespace volio;
using namespace volio::render::remote;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

constexpr const char* kHelp = R"HELP(usage: mpirun -np N volio-render-server [options]

Composites shear-warp frames on N MPI ranks for `volio render IN --remote
HOST:PORT` (spec/remote.md). One client at a time; others are told it is busy.

  --listen ADDR:PORT      the address to listen on (default 127.0.0.1:0: a free
                          port); any but a loopback address needs --token-file
  --token-file F          clients prove they hold this token (HMAC-SHA256 over a
                          nonce; the token never crosses the wire)
  --data-root DIR         clients may name volumes by a path under DIR (no '..',
                          no links out of DIR, regular files only)
  --max-memory BYTES      a connection's volume and slice stacks (K, M, G, T;
                          default: min(32 GiB, half the RAM))
  --max-message BYTES     the largest VOLUME_DATA message (default 16M)
  --idle-timeout S        close a connection silent this long (default 300)
  --message-timeout S     close one whose message stays incomplete this long (default 10)
  --root-share F          the root's share of scanlines against another rank's
                          (default 0.5: it also encodes and sends)
  --help                  this text

Prints "volio-render-server: listening on ADDR:PORT (N ranks)" once it serves.
Exit status: 0 after SIGINT/SIGTERM, 1 when it cannot start (the reason is
printed), 2 for a bad command line.
)HELP";

struct Parsed {
    ServerConfig config;
    std::optional<std::string> token_file;
    bool help = false;
};

bool parse_bytes(std::string_view t, std::uint64_t& out) {
    std::size_t end = 0;
    while (end < t.size() && t[end] >= '0' && t[end] <= '9') ++end;
    if (end == 0 || end > 15) return false;
    std::uint64_t v = std::stoull(std::string(t.substr(0, end)));
    const std::string_view unit = t.substr(end);
    int shift = 0;
    if (unit == "K" || unit == "k") shift = 10;
    else if (unit == "M" || unit == "m") shift = 20;
    else if (unit == "G" || unit == "g") shift = 30;
    else if (unit == "T" || unit == "t") shift = 40;
    else if (!unit.empty()) return false;
    if (shift && v > (~std::uint64_t{0} >> shift)) return false;
    out = v << shift;
    return true;
}

bool parse_seconds(const char* t, double& out) {
    char* end = nullptr;
    out = std::strtod(t, &end);
    return end && *end == '\0' && end != t && out > 0 && out <= 86400;
}

// Errors are usage errors (exit 2).
Result<Parsed> parse(int argc, char** argv) {
    Parsed p;
    auto usage = [](std::string m) { return make_error(Errc::usage, "", std::nullopt, std::move(m)); };
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            p.help = true;
            continue;
        }
        if (i + 1 >= argc) return usage(a + (a.rfind("--", 0) == 0 ? " needs a value" : ": unknown argument"));
        const char* v = argv[++i];
        if (a == "--listen") {
            auto e = parse_endpoint(v, "--listen");
            if (!e) return e.take_error();
            p.config.listen = *e;
        } else if (a == "--token-file") {
            p.token_file = v;
        } else if (a == "--data-root") {
            p.config.data_root = v;
        } else if (a == "--max-memory" || a == "--max-message") {
            std::uint64_t b = 0;
            if (!parse_bytes(v, b) || b == 0) return usage(a + " wants a size in bytes (K, M, G, T), got '" + v + "'");
            if (a == "--max-memory") p.config.max_memory = b;
            else if (b > 0xffffffffu) return usage("--max-message is at most 4G - 1");
            else p.config.max_message = static_cast<std::uint32_t>(b);
        } else if (a == "--idle-timeout" || a == "--message-timeout") {
            double s = 0;
            if (!parse_seconds(v, s)) return usage(a + " wants seconds in (0, 86400], got '" + v + "'");
            (a == "--idle-timeout" ? p.config.idle_s : p.config.message_s) = s;
        } else if (a == "--root-share") {
            char* end = nullptr;
            const double s = std::strtod(v, &end);
            if (!end || *end || !(s >= 0 && s <= 1)) return usage(std::string("--root-share wants 0 .. 1, got '") + v + "'");
            p.config.root_share = s;
        } else {
            return usage(a + ": unknown option (--help lists them)");
        }
    }
    return p;
}

}  // namespace

int main(int argc, char** argv) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    // Every rank stops when the root says so: a signal only sets the flag.
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::signal(SIGPIPE, SIG_IGN);

    // The root parses, reads the token and binds; the others learn the outcome.
    int status = 0;
    std::unique_ptr<Server> server;
    if (rank == 0) {
        auto p = parse(argc, argv);
        if (!p) {
            std::fprintf(stderr, "volio-render-server: %s\n", p.error().message.c_str());
            status = 2;
        } else if (p->help) {
            std::fputs(kHelp, stdout);
            status = -1;
        } else {
            if (p->token_file) {
                auto t = volio::render::read_token_file(*p->token_file);
                if (!t) {
                    std::fprintf(stderr, "volio-render-server: --token-file %s\n", t.error().to_string().c_str());
                    status = 1;
                } else {
                    p->config.token = *t;
                }
            }
            if (status == 0) {
                auto s = Server::open(p->config);
                if (!s) {
                    std::fprintf(stderr, "volio-render-server: %s\n", s.error().message.c_str());
                    status = 1;
                } else {
                    server = std::move(*s);
                    const Endpoint& l = p->config.listen;
                    std::printf("volio-render-server: listening on %s:%u (%d rank%s)\n", l.host.c_str(),
                                static_cast<unsigned>(server->port()), ranks, ranks == 1 ? "" : "s");
                    std::fflush(stdout);
                }
            }
        }
    }
    MPI_Bcast(&status, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (status != 0) {
        MPI_Finalize();
        return status < 0 ? 0 : status;
    }
    if (rank == 0) {
        volio::server::MpiCluster cluster(ranks);
        server->serve(cluster, g_stop);
        cluster.quit();
    } else {
        volio::server::worker_loop(rank, ranks);
    }
    MPI_Finalize();
    return 0;
}
