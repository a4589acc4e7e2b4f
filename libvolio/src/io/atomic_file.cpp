#include "io/atomic_file.h"

#include <fcntl.h>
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

}  // namespace

AtomicFile::AtomicFile(std::string path, std::string temp, int fd, bool no_clobber)
    : path_(std::move(path)), temp_(std::move(temp)), fd_(fd), no_clobber_(no_clobber) {
    buf_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(temp_.c_str());
}

Error AtomicFile::fail(const std::string& what, int err) const {
    return make_error(Errc::output_failed, path_, std::nullopt,
                      what + ": " + std::strerror(err));
}

Result<std::unique_ptr<AtomicFile>> AtomicFile::create(const std::string& path, bool no_clobber) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return make_error(Errc::output_failed, path, std::nullopt,
                              "is a directory; give a file name");
        if (no_clobber)
            return make_error(Errc::output_exists, path, std::nullopt,
                              "exists and --no-clobber was given");
    }
    // Same folder as the destination, so the rename cannot cross file systems.
    std::string tmpl = parent_dir(path) + "/." + base_name(path) + ".volio-XXXXXX";
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    int fd = ::mkostemp(name.data(), O_CLOEXEC);
    if (fd < 0)
        return make_error(Errc::output_failed, path, std::nullopt,
                          std::string("cannot create a file in ") + parent_dir(path) + ": " +
                              std::strerror(errno));
    return std::unique_ptr<AtomicFile>(
        new AtomicFile(path, std::string(name.data()), fd, no_clobber));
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
    // Keep the permissions of the file being replaced; a new file gets 0666 & ~umask.
    struct stat st {};
    mode_t mode = (::stat(path_.c_str(), &st) == 0) ? (st.st_mode & 07777)
                                                    : (0666 & ~current_umask());
    if (::fchmod(fd_, mode) != 0) return fail("cannot set permissions", errno);
    if (::fsync(fd_) != 0) return fail("fsync failed", errno);
    int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) return fail("close failed", errno);
    if (no_clobber_) {
        // Atomic "rename unless it exists": another process may have created it meanwhile.
        if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, path_.c_str(), RENAME_NOREPLACE) != 0) {
            int e = errno;
            if (e == EEXIST)
                return make_error(Errc::output_exists, path_, std::nullopt,
                                  "exists and --no-clobber was given");
            return fail("rename failed", e);
        }
    } else if (::rename(temp_.c_str(), path_.c_str()) != 0) {
        return fail("rename failed", errno);
    }
    committed_ = true;
    int dfd = ::open(parent_dir(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        ::fsync(dfd);  // the rename itself durable; best effort on odd file systems
        ::close(dfd);
    }
    return Status::success();
}

}  // namespace volio
