// Atomic output (libvolio/src/io/atomic_file.cpp and volio::write): failures
// never leave a partial or temporary file and never touch the destination.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "io/atomic_file.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::Errc;
using volio::Volume;
using volio::test::pattern_volume;
using volio::test::read_file_bytes;
using volio::test::TempDir;
using volio::test::write_file_bytes;

Volume u8_volume(std::uint64_t x, std::uint64_t y, std::uint64_t z, std::uint32_t seed = 1) {
    return pattern_volume(x, y, z, 1, 1, volio::SampleType::u8, seed);
}

// The exact bytes an RVF file of `v` has.
std::vector<std::byte> rvf_bytes(const Volume& v) {
    std::vector<std::byte> out;
    for (auto d : v.spec.dims) {
        out.push_back(std::byte(d >> 8));
        out.push_back(std::byte(d & 0xff));
    }
    out.insert(out.end(), v.frames[0].bytes().begin(), v.frames[0].bytes().end());
    return out;
}

std::vector<std::string> entries(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

// Temporary files are hidden ('.' + name + ".volio-XXXXXX").
std::vector<std::string> hidden(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& n : entries(dir))
        if (!n.empty() && n[0] == '.') names.push_back(n);
    return names;
}

mode_t mode_of(const fs::path& p) {
    struct stat st {};
    EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
    return st.st_mode & 07777;
}

std::vector<std::byte> pattern_bytes(std::size_t n, unsigned seed) {
    std::vector<std::byte> b(n);
    for (std::size_t i = 0; i < n; ++i) b[i] = std::byte((i * 131 + seed * 7 + (i >> 9)) & 0xff);
    return b;
}

std::string read_pipe(int fd) {
    std::string s;
    char buf[4096];
    ssize_t n;
    while ((n = ::read(fd, buf, sizeof buf)) > 0) s.append(buf, static_cast<std::size_t>(n));
    return s;
}

void write_all(int fd, const std::string& s) {
    std::size_t done = 0;
    while (done < s.size()) {
        ssize_t n = ::write(fd, s.data() + done, s.size() - done);
        if (n <= 0) return;
        done += static_cast<std::size_t>(n);
    }
}

TEST(AtomicWrite, OverwriteAndTruncateBeforeCommit) {
    TempDir tmp;
    const fs::path p = tmp / "out.bin";
    auto f = volio::AtomicFile::create(p.string(), false);
    ASSERT_TRUE(f.ok());
    auto& file = **f;
    ASSERT_TRUE(file.seekable());
    const std::string head = "0123456789";
    ASSERT_TRUE(file.write(head).ok());
    std::vector<std::byte> big(std::size_t{3} << 20, std::byte{'x'});  // goes past the write buffer
    ASSERT_TRUE(file.write(big).ok());
    const std::string patch = "AB";
    ASSERT_TRUE(file.overwrite(2, std::as_bytes(std::span(patch))).ok());
    ASSERT_TRUE(file.truncate(12).ok());  // keeps the head and two x
    EXPECT_EQ(file.written(), 12u);
    ASSERT_TRUE(file.write(std::string_view("yz")).ok());
    auto past = file.overwrite(13, std::as_bytes(std::span(patch)));
    ASSERT_FALSE(past.ok());
    EXPECT_EQ(past.error().code, Errc::internal);
    EXPECT_FALSE(file.truncate(15).ok());
    ASSERT_TRUE(file.commit().ok());
    auto bytes = read_file_bytes(p);
    EXPECT_EQ(std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()), "01AB456789xxyz");
}

TEST(AtomicWrite, WritesTheExactBytes) {
    TempDir tmp;
    Volume v = u8_volume(7, 5, 3);
    const fs::path out = tmp / "out.rvf";
    ASSERT_TRUE(volio::write(v, out.string()).ok());
    EXPECT_EQ(read_file_bytes(out), rvf_bytes(v));
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"out.rvf"});
}

