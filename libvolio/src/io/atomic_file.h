// Output that never leaves a partial file: bytes go to a temporary file in the
// destination's folder; commit() fsyncs and renames it over the destination.
// Destroying an uncommitted AtomicFile removes the temporary.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "volio/source.h"

namespace volio {

class AtomicFile final : public Sink {
public:
    static Result<std::unique_ptr<AtomicFile>> create(const std::string& path, bool no_clobber);
    ~AtomicFile() override;
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::string& name() const override { return path_; }
    Status write(std::span<const std::byte> bytes) override;
    using Sink::write;
    std::uint64_t written() const override { return written_; }
    bool seekable() const override { return true; }
    Status overwrite(std::uint64_t offset, std::span<const std::byte> bytes) override;
    Status truncate(std::uint64_t size) override;
    const std::string& temp_path() const { return temp_; }

    // Flush, fsync, give the file the destination's permissions, rename, fsync the folder.
    Status commit();

private:
    AtomicFile(std::string path, std::string temp, int fd, bool no_clobber);
    Status flush();
    Status write_all(const std::byte* p, std::size_t n);
    Error fail(const std::string& what, int err) const;

    std::string path_, temp_;
    int fd_ = -1;
    bool no_clobber_ = false;
    bool committed_ = false;
    std::uint64_t written_ = 0;
    std::vector<std::byte> buf_;
};

}  // namespace volio
