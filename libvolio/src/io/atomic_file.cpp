#include "io/atomic_file.h"

#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/random.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>

namespace volio {

namespace {

constexpr std::size_t kBufferBytes = std::size_t{1} << 20;

std::string parent_dir(const std::string& path) {
    auto slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

std::string base_name(const std::string& path) {
    auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

mode_t current_umask() {
    mode_t m = ::umask(0);
    ::umask(m);
    return m;
}

Error refuse(const std::string& path, std::string why) {
    return make_error(Errc::output_failed, path, std::nullopt, std::move(why));
}

// What a symbolic link says (for messages), or "?".
std::string link_text(const std::string& path) {
    char buf[PATH_MAX];
    ssize_t n = ::readlink(path.c_str(), buf, sizeof buf);
    return n < 0 ? std::string("?") : std::string(buf, static_cast<std::size_t>(n));
}

// ---- The table of temporary names, and the signals that empty it ----------
//
// Names live in chunks of slots that are only ever added, so the handler walks
// them without a lock. The table changes only inside HoldSignals: that thread
// cannot take the signal meanwhile, and a handler running in another thread
// waits (g_busy) until the change is done, then stops new ones (g_dying).

constexpr int kSlotsPerChunk = 1024;
struct Chunk {
    std::atomic<char*> names[kSlotsPerChunk] = {};
    std::atomic<Chunk*> next{nullptr};
};
Chunk g_first_chunk;
std::mutex g_table_mutex;  // between threads that change the table; never taken by the handler
std::atomic<int> g_busy{0};
std::atomic<bool> g_dying{false};
constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

sigset_t cleanup_signals() {
    sigset_t s;
    ::sigemptyset(&s);
    for (int sig : kSignals) ::sigaddset(&s, sig);
    return s;
}

// The signals held back in this thread while the table or a file's name changes.
class HoldSignals {
public:
    HoldSignals() {
        const sigset_t s = cleanup_signals();
        ::pthread_sigmask(SIG_BLOCK, &s, &old_);
        g_busy.fetch_add(1);
        // A handler in another thread is removing the temporaries and ends the
        // process: wait for that, unless this thread is already inside (then
        // the handler is waiting for it to come out).
        if (depth_++ == 0 && g_dying.load()) {
            g_busy.fetch_sub(1);
            for (;;) ::pause();
        }
    }
    ~HoldSignals() {
        --depth_;
        g_busy.fetch_sub(1);
        ::pthread_sigmask(SIG_SETMASK, &old_, nullptr);
    }
    HoldSignals(const HoldSignals&) = delete;
    HoldSignals& operator=(const HoldSignals&) = delete;

private:
    sigset_t old_;
    static thread_local int depth_;
};
thread_local int HoldSignals::depth_ = 0;

// Both inside HoldSignals. The slot number is for removing the name again.
int add_temporary(const std::string& name) {
    std::lock_guard lock(g_table_mutex);
    int index = 0;
    for (Chunk* c = &g_first_chunk;; c = c->next.load()) {
        for (auto& slot : c->names) {
            if (!slot.load()) {
                slot.store(::strdup(name.c_str()));
                return index;
            }
            ++index;
        }
        if (!c->next.load()) c->next.store(new Chunk);  // never freed: the handler may be reading it
    }
}

void drop_temporary(int index) {
    if (index < 0) return;
    std::lock_guard lock(g_table_mutex);
    Chunk* c = &g_first_chunk;
    for (; index >= kSlotsPerChunk; index -= kSlotsPerChunk) c = c->next.load();
    ::free(c->names[index].exchange(nullptr));
}

extern "C" void remove_temporaries_and_die(int sig) {
    g_dying.store(true);
    while (g_busy.load() > 0) {
    }  // another thread finishing a change of the table (a rename, an unlink)
    for (Chunk* c = &g_first_chunk; c; c = c->next.load())
        for (auto& slot : c->names)
            if (const char* name = slot.load()) ::unlink(name);
    // End by the signal itself, so that the parent sees what ended us.
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    ::sigemptyset(&dfl.sa_mask);
    ::sigaction(sig, &dfl, nullptr);
    sigset_t s;
    ::sigemptyset(&s);
    ::sigaddset(&s, sig);
    ::pthread_sigmask(SIG_UNBLOCK, &s, nullptr);
    ::raise(sig);
    ::_exit(128 + sig);
}

// ---- Test hooks (tests/cli/kill_test.cpp; documented in spec/output.md) ----
//
// VOLIO_TEST_PAUSE_AT=POINT[:N]: the Nth time (default 1) a write reaches
// POINT, the process says "volio: test pause at POINT:N" on stderr and waits
// (at most 30 s) for one of the signals, so a test can kill it there. POINT:
// create (the file exists, no byte written), write (before each write of at
// most 1 MiB), fsync (all written, before the fsync), staged (a finished file
// beyond the descriptor budget has its temporary name), rename (before a file
// gets its name; the signals are held back there, so one arriving waits for
// the last rename of a set).
// VOLIO_TEST_NO_TMPFILE=1: as if the file system refused O_TMPFILE.

enum class Pause { create, write, fsync, staged, rename, count };
constexpr const char* kPauseNames[] = {"create", "write", "fsync", "staged", "rename"};

void test_pause(Pause point) {
    const char* const spec = ::getenv("VOLIO_TEST_PAUSE_AT");  // read each time: tests set it in a fork
    if (!spec) return;
    static std::atomic<long> reached[static_cast<int>(Pause::count)] = {};
    const char* name = kPauseNames[static_cast<int>(point)];
    const std::size_t len = std::strlen(name);
    if (std::strncmp(spec, name, len) != 0 || (spec[len] != '\0' && spec[len] != ':')) return;
    const long want = spec[len] == ':' ? std::atol(spec + len + 1) : 1;
    const long n = reached[static_cast<int>(point)].fetch_add(1) + 1;
    if (n != want) return;
    char msg[64];
    const int m = std::snprintf(msg, sizeof msg, "volio: test pause at %s:%ld\n", name, n);
    if (m > 0 && ::write(2, msg, static_cast<std::size_t>(m)) < 0) return;
    for (int i = 0; i < 15000; ++i) {
        const timespec two_ms{0, 2'000'000};
        ::nanosleep(&two_ms, nullptr);  // an unblocked signal ends the process here
        if (g_dying.load()) return;      // taken by another thread, which waits for this one
        sigset_t pending;
        ::sigpending(&pending);
        for (int sig : kSignals)
            if (::sigismember(&pending, sig) == 1) return;  // held back (HoldSignals): go on
    }
}

// ---- Naming files -----------------------------------------------------------

// ".NAME.volio-XXXXXX" beside `target` (NAME shortened to keep within NAME_MAX).
std::string temporary_template(const std::string& target) {
    std::string base = base_name(target);
    if (base.size() > 200) base.resize(200);
    return parent_dir(target) + "/." + base + ".volio-XXXXXX";
}

std::string proc_fd_path(int fd) { return "/proc/self/fd/" + std::to_string(fd); }

// An unnamed file in `dir`, or -1 where that cannot be (the caller then makes
// a named temporary, whose error is the one to report).
int open_unnamed(const std::string& dir) {
    const char* off = ::getenv("VOLIO_TEST_NO_TMPFILE");
    if (off && *off && std::strcmp(off, "0") != 0) return -1;
    // EOPNOTSUPP (the file system), EISDIR or EINVAL (the kernel), ENOENT ...
    const int fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0600);
    if (fd < 0) return -1;
    // Naming it needs /proc (AT_EMPTY_PATH alone needs CAP_DAC_READ_SEARCH).
    if (::access(proc_fd_path(fd).c_str(), F_OK) != 0) {
        ::close(fd);
        return -1;
    }
    return fd;
}

// Gives the unnamed file `fd` the name `dest`; fails with EEXIST if it exists.
int link_fd(int fd, const std::string& dest) {
    if (::linkat(AT_FDCWD, proc_fd_path(fd).c_str(), AT_FDCWD, dest.c_str(), AT_SYMLINK_FOLLOW) == 0) return 0;
    if (errno != ENOENT || ::access("/proc/self/fd", F_OK) == 0) return -1;
    return ::linkat(fd, "", AT_FDCWD, dest.c_str(), AT_EMPTY_PATH);
}

// rename() that fails with EEXIST if `to` exists; link + unlink where the file
// system has no RENAME_NOREPLACE (either way no window to replace a file).
int rename_noreplace(const std::string& from, const std::string& to) {
    if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
    if (errno != EINVAL && errno != ENOSYS) return -1;
    if (::link(from.c_str(), to.c_str()) != 0) return -1;
    ::unlink(from.c_str());
    return 0;
}

void sync_folder(const std::string& dir) {
    int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        ::fsync(dfd);  // the new name durable; best effort on odd file systems
        ::close(dfd);
    }
}

// Finished files of a set kept open (unnamed) until the renames, at most a
// quarter of the descriptors the process may have; the rest get a temporary
// name early, so that a stack of thousands of slices still opens.
std::atomic<long> g_held_open{0};

long descriptor_budget() {
    struct rlimit rl {};
    if (::getrlimit(RLIMIT_NOFILE, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) return 256;
    return static_cast<long>(std::min<rlim_t>(rl.rlim_cur / 4, 1 << 20));
}

Error exists_error(const std::string& path) {
    return make_error(Errc::output_exists, path, std::nullopt, "exists and --no-clobber was given");
}

}  // namespace

void remove_temporaries_on_signals() {
    struct sigaction sa {};
    sa.sa_handler = remove_temporaries_and_die;
    sa.sa_mask = cleanup_signals();  // one handler at a time per thread
    for (int sig : kSignals) {
        struct sigaction old {};
        if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
        ::sigaction(sig, &sa, nullptr);
    }
}

Result<OutputTarget> classify_output(const std::string& path, bool no_clobber) {
    struct stat lst {};
    if (::lstat(path.c_str(), &lst) != 0) {
        // Nothing there (or a missing folder, which creating the temporary reports).
        if (errno == ENOENT || errno == ENOTDIR) return OutputTarget{OutputKind::file, path};
        return refuse(path, std::string("cannot look at the destination: ") + std::strerror(errno));
    }
    struct stat st = lst;
    std::string target = path;
    if (S_ISLNK(lst.st_mode)) {
        if (::stat(path.c_str(), &st) != 0) {
            const int e = errno;
            if (e == ENOENT)
                return refuse(path, "is a dangling symbolic link (to '" + link_text(path) +
                                        "', which does not exist); volio writes through a link only to an "
                                        "existing file: create the target or remove the link");
            if (e == ELOOP) return refuse(path, "is a loop of symbolic links");
            return refuse(path, "is a symbolic link volio cannot follow: " + std::string(std::strerror(e)));
        }
        if (S_ISREG(st.st_mode)) {
            // The rename replaces the link's final target, beside it (a chain resolved).
            char* real = ::realpath(path.c_str(), nullptr);
            if (!real)
                return refuse(path, "cannot resolve the symbolic link: " + std::string(std::strerror(errno)));
            target = real;
            ::free(real);
        }
    }
    if (S_ISREG(st.st_mode)) {
        if (no_clobber)
            return make_error(Errc::output_exists, path, std::nullopt, "exists and --no-clobber was given");
        return OutputTarget{OutputKind::file, target};
    }
    if (S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode)) return OutputTarget{OutputKind::stream, path};
    if (S_ISDIR(st.st_mode)) return refuse(path, "is a directory; give a file name");
    if (S_ISBLK(st.st_mode))
        return refuse(path, "is a block device; volio does not write onto disks and partitions "
                            "(write a file, or use dd)");
    if (S_ISSOCK(st.st_mode)) return refuse(path, "is a socket; volio writes files, FIFOs and character devices");
    return refuse(path, "is not a regular file, a FIFO or a character device");
}

AtomicFile::AtomicFile(std::string path, std::string target, std::string temp, int fd, bool no_clobber,
                       bool direct, bool owns_fd, bool unnamed)
    : path_(std::move(path)),
      target_(std::move(target)),
      temp_(std::move(temp)),
      fd_(fd),
      no_clobber_(no_clobber),
      direct_(direct),
      owns_fd_(owns_fd),
      unnamed_(unnamed) {
    buf_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
    close_fd();  // an unnamed file is gone with its last descriptor
    if (!committed_ && !temp_.empty()) {
        HoldSignals hold;
        ::unlink(temp_.c_str());
        drop_temporary(slot_);
    }
}

void AtomicFile::close_fd() {
    if (fd_ >= 0 && owns_fd_) ::close(fd_);
    fd_ = -1;
    if (held_open_) g_held_open.fetch_sub(1);
    held_open_ = false;
}

Error AtomicFile::fail(const std::string& what, int err) const {
    return make_error(Errc::output_failed, path_, std::nullopt,
                      what + ": " + std::strerror(err));
}

Result<std::unique_ptr<AtomicFile>> AtomicFile::create(const std::string& path, bool no_clobber,
                                                       bool one_of_set) {
    auto out = classify_output(path, no_clobber);
    if (!out) return out.take_error();
    if (out->kind == OutputKind::stream) {
        if (one_of_set)
            return make_error(Errc::unsupported, path, std::nullopt,
                              "is a FIFO or a device, which takes one stream; this output is several files "
                              "written all or nothing");
        // A FIFO waits here for its reader, as a shell redirection does.
        int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
        if (fd < 0) return refuse(path, std::string("cannot open for writing: ") + std::strerror(errno));
        return std::unique_ptr<AtomicFile>(new AtomicFile(path, path, "", fd, false, true, true, false));
    }
    // Same folder as the file replaced, so the rename cannot cross file systems.
    const std::string& target = out->target;
    std::unique_ptr<AtomicFile> f;
    if (int fd = open_unnamed(parent_dir(target)); fd >= 0) {
        f.reset(new AtomicFile(path, target, "", fd, no_clobber, false, true, true));
    } else {
        std::string tmpl = temporary_template(target);
        std::vector<char> name(tmpl.begin(), tmpl.end());
        name.push_back('\0');
        HoldSignals hold;  // created and in the table at once
        fd = ::mkostemp(name.data(), O_CLOEXEC);
        if (fd < 0)
            return make_error(Errc::output_failed, path, std::nullopt,
                              std::string("cannot create a file in ") + parent_dir(target) + ": " +
                                  std::strerror(errno));
        f.reset(new AtomicFile(path, target, std::string(name.data()), fd, no_clobber, false, true, false));
        f->slot_ = add_temporary(f->temp_);
    }
    test_pause(Pause::create);
    return f;
}

std::unique_ptr<AtomicFile> AtomicFile::stream(int fd, std::string name) {
    std::string target = name;
    return std::unique_ptr<AtomicFile>(
        new AtomicFile(std::move(name), std::move(target), "", fd, false, true, false, false));
}

Status AtomicFile::write_all(const std::byte* p, std::size_t n) {
    std::size_t done = 0;
    while (done < n) {
        if (!direct_) test_pause(Pause::write);
        ssize_t w = ::write(fd_, p + done, std::min(n - done, kBufferBytes));
        if (w < 0) {
            if (errno == EINTR) continue;
            return fail("write failed", errno);
        }
        done += static_cast<std::size_t>(w);
    }
    return Status::success();
}
Status AtomicFile::flush() {
    VOLIO_TRY(write_all(buf_.data(), buf_.size()));
    buf_.clear();
    return Status::success();
}

Status AtomicFile::write(std::span<const std::byte> bytes) {
    if (committed_ || fd_ < 0)
        return make_error(Errc::internal, path_, std::nullopt, "write after commit");
    written_ += bytes.size();
    if (buf_.size() + bytes.size() <= kBufferBytes) {
        buf_.insert(buf_.end(), bytes.begin(), bytes.end());
        return Status::success();
    }
    VOLIO_TRY(flush());
    if (bytes.size() < kBufferBytes) {
        buf_.insert(buf_.end(), bytes.begin(), bytes.end());
        return Status::success();
    }
    // Large blocks (whole frames) go straight to the file.
    return write_all(bytes.data(), bytes.size());
}

Status AtomicFile::overwrite(std::uint64_t offset, std::span<const std::byte> bytes) {
    if (direct_) return Sink::overwrite(offset, bytes);
    if (committed_ || fd_ < 0) return make_error(Errc::internal, path_, std::nullopt, "write after commit");
    if (offset > written_ || bytes.size() > written_ - offset)
        return make_error(Errc::internal, path_, offset, "overwrite past the end of the output");
    VOLIO_TRY(flush());
    for (std::size_t done = 0; done < bytes.size();) {
        ssize_t w = ::pwrite(fd_, bytes.data() + done, bytes.size() - done, static_cast<off_t>(offset + done));
        if (w < 0) {
            if (errno == EINTR) continue;
            return fail("write failed", errno);
        }
        done += static_cast<std::size_t>(w);
    }
    return Status::success();
}

Status AtomicFile::truncate(std::uint64_t size) {
    if (direct_) return Sink::truncate(size);
    if (committed_ || fd_ < 0) return make_error(Errc::internal, path_, std::nullopt, "write after commit");
    if (size > written_) return make_error(Errc::internal, path_, size, "truncate past the end of the output");
    VOLIO_TRY(flush());
    if (::ftruncate(fd_, static_cast<off_t>(size)) != 0) return fail("cannot truncate", errno);
    if (::lseek(fd_, static_cast<off_t>(size), SEEK_SET) < 0) return fail("cannot seek", errno);
    written_ = size;
    return Status::success();
}

Status AtomicFile::commit() {
    if (!direct_) {
        AtomicFile* self = this;
        return commit_all(std::span<AtomicFile* const>(&self, 1));
    }
    VOLIO_TRY(flush());
    committed_ = true;
    int fd = fd_;
    fd_ = -1;
    if (owns_fd_ && ::close(fd) != 0) return fail("close failed", errno);
    return Status::success();
}

Status AtomicFile::prepare() {
    if (prepared_) return Status::success();
    if (committed_ || fd_ < 0) return make_error(Errc::internal, path_, std::nullopt, "commit after commit");
    VOLIO_TRY(flush());
    // Keep the permissions of the file being replaced; a new file gets 0666 & ~umask.
    struct stat st {};
    mode_t mode = (::stat(target_.c_str(), &st) == 0) ? (st.st_mode & 07777)
                                                      : (0666 & ~current_umask());
    if (::fchmod(fd_, mode) != 0) return fail("cannot set permissions", errno);
    test_pause(Pause::fsync);
    if (sync_ && ::fsync(fd_) != 0) return fail("fsync failed", errno);
    if (!unnamed_) {
        // Named: the descriptor is done with (a network file system reports here).
        int fd = fd_;
        fd_ = -1;
        if (::close(fd) != 0) return fail("close failed", errno);
    }
    prepared_ = true;
    return Status::success();
}

Status AtomicFile::finish() {
    VOLIO_TRY(prepare());
    if (!unnamed_ || !temp_.empty() || held_open_) return Status::success();
    if (g_held_open.load() < descriptor_budget()) {
        // Still unnamed: a SIGKILL before the renames leaves nothing of it.
        held_open_ = true;
        g_held_open.fetch_add(1);
        return Status::success();
    }
    VOLIO_TRY(link_to_temporary());  // renamed by its temporary name from now on
    close_fd();
    test_pause(Pause::staged);
    return Status::success();
}

Status AtomicFile::link_to_temporary() {
    static constexpr char kLetters[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
    const std::string tmpl = temporary_template(target_);
    HoldSignals hold;  // linked and in the table at once
    for (int attempt = 0; attempt < 100; ++attempt) {
        unsigned char r[6] = {};
        if (::getrandom(r, sizeof r, 0) != static_cast<ssize_t>(sizeof r))
            for (std::size_t i = 0; i < sizeof r; ++i) r[i] = static_cast<unsigned char>(::rand());
        std::string name = tmpl;
        for (std::size_t i = 0; i < sizeof r; ++i) name[name.size() - 6 + i] = kLetters[r[i] % 62];
        if (link_fd(fd_, name) == 0) {
            temp_ = std::move(name);
            slot_ = add_temporary(temp_);
            return Status::success();
        }
        if (errno != EEXIST) return fail("cannot link the file into " + parent_dir(target_), errno);
    }
    return fail("cannot find a free temporary name in " + parent_dir(target_), EEXIST);
}

Status AtomicFile::publish() {
    test_pause(Pause::rename);
    if (temp_.empty()) {
        // Unnamed: straight to its name when that is free (race-free for
        // --no-clobber: linkat never replaces); over an existing file through
        // a temporary name and a rename.
        if (link_fd(fd_, target_) == 0) {
            committed_ = true;
            close_fd();
            return Status::success();
        }
        const int e = errno;
        if (e != EEXIST) return fail("cannot give the file its name", e);
        if (no_clobber_) return exists_error(path_);
        VOLIO_TRY(link_to_temporary());
    }
    if (no_clobber_ ? rename_noreplace(temp_, target_) != 0 : ::rename(temp_.c_str(), target_.c_str()) != 0) {
        const int e = errno;
        if (e == EEXIST) return exists_error(path_);
        return fail("rename failed", e);
    }
    committed_ = true;
    drop_temporary(slot_);
    slot_ = -1;
    close_fd();
    return Status::success();
}

Status AtomicFile::commit_all(std::span<AtomicFile* const> files) {
    // All written and durable first; a stream (a FIFO given as one of the
    // files) is flushed now, not while the signals are held back.
    for (AtomicFile* f : files) VOLIO_TRY(f->direct_ ? f->commit() : f->prepare());
    Status st = Status::success();
    {
        HoldSignals hold;  // a set is renamed whole: a signal waits for the last rename
        std::size_t done = 0;
        for (; done < files.size(); ++done)
            if (!files[done]->direct_ && !(st = files[done]->publish())) break;
        if (!st)
            for (std::size_t k = 0; k < done; ++k)  // take back those renamed
                if (!files[k]->direct_) ::unlink(files[k]->target_.c_str());
    }
    if (!st) return st;
    std::vector<std::string> synced;
    for (AtomicFile* f : files) {
        if (f->direct_ || !f->sync_) continue;
        std::string dir = parent_dir(f->target_);
        if (std::find(synced.begin(), synced.end(), dir) != synced.end()) continue;
        sync_folder(dir);
        synced.push_back(std::move(dir));
    }
    return Status::success();
}

}  // namespace volio
