// Where bytes come from (Source) and where they go (Sink). Every reader works
// on a Source, so files, memory buffers and (later) sockets are all the same
// to a format; every writer emits through a Sink.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "volio/error.h"

namespace volio {

class Source {
public:
    virtual ~Source() = default;
    // Name used in error messages (the path, or "<memory>").
    virtual const std::string& name() const = 0;
    virtual std::uint64_t size() const = 0;
    // Reads exactly out.size() bytes at `offset`; a short read is a corrupt-input
    // error naming the offset and `what` (e.g. "voxel data of frame 2").
    virtual Status read_exact(std::uint64_t offset, std::span<std::byte> out,
                              const char* what) const = 0;
    // Reads up to out.size() bytes; returns how many were read.
    virtual Result<std::size_t> read_some(std::uint64_t offset, std::span<std::byte> out) const = 0;
    // Contiguous view of the whole content when it is already in memory, else empty.
    virtual std::span<const std::byte> memory() const { return {}; }
    // The file's path when the bytes come from a file on disk, else empty. Readers
    // that need the files next to this one (a detached Nrrd's data, a DICOMDIR's
    // images) find them from here; from memory they cannot.
    virtual std::string path() const { return {}; }

    Error error(Errc code, std::uint64_t offset, std::string message) const;
};

// Opens a regular file for reading (errors: cannot_open).
Result<std::unique_ptr<Source>> open_file(const std::string& path);
// A Source over bytes the caller keeps alive.
std::unique_ptr<Source> memory_source(std::span<const std::byte> bytes,
                                      std::string name = "<memory>");
// Reads `fd` (stdin, a pipe) to its end into memory: at most `max_bytes`, more
// is limit_exceeded (found after max_bytes + 1 bytes, not at the end). The bytes
// have no path, so readers that need files beside them (a detached Nrrd's data)
// fail as from memory. `name` is for messages ("-").
Result<std::vector<std::byte>> read_stream(int fd, const std::string& name, std::uint64_t max_bytes);

class Sink {
public:
    virtual ~Sink() = default;
    virtual const std::string& name() const = 0;
    virtual Status write(std::span<const std::byte> bytes) = 0;
    Status write(const void* p, std::size_t n) {
        return write(std::span<const std::byte>(static_cast<const std::byte*>(p), n));
    }
    Status write(std::string_view s) { return write(s.data(), s.size()); }
    virtual std::uint64_t written() const = 0;
    // Seekable sinks (a file, memory) can replace bytes already written and cut
    // the output back: an encoder can then stream data whose length prefix it
    // knows only at the end, without holding it all. The defaults cannot.
    virtual bool seekable() const { return false; }
    // Replaces bytes [offset, offset + bytes.size()), all already written.
    virtual Status overwrite(std::uint64_t offset, std::span<const std::byte> bytes);
    // Cuts the output back to its first `size` bytes (size <= written()).
    virtual Status truncate(std::uint64_t size);
};

// Collects the output in memory (tests, fuzzing, the network path).
class MemorySink final : public Sink {
public:
    explicit MemorySink(std::string name = "<memory>") : name_(std::move(name)) {}
    const std::string& name() const override { return name_; }
    Status write(std::span<const std::byte> bytes) override;
    using Sink::write;
    std::uint64_t written() const override { return data_.size(); }
    bool seekable() const override { return true; }
    Status overwrite(std::uint64_t offset, std::span<const std::byte> bytes) override;
    Status truncate(std::uint64_t size) override;
    const std::vector<std::byte>& data() const { return data_; }

private:
    std::string name_;
    std::vector<std::byte> data_;
};

}  // namespace volio
