// Output that never leaves a partial file: bytes go to a temporary file in the
// destination's folder; commit() fsyncs and renames it over the destination.
// Destroying an uncommitted AtomicFile removes the temporary.
//
// What the destination is decides how it is written (classify_output):
// - nothing yet, or a regular file: the temporary in its folder, renamed over it;
// - a symbolic link (or a chain of them) to a regular file: the same beside the
//   link's final target, which is replaced; the link stays a link;
// - a FIFO or a character device (/dev/null, a pipe's /dev/stdout): a stream,
//   written directly (nothing to rename; a stream replaces nothing, so
//   --no-clobber does not refuse it);
// - a folder, a socket, a block device, a dangling link: refused (output_failed).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "volio/io.h"
#include "volio/source.h"

namespace volio {

// Where writing `path` goes, and the file a rename replaces (the path itself,
// or the real path of a symbolic link's target). Errors: output_failed for a
// destination that cannot be written, output_exists for --no-clobber.
struct OutputTarget {
    OutputKind kind = OutputKind::file;
    std::string target;
};
Result<OutputTarget> classify_output(const std::string& path, bool no_clobber);

class AtomicFile final : public Sink {
public:
    // `one_of_set`: this file is one of several written all or nothing (slices,
    // a detached header and its data); a stream destination is then refused
    // (unsupported), as it cannot be taken back.
    static Result<std::unique_ptr<AtomicFile>> create(const std::string& path, bool no_clobber,
                                                      bool one_of_set = false);
    // The bytes go to `fd` (stdout) as they come; commit() flushes; the
    // descriptor stays open. `name` is for messages.
    static std::unique_ptr<AtomicFile> stream(int fd, std::string name);
    ~AtomicFile() override;
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::string& name() const override { return path_; }
    Status write(std::span<const std::byte> bytes) override;
    using Sink::write;
    std::uint64_t written() const override { return written_; }
    bool seekable() const override { return !direct_; }
    Status overwrite(std::uint64_t offset, std::span<const std::byte> bytes) override;
    Status truncate(std::uint64_t size) override;
    const std::string& temp_path() const { return temp_; }
    // The file commit() replaces: name(), or a symbolic link's target.
    const std::string& target() const { return target_; }
    // Written straight to a stream (no temporary, no rename).
    bool direct() const { return direct_; }

    // Files: flush, fsync, give the file the destination's permissions, rename,
    // fsync the folder. Streams: flush (and close what create() opened).
    Status commit();

private:
    AtomicFile(std::string path, std::string target, std::string temp, int fd, bool no_clobber, bool direct,
               bool owns_fd);
    Status flush();
    Status write_all(const std::byte* p, std::size_t n);
    Error fail(const std::string& what, int err) const;

    std::string path_, target_, temp_;
    int fd_ = -1;
    bool no_clobber_ = false;
    bool direct_ = false;
    bool owns_fd_ = true;
    bool committed_ = false;
    std::uint64_t written_ = 0;
    std::vector<std::byte> buf_;
};

}  // namespace volio
