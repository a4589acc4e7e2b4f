// The Nrrd encodings, writing side. Data arrive in chunks (a frame at a time)
// already in the byte order the header states; each encoder streams to the Sink.
#include <array>
#include <charconv>
#include <cstring>

#include "codecs/deflate_stream.h"
#include "formats/nrrd/nrrd_data.h"
#include "model/dispatch.h"

namespace volio::nrrd {

namespace {

constexpr std::size_t kOut = std::size_t{1} << 18;

class RawEncoder final : public PieceEncoder {
public:
    explicit RawEncoder(Sink& out) : out_(out) {}
    Status write(std::span<const std::byte> d) override { return out_.write(d); }
    Status finish() override { return Status::success(); }

private:
    Sink& out_;
};

// gzip and bzip2: the shared compressors (codecs/deflate_stream.h).
class CompressedEncoder final : public PieceEncoder {
public:
    explicit CompressedEncoder(std::unique_ptr<codecs::CompressStream> c) : c_(std::move(c)) {}
    Status write(std::span<const std::byte> d) override { return c_->write(d); }
    Status finish() override { return c_->finish(); }

private:
    std::unique_ptr<codecs::CompressStream> c_;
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
        case Encoding::gzip:
            return std::make_unique<CompressedEncoder>(codecs::make_compressor(codecs::Compression::gzip, out));
        case Encoding::bzip2:
            return std::make_unique<CompressedEncoder>(codecs::make_compressor(codecs::Compression::bzip2, out));
        case Encoding::ascii: return std::make_unique<AsciiEncoder>(out, type, row_samples);
        case Encoding::hex: return std::make_unique<HexEncoder>(out);
    }
    return std::make_unique<RawEncoder>(out);
}

}  // namespace volio::nrrd