TEST(AtomicWrite, MissingFolderFailsAndCreatesNothing) {
    TempDir tmp;
    const fs::path out = tmp / "missing" / "out.rvf";
    volio::Status st = volio::write(u8_volume(2, 2, 2), out.string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_failed);
    EXPECT_EQ(st.error().file, out.string());
    EXPECT_NE(st.error().message.find(std::strerror(ENOENT)), std::string::npos)
        << st.error().message;
    EXPECT_FALSE(fs::exists(tmp / "missing"));
    EXPECT_TRUE(entries(tmp.path()).empty());
}

TEST(AtomicWrite, ParentIsARegularFile) {
    TempDir tmp;
    const std::vector<std::byte> content = pattern_bytes(100, 3);
    write_file_bytes(tmp / "plain", content);
    const fs::path out = tmp / "plain" / "out.rvf";
    volio::Status st = volio::write(u8_volume(2, 2, 2), out.string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_failed);
    EXPECT_EQ(st.error().file, out.string());
    EXPECT_EQ(read_file_bytes(tmp / "plain"), content);
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"plain"});
}

TEST(AtomicWrite, DirectoryPathFails) {
    TempDir tmp;
    fs::create_directory(tmp / "vol.rvf");
    volio::Status st = volio::write(u8_volume(2, 2, 2), (tmp / "vol.rvf").string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_failed);
    EXPECT_NE(st.error().message.find("directory"), std::string::npos) << st.error().message;
    EXPECT_TRUE(fs::is_directory(tmp / "vol.rvf"));
    EXPECT_TRUE(entries(tmp / "vol.rvf").empty());

    // The folder itself, with the format named explicitly.
    volio::WriteOptions opts;
    opts.format = "rvf";
    st = volio::write(u8_volume(2, 2, 2), tmp.path().string(), opts);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_failed);
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"vol.rvf"});
}

TEST(AtomicWrite, NoClobberRefusesAnExistingFileAndLeavesItAlone) {
    TempDir tmp;
    const fs::path out = tmp / "keep.rvf";
    Volume first = u8_volume(4, 4, 4, 1);
    ASSERT_TRUE(volio::write(first, out.string()).ok());
    const auto before = read_file_bytes(out);

    volio::WriteOptions opts;
    opts.no_clobber = true;
    volio::Status st = volio::write(u8_volume(4, 4, 4, 2), out.string(), opts);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_exists);
    EXPECT_EQ(st.error().file, out.string());
    EXPECT_NE(st.error().message.find("--no-clobber"), std::string::npos) << st.error().message;
    EXPECT_EQ(read_file_bytes(out), before);
    EXPECT_TRUE(hidden(tmp.path()).empty());

    // A new name is fine under --no-clobber.
    ASSERT_TRUE(volio::write(first, (tmp / "new.rvf").string(), opts).ok());
    EXPECT_EQ(read_file_bytes(tmp / "new.rvf"), before);
}

TEST(AtomicWrite, ReplacingKeepsThePermissionBits) {
    TempDir tmp;
    const fs::path out = tmp / "perm.rvf";
    for (mode_t m : {mode_t{0640}, mode_t{0600}, mode_t{0755}, mode_t{0444}}) {
        ASSERT_TRUE(volio::write(u8_volume(3, 3, 3, 1), out.string()).ok());
        ASSERT_EQ(::chmod(out.c_str(), m), 0);
        Volume next = u8_volume(5, 4, 3, 9);
        ASSERT_TRUE(volio::write(next, out.string()).ok()) << std::oct << m;
        EXPECT_EQ(read_file_bytes(out), rvf_bytes(next));
        EXPECT_EQ(mode_of(out), m) << "expected " << std::oct << m;
        ASSERT_EQ(::chmod(out.c_str(), 0644), 0);
    }
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"perm.rvf"});
}

TEST(AtomicWrite, NewFileGetsTheUmaskDefault) {
    TempDir tmp;
    mode_t old = ::umask(027);
    volio::Status st = volio::write(u8_volume(2, 2, 2), (tmp / "a.rvf").string());
    ::umask(022);
    volio::Status st2 = volio::write(u8_volume(2, 2, 2), (tmp / "b.rvf").string());
    ::umask(old);
    ASSERT_TRUE(st.ok());
    ASSERT_TRUE(st2.ok());
    EXPECT_EQ(mode_of(tmp / "a.rvf"), mode_t{0640});
    EXPECT_EQ(mode_of(tmp / "b.rvf"), mode_t{0644});
}

