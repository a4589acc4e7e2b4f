// The data side of Nrrd: where the bytes are (attached, or detached data
// files resolved safely) and the encodings that turn them into samples.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "formats/nrrd/nrrd.h"
#include "io/data_files.h"

namespace volio::nrrd {

// Where one piece of data (the attached data, or one data file) starts after
// `line skip` lines from `offset`, for raw data also after `byte skip`.
// `bytes` is what the piece holds decoded; byte skip -1 puts raw data at the end.
Result<std::uint64_t> skip_lines(const Source& src, std::uint64_t offset, std::uint64_t lines);

// Decodes one piece sequentially: each read() continues where the last stopped.
class PieceDecoder {
public:
    virtual ~PieceDecoder() = default;
    // Fills `out` with the next decoded bytes (samples in the file's byte order;
    // for ascii, already in host order).
    virtual Status read(std::span<std::byte> out) = 0;
    // After the last read: whether the encoded data holds more than was asked
    // (decoded bytes beyond the declared size), for a note.
    virtual bool has_surplus() { return false; }
};

struct PieceSpec {
    Encoding encoding = Encoding::raw;
    std::uint64_t offset = 0;       // after the header (attached) or 0, before line skip
    std::uint64_t line_skip = 0;
    std::int64_t byte_skip = 0;
    std::uint64_t bytes = 0;        // decoded bytes this piece holds
    SampleType type = SampleType::u8;  // for ascii
    std::uint64_t max_prefix = 0;   // byte skip -1 on compressed data: most bytes skipped
};

// A decoder for a piece of `src` (raw included: then plain sequential reads).
Result<std::unique_ptr<PieceDecoder>> open_piece(const Source& src, const PieceSpec& p);

// Raw data: the offset of the piece's first sample (line and byte skip applied).
Result<std::uint64_t> raw_start(const Source& src, const PieceSpec& p);

// Writers: encoders that take the data in chunks and emit to a Sink.
class PieceEncoder {
public:
    virtual ~PieceEncoder() = default;
    virtual Status write(std::span<const std::byte> data) = 0;
    virtual Status finish() = 0;
};
std::unique_ptr<PieceEncoder> make_encoder(Encoding e, Sink& out, SampleType type, std::uint64_t row_samples);

}  // namespace volio::nrrd
