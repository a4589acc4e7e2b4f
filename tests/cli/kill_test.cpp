// `volio` killed in the middle of its writes (spec/output.md "Interrupted
// runs"): stopped by the test pause VOLIO_TEST_PAUSE_AT=POINT[:N] at a point
// of the write (before the first byte, mid-frame, before the fsync, between
// the files of a set, inside the renames), then sent SIGINT, SIGTERM, SIGHUP,
// or SIGKILL where the folder takes unnamed files (O_TMPFILE). Each
// destination is then exactly the old file or the complete new one, as the
// point decides, and nothing else is in the folder. The catchable signals run
// both ways: unnamed files and named temporaries (VOLIO_TEST_NO_TMPFILE=1).
#include <gtest/gtest.h>

#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace volio::test {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::byte>;

// The files of a folder (recursively) and their bytes; a folder as "NAME/".
std::map<std::string, Bytes> snapshot(const fs::path& dir) {
    std::map<std::string, Bytes> files;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        const std::string name = fs::relative(e.path(), dir).string();
        if (e.is_directory()) files[name + "/"] = {};
        else files[name] = read_file_bytes(e.path());
    }
    return files;
}

std::string names(const std::map<std::string, Bytes>& files) {
    std::string s;
    for (const auto& [name, bytes] : files) s += name + " (" + std::to_string(bytes.size()) + " bytes) ";
    return s;
}

// The pixels of an image, through the CLI's OpenImageIO plugin (loaded only
// here, as in render_cli_test.cpp).
std::vector<float> pixels_of(const std::string& path) {
    using ReadFn = int (*)(const char*, float*, std::size_t, int*, int*, int*, int*, char*, std::size_t);
    static ReadFn read = [] {
        void* h = ::dlopen(VOLIO_OIIO_PLUGIN_PATH, RTLD_LAZY | RTLD_LOCAL);
        if (!h) throw std::runtime_error(std::string("cannot load the OIIO plugin: ") + ::dlerror());
        auto fn = reinterpret_cast<ReadFn>(::dlsym(h, "volio_oiio_read"));
        if (!fn) throw std::runtime_error("the OIIO plugin has no volio_oiio_read");
        return fn;
    }();
    int w = 0, h = 0, c = 0, fl = 0;
    char err[512] = "";
    std::vector<float> px;
    int rc = read(path.c_str(), nullptr, 0, &w, &h, &c, &fl, err, sizeof err);
    if (rc == 2) {
        px.resize(static_cast<std::size_t>(w) * h * c);
        rc = read(path.c_str(), px.data(), px.size(), &w, &h, &c, &fl, err, sizeof err);
    }
    if (rc != 0) throw std::runtime_error("cannot read " + path + ": " + err);
    return px;
}

// The same files; a TIFF or EXR may differ in its header's date (it holds
// when it was written), so those compare by their pixels.
bool same_files(const fs::path& dir, const std::map<std::string, Bytes>& now,
                const std::map<std::string, Bytes>& want) {
    if (now.size() != want.size()) return false;
    for (const auto& [name, bytes] : want) {
        auto it = now.find(name);
        if (it == now.end()) return false;
        if (it->second == bytes) continue;
        if (!name.ends_with(".exr") && !name.ends_with(".tif")) return false;
        if (it->second.size() != bytes.size()) return false;
        TempDir other;
        write_file_bytes(other / name, bytes);
        std::vector<float> a, b;
        try {
            a = pixels_of((dir / name).string());
            b = pixels_of((other / name).string());
        } catch (const std::exception&) {
            return false;  // the old bytes, which are no image
        }
        if (a != b) return false;
    }
    return true;
}

bool tmpfile_works(const fs::path& dir) {
    const int fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0600);
    if (fd < 0) return false;
    ::close(fd);
    return true;
}

struct Outcome {
    std::string said;  // stderr up to the pause
    int status = 0;    // waitpid's
};