TEST(AtomicWrite, ConvertingAFileOntoItself) {
    TempDir tmp;
    const fs::path p = tmp / "self.rvf";
    Volume v = u8_volume(33, 17, 9, 4);
    ASSERT_TRUE(volio::write(v, p.string()).ok());
    const auto before = read_file_bytes(p);

    // The reader still holds the file open while the same path is written.
    auto ov = volio::open(p.string());
    ASSERT_TRUE(ov.ok()) << ov.error().to_string();
    auto vol = ov->read_all();
    ASSERT_TRUE(vol.ok()) << vol.error().to_string();
    ASSERT_TRUE(volio::write(*vol, p.string()).ok());
    EXPECT_EQ(read_file_bytes(p), before);
    // The opened source still reads the old content (it holds the old inode).
    auto again = ov->read_all();
    ASSERT_TRUE(again.ok());
    EXPECT_TRUE(volio::test::same_voxels(*again, v));

    // And via read() + write() with nothing changed.
    auto r = volio::read(p.string());
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE(volio::write(*r, p.string()).ok());
    EXPECT_EQ(read_file_bytes(p), before);
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"self.rvf"});
}

TEST(AtomicWrite, RefusedVolumeCreatesNothing) {
    TempDir tmp;
    Volume v = pattern_volume(2, 2, 2, 1, 1, volio::SampleType::u16);
    volio::Status st = volio::write(v, (tmp / "x.rvf").string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::unsupported);
    EXPECT_EQ(st.error().file, (tmp / "x.rvf").string());
    EXPECT_TRUE(entries(tmp.path()).empty());
}

TEST(AtomicWrite, UnknownExtensionCreatesNothing) {
    TempDir tmp;
    volio::Status st = volio::write(u8_volume(2, 2, 2), (tmp / "x.unknownext").string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::unknown_format);
    EXPECT_TRUE(entries(tmp.path()).empty());
}

// A write that fails half way (file size limit -> EFBIG) leaves the old file
// byte-identical and removes the temporary.
TEST(AtomicWrite, FailureMidWriteLeavesTheOldFile) {
    TempDir tmp;
    const fs::path p = tmp / "old.rvf";
    ASSERT_TRUE(volio::write(u8_volume(8, 8, 8), p.string()).ok());
    const auto before = read_file_bytes(p);

    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        ::close(fds[0]);
        ::signal(SIGXFSZ, SIG_IGN);
        struct rlimit rl {};
        rl.rlim_cur = rl.rlim_max = 64 * 1024;
        if (::setrlimit(RLIMIT_FSIZE, &rl) != 0) ::_exit(100);
        Volume big = u8_volume(128, 128, 64, 5);  // 1 MiB
        volio::Status st = volio::write(big, p.string());
        if (!st.ok()) write_all(fds[1], st.error().to_string());
        ::close(fds[1]);
        ::_exit(st.ok() ? 0 : volio::exit_code(st.error().code));
    }
    ::close(fds[1]);
    std::string msg = read_pipe(fds[0]);
    ::close(fds[0]);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "child died with signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), volio::exit_code(Errc::output_failed)) << msg;
    EXPECT_NE(msg.find(std::strerror(EFBIG)), std::string::npos) << msg;
    EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
    EXPECT_EQ(read_file_bytes(p), before);
    EXPECT_TRUE(hidden(tmp.path()).empty());
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"old.rvf"});
}

