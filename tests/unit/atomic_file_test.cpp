// Unnamed output files (O_TMPFILE), sets of files written as one, and the
// handler that removes the temporaries on SIGINT, SIGTERM and SIGHUP
// (libvolio/src/io/atomic_file.cpp, io/commit_files.h). Most tests run both
// ways: unnamed, and with a named temporary (VOLIO_TEST_NO_TMPFILE, as where
// the file system refuses O_TMPFILE).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/atomic_file.h"
#include "io/commit_files.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using volio::AtomicFile;
using volio::Errc;
using volio::test::read_file_bytes;
using volio::test::TempDir;
using volio::test::write_file_bytes;

std::vector<std::byte> bytes_of(std::size_t n, unsigned seed) {
    std::vector<std::byte> b(n);
    for (std::size_t i = 0; i < n; ++i) b[i] = std::byte((i * 167 + seed * 13 + (i >> 11)) & 0xff);
    return b;
}

// Every name in `dir` (recursively, folders too), sorted, relative to it.
std::vector<std::string> tree(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        names.push_back(fs::relative(e.path(), dir).string());
    std::sort(names.begin(), names.end());
    return names;
}

std::size_t hidden_count(const fs::path& dir) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string()[0] == '.';
    return n;
}

// PREFIX, i, SUFFIX (appended: GCC 12 warns falsely about "literal" + std::string).
std::string numbered(const char* prefix, int i, const char* suffix = "") {
    std::string s(prefix);
    s += std::to_string(i);
    s += suffix;
    return s;
}

mode_t mode_of(const fs::path& p) {
    struct stat st {};
    EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
    return st.st_mode & 07777;
}

bool tmpfile_works(const fs::path& dir) {
    const int fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0600);
    if (fd < 0) return false;
    ::close(fd);
    return true;
}

std::unique_ptr<AtomicFile> open_or_die(const fs::path& p, bool no_clobber = false) {
    auto f = AtomicFile::create(p.string(), no_clobber, /*one_of_set=*/true);
    if (!f) throw std::runtime_error(f.error().to_string());
    return std::move(*f);
}

// Unnamed (true) or a named temporary (false) for the files created in the test.
class BothWays : public ::testing::TestWithParam<bool> {
protected:
    void SetUp() override {
        if (GetParam()) {
            if (!tmpfile_works(tmp_.path())) GTEST_SKIP() << "O_TMPFILE is refused in " << tmp_.path();
            ::unsetenv("VOLIO_TEST_NO_TMPFILE");
        } else {
            ::setenv("VOLIO_TEST_NO_TMPFILE", "1", 1);
        }
    }
    void TearDown() override { ::unsetenv("VOLIO_TEST_NO_TMPFILE"); }
    TempDir tmp_;
};

INSTANTIATE_TEST_SUITE_P(AtomicFile, BothWays, ::testing::Values(true, false),
                         [](const auto& p) { return p.param ? "unnamed" : "named"; });

// Overwrite and truncate (the seekable Sink) work on the unnamed file; the
// folder shows nothing new until commit; the replaced file's mode is kept.
TEST_P(BothWays, ReplacesWithSeekableWritesAndKeepsTheMode) {
    const fs::path p = tmp_ / "d.bin";
    write_file_bytes(p, bytes_of(100, 1));
    ASSERT_EQ(::chmod(p.c_str(), 0640), 0);
    auto f = open_or_die(p);
    EXPECT_EQ(f->unnamed(), GetParam());
    EXPECT_EQ(f->temp_path().empty(), GetParam());
    auto data = bytes_of((3u << 20) + 11, 2);
    ASSERT_TRUE(f->write(data).ok());
    const auto patch = bytes_of(4, 3);
    ASSERT_TRUE(f->overwrite(10, patch).ok());
    std::copy(patch.begin(), patch.end(), data.begin() + 10);
    ASSERT_TRUE(f->truncate((2u << 20) + 7).ok());
    data.resize((2u << 20) + 7);
    EXPECT_EQ(hidden_count(tmp_.path()), GetParam() ? 0u : 1u);
    EXPECT_EQ(read_file_bytes(p), bytes_of(100, 1));
    ASSERT_TRUE(f->commit().ok());
    EXPECT_EQ(read_file_bytes(p), data);
    EXPECT_EQ(mode_of(p), 0640u);
    EXPECT_EQ(tree(tmp_.path()), std::vector<std::string>{"d.bin"});
}

