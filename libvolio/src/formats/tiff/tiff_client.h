// libtiff handles over volio's byte sources and sinks (TIFFClientOpenExt), so
// that memory buffers read like files, and libtiff's messages become values
// instead of lines on stderr.
#pragma once

#include <tiffio.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "volio/error.h"
#include "volio/source.h"

namespace volio::tiff {

// What libtiff said about one handle, in order (a few dozen at most).
struct Messages {
    std::vector<std::string> errors;
    std::vector<std::string> warnings;
    // The last error, or `fallback` when libtiff gave none.
    std::string last_error(const std::string& fallback) const;
};

// A TIFF being read from a Source. The Source must outlive it.
class SourceTiff {
public:
    // max_alloc caps each allocation libtiff makes for this handle.
    static Result<std::unique_ptr<SourceTiff>> open(const Source& src, std::uint64_t max_alloc);
    ~SourceTiff();
    SourceTiff(const SourceTiff&) = delete;
    SourceTiff& operator=(const SourceTiff&) = delete;

    TIFF* get() const { return tif_; }
    const Source& source() const { return *src_; }
    Messages& messages() { return messages_; }
    // The first read error of the Source itself (an I/O failure, not bad content).
    const std::optional<Error>& io_error() const { return io_error_; }

    // Up to dst.size() bytes at `at` (fewer only where the source ends). Small
    // reads of a file come from a window read ahead in one call: walking a
    // directory is a read each for the entry count, the entries, the next
    // offset and every out-of-line value, so 10^5 pages were 10^6 preads.
    // Strips (bigger than half the window) and memory go straight to the Source.
    Result<std::size_t> read_at(std::uint64_t at, std::span<std::byte> dst);

    // For libtiff's callbacks.
    std::uint64_t pos = 0;
    void set_io_error(Error e) {
        if (!io_error_) io_error_ = std::move(e);
    }

private:
    explicit SourceTiff(const Source& src) : src_(&src) {}
    const Source* src_;
    TIFF* tif_ = nullptr;
    Messages messages_;
    std::optional<Error> io_error_;
    std::uint64_t window_at_ = 0;
    std::size_t window_size_ = 0;
    std::array<std::byte, 8192> window_;
};

// A TIFF written straight into a seekable Sink (sink.seekable()): big strips
// go to the Sink as they come, small writes gather in a tail of up to 1 MiB,
// and the few bytes libtiff goes back to (an IFD placed before its
// out-of-line values, the link from the previous IFD or the header) are
// changed in the tail or, rarely, overwritten in the Sink. Nothing of the
// volume is held. The Sink must outlive it.
class SinkTiff {
public:
    // mode: "w" (classic) or "w8" (BigTIFF).
    static Result<std::unique_ptr<SinkTiff>> create(Sink& out, const char* mode);
    ~SinkTiff();
    SinkTiff(const SinkTiff&) = delete;
    SinkTiff& operator=(const SinkTiff&) = delete;

    TIFF* get() const { return tif_; }
    Messages& messages() { return messages_; }
    // The first error of the Sink itself (a full disk), not of libtiff.
    const std::optional<Error>& io_error() const { return io_error_; }
    // Flushes and closes the handle; false when libtiff or the Sink failed.
    bool close();
    // Bracket every TIFFWriteDirectory: linking the next IFD reads this one's
    // entry count and link back (libtiff 4.5), so what libtiff writes inside
    // a directory call is kept until the next directory call has ended. Strips
    // are never kept.
    void directory_begins();
    void directory_ends() { in_directory_ = false; }

    // For libtiff's callbacks: `pos` and size() are offsets in the TIFF, which
    // starts at the Sink's `base_`.
    std::uint64_t pos = 0;
    std::uint64_t size() const { return out_->written() - base_ + tail_.size(); }
    Status put(std::span<const std::byte> bytes);  // at pos
    // n bytes at pos, from what is kept; false when they are not kept.
    bool get(std::byte* to, std::size_t n);
    void set_io_error(Error e) {
        if (!io_error_) io_error_ = std::move(e);
    }

private:
    explicit SinkTiff(Sink& out) : out_(&out), base_(out.written()) {}
    struct Kept {
        std::uint64_t offset;
        std::vector<std::byte> bytes;
    };
    Sink* out_;
    std::uint64_t base_;
    bool in_directory_ = true;  // the header, written by the open
    std::vector<Kept> previous_, current_;  // the last directory call's writes, this one's
    std::vector<std::byte> tail_;           // the TIFF's last bytes, not yet in the Sink
    Status flush_tail();
    TIFF* tif_ = nullptr;
    Messages messages_;
    std::optional<Error> io_error_;
};

// A TIFF being written into memory, for a Sink that cannot seek (libtiff goes
// back to link directories); bytes() is the finished file after close().
class MemoryTiff {
public:
    // mode: "w" (classic) or "w8" (BigTIFF), plus libtiff's byte-order letters.
    // `expected_bytes` is reserved up front: growing by copies would touch every
    // page of a large file twice more.
    static Result<std::unique_ptr<MemoryTiff>> create(const std::string& name, const char* mode,
                                                      std::uint64_t expected_bytes = 0);
    ~MemoryTiff();
    MemoryTiff(const MemoryTiff&) = delete;
    MemoryTiff& operator=(const MemoryTiff&) = delete;

    TIFF* get() const { return tif_; }
    Messages& messages() { return messages_; }
    // Flushes and closes the handle; false when libtiff reported an error.
    bool close();
    const std::vector<std::byte>& bytes() const { return bytes_; }

    // Up to dst.size() bytes at `at` (fewer only where the source ends). Small
    // reads of a file come from a window read ahead in one call: walking a
    // directory is a read each for the entry count, the entries, the next
    // offset and every out-of-line value, so 10^5 pages were 10^6 preads.
    // Strips (bigger than half the window) and memory go straight to the Source.
    Result<std::size_t> read_at(std::uint64_t at, std::span<std::byte> dst);

    // For libtiff's callbacks.
    std::uint64_t pos = 0;
    std::vector<std::byte>& buffer() { return bytes_; }

private:
    MemoryTiff() = default;
    TIFF* tif_ = nullptr;
    Messages messages_;
    std::vector<std::byte> bytes_;
};

}  // namespace volio::tiff