// A process killed before commit() leaves the destination untouched; what it
// leaves behind is only its hidden temporary in the same folder, where the file
// system refuses unnamed files (forced here; atomic_file_test.cpp has the
// unnamed case, which leaves nothing).
TEST(AtomicWrite, KilledBeforeCommitLeavesTheDestination) {
    TempDir tmp;
    const fs::path p = tmp / "dest.rvf";
    ASSERT_TRUE(volio::write(u8_volume(4, 4, 4), p.string()).ok());
    const auto before = read_file_bytes(p);

    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        ::close(fds[0]);
        ::setenv("VOLIO_TEST_NO_TMPFILE", "1", 1);
        auto f = volio::AtomicFile::create(p.string(), false);
        if (!f.ok()) ::_exit(2);
        write_all(fds[1], (*f)->temp_path());
        ::close(fds[1]);
        auto chunk = pattern_bytes(3 << 20, 1);  // more than the buffer: reaches the file
        if (!(*f)->write(chunk).ok()) ::_exit(3);
        ::raise(SIGKILL);
        ::_exit(4);
    }
    ::close(fds[1]);
    const std::string temp = read_pipe(fds[0]);
    ::close(fds[0]);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), SIGKILL);
    EXPECT_EQ(read_file_bytes(p), before);

    ASSERT_FALSE(temp.empty());
    const fs::path tp(temp);
    EXPECT_EQ(tp.parent_path(), p.parent_path());
    EXPECT_EQ(tp.filename().string().rfind(".dest.rvf.volio-", 0), 0u) << temp;
    EXPECT_EQ(hidden(tmp.path()), std::vector<std::string>{tp.filename().string()});
    EXPECT_GT(fs::file_size(tp), 0u);
    fs::remove(tp);
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"dest.rvf"});
}

// volio::write killed at several points: the destination is always either the
// old file or the complete new one, never a mix.
TEST(AtomicWrite, KilledAtRandomPointsNeverLeavesAPartialFile) {
    TempDir tmp;
    const fs::path p = tmp / "victim.rvf";
    Volume old_v = u8_volume(16, 16, 16, 1);
    ASSERT_TRUE(volio::write(old_v, p.string()).ok());
    const auto old_bytes = read_file_bytes(p);
    Volume new_v = u8_volume(256, 256, 256, 2);  // 16 MiB
    const auto new_bytes = rvf_bytes(new_v);

    int saw_old = 0, saw_new = 0;
    for (int delay_ms : {0, 1, 3, 10, 30, 100, -1}) {
        ASSERT_TRUE(volio::write(old_v, p.string()).ok());
        pid_t pid = ::fork();
        ASSERT_GE(pid, 0);
        if (pid == 0) {
            volio::Status st = volio::write(new_v, p.string());
            ::_exit(st.ok() ? 0 : 1);
        }
        if (delay_ms >= 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
            ::kill(pid, SIGKILL);
        }
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        if (delay_ms < 0) {
            ASSERT_TRUE(WIFEXITED(status));
            EXPECT_EQ(WEXITSTATUS(status), 0);
        }
        const auto now = read_file_bytes(p);
        if (now == old_bytes) {
            ++saw_old;
        } else {
            ASSERT_TRUE(now == new_bytes) << "partial destination after a kill at " << delay_ms
                                          << " ms: " << now.size() << " bytes";
            ++saw_new;
        }
        for (const auto& h : hidden(tmp.path())) fs::remove(tmp / h);  // a killed writer's temp
        EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"victim.rvf"});
    }
    EXPECT_GE(saw_new, 1);  // the uninterrupted run at least
    EXPECT_EQ(saw_old + saw_new, 7);
}

TEST(AtomicFile, UncommittedIsRemovedAndDestinationUntouched) {
    TempDir tmp;
    const fs::path p = tmp / "d.bin";
    write_file_bytes(p, pattern_bytes(50, 1));
    {
        ::setenv("VOLIO_TEST_NO_TMPFILE", "1", 1);  // a named temporary, to look at
        auto f = volio::AtomicFile::create(p.string(), false);
        ::unsetenv("VOLIO_TEST_NO_TMPFILE");
        ASSERT_TRUE(f.ok()) << f.error().to_string();
        EXPECT_EQ((*f)->name(), p.string());
        const fs::path tp((*f)->temp_path());
        EXPECT_EQ(tp.parent_path(), tmp.path());
        EXPECT_EQ(tp.filename().string().rfind(".d.bin.volio-", 0), 0u) << tp;
        EXPECT_TRUE(fs::exists(tp));
        ASSERT_TRUE((*f)->write(pattern_bytes(2 << 20, 2)).ok());
        EXPECT_EQ((*f)->written(), std::uint64_t{2} << 20);
    }
    EXPECT_EQ(read_file_bytes(p), pattern_bytes(50, 1));
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"d.bin"});
}