// Runs the CLI in `dir` with `env` added, waits for its test pause, sends
// `sig` and reaps it. `max_files`: its RLIMIT_NOFILE (0: as it is).
Outcome run_and_kill(const fs::path& dir, const std::vector<std::string>& args, const std::vector<std::string>& env,
                     int sig, rlim_t max_files = 0) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    std::vector<std::string> argv_s = {VOLIO_CLI};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_s = env;
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::close(fds[0]);
        ::dup2(fds[1], 2);
        const int null = ::open("/dev/null", O_RDWR);
        ::dup2(null, 0);
        ::dup2(null, 1);
        if (::chdir(dir.c_str()) != 0) ::_exit(120);
        for (auto& e : env_s) ::putenv(e.data());
        if (max_files) {
            struct rlimit rl {};
            ::getrlimit(RLIMIT_NOFILE, &rl);
            rl.rlim_cur = max_files;
            ::setrlimit(RLIMIT_NOFILE, &rl);
        }
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    ::close(fds[1]);
    Outcome o;
    char buf[512];
    pollfd p{fds[0], POLLIN, 0};
    while (o.said.find("volio: test pause at ") == std::string::npos || o.said.back() != '\n') {
        if (::poll(&p, 1, 30000) <= 0) break;
        const ssize_t n = ::read(fds[0], buf, sizeof buf);
        if (n <= 0) break;
        o.said.append(buf, static_cast<std::size_t>(n));
    }
    // Not paused within 30 s (or it ended): make sure it ends; the caller reports it.
    ::kill(pid, o.said.find("volio: test pause at ") != std::string::npos ? sig : SIGKILL);
    ::close(fds[0]);
    while (::waitpid(pid, &o.status, 0) < 0 && errno == EINTR) {
    }
    return o;
}

// A kill: at `point`, `sig`, unnamed files or named temporaries.
struct Kill {
    std::string point;
    int sig;
    bool named;
    bool lands_new;  // the destinations are then the new ones (a catchable signal inside the renames)
};

// The kills of one scenario: every point twice, unnamed and named (once, the
// two ways in turn, without `both_ways`), the catchable signals in turn; and,
// where unnamed files work, SIGKILL at each point of `kill9_points`.
std::vector<Kill> kills(const std::vector<std::string>& points, const std::vector<std::string>& kill9_points,
                        bool unnamed_ok, bool both_ways = true) {
    const int catchable[] = {SIGINT, SIGTERM, SIGHUP};
    std::vector<Kill> out;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const bool in_renames = points[i].starts_with("rename");
        const bool unnamed_only = points[i].starts_with("staged");  // only unnamed files are staged
        if (unnamed_only && !unnamed_ok) continue;
        const int first = both_ways ? 0 : static_cast<int>(i % 2), last = both_ways ? 1 : first;
        for (int way = first; way <= last; ++way)
            out.push_back({points[i], catchable[(i + way) % 3], !unnamed_only && (way == 1 || !unnamed_ok),
                           in_renames});
    }
    if (unnamed_ok)
        for (const auto& p : kill9_points) out.push_back({p, SIGKILL, false, false});
    return out;
}

// One scenario: `old_files` is the whole content of `dir` before each run;
// `stopped` what it holds after a kill before the renames, `landed` after one
// a catchable signal met inside them.
void check_kills(const fs::path& dir, const std::vector<std::string>& args, const std::vector<Kill>& list,
                 const std::map<std::string, Bytes>& old_files, const std::map<std::string, Bytes>& stopped,
                 const std::map<std::string, Bytes>& landed, rlim_t max_files = 0) {
    for (const Kill& k : list) {
        SCOPED_TRACE("pause at " + k.point + ", signal " + std::to_string(k.sig) +
                     (k.named ? ", named temporaries" : ", unnamed files"));
        fs::remove_all(dir);
        fs::create_directories(dir);
        for (const auto& [name, bytes] : old_files) {
            fs::create_directories((dir / name).parent_path());
            if (!name.ends_with("/")) write_file_bytes(dir / name, bytes);
        }
        std::vector<std::string> env = {"VOLIO_TEST_PAUSE_AT=" + k.point};
        if (k.named) env.push_back("VOLIO_TEST_NO_TMPFILE=1");
        const Outcome o = run_and_kill(dir, args, env, k.sig, max_files);
        ASSERT_NE(o.said.find("volio: test pause at " + k.point), std::string::npos)
            << "the run did not reach the point; it said: " << o.said;
        ASSERT_TRUE(WIFSIGNALED(o.status)) << "exit status " << WEXITSTATUS(o.status) << "; it said: " << o.said;
        EXPECT_EQ(WTERMSIG(o.status), k.sig);
        const auto now = snapshot(dir);
        const auto& want = k.lands_new ? landed : stopped;
        EXPECT_TRUE(same_files(dir, now, want)) << "left: " << names(now) << "\nwanted: " << names(want);
    }
}

