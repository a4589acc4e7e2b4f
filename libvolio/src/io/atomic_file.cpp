#include "io/atomic_file.h"

#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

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

}  // namespace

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
                       bool direct, bool owns_fd)
    : path_(std::move(path)),
      target_(std::move(target)),
      temp_(std::move(temp)),
      fd_(fd),
      no_clobber_(no_clobber),
      direct_(direct),
      owns_fd_(owns_fd) {
    buf_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
    if (fd_ >= 0 && owns_fd_) ::close(fd_);
    if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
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
        return std::unique_ptr<AtomicFile>(new AtomicFile(path, path, "", fd, false, true, true));
    }
    // Same folder as the file replaced, so the rename cannot cross file systems.
    const std::string& target = out->target;
    std::string tmpl = parent_dir(target) + "/." + base_name(target) + ".volio-XXXXXX";
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    int fd = ::mkostemp(name.data(), O_CLOEXEC);
    if (fd < 0)
        return make_error(Errc::output_failed, path, std::nullopt,
                          std::string("cannot create a file in ") + parent_dir(target) + ": " +
                              std::strerror(errno));
    return std::unique_ptr<AtomicFile>(
        new AtomicFile(path, target, std::string(name.data()), fd, no_clobber, false, true));
}

std::unique_ptr<AtomicFile> AtomicFile::stream(int fd, std::string name) {
    std::string target = name;
    return std::unique_ptr<AtomicFile>(new AtomicFile(std::move(name), std::move(target), "", fd, false, true, false));
}

Status AtomicFile::write_all(const std::byte* p, std::size_t n) {
    std::size_t done = 0;
    while (done < n) {
        ssize_t w = ::write(fd_, p + done, n - done);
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
    VOLIO_TRY(flush());
    if (direct_) {
        committed_ = true;
        int fd = fd_;
        fd_ = -1;
        if (owns_fd_ && ::close(fd) != 0) return fail("close failed", errno);
        return Status::success();
    }
    // Keep the permissions of the file being replaced; a new file gets 0666 & ~umask.
    struct stat st {};
    mode_t mode = (::stat(target_.c_str(), &st) == 0) ? (st.st_mode & 07777)
                                                      : (0666 & ~current_umask());
    if (::fchmod(fd_, mode) != 0) return fail("cannot set permissions", errno);
    if (::fsync(fd_) != 0) return fail("fsync failed", errno);
    int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) return fail("close failed", errno);
    if (no_clobber_) {
        // Atomic "rename unless it exists": another process may have created it meanwhile.
        if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0) {
            int e = errno;
            if (e == EEXIST)
                return make_error(Errc::output_exists, path_, std::nullopt,
                                  "exists and --no-clobber was given");
            return fail("rename failed", e);
        }
    } else if (::rename(temp_.c_str(), target_.c_str()) != 0) {
        return fail("rename failed", errno);
    }
    committed_ = true;
    int dfd = ::open(parent_dir(target_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        ::fsync(dfd);  // the rename itself durable; best effort on odd file systems
        ::close(dfd);
    }
    return Status::success();
}

}  // namespace volio