TEST(AtomicFile, MixedWriteSizesComeOutInOrder) {
    TempDir tmp;
    const fs::path p = tmp / "mix.bin";
    std::vector<std::byte> expect;
    {
        auto f = volio::AtomicFile::create(p.string(), false);
        ASSERT_TRUE(f.ok());
        const std::size_t sizes[] = {10, (1u << 20) + 5, 3, 1u << 20, (1u << 20) - 1, 2, 3u << 20, 7, 0};
        unsigned seed = 0;
        for (std::size_t n : sizes) {
            auto b = pattern_bytes(n, ++seed);
            ASSERT_TRUE((*f)->write(b).ok());
            expect.insert(expect.end(), b.begin(), b.end());
        }
        ASSERT_TRUE((*f)->write(std::string_view("tail")).ok());
        for (char c : std::string("tail")) expect.push_back(std::byte(c));
        EXPECT_EQ((*f)->written(), expect.size());
        ASSERT_TRUE((*f)->commit().ok());
        // Nothing more may be written once committed.
        volio::Status late = (*f)->write(std::string_view("x"));
        ASSERT_FALSE(late.ok());
        EXPECT_EQ(late.error().code, Errc::internal);
    }
    EXPECT_EQ(read_file_bytes(p), expect);
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"mix.bin"});
}

TEST(AtomicFile, NoClobberOnCreateWhenTheFileExists) {
    TempDir tmp;
    const fs::path p = tmp / "e.bin";
    write_file_bytes(p, pattern_bytes(10, 1));
    auto f = volio::AtomicFile::create(p.string(), true);
    ASSERT_FALSE(f.ok());
    EXPECT_EQ(f.error().code, Errc::output_exists);
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"e.bin"});
}

// Another process creates the destination between create() and commit():
// --no-clobber must still not replace it.
TEST(AtomicFile, NoClobberRaceIsCaughtAtCommit) {
    TempDir tmp;
    const fs::path p = tmp / "race.bin";
    {
        auto f = volio::AtomicFile::create(p.string(), true);
        ASSERT_TRUE(f.ok());
        ASSERT_TRUE((*f)->write(pattern_bytes(1000, 1)).ok());
        write_file_bytes(p, pattern_bytes(20, 9));  // the other process
        volio::Status st = (*f)->commit();
        ASSERT_FALSE(st.ok());
        EXPECT_EQ(st.error().code, Errc::output_exists);
    }
    EXPECT_EQ(read_file_bytes(p), pattern_bytes(20, 9));
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"race.bin"});
}

TEST(AtomicFile, RelativePathInTheCurrentFolder) {
    TempDir tmp;
    const fs::path cwd = fs::current_path();
    fs::current_path(tmp.path());
    Volume v = u8_volume(3, 2, 1);
    volio::Status st = volio::write(v, "rel.rvf");
    fs::current_path(cwd);
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    EXPECT_EQ(read_file_bytes(tmp / "rel.rvf"), rvf_bytes(v));
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"rel.rvf"});
}

// --- destinations that are not regular files ---------------------------------

bool is_link(const fs::path& p) { return fs::is_symlink(fs::symlink_status(p)); }

// Reads a FIFO to its end on a thread, as the other side of a pipe would.
// finish() also unblocks the reader when nothing ever opened the FIFO.
class FifoReader {
public:
    explicit FifoReader(fs::path p) : path_(std::move(p)), thread_([this] {
        int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) return;
        bytes_ = read_pipe(fd);
        ::close(fd);
    }) {}
    std::string finish() {
        int fd = ::open(path_.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
        if (fd >= 0) ::close(fd);
        thread_.join();
        return bytes_;
    }

private:
    fs::path path_;
    std::string bytes_;
    std::thread thread_;
};

std::string as_text(const std::vector<std::byte>& b) {
    return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}

