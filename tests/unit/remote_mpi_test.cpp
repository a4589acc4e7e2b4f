// volio-render-server under mpiexec on loopback (spec/remote.md): 1, 2 and 4
// ranks give the local renderer's images bit for bit; a rank that dies gives
// the client an error within its time-out; a port that cannot be bound makes
// the server say why and exit 1. Every server is killed by the test itself.
#include <gtest/gtest.h>

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>

#include "remote/net.h"
#include "volio/remote.h"
#include "volio/render_modes.h"
#include "volio/test_volumes.h"

namespace volio::render {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr const char* kSkip = "Open MPI under AddressSanitizer: its own leaks and interceptors; the Release suite runs these";
#elif !defined(VOLIO_RENDER_SERVER)
constexpr const char* kSkip = "volio-render-server was not built (no MPI: libopenmpi-dev)";
#else
constexpr const char* kSkip = nullptr;
#endif

// mpiexec -np N volio-render-server ARGS, in its own process group; stdout and
// stderr read back. The destructor ends it (TERM, then KILL).
struct Spawned {
    pid_t pid = -1;
    int out = -1, err = -1;
    std::string out_text, err_text;

    Spawned(int ranks, const std::vector<std::string>& args) {
#if defined(VOLIO_RENDER_SERVER)
        int po[2], pe[2];
        if (::pipe(po) != 0 || ::pipe(pe) != 0) return;
        pid = ::fork();
        if (pid == 0) {
            ::setpgid(0, 0);
            ::dup2(po[1], 1);
            ::dup2(pe[1], 2);
            ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
            ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
            ::setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 1);
            std::vector<std::string> a = {VOLIO_MPIEXEC, "--oversubscribe", "-np", std::to_string(ranks), VOLIO_RENDER_SERVER};
            a.insert(a.end(), args.begin(), args.end());
            std::vector<char*> argv;
            for (auto& s : a) argv.push_back(s.data());
            argv.push_back(nullptr);
            ::execv(argv[0], argv.data());
            ::_exit(127);
        }
        ::setpgid(pid, pid);
        ::close(po[1]);
        ::close(pe[1]);
        out = po[0];
        err = pe[0];
#else
        (void)ranks;
        (void)args;
#endif
    }
    ~Spawned() {
        if (pid > 0) {
            ::kill(-pid, SIGTERM);
            for (int i = 0; i < 30 && ::waitpid(pid, nullptr, WNOHANG) == 0; ++i) ::usleep(100000);
            ::kill(-pid, SIGKILL);
            ::waitpid(pid, nullptr, 0);
        }
        if (out >= 0) ::close(out);
        if (err >= 0) ::close(err);
    }
    // Reads stdout until a full line arrives (or `seconds` pass).
    std::string line(double seconds) {
        const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
        while (out_text.find('\n') == std::string::npos && std::chrono::steady_clock::now() < end) {
            pollfd p{out, POLLIN, 0};
            if (::poll(&p, 1, 100) <= 0) continue;
            char b[256];
            const ssize_t n = ::read(out, b, sizeof b);
            if (n <= 0) break;
            out_text.append(b, static_cast<std::size_t>(n));
        }
        return out_text.substr(0, out_text.find('\n'));
    }
    // The exit status, waiting at most `seconds` (-1: still running).
    int exit_code(double seconds) {
        for (int i = 0; i < seconds * 10; ++i) {
            int st = 0;
            if (::waitpid(pid, &st, WNOHANG) == pid) {
                pid = -1;
                char b[4096];
                ssize_t n;
                while ((n = ::read(err, b, sizeof b)) > 0) err_text.append(b, static_cast<std::size_t>(n));
                return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
            }
            ::usleep(100000);
        }
        return -1;
    }
    int port(double seconds) {
        const std::string l = line(seconds);
        const auto colon = l.rfind("127.0.0.1:");
        if (colon == std::string::npos) return 0;
        return std::atoi(l.c_str() + colon + 10);
    }
};

Options view(Mode m, bool persp) {
    Options o;
    o.mode = m;
    o.width = 32;
    o.height = 28;
    o.tf = m == Mode::preintegrated ? steep_tf() : marschner_lobb_tf();
    o.camera.azimuth_deg = -23;
    o.camera.elevation_deg = 17;
    o.threads = 1;
    if (persp) o.camera.distance = 60;
    return o;
}

bool same_bits(const Image& a, const Image& b) {
    return a.rgba.size() == b.rgba.size() && std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * 4) == 0;
}

