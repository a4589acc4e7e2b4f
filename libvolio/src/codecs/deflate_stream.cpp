// The gzip and bzip2 compressors (see deflate_stream.h).
#include "codecs/deflate_stream.h"

#include <bzlib.h>
#include <zlib.h>

#include <algorithm>

namespace volio::codecs {

namespace {

constexpr std::size_t kOut = std::size_t{1} << 18;
constexpr std::size_t kMaxStep = std::size_t{1} << 30;

Error encode_error(Sink& out, std::string msg) {
    return make_error(Errc::internal, out.name(), std::nullopt, std::move(msg));
}

class GzipStream final : public CompressStream {
public:
    GzipStream(Sink& out, int window_bits) : out_(out), buf_(kOut) {
        ok_ = deflateInit2(&zs_, 6, Z_DEFLATED, window_bits, 8, Z_DEFAULT_STRATEGY) == Z_OK;
    }
    ~GzipStream() override { if (ok_) deflateEnd(&zs_); }
    Status write(std::span<const std::byte> d) override { return run(d, Z_NO_FLUSH); }
    Status finish() override { return run({}, Z_FINISH); }

private:
    Status run(std::span<const std::byte> d, int flush) {
        if (!ok_) return encode_error(out_, "zlib: cannot initialise the compressor");
        do {
            const std::size_t n = std::min(d.size(), kMaxStep);
            zs_.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(d.data()));
            zs_.avail_in = static_cast<uInt>(n);
            const bool last = flush == Z_FINISH || n == d.size();
            int rc = Z_OK;
            do {
                zs_.next_out = reinterpret_cast<Bytef*>(buf_.data());
                zs_.avail_out = static_cast<uInt>(buf_.size());
                rc = deflate(&zs_, last ? flush : Z_NO_FLUSH);
                if (rc == Z_STREAM_ERROR) return encode_error(out_, "zlib: compression failed");
                VOLIO_TRY(out_.write(std::span<const std::byte>(buf_.data(), buf_.size() - zs_.avail_out)));
            } while (zs_.avail_out == 0 || (flush == Z_FINISH && rc != Z_STREAM_END));
            d = d.subspan(n);
        } while (!d.empty());
        return Status::success();
    }
    Sink& out_;
    z_stream zs_{};
    bool ok_ = false;
    std::vector<std::byte> buf_;
};

class Bzip2Stream final : public CompressStream {
public:
    explicit Bzip2Stream(Sink& out) : out_(out), buf_(kOut) { ok_ = BZ2_bzCompressInit(&bz_, 9, 0, 0) == BZ_OK; }
    ~Bzip2Stream() override { if (ok_) BZ2_bzCompressEnd(&bz_); }
    // Nothing to add is nothing to do: libbz2 answers BZ_RUN without input with
    // BZ_PARAM_ERROR, which would fail the write of an empty volume part.
    Status write(std::span<const std::byte> d) override { return d.empty() ? Status::success() : run(d, BZ_RUN); }
    Status finish() override { return run({}, BZ_FINISH); }

private:
    Status run(std::span<const std::byte> d, int action) {
        if (!ok_) return encode_error(out_, "libbz2: cannot initialise the compressor");
        do {
            const std::size_t n = std::min(d.size(), kMaxStep);
            bz_.next_in = reinterpret_cast<char*>(const_cast<std::byte*>(d.data()));
            bz_.avail_in = static_cast<unsigned>(n);
            int rc = BZ_RUN_OK;
            do {
                bz_.next_out = reinterpret_cast<char*>(buf_.data());
                bz_.avail_out = static_cast<unsigned>(buf_.size());
                rc = BZ2_bzCompress(&bz_, action);
                if (rc < 0) return encode_error(out_, "libbz2: compression failed (code " + std::to_string(rc) + ")");
                VOLIO_TRY(out_.write(std::span<const std::byte>(buf_.data(), buf_.size() - bz_.avail_out)));
            } while (action == BZ_FINISH ? rc != BZ_STREAM_END : bz_.avail_in > 0);
            d = d.subspan(n);
        } while (!d.empty());
        return Status::success();
    }
    Sink& out_;
    bz_stream bz_{};
    bool ok_ = false;
    std::vector<std::byte> buf_;
};

}  // namespace

std::unique_ptr<CompressStream> make_compressor(Compression c, Sink& out) {
    if (c == Compression::gzip) return std::make_unique<GzipStream>(out, 15 + 16);
    if (c == Compression::zlib) return std::make_unique<GzipStream>(out, 15);
    return std::make_unique<Bzip2Stream>(out);
}

}  // namespace volio::codecs
