// Streaming gzip (or zlib) and bzip2 decoding of data that start at an offset
// of a Source: what every file-based format with compressed data needs (Nrrd's
// gzip/bzip2 encodings, .nii.gz, MetaImage's CompressedData). The decoder
// writes only into the buffers it is given, so a bomb cannot make it allocate.
//
// A stream that ends before the bytes asked for may be followed by another
// member (as `cat a.gz b.gz` makes; gzip reads on); anything else there is
// corrupt data. Whatever follows the bytes asked for is left unread.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "volio/source.h"

namespace volio::codecs {

// Decoding gzip (or zlib) takes either wrapper, told by its header; encoding
// writes a gzip wrapper for gzip, a zlib one for zlib (MetaImage's CompressedData).
enum class Compression { gzip, bzip2, zlib };
const char* compression_name(Compression c);  // "gzip", "bzip2", "zlib"

class InflateStream {
public:
    virtual ~InflateStream() = default;
    // Fills `out` with the next decoded bytes; each call continues where the last stopped.
    virtual Status read(std::span<std::byte> out) = 0;
    // Skips `n` decoded bytes (through a bounded scratch buffer).
    virtual Status skip(std::uint64_t n) = 0;
    // Decodes every member to the end and returns it all: more than `cap` bytes is
    // a limit_exceeded error saying "<name> <what> decode to more than cap bytes <why>".
    virtual Result<std::vector<std::byte>> read_to_end(std::uint64_t cap, const std::string& what,
                                                       const std::string& why) = 0;
    // After the last read: whether the stream holds more decoded bytes (for a note).
    virtual bool has_surplus() = 0;
};

// A decoder of the compressed data at `start` of `src`; `bytes` is how many
// decoded bytes the caller expects (for messages).
Result<std::unique_ptr<InflateStream>> open_inflate(Compression c, const Source& src, std::uint64_t start,
                                                    std::uint64_t bytes);

}  // namespace volio::codecs