TEST(AtomicWrite, ThroughASymlinkTheTargetIsReplacedBesideItAndTheLinkStays) {
    TempDir tmp;
    fs::create_directory(tmp / "data");
    fs::create_directory(tmp / "links");
    const fs::path real = tmp / "data" / "real.rvf", link = tmp / "links" / "link.rvf";
    write_file_bytes(real, pattern_bytes(40, 1));
    ASSERT_EQ(::chmod(real.c_str(), 0640), 0);
    fs::create_symlink("../data/real.rvf", link);  // relative, to another folder
    Volume v = u8_volume(5, 4, 3);
    volio::Status st = volio::write(v, link.string());
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    ASSERT_TRUE(is_link(link));
    EXPECT_EQ(fs::read_symlink(link), fs::path("../data/real.rvf"));
    EXPECT_EQ(read_file_bytes(real), rvf_bytes(v));
    EXPECT_EQ(mode_of(real), mode_t{0640});  // the target's permissions, not the link's
    EXPECT_EQ(entries(tmp / "data"), std::vector<std::string>{"real.rvf"});
    EXPECT_EQ(entries(tmp / "links"), std::vector<std::string>{"link.rvf"});

    // --no-clobber: the target exists, so nothing is replaced.
    volio::WriteOptions keep;
    keep.no_clobber = true;
    st = volio::write(u8_volume(5, 4, 3, 2), link.string(), keep);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_exists);
    EXPECT_EQ(read_file_bytes(real), rvf_bytes(v));
    EXPECT_TRUE(is_link(link));
}

TEST(AtomicWrite, ThroughAChainOfSymlinksTheLastTargetIsReplaced) {
    TempDir tmp;
    fs::create_directory(tmp / "a");
    fs::create_directory(tmp / "b");
    const fs::path real = tmp / "b" / "real.rvf";
    write_file_bytes(real, pattern_bytes(10, 1));
    fs::create_symlink(real, tmp / "a" / "second.rvf");     // absolute
    fs::create_symlink("a/second.rvf", tmp / "first.rvf");  // relative, to the next link
    Volume v = u8_volume(3, 3, 2);
    volio::Status st = volio::write(v, (tmp / "first.rvf").string());
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    EXPECT_TRUE(is_link(tmp / "first.rvf"));
    EXPECT_TRUE(is_link(tmp / "a" / "second.rvf"));
    EXPECT_EQ(fs::read_symlink(tmp / "first.rvf"), fs::path("a/second.rvf"));
    EXPECT_EQ(read_file_bytes(real), rvf_bytes(v));
    EXPECT_EQ(entries(tmp / "a"), std::vector<std::string>{"second.rvf"});
    EXPECT_EQ(entries(tmp / "b"), std::vector<std::string>{"real.rvf"});
    EXPECT_EQ(entries(tmp.path()), (std::vector<std::string>{"a", "b", "first.rvf"}));
}

TEST(AtomicWrite, ADanglingSymlinkIsRefusedAndNothingIsCreated) {
    TempDir tmp;
    fs::create_symlink("missing/target.rvf", tmp / "dangling.rvf");
    for (bool no_clobber : {false, true}) {
        volio::WriteOptions opts;
        opts.no_clobber = no_clobber;
        volio::Status st = volio::write(u8_volume(2, 2, 2), (tmp / "dangling.rvf").string(), opts);
        ASSERT_FALSE(st.ok());
        EXPECT_EQ(st.error().code, Errc::output_failed);
        EXPECT_EQ(st.error().file, (tmp / "dangling.rvf").string());
        EXPECT_NE(st.error().message.find("dangling symbolic link (to 'missing/target.rvf'"), std::string::npos)
            << st.error().message;
        EXPECT_TRUE(is_link(tmp / "dangling.rvf"));
        EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"dangling.rvf"});
    }
    auto kind = volio::output_kind((tmp / "dangling.rvf").string(), false);
    ASSERT_FALSE(kind.ok());
    EXPECT_EQ(kind.error().code, Errc::output_failed);
}

