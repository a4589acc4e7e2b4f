// The Nrrd encodings, writing side. Data arrive in chunks (a frame at a time)
// already in the byte order the header states; each encoder streams to the Sink.
#include <bzlib.h>
#include <zlib.h>

#include <array>
#include <charconv>
#include <cstring>

#include "formats/nrrd/nrrd_data.h"
#include "model/dispatch.h"

namespace volio::nrrd {

namespace {

constexpr std::size_t kOut = std::size_t{1} << 18;
constexpr std::size_t kMaxStep = std::size_t{1} << 30;

Error encode_error(Sink& out, std::string msg) {
    return make_error(Errc::internal, out.name(), std::nullopt, std::move(msg));
}

class RawEncoder final : public PieceEncoder {
public:
    explicit RawEncoder(Sink& out) : out_(out) {}
    Status write(std::span<const std::byte> d) override { return out_.write(d); }
    Status finish() override { return Status::success(); }

private:
    Sink& out_;
};

class GzipEncoder final : public PieceEncoder {
public:
    explicit GzipEncoder(Sink& out) : out_(out), buf_(kOut) {
        ok_ = deflateInit2(&zs_, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) == Z_OK;
    }
    ~GzipEncoder() override { if (ok_) deflateEnd(&zs_); }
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

class Bzip2Encoder final : public PieceEncoder {
public:
    explicit Bzip2Encoder(Sink& out) : out_(out), buf_(kOut) { ok_ = BZ2_bzCompressInit(&bz_, 9, 0, 0) == BZ_OK; }
    ~Bzip2Encoder() override { if (ok_) BZ2_bzCompressEnd(&bz_); }
    Status write(std::span<const std::byte> d) override { return run(d, BZ_RUN); }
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

// One text line per row of samples; floats in the shortest form that reads back exactly.
class AsciiEncoder final : public PieceEncoder {
public:
    AsciiEncoder(Sink& out, SampleType t, std::uint64_t row) : out_(out), type_(t), row_(row ? row : 1) {}
    Status write(std::span<const std::byte> d) override {
        return visit_sample_type(type_, [&](auto tag) -> Status {
            using T = decltype(tag);
            std::array<char, 40> num{};
            for (std::size_t i = 0; i + sizeof(T) <= d.size(); i += sizeof(T)) {
                T v{};
                std::memcpy(&v, d.data() + i, sizeof(T));
                auto r = std::to_chars(num.data(), num.data() + num.size(), v);
                text_.append(num.data(), r.ptr);
                text_ += ++in_row_ == row_ ? '\n' : ' ';
                if (in_row_ == row_) in_row_ = 0;
                if (text_.size() >= kOut) VOLIO_TRY(flush());
            }
            return Status::success();
        });
    }
    Status finish() override {
        if (in_row_ != 0) text_ += '\n';
        return flush();
    }

private:
    Status flush() {
        VOLIO_TRY(out_.write(text_));
        text_.clear();
        return Status::success();
    }
    Sink& out_;
    SampleType type_;
    std::uint64_t row_, in_row_ = 0;
    std::string text_;
};

class HexEncoder final : public PieceEncoder {
public:
    explicit HexEncoder(Sink& out) : out_(out) {}
    Status write(std::span<const std::byte> d) override {
        static const char digits[] = "0123456789abcdef";
        for (std::byte b : d) {
            const unsigned v = std::to_integer<unsigned>(b);
            text_ += digits[v >> 4];
            text_ += digits[v & 15];
            if (++in_line_ == 32) { text_ += '\n'; in_line_ = 0; }
            if (text_.size() >= kOut) {
                VOLIO_TRY(out_.write(text_));
                text_.clear();
            }
        }
        return Status::success();
    }
    Status finish() override {
        if (in_line_) text_ += '\n';
        VOLIO_TRY(out_.write(text_));
        text_.clear();
        return Status::success();
    }

private:
    Sink& out_;
    std::string text_;
    unsigned in_line_ = 0;
};

}  // namespace

std::unique_ptr<PieceEncoder> make_encoder(Encoding e, Sink& out, SampleType type, std::uint64_t row_samples) {
    switch (e) {
        case Encoding::raw: return std::make_unique<RawEncoder>(out);
        case Encoding::gzip: return std::make_unique<GzipEncoder>(out);
        case Encoding::bzip2: return std::make_unique<Bzip2Encoder>(out);
        case Encoding::ascii: return std::make_unique<AsciiEncoder>(out, type, row_samples);
        case Encoding::hex: return std::make_unique<HexEncoder>(out);
    }
    return std::make_unique<RawEncoder>(out);
}

}  // namespace volio::nrrd