// What `args` writes into an empty `dir`, run to the end.
std::map<std::string, Bytes> uninterrupted(const fs::path& dir, const std::vector<std::string>& args) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path cwd = fs::current_path();
    fs::current_path(dir);
    const CommandResult r = run_cli(args);
    fs::current_path(cwd);
    if (r.exit_code != 0) throw std::runtime_error("volio failed: " + r.err);
    return snapshot(dir);
}

// A file in `dir` (not the output folder) holding a volume.
std::string input_volume(const TempDir& tmp, const std::string& name, std::uint64_t x, std::uint64_t y,
                         std::uint64_t z, std::uint32_t seed) {
    const std::string path = (tmp / name).string();
    Volume v = pattern_volume(x, y, z, 1, 1, SampleType::u8, seed);
    if (Status st = volio::write(v, path); !st) throw std::runtime_error(st.error().to_string());
    return path;
}

Bytes text(const std::string& s) {
    Bytes b;
    for (char c : s) b.push_back(std::byte(c));
    return b;
}

// One file, 8 MiB: before the first byte, mid-frame, before the fsync, at the
// rename (held back: the new file). SIGKILL leaves nothing but the old file.
TEST(KillCli, ConvertOneFile) {
    TempDir tmp;
    const std::string in = input_volume(tmp, "in.rvf", 256, 256, 128, 2);
    const fs::path out = tmp / "out";
    const std::vector<std::string> args = {"convert", in, "vol.rvf"};
    const auto new_files = uninterrupted(out, args);
    ASSERT_EQ(new_files.size(), 1u);
    const std::map<std::string, Bytes> old_files = {{"vol.rvf", text("the old file")}};
    const std::vector<std::string> points = {"create", "write:1", "write:5", "fsync", "rename"};
    check_kills(out, args, kills(points, points, tmpfile_works(tmp.path())), old_files, old_files, new_files);
}

// A new destination: nothing before, nothing after.
TEST(KillCli, ConvertToANewName) {
    TempDir tmp;
    const std::string in = input_volume(tmp, "in.rvf", 128, 128, 128, 3);
    const fs::path out = tmp / "out";
    const std::vector<std::string> args = {"convert", in, "new.nrrd"};
    const auto new_files = uninterrupted(out, args);
    const std::vector<std::string> points = {"create", "write:2", "fsync", "rename"};
    check_kills(out, args, kills(points, points, tmpfile_works(tmp.path())), {}, {}, new_files);
}

// A detached Nrrd: its data file and header. Between the two renames a
// catchable signal waits for the second (the new pair); SIGKILL there would
// leave a mix (the one window spec/output.md names), so it is not sent there.
TEST(KillCli, ConvertDetachedNrrd) {
    TempDir tmp;
    const std::string in = input_volume(tmp, "in.rvf", 128, 128, 128, 4);
    const fs::path out = tmp / "out";
    const std::vector<std::string> args = {"convert", in, "vol.nhdr"};
    const auto new_files = uninterrupted(out, args);
    ASSERT_EQ(new_files.size(), 2u) << names(new_files);
    std::map<std::string, Bytes> old_files;
    for (const auto& [name, bytes] : new_files) old_files[name] = text("old " + name);
    const std::vector<std::string> points = {"create:1", "create:2", "write:2", "fsync:1",
                                             "fsync:2",  "rename:1", "rename:2"};
    const std::vector<std::string> kill9 = {"create:2", "write:2", "fsync:2", "rename:1"};
    check_kills(out, args, kills(points, kill9, tmpfile_works(tmp.path())), old_files, old_files, new_files);
}

