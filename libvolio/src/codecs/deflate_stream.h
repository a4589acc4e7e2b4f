// Streaming gzip and bzip2 compression into a Sink: data arrive in chunks (a
// frame at a time), compressed output goes out in bounded pieces. The writing
// side of inflate_stream.h (Nrrd's encodings, .nii.gz).
#pragma once

#include <memory>
#include <span>

#include "codecs/inflate_stream.h"
#include "volio/source.h"

namespace volio::codecs {

class CompressStream {
public:
    virtual ~CompressStream() = default;
    virtual Status write(std::span<const std::byte> data) = 0;
    virtual Status finish() = 0;  // flushes and ends the stream (gzip: one member)
};

// gzip (level 6, a gzip wrapper), zlib (the same, a zlib wrapper) or bzip2 (block size 9) into `out`.
std::unique_ptr<CompressStream> make_compressor(Compression c, Sink& out);

}  // namespace volio::codecs