TEST(AtomicWrite, ALoopOfSymlinksAndALinkToAFolderAreRefused) {
    TempDir tmp;
    fs::create_symlink("b.rvf", tmp / "a.rvf");
    fs::create_symlink("a.rvf", tmp / "b.rvf");
    fs::create_directory(tmp / "dir");
    fs::create_symlink("dir", tmp / "dir.rvf");
    volio::Status st = volio::write(u8_volume(2, 2, 2), (tmp / "a.rvf").string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_failed);
    EXPECT_NE(st.error().message.find("loop of symbolic links"), std::string::npos) << st.error().message;
    st = volio::write(u8_volume(2, 2, 2), (tmp / "dir.rvf").string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_failed);
    EXPECT_NE(st.error().message.find("is a directory"), std::string::npos) << st.error().message;
    EXPECT_TRUE(is_link(tmp / "a.rvf"));
    EXPECT_TRUE(is_link(tmp / "dir.rvf"));
    EXPECT_TRUE(entries(tmp / "dir").empty());
    EXPECT_TRUE(hidden(tmp.path()).empty());
}

TEST(AtomicWrite, AFifoIsWrittenDirectlyAndStaysAFifo) {
    TempDir tmp;
    const fs::path fifo = tmp / "pipe.rvf";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
    auto kind = volio::output_kind(fifo.string(), true);
    ASSERT_TRUE(kind.ok()) << kind.error().to_string();
    EXPECT_EQ(*kind, volio::OutputKind::stream);
    Volume v = u8_volume(6, 5, 4);
    // A stream replaces nothing: --no-clobber does not refuse it.
    volio::WriteOptions opts;
    opts.no_clobber = true;
    FifoReader reader(fifo);
    volio::Status st = volio::write(v, fifo.string(), opts);
    const std::string got = reader.finish();
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    EXPECT_EQ(got, as_text(rvf_bytes(v)));
    EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"pipe.rvf"});
}

TEST(AtomicWrite, AStreamOfSeveralSlicesIsOneFileOrRefusedBeforeItIsOpened) {
    TempDir tmp;
    Volume v = u8_volume(4, 3, 5);
    // PNM: several slices to a stream are one stream of images, read back as the volume.
    const fs::path fifo = tmp / "stack.pgm";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
    FifoReader reader(fifo);
    volio::Status st = volio::write(v, fifo.string());
    const std::string got = reader.finish();
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    std::vector<std::byte> bytes(reinterpret_cast<const std::byte*>(got.data()),
                                 reinterpret_cast<const std::byte*>(got.data()) + got.size());
    auto back = volio::open(volio::memory_source(bytes, "stream"));
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    auto vol = back->read_all();
    ASSERT_TRUE(vol.ok()) << vol.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(*vol, v));
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"stack.pgm"});

    // A detached Nrrd is two files: refused (unsupported) before the FIFO is
    // opened (no reader here: an open would block).
    const fs::path nhdr = tmp / "vol.nhdr";
    ASSERT_EQ(::mkfifo(nhdr.c_str(), 0600), 0);
    st = volio::write(v, nhdr.string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::unsupported);
    EXPECT_NE(st.error().message.find("not one stream"), std::string::npos) << st.error().message;
    EXPECT_EQ(entries(tmp.path()), (std::vector<std::string>{"stack.pgm", "vol.nhdr"}));
}

TEST(AtomicWrite, AFifoAmongTheFilesOfASetIsRefusedAndNothingIsLeft) {
    TempDir tmp;
    ASSERT_EQ(::mkfifo((tmp / "s1.pgm").c_str(), 0600), 0);
    volio::Status st = volio::write(u8_volume(3, 3, 3), (tmp / "s%d.pgm").string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::unsupported);
    EXPECT_EQ(st.error().file, (tmp / "s1.pgm").string());
    EXPECT_NE(st.error().message.find("several files"), std::string::npos) << st.error().message;
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"s1.pgm"});  // no slice, no temporary
    EXPECT_TRUE(fs::is_fifo(tmp / "s1.pgm"));
}

TEST(AtomicWrite, ASymlinkToACharacterDeviceWritesTheDevice) {
    // /dev/null through a link: no root needed, and the device must survive.
    TempDir tmp;
    fs::create_symlink("/dev/null", tmp / "null.rvf");
    volio::Status st = volio::write(u8_volume(8, 8, 8), (tmp / "null.rvf").string());
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    EXPECT_TRUE(is_link(tmp / "null.rvf"));
    EXPECT_TRUE(fs::is_character_file("/dev/null"));
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"null.rvf"});
}