// A PGM stack of 12 slices with 36 descriptors allowed: slices 1-9 stay
// unnamed until the renames, 10-12 are linked to temporary names ("staged");
// a catchable signal removes those too. SIGKILL only before any is staged.
TEST(KillCli, ConvertSliceStack) {
    TempDir tmp;
    const std::string in = input_volume(tmp, "in.rvf", 64, 48, 12, 5);
    const fs::path out = tmp / "out";
    const std::vector<std::string> args = {"convert", in, "s%02d.pgm"};
    const auto new_files = uninterrupted(out, args);
    ASSERT_EQ(new_files.size(), 12u) << names(new_files);
    std::map<std::string, Bytes> old_files;
    for (const auto& [name, bytes] : new_files)
        if (name < "s06") old_files[name] = text("old " + name);  // half the set exists
    const bool unnamed_ok = tmpfile_works(tmp.path());
    const std::vector<std::string> points = {"create:1", "write:7", "fsync:9", "staged:2", "rename:1", "rename:8"};
    check_kills(out, args, kills(points, {"create:1", "write:7", "fsync:9"}, unnamed_ok), old_files, old_files,
                new_files, 36);
}

// `volio thumb -o DIR/`: one PNG per input, each its own atomic file. Killed
// while the second is written, the first is new and the second and third old.
TEST(KillCli, ThumbIntoAFolder) {
    TempDir tmp;
    std::vector<std::string> args = {"thumb"};
    for (int i = 0; i < 3; ++i)
        args.push_back(input_volume(tmp, std::string(1, static_cast<char>('a' + i)) + ".rvf", 24, 20, 16, 10 + i));
    args.insert(args.end(), {"-o", "thumbs/", "--size", "32"});
    const fs::path out = tmp / "out";
    const auto all_new = uninterrupted(out, args);
    ASSERT_EQ(all_new.size(), 4u) << names(all_new);  // the folder and three PNGs
    std::map<std::string, Bytes> old_files, first_new;
    for (const auto& [name, bytes] : all_new) old_files[name] = name.ends_with("/") ? Bytes{} : text("old " + name);
    first_new = old_files;
    first_new["thumbs/a.png"] = all_new.at("thumbs/a.png");
    const bool unnamed_ok = tmpfile_works(tmp.path());
    // Before the second image: the first is new; at the second's rename (held back) both are.
    check_kills(out, args, kills({"create:2", "write:2", "fsync:2"}, {"fsync:2"}, unnamed_ok, false),
                old_files, first_new, first_new);
    auto two_new = first_new;
    two_new["thumbs/b.png"] = all_new.at("thumbs/b.png");
    check_kills(out, args, kills({"rename:2"}, {}, unnamed_ok), old_files, first_new, two_new);
}

// `volio render -o`: a PNG, a float32 TIFF and EXR (all encoded in memory,
// then written through AtomicFile).
TEST(KillCli, RenderImages) {
    TempDir tmp;
    const std::string in = input_volume(tmp, "in.rvf", 32, 32, 32, 20);
    const bool unnamed_ok = tmpfile_works(tmp.path());
    const fs::path out = tmp / "out";
    struct Case {
        const char* name;
        std::vector<Kill> list;
    };
    const Case cases[] = {{"view.png", kills({"create", "fsync", "rename"}, {"create"}, unnamed_ok, false)},
                          {"view.tif", kills({"rename"}, {"fsync"}, unnamed_ok)},
                          {"view.exr", kills({"write"}, {}, unnamed_ok, false)}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::vector<std::string> args = {"render", in, "-o", c.name, "--size", "48"};
        const auto new_files = uninterrupted(out, args);
        ASSERT_EQ(new_files.size(), 1u);
        const std::map<std::string, Bytes> old_files = {{c.name, text("the old image")}};
        check_kills(out, args, c.list, old_files, old_files, new_files);
    }
}

}  // namespace
}  // namespace volio::test