TEST_P(BothWays, NewFileGetsTheUmasksMode) {
    const mode_t old_mask = ::umask(027);
    const fs::path p = tmp_ / "new.bin";
    auto f = open_or_die(p);
    ASSERT_TRUE(f->write(bytes_of(5000, 4)).ok());
    const volio::Status st = f->commit();
    ::umask(old_mask);
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    EXPECT_EQ(read_file_bytes(p), bytes_of(5000, 4));
    EXPECT_EQ(mode_of(p), 0640u);
    EXPECT_EQ(tree(tmp_.path()), std::vector<std::string>{"new.bin"});
}

TEST_P(BothWays, UncommittedLeavesNothing) {
    const fs::path p = tmp_ / "d.bin";
    write_file_bytes(p, bytes_of(100, 1));
    {
        auto f = open_or_die(p);
        ASSERT_TRUE(f->write(bytes_of(3u << 20, 2)).ok());
        ASSERT_TRUE(f->finish().ok());  // even finished: not committed
    }
    EXPECT_EQ(read_file_bytes(p), bytes_of(100, 1));
    EXPECT_EQ(tree(tmp_.path()), std::vector<std::string>{"d.bin"});
}

// The name appears between create() and commit(): --no-clobber is decided by
// the link or rename itself (EEXIST), not by a look beforehand.
TEST_P(BothWays, NoClobberRaceIsLostByTheLateWriter) {
    const fs::path p = tmp_ / "race.bin";
    {
        auto f = open_or_die(p, /*no_clobber=*/true);
        ASSERT_TRUE(f->write(bytes_of(1000, 1)).ok());
        write_file_bytes(p, bytes_of(20, 9));  // another process
        const volio::Status st = f->commit();
        ASSERT_FALSE(st.ok());
        EXPECT_EQ(st.error().code, Errc::output_exists);
    }
    EXPECT_EQ(read_file_bytes(p), bytes_of(20, 9));
    EXPECT_EQ(tree(tmp_.path()), std::vector<std::string>{"race.bin"});
}

TEST_P(BothWays, SetInTwoFoldersIsCommittedWhole) {
    fs::create_directory(tmp_ / "sub");
    write_file_bytes(tmp_ / "b.bin", bytes_of(7, 7));
    auto a = open_or_die(tmp_ / "a.bin");
    auto b = open_or_die(tmp_ / "b.bin");
    auto c = open_or_die(tmp_ / "sub" / "c.bin");
    ASSERT_TRUE(a->write(bytes_of(300, 1)).ok());
    ASSERT_TRUE(b->write(bytes_of(2u << 20, 2)).ok());
    ASSERT_TRUE(c->write(bytes_of(1, 3)).ok());
    ASSERT_TRUE(volio::commit_files({a.get(), b.get(), c.get()}).ok());
    EXPECT_EQ(read_file_bytes(tmp_ / "a.bin"), bytes_of(300, 1));
    EXPECT_EQ(read_file_bytes(tmp_ / "b.bin"), bytes_of(2u << 20, 2));
    EXPECT_EQ(read_file_bytes(tmp_ / "sub" / "c.bin"), bytes_of(1, 3));
    EXPECT_EQ(tree(tmp_.path()), (std::vector<std::string>{"a.bin", "b.bin", "sub", "sub/c.bin"}));
}

// The third name is taken meanwhile (--no-clobber): the two already named are
// removed again, the other process's file stays, no temporary is left.
TEST_P(BothWays, SetFailureTakesBackTheFilesAlreadyNamed) {
    std::vector<std::unique_ptr<AtomicFile>> files;
    for (const char* n : {"s0.bin", "s1.bin", "s2.bin"}) {
        files.push_back(open_or_die(tmp_ / n, /*no_clobber=*/true));
        ASSERT_TRUE(files.back()->write(bytes_of(4096, 5)).ok());
        ASSERT_TRUE(files.back()->finish().ok());
    }
    write_file_bytes(tmp_ / "s2.bin", bytes_of(3, 8));
    const volio::Status st = volio::commit_files(files);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_exists);
    files.clear();
    EXPECT_EQ(read_file_bytes(tmp_ / "s2.bin"), bytes_of(3, 8));
    EXPECT_EQ(tree(tmp_.path()), std::vector<std::string>{"s2.bin"});
}

