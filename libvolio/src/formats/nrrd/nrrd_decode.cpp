// The Nrrd encodings, reading side: raw, gzip, bzip2, ascii, hex. Every
// decoder writes only into the buffer it is given (at most the size the
// header declared, which the gate has accepted), so a bomb cannot make it
// allocate; byte skip goes through a fixed scratch buffer.
//
// gzip and bzip2: the data end when the declared bytes are decoded. A stream
// that ends early may be followed by another member (as `cat a.gz b.gz`
// makes; gzip and teem's gzread read on); anything else there is corrupt data.
// Whatever follows the declared bytes (more decoded data, further members,
// other bytes) is ignored, as teem does; the reader notes surplus data.
#include <algorithm>
#include <array>
#include <charconv>
#include <cstring>
#include <limits>

#include "codecs/inflate_stream.h"
#include "codecs/source_chunks.h"
#include "formats/nrrd/nrrd_data.h"
#include "model/dispatch.h"

namespace volio::nrrd {

namespace {

Error corrupt(const Source& src, std::uint64_t offset, std::string msg) {
    return src.error(Errc::corrupt, offset, std::move(msg));
}

// --- raw ------------------------------------------------------------------

class RawDecoder final : public PieceDecoder {
public:
    RawDecoder(const Source& src, std::uint64_t start) : src_(src), pos_(start) {}
    Status read(std::span<std::byte> out) override {
        VOLIO_TRY(src_.read_exact(pos_, out, "Nrrd raw data"));
        pos_ += out.size();
        return Status::success();
    }

private:
    const Source& src_;
    std::uint64_t pos_;
};

// --- gzip and bzip2: the shared streams (codecs/inflate_stream.h) ------------

class CompressedDecoder final : public PieceDecoder {
public:
    explicit CompressedDecoder(std::unique_ptr<codecs::InflateStream> s) : s_(std::move(s)) {}
    Status read(std::span<std::byte> out) override { return s_->read(out); }
    bool has_surplus() override { return s_->has_surplus(); }

private:
    std::unique_ptr<codecs::InflateStream> s_;
};

// Decoded bytes already in memory (compressed data with byte skip -1).
class BufferDecoder final : public PieceDecoder {
public:
    explicit BufferDecoder(std::vector<std::byte> data, std::size_t start) : data_(std::move(data)), pos_(start) {}
    Status read(std::span<std::byte> out) override {
        std::memcpy(out.data(), data_.data() + pos_, out.size());
        pos_ += out.size();
        return Status::success();
    }

private:
    std::vector<std::byte> data_;
    std::size_t pos_;
};

// --- ascii and hex ------------------------------------------------------------

// Reads one character at a time from chunks.
class CharStream {
public:
    CharStream(const Source& src, std::uint64_t pos) : in_(src, pos) {}
    // -1 at the end.
    Result<int> next() {
        if (i_ == cur_.size()) {
            if (!cur_.empty()) in_.consume(cur_.size());
            auto c = in_.chunk();
            if (!c) return c.take_error();
            cur_ = *c;
            i_ = 0;
            if (cur_.empty()) return -1;
        }
        return std::to_integer<int>(cur_[i_++]);
    }
    std::uint64_t pos() const { return in_.pos() + i_; }
    const Source& src() const { return in_.src(); }

private:
    codecs::SourceChunks in_;
    std::span<const std::byte> cur_;
    std::size_t i_ = 0;
};

bool is_separator(int c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ',' || c == '\f' || c == '\v'; }

class AsciiDecoder final : public PieceDecoder {
public:
    AsciiDecoder(const Source& src, std::uint64_t pos, SampleType t) : cs_(src, pos), type_(t) {}
    Status read(std::span<std::byte> out) override {
        return visit_sample_type(type_, [&](auto tag) -> Status {
            using T = decltype(tag);
            const std::size_t n = out.size() / sizeof(T);
            for (std::size_t i = 0; i < n; ++i) {
                std::string tok;
                int c = 0;
                do {
                    auto r = cs_.next();
                    if (!r) return r.take_error();
                    c = *r;
                } while (c >= 0 && is_separator(c));
                const std::uint64_t at = cs_.pos() - 1;
                while (c >= 0 && !is_separator(c)) {
                    if (tok.size() >= 64) return corrupt(cs_.src(), at, "Nrrd ascii value longer than 64 characters");
                    tok += static_cast<char>(c);
                    auto r = cs_.next();
                    if (!r) return r.take_error();
                    c = *r;
                }
                if (tok.empty())
                    return corrupt(cs_.src(), cs_.pos(),
                                   "Nrrd ascii data end after " + std::to_string(done_) + " values");
                T v{};
                if constexpr (std::is_floating_point_v<T>) {
                    // Straight into T: a float written in its shortest form reads back exactly.
                    const char* b = tok.data() + (tok.front() == '+' ? 1 : 0);
                    auto r = std::from_chars(b, tok.data() + tok.size(), v);
                    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size()) {
                        double d = 0;  // nan, inf and out-of-range spellings
                        if (!parse_double(tok, d)) return bad(at, tok);
                        v = static_cast<T>(d);
                    }
                } else {
                    std::int64_t x = 0;
                    if (!parse_i64(tok, x)) return bad(at, tok);
                    if (x < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
                        x > static_cast<std::int64_t>(std::numeric_limits<T>::max()))
                        return corrupt(cs_.src(), at, "Nrrd ascii value " + tok + " does not fit the type " +
                                                          sample_type_name(type_));
                    v = static_cast<T>(x);
                }
                std::memcpy(out.data() + i * sizeof(T), &v, sizeof(T));
                ++done_;
            }
            return Status::success();
        });
    }

private:
    Error bad(std::uint64_t at, const std::string& tok) {
        return corrupt(cs_.src(), at, "Nrrd ascii value '" + tok + "' is not a " + sample_type_name(type_));
    }
    CharStream cs_;
    SampleType type_;
    std::uint64_t done_ = 0;
};

int hex_digit(int c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

class HexDecoder final : public PieceDecoder {
public:
    HexDecoder(const Source& src, std::uint64_t pos) : cs_(src, pos) {}
    Status read(std::span<std::byte> out) override {
        for (auto& b : out) {
            int v = 0;
            for (int k = 0; k < 2; ++k) {
                int c = 0;
                do {
                    auto r = cs_.next();
                    if (!r) return r.take_error();
                    c = *r;
                } while (c >= 0 && is_separator(c));
                if (c < 0)
                    return corrupt(cs_.src(), cs_.pos(), "Nrrd hex data end after " + std::to_string(done_) + " bytes");
                const int d = hex_digit(c);
                if (d < 0)
                    return corrupt(cs_.src(), cs_.pos() - 1,
                                   "Nrrd hex data hold the character '" + std::string(1, static_cast<char>(c)) + "'");
                v = v * 16 + d;
            }
            b = std::byte(v);
            ++done_;
        }
        return Status::success();
    }

private:
    CharStream cs_;
    std::uint64_t done_ = 0;
};

}  // namespace

Result<std::uint64_t> skip_lines(const Source& src, std::uint64_t offset, std::uint64_t lines) {
    std::vector<std::byte> buf;
    std::uint64_t pos = offset;
    while (lines > 0) {
        buf.resize(65536);
        auto n = src.read_some(pos, buf);
        if (!n) return n.take_error();
        if (*n == 0)
            return corrupt(src, pos, "Nrrd line skip: the file ends " + std::to_string(lines) + " lines early");
        for (std::size_t i = 0; i < *n && lines > 0; ++i)
            if (buf[i] == std::byte{'\n'}) {
                --lines;
                if (lines == 0) return pos + i + 1;
            }
        pos += *n;
    }
    return pos;
}

Result<std::uint64_t> raw_start(const Source& src, const PieceSpec& p) {
    auto after = skip_lines(src, p.offset, p.line_skip);
    if (!after) return after.take_error();
    if (p.byte_skip == -1) {
        if (src.size() < p.bytes || src.size() - p.bytes < *after)
            return corrupt(src, *after, "Nrrd byte skip -1: the file holds " + std::to_string(src.size() - *after) +
                                            " bytes after the header, the data need " + std::to_string(p.bytes));
        return src.size() - p.bytes;
    }
    std::uint64_t start = 0;
    if (!checked_add(*after, static_cast<std::uint64_t>(p.byte_skip), start))
        return corrupt(src, *after, "Nrrd byte skip is past any file");
    return start;
}

Result<std::unique_ptr<PieceDecoder>> open_piece(const Source& src, const PieceSpec& p) {
    if (p.encoding == Encoding::raw) {
        auto start = raw_start(src, p);
        if (!start) return start.take_error();
        return std::unique_ptr<PieceDecoder>(new RawDecoder(src, *start));
    }
    auto after = skip_lines(src, p.offset, p.line_skip);
    if (!after) return after.take_error();
    if (p.encoding == Encoding::ascii || p.encoding == Encoding::hex) {
        if (p.byte_skip < 0)
            return corrupt(src, *after, std::string("Nrrd byte skip -1 works with raw, gzip and bzip2 data, not ") +
                                            encoding_name(p.encoding));
        std::uint64_t start = *after + static_cast<std::uint64_t>(p.byte_skip);
        if (p.encoding == Encoding::ascii) return std::unique_ptr<PieceDecoder>(new AsciiDecoder(src, start, p.type));
        return std::unique_ptr<PieceDecoder>(new HexDecoder(src, start));
    }
    auto dec = codecs::open_inflate(p.encoding == Encoding::gzip ? codecs::Compression::gzip : codecs::Compression::bzip2,
                                    src, *after, p.bytes);
    if (!dec) return dec.take_error();
    if (p.byte_skip > 0) VOLIO_TRY((*dec)->skip(static_cast<std::uint64_t>(p.byte_skip)));
    if (p.byte_skip == -1) {
        auto all = (*dec)->read_to_end(p.bytes + p.max_prefix, "data with byte skip -1",
                                       "(the declared data plus the header limit)");
        if (!all) return all.take_error();
        if (all->size() < p.bytes)
            return corrupt(src, *after, std::string(encoding_name(p.encoding)) + " data decode to " +
                                            std::to_string(all->size()) + " bytes, the header declares " +
                                            std::to_string(p.bytes));
        const std::size_t start = all->size() - static_cast<std::size_t>(p.bytes);
        return std::unique_ptr<PieceDecoder>(new BufferDecoder(std::move(*all), start));
    }
    return std::unique_ptr<PieceDecoder>(new CompressedDecoder(std::move(*dec)));
}

}  // namespace volio::nrrd
