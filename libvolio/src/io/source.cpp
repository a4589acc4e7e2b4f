#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "volio/source.h"

namespace volio {

Error Source::error(Errc code, std::uint64_t offset, std::string message) const {
    return make_error(code, name(), offset, std::move(message));
}

namespace {

class FileSource final : public Source {
public:
    FileSource(std::string path, int fd, std::uint64_t size)
        : path_(std::move(path)), fd_(fd), size_(size) {}
    ~FileSource() override { ::close(fd_); }
    const std::string& name() const override { return path_; }
    std::string path() const override { return path_; }
    std::uint64_t size() const override { return size_; }

    Result<std::size_t> read_some(std::uint64_t offset, std::span<std::byte> out) const override {
        if (offset >= size_) return std::size_t{0};  // past the end: a short read, not an I/O error
        std::size_t done = 0;
        while (done < out.size()) {
            ssize_t n = ::pread(fd_, out.data() + done, out.size() - done,
                                static_cast<off_t>(offset + done));
            if (n < 0) {
                if (errno == EINTR) continue;
                return error(Errc::cannot_open, offset + done,
                             std::string("read failed: ") + std::strerror(errno));
            }
            if (n == 0) break;
            done += static_cast<std::size_t>(n);
        }
        return done;
    }

    Status read_exact(std::uint64_t offset, std::span<std::byte> out,
                      const char* what) const override {
        auto n = read_some(offset, out);
        if (!n) return n.take_error();
        if (*n != out.size())
            return error(Errc::corrupt, offset + *n,
                         std::string("file ends inside the ") + what + " (needs " +
                             std::to_string(out.size()) + " bytes at offset " +
                             std::to_string(offset) + ", has " + std::to_string(*n) + ")");
        return Status::success();
    }

private:
    std::string path_;
    int fd_;
    std::uint64_t size_;
};

class MemorySource final : public Source {
public:
    MemorySource(std::span<const std::byte> bytes, std::string name)
        : bytes_(bytes), name_(std::move(name)) {}
    const std::string& name() const override { return name_; }
    std::uint64_t size() const override { return bytes_.size(); }
    std::span<const std::byte> memory() const override { return bytes_; }

    Result<std::size_t> read_some(std::uint64_t offset, std::span<std::byte> out) const override {
        if (offset >= bytes_.size()) return std::size_t{0};
        std::size_t n = std::min<std::uint64_t>(out.size(), bytes_.size() - offset);
        if (n) std::memcpy(out.data(), bytes_.data() + offset, n);
        return n;
    }

    Status read_exact(std::uint64_t offset, std::span<std::byte> out,
                      const char* what) const override {
        auto n = read_some(offset, out);
        if (*n != out.size())
            return error(Errc::corrupt, offset + *n,
                         std::string("data ends inside the ") + what + " (needs " +
                             std::to_string(out.size()) + " bytes at offset " +
                             std::to_string(offset) + ", has " + std::to_string(*n) + ")");
        return Status::success();
    }

private:
    std::span<const std::byte> bytes_;
    std::string name_;
};

}  // namespace

Result<std::unique_ptr<Source>> open_file(const std::string& path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return make_error(Errc::cannot_open, path, std::nullopt,
                          std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        int e = errno;
        ::close(fd);
        return make_error(Errc::cannot_open, path, std::nullopt,
                          std::string("cannot stat: ") + std::strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        ::close(fd);
        return make_error(Errc::cannot_open, path, std::nullopt,
                          S_ISDIR(st.st_mode) ? "is a directory, not a volume file"
                                              : "is not a regular file");
    }
    return std::unique_ptr<Source>(
        new FileSource(path, fd, static_cast<std::uint64_t>(st.st_size)));
}

std::unique_ptr<Source> memory_source(std::span<const std::byte> bytes, std::string name) {
    return std::make_unique<MemorySource>(bytes, std::move(name));
}

Result<std::vector<std::byte>> read_stream(int fd, const std::string& name, std::uint64_t max_bytes) {
    std::vector<std::byte> bytes;
    constexpr std::size_t kChunk = std::size_t{1} << 20;
    for (;;) {
        if (bytes.size() > max_bytes)
            return make_error(Errc::limit_exceeded, name, std::nullopt,
                              "the input holds more than " + std::to_string(max_bytes) +
                                  " bytes, the memory limit for a stream read into memory (raise it "
                                  "with --max-memory, or give a file)");
        const std::size_t at = bytes.size();
        // One byte past the limit is enough to know it is passed.
        const std::uint64_t left = max_bytes - at;
        bytes.resize(at + (left < kChunk ? static_cast<std::size_t>(left) + 1 : kChunk));
        ssize_t n = ::read(fd, bytes.data() + at, bytes.size() - at);
        if (n < 0) {
            const int e = errno;
            bytes.resize(at);
            if (e == EINTR) continue;
            return make_error(Errc::cannot_open, name, at, std::string("read failed: ") + std::strerror(e));
        }
        bytes.resize(at + static_cast<std::size_t>(n));
        if (n == 0) return bytes;
    }
}

Status Sink::overwrite(std::uint64_t, std::span<const std::byte>) {
    return make_error(Errc::internal, name(), std::nullopt, "this output cannot be rewritten");
}

Status Sink::truncate(std::uint64_t) {
    return make_error(Errc::internal, name(), std::nullopt, "this output cannot be cut back");
}

Status MemorySink::overwrite(std::uint64_t offset, std::span<const std::byte> bytes) {
    if (offset > data_.size() || bytes.size() > data_.size() - offset)
        return make_error(Errc::internal, name_, offset, "overwrite past the end of the output");
    std::copy(bytes.begin(), bytes.end(), data_.begin() + static_cast<std::ptrdiff_t>(offset));
    return Status::success();
}

Status MemorySink::truncate(std::uint64_t size) {
    if (size > data_.size()) return make_error(Errc::internal, name_, size, "truncate past the end of the output");
    data_.resize(static_cast<std::size_t>(size));
    return Status::success();
}

Status MemorySink::write(std::span<const std::byte> bytes) {
    data_.insert(data_.end(), bytes.begin(), bytes.end());
    return Status::success();
}

}  // namespace volio