TEST(RemoteMpi, OneTwoAndFourRanksGiveTheLocalImage) {
    if (kSkip) GTEST_SKIP() << kSkip;
    const Volume v = marschner_lobb(16);
    Renderer local(v);
    for (int ranks : {1, 2, 4}) {
        Spawned server(ranks, {"--listen", "127.0.0.1:0"});
        const int port = server.port(30);
        ASSERT_GT(port, 0) << ranks << " ranks: " << server.out_text;
        const std::string ranks_text = std::to_string(ranks) + " rank";
        EXPECT_NE(server.out_text.find(ranks_text), std::string::npos) << server.out_text;
        RemoteOptions ro;
        ro.endpoint = "127.0.0.1:" + std::to_string(port);
        ro.timeout_s = 30;
        auto r = RemoteRenderer::connect(ro);
        ASSERT_TRUE(r) << r.error().to_string();
        ASSERT_TRUE((*r)->upload(v));
        for (Mode m : {Mode::shearwarp, Mode::preintegrated, Mode::mip})
            for (bool persp : {false, true}) {
                Options o = view(m, persp);
                if (ranks == 4 && m == Mode::shearwarp && !persp) o.threads = 2;  // ranks x threads
                RemoteTimes t;
                auto img = (*r)->render(o, &t);
                ASSERT_TRUE(img) << img.error().to_string();
                auto want = local.render(o);
                ASSERT_TRUE(want);
                EXPECT_TRUE(same_bits(*img, *want)) << ranks << " ranks, " << mode_info(m).name << (persp ? " persp" : "");
                EXPECT_EQ(t.ranks, ranks);
                EXPECT_GT(image_content(*img).lit_fraction, 0.02);  // not blank
            }
    }
}

// The pid of rank `rank` among the children of mpiexec `parent`.
pid_t rank_pid(pid_t parent, int rank) {
    DIR* d = ::opendir("/proc");
    pid_t found = -1;
    const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
    while (dirent* e = d ? ::readdir(d) : nullptr) {
        const pid_t p = std::atoi(e->d_name);
        if (p <= 0) continue;
        std::ifstream stat("/proc/" + std::to_string(p) + "/stat");
        std::string s((std::istreambuf_iterator<char>(stat)), {});
        const auto close = s.rfind(')');
        if (close == std::string::npos) continue;
        std::istringstream rest(s.substr(close + 2));
        char state;
        pid_t ppid = 0;
        rest >> state >> ppid;
        if (ppid != parent) continue;
        std::ifstream env("/proc/" + std::to_string(p) + "/environ");
        std::string vars((std::istreambuf_iterator<char>(env)), {});
        std::istringstream items(vars);
        for (std::string item; std::getline(items, item, '\0');)
            if (item == want) found = p;
    }
    if (d) ::closedir(d);
    return found;
}

TEST(RemoteMpi, ADeadRankIsAnErrorWithinTheTimeout) {
    if (kSkip) GTEST_SKIP() << kSkip;
    Spawned server(2, {"--listen", "127.0.0.1:0"});
    const int port = server.port(30);
    ASSERT_GT(port, 0) << server.out_text;
    RemoteOptions ro;
    ro.endpoint = "127.0.0.1:" + std::to_string(port);
    ro.timeout_s = 8;
    auto r = RemoteRenderer::connect(ro);
    ASSERT_TRUE(r) << r.error().to_string();
    const Volume v = marschner_lobb(16);
    ASSERT_TRUE((*r)->upload(v));
    ASSERT_TRUE((*r)->render(view(Mode::shearwarp, false)));
    const pid_t victim = rank_pid(server.pid, 1);
    ASSERT_GT(victim, 0) << "no rank 1 under mpiexec " << server.pid;
    ASSERT_EQ(::kill(victim, SIGKILL), 0);
    const auto t0 = std::chrono::steady_clock::now();
    auto img = (*r)->render(view(Mode::shearwarp, false));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_FALSE(img);
    EXPECT_EQ(img.error().code, Errc::cannot_open);
    EXPECT_LT(s, ro.timeout_s + 2) << img.error().message;
}

TEST(RemoteMpi, APortInUseSaysWhyAndExits1) {
    if (kSkip) GTEST_SKIP() << kSkip;
    std::uint16_t taken = 0;
    auto hold = remote::listen_on({"127.0.0.1", 0}, taken);
    ASSERT_TRUE(hold);
    Spawned server(2, {"--listen", "127.0.0.1:" + std::to_string(taken)});
    EXPECT_EQ(server.exit_code(30), 1) << server.err_text;
    EXPECT_NE(server.err_text.find("cannot listen: Address already in use"), std::string::npos) << server.err_text;
}

}  // namespace
}  // namespace volio::render