// finish() keeps unnamed slices open up to a quarter of RLIMIT_NOFILE; the
// rest are linked to temporary names and closed (a stack of thousands of
// slices must not run out of descriptors). Named temporaries are closed anyway.
TEST_P(BothWays, FinishedFilesBeyondTheDescriptorBudgetGetATemporaryName) {
    struct rlimit saved {};
    ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &saved), 0);
    struct rlimit low = saved;
    low.rlim_cur = 48;  // a budget of 12
    ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
    std::vector<std::unique_ptr<AtomicFile>> files;
    bool ok = true;
    for (int i = 0; i < 40 && ok; ++i) {
        auto f = AtomicFile::create((tmp_ / numbered("z", i, ".bin")).string(), false, true);
        ok = f.ok() && (*f)->write(bytes_of(100 + i, i)).ok() && (*f)->finish().ok();
        if (f.ok()) files.push_back(std::move(*f));
    }
    const std::size_t hidden = hidden_count(tmp_.path());
    const volio::Status st = ok ? volio::commit_files(files) : volio::Status::success();
    files.clear();
    ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &saved), 0);
    ASSERT_TRUE(ok) << "40 files did not fit in 48 descriptors";
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    EXPECT_EQ(hidden, GetParam() ? 28u : 40u);
    for (int i = 0; i < 40; ++i)
        EXPECT_EQ(read_file_bytes(tmp_ / numbered("z", i, ".bin")), bytes_of(100 + i, i)) << i;
    EXPECT_EQ(hidden_count(tmp_.path()), 0u);
}

// A forked child that writes files, says "ready" on a pipe and waits to be killed.
struct Child {
    pid_t pid = -1;
    int from_child = -1;
};

template <class Body>
Child fork_child(Body body) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    Child c;
    c.pid = ::fork();
    if (c.pid == 0) {
        ::close(fds[0]);
        ::dup2(fds[1], 2);  // the test pause's message comes on stderr
        body(fds[1]);
        ::_exit(0);
    }
    ::close(fds[1]);
    c.from_child = fds[0];
    return c;
}

// What the child sent until `marker` appeared (or it closed the pipe, or 20 s).
std::string read_until(int fd, const std::string& marker) {
    std::string got;
    char buf[256];
    pollfd p{fd, POLLIN, 0};
    while (got.find(marker) == std::string::npos && ::poll(&p, 1, 20000) > 0) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n <= 0) break;
        got.append(buf, static_cast<std::size_t>(n));
    }
    return got;
}

int wait_for(pid_t pid) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    return status;
}

void say(int fd, const char* s) {
    if (::write(fd, s, std::strlen(s)) < 0) ::_exit(90);
}

// Named temporaries and unnamed files linked to temporary names (beyond the
// descriptor budget) are all removed; the process ends by the signal itself.
TEST(AtomicFileSignals, EachSignalRemovesEveryTemporaryAndEndsByIt) {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        TempDir tmp;
        write_file_bytes(tmp / "keep.bin", bytes_of(10, 1));
        const bool unnamed = tmpfile_works(tmp.path());
        Child c = fork_child([&](int out) {
            volio::remove_temporaries_on_signals();
            struct rlimit low {};
            ::getrlimit(RLIMIT_NOFILE, &low);
            low.rlim_cur = 24;  // keeps 6 unnamed files open, links the rest
            ::setrlimit(RLIMIT_NOFILE, &low);
            std::vector<std::unique_ptr<AtomicFile>> files;
            for (int i = 0; i < 10; ++i) {
                if (i == 7) ::setenv("VOLIO_TEST_NO_TMPFILE", "1", 1);
                auto f = AtomicFile::create((tmp / numbered("f", i)).string(), false, true);
                if (!f || !(*f)->write(bytes_of(4096, i)).ok()) ::_exit(91);
                if (i < 7 && !(*f)->finish().ok()) ::_exit(92);
                files.push_back(std::move(*f));
            }
            auto keep = AtomicFile::create((tmp / "keep.bin").string(), false);
            if (!keep || !(*keep)->write(bytes_of(1u << 20, 3)).ok()) ::_exit(93);
            say(out, "ready\n");
            for (;;) ::pause();
        });
        ASSERT_NE(read_until(c.from_child, "ready\n").find("ready"), std::string::npos);
        // Unnamed: f0-f5 open; f6 linked; f7-f9 and keep.bin named. Else all 11 named.
        EXPECT_EQ(hidden_count(tmp.path()), unnamed ? 5u : 11u) << "signal " << sig;
        ASSERT_EQ(::kill(c.pid, sig), 0);
        const int status = wait_for(c.pid);
        ::close(c.from_child);
        ASSERT_TRUE(WIFSIGNALED(status)) << "signal " << sig << ": status " << status;
        EXPECT_EQ(WTERMSIG(status), sig);
        EXPECT_EQ(tree(tmp.path()), std::vector<std::string>{"keep.bin"}) << "signal " << sig;
        EXPECT_EQ(read_file_bytes(tmp / "keep.bin"), bytes_of(10, 1));
    }
}