TEST(AtomicWrite, ACharacterDeviceNodeIsWrittenDirectly) {
    TempDir tmp;
    const fs::path node = tmp / "n";
    if (::mknod(node.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0)
        GTEST_SKIP() << "cannot make a character device (1,3) here (" << std::strerror(errno)
                     << "; needs root or CAP_MKNOD); skipping";
    volio::WriteOptions opts;
    opts.format = "raw";
    volio::Status st = volio::write(u8_volume(8, 8, 8), node.string(), opts);
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    EXPECT_TRUE(fs::is_character_file(fs::symlink_status(node)));
    EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"n"});
}

TEST(AtomicWrite, SocketsAndBlockDevicesAreRefused) {
    TempDir tmp;
    const fs::path sock = tmp / "s.rvf";
    int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    ASSERT_GE(fd, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    ASSERT_LT(sock.string().size(), sizeof addr.sun_path);
    std::strcpy(addr.sun_path, sock.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << std::strerror(errno);
    volio::Status st = volio::write(u8_volume(2, 2, 2), sock.string());
    ::close(fd);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_failed);
    EXPECT_NE(st.error().message.find("socket"), std::string::npos) << st.error().message;
    EXPECT_TRUE(fs::is_socket(sock));
    EXPECT_TRUE(hidden(tmp.path()).empty());

    const fs::path blk = tmp / "b.rvf";
    if (::mknod(blk.c_str(), S_IFBLK | 0600, makedev(7, 0)) != 0)
        GTEST_SKIP() << "cannot make a block device node here (" << std::strerror(errno) << "); skipping";
    st = volio::write(u8_volume(2, 2, 2), blk.string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::output_failed);
    EXPECT_NE(st.error().message.find("block device"), std::string::npos) << st.error().message;
    EXPECT_TRUE(fs::is_block_file(blk));
    EXPECT_TRUE(hidden(tmp.path()).empty());
}

TEST(AtomicWrite, ADetachedNrrdThroughASymlinkPutsItsDataBesideTheTarget) {
    TempDir tmp;
    fs::create_directory(tmp / "store");
    fs::create_directory(tmp / "work");
    write_file_bytes(tmp / "store" / "real.nhdr", pattern_bytes(10, 1));
    fs::create_symlink("../store/real.nhdr", tmp / "work" / "vol.nhdr");
    Volume v = u8_volume(4, 3, 2);
    volio::Status st = volio::write(v, (tmp / "work" / "vol.nhdr").string());
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    EXPECT_TRUE(is_link(tmp / "work" / "vol.nhdr"));
    EXPECT_EQ(entries(tmp / "work"), std::vector<std::string>{"vol.nhdr"});
    EXPECT_EQ(entries(tmp / "store"), (std::vector<std::string>{"real.nhdr", "real.raw"}));
    EXPECT_NE(as_text(read_file_bytes(tmp / "store" / "real.nhdr")).find("data file: real.raw\n"),
              std::string::npos);
    // The header found where it lives (a reader resolves `data file:` from the
    // folder of the path it is given, as teem does).
    auto back = volio::read((tmp / "store" / "real.nhdr").string());
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(*back, v));
}

TEST(AtomicWrite, WriteStreamToAPipe) {
    Volume v = u8_volume(5, 5, 2);
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    std::string got;
    std::thread reader([&] { got = read_pipe(fds[0]); });
    volio::WriteOptions opts;
    opts.format = "rvf";
    volio::Status st = volio::write_stream(v, fds[1], "-", opts);
    ::close(fds[1]);
    reader.join();
    ::close(fds[0]);
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    EXPECT_EQ(got, as_text(rvf_bytes(v)));

    // No format: a usage error; a format of several files: unsupported. Nothing written.
    ASSERT_EQ(::pipe(fds), 0);
    st = volio::write_stream(v, fds[1], "-", {});
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::usage);
    opts.format = "nrrd";
    opts.options = {{"detached", "1"}};
    st = volio::write_stream(v, fds[1], "-", opts);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::unsupported);
    EXPECT_EQ(st.error().file, "-");
    ::close(fds[1]);
    EXPECT_EQ(read_pipe(fds[0]), "");
    ::close(fds[0]);
}

}  // namespace