// nohup (SIGHUP ignored) and a background job (SIGINT ignored) keep ignoring them.
TEST(AtomicFileSignals, AnIgnoredSignalStaysIgnored) {
    TempDir tmp;
    Child c = fork_child([&](int out) {
        ::signal(SIGHUP, SIG_IGN);
        volio::remove_temporaries_on_signals();
        ::setenv("VOLIO_TEST_NO_TMPFILE", "1", 1);
        auto f = AtomicFile::create((tmp / "out.bin").string(), false);
        if (!f || !(*f)->write(bytes_of(1000, 2)).ok()) ::_exit(91);
        ::raise(SIGHUP);
        if (!fs::exists((*f)->temp_path()) || !(*f)->commit().ok()) ::_exit(92);
        say(out, "done\n");
    });
    EXPECT_NE(read_until(c.from_child, "done\n").find("done"), std::string::npos);
    const int status = wait_for(c.pid);
    ::close(c.from_child);
    ASSERT_TRUE(WIFEXITED(status)) << status;
    EXPECT_EQ(WEXITSTATUS(status), 0);
    EXPECT_EQ(read_file_bytes(tmp / "out.bin"), bytes_of(1000, 2));
    EXPECT_EQ(tree(tmp.path()), std::vector<std::string>{"out.bin"});
}

// SIGTERM while a set is being renamed (the test pause between its first and
// second rename) is held back until the last rename: the new set, whole.
TEST_P(BothWays, ASignalBetweenTheRenamesOfASetWaitsForTheLast) {
    write_file_bytes(tmp_ / "head", bytes_of(10, 1));
    write_file_bytes(tmp_ / "data", bytes_of(20, 2));
    Child c = fork_child([&](int) {
        volio::remove_temporaries_on_signals();
        ::setenv("VOLIO_TEST_PAUSE_AT", "rename:2", 1);
        auto data = AtomicFile::create((tmp_ / "data").string(), false, true);
        auto head = AtomicFile::create((tmp_ / "head").string(), false, true);
        if (!data || !head || !(*data)->write(bytes_of(2u << 20, 3)).ok() || !(*head)->write(bytes_of(99, 4)).ok())
            ::_exit(91);
        if (!volio::commit_files({data->get(), head->get()}).ok()) ::_exit(92);
        ::_exit(0);  // not reached: the signal ends it once the set is named
    });
    const std::string said = read_until(c.from_child, "rename:2\n");
    ASSERT_NE(said.find("volio: test pause at rename:2"), std::string::npos) << said;
    EXPECT_EQ(read_file_bytes(tmp_ / "data"), bytes_of(2u << 20, 3));  // the first renamed
    EXPECT_EQ(read_file_bytes(tmp_ / "head"), bytes_of(10, 1));         // the second not yet
    ASSERT_EQ(::kill(c.pid, SIGTERM), 0);
    const int status = wait_for(c.pid);
    ::close(c.from_child);
    ASSERT_TRUE(WIFSIGNALED(status)) << status;
    EXPECT_EQ(WTERMSIG(status), SIGTERM);
    EXPECT_EQ(read_file_bytes(tmp_ / "data"), bytes_of(2u << 20, 3));
    EXPECT_EQ(read_file_bytes(tmp_ / "head"), bytes_of(99, 4));
    EXPECT_EQ(tree(tmp_.path()), (std::vector<std::string>{"data", "head"}));
}

// SIGKILL cannot be caught: with an unnamed file there is nothing to remove.
TEST(AtomicFileUnnamed, KilledAnywhereBeforeTheNameLeavesNothing) {
    TempDir tmp;
    if (!tmpfile_works(tmp.path())) GTEST_SKIP() << "O_TMPFILE is refused in " << tmp.path();
    const fs::path p = tmp / "dest.bin";
    write_file_bytes(p, bytes_of(64, 1));
    for (const char* point : {"create", "write:2", "fsync"}) {
        Child c = fork_child([&](int) {
            ::setenv("VOLIO_TEST_PAUSE_AT", point, 1);
            auto f = AtomicFile::create(p.string(), false);
            if (!f || !(*f)->write(bytes_of(5u << 20, 2)).ok() || !(*f)->commit().ok()) ::_exit(91);
        });
        const std::string said = read_until(c.from_child, "\n");
        ASSERT_NE(said.find("volio: test pause at "), std::string::npos) << point << ": " << said;
        ASSERT_EQ(::kill(c.pid, SIGKILL), 0);
        const int status = wait_for(c.pid);
        ::close(c.from_child);
        ASSERT_TRUE(WIFSIGNALED(status)) << point;
        EXPECT_EQ(read_file_bytes(p), bytes_of(64, 1)) << point;
        EXPECT_EQ(tree(tmp.path()), std::vector<std::string>{"dest.bin"}) << point;
    }
}

}  // namespace
