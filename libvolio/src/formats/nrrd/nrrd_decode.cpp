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
#include <bzlib.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstring>
#include <limits>

#include "formats/nrrd/nrrd_data.h"
#include "model/dispatch.h"

namespace volio::nrrd {

namespace {

constexpr std::size_t kChunk = std::size_t{1} << 20;
constexpr std::size_t kMaxStep = std::size_t{1} << 30;  // zlib and bzip2 count in unsigned int

// Encoded bytes of a piece, handed out in chunks (the whole rest at once when
// the source is already in memory).
class Input {
public:
    Input(const Source& src, std::uint64_t pos) : src_(src), pos_(pos) {}
    // The next chunk at the current position (empty at the end); the caller
    // says how much it used with consume().
    Result<std::span<const std::byte>> chunk() {
        if (!pending_.empty()) return pending_;
        if (pos_ >= src_.size()) return std::span<const std::byte>{};
        auto mem = src_.memory();
        if (!mem.empty()) {
            pending_ = mem.subspan(static_cast<std::size_t>(pos_));
            if (pending_.size() > kMaxStep) pending_ = pending_.first(kMaxStep);
            return pending_;
        }
        buf_.resize(kChunk);
        auto n = src_.read_some(pos_, buf_);
        if (!n) return n.take_error();
        pending_ = std::span<const std::byte>(buf_.data(), *n);
        return pending_;
    }
    // Forget the chunk; the next one is read fresh at the same position.
    void reset() { pending_ = {}; }
    void consume(std::size_t n) {
        pos_ += n;
        pending_ = pending_.subspan(n);
    }
    std::uint64_t pos() const { return pos_; }
    const Source& src() const { return src_; }

private:
    const Source& src_;
    std::uint64_t pos_;
    std::vector<std::byte> buf_;
    std::span<const std::byte> pending_;
};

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

// --- gzip and bzip2 ---------------------------------------------------------

// What differs between zlib and libbz2; the member and chunk logic is shared.
struct Inflater {
    virtual ~Inflater() = default;
    // One step: consumes from `in`, produces into `out`; sets ended at a stream's end.
    virtual std::optional<std::string> step(std::span<const std::byte>& in, std::span<std::byte>& out,
                                            bool& ended) = 0;
    virtual bool restart() = 0;  // for the next member
    virtual bool member_magic(std::span<const std::byte> next) const = 0;
    virtual const char* name() const = 0;
};

class Zlib final : public Inflater {
public:
    Zlib() { ok_ = inflateInit2(&zs_, 15 + 32) == Z_OK; }  // gzip or zlib wrapper, by header
    ~Zlib() override { if (ok_) inflateEnd(&zs_); }
    bool ok() const { return ok_; }
    std::optional<std::string> step(std::span<const std::byte>& in, std::span<std::byte>& out, bool& ended) override {
        zs_.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(in.data()));
        zs_.avail_in = static_cast<uInt>(std::min(in.size(), kMaxStep));
        zs_.next_out = reinterpret_cast<Bytef*>(out.data());
        zs_.avail_out = static_cast<uInt>(std::min(out.size(), kMaxStep));
        const uInt in0 = zs_.avail_in, out0 = zs_.avail_out;
        int rc = inflate(&zs_, Z_NO_FLUSH);
        in = in.subspan(in0 - zs_.avail_in);
        out = out.subspan(out0 - zs_.avail_out);
        if (rc == Z_STREAM_END) ended = true;
        else if (rc != Z_OK && rc != Z_BUF_ERROR) return std::string("gzip: ") + (zs_.msg ? zs_.msg : "corrupt data");
        return std::nullopt;
    }
    bool restart() override { return inflateReset(&zs_) == Z_OK; }
    bool member_magic(std::span<const std::byte> n) const override {
        return n.size() >= 2 && n[0] == std::byte{0x1f} && n[1] == std::byte{0x8b};
    }
    const char* name() const override { return "gzip"; }

private:
    z_stream zs_{};
    bool ok_ = false;
};

class Bzip2 final : public Inflater {
public:
    Bzip2() { ok_ = BZ2_bzDecompressInit(&bz_, 0, 0) == BZ_OK; }
    ~Bzip2() override { if (ok_) BZ2_bzDecompressEnd(&bz_); }
    bool ok() const { return ok_; }
    std::optional<std::string> step(std::span<const std::byte>& in, std::span<std::byte>& out, bool& ended) override {
        bz_.next_in = reinterpret_cast<char*>(const_cast<std::byte*>(in.data()));
        bz_.avail_in = static_cast<unsigned>(std::min(in.size(), kMaxStep));
        bz_.next_out = reinterpret_cast<char*>(out.data());
        bz_.avail_out = static_cast<unsigned>(std::min(out.size(), kMaxStep));
        const unsigned in0 = bz_.avail_in, out0 = bz_.avail_out;
        int rc = BZ2_bzDecompress(&bz_);
        in = in.subspan(in0 - bz_.avail_in);
        out = out.subspan(out0 - bz_.avail_out);
        if (rc == BZ_STREAM_END) ended = true;
        else if (rc != BZ_OK) return "bzip2: corrupt data (libbz2 code " + std::to_string(rc) + ")";
        return std::nullopt;
    }
    bool restart() override {
        BZ2_bzDecompressEnd(&bz_);
        bz_ = bz_stream{};
        ok_ = BZ2_bzDecompressInit(&bz_, 0, 0) == BZ_OK;
        return ok_;
    }
    bool member_magic(std::span<const std::byte> n) const override {
        return n.size() >= 3 && n[0] == std::byte{'B'} && n[1] == std::byte{'Z'} && n[2] == std::byte{'h'};
    }
    const char* name() const override { return "bzip2"; }

private:
    bz_stream bz_{};
    bool ok_ = false;
};

class CompressedDecoder final : public PieceDecoder {
public:
    CompressedDecoder(std::unique_ptr<Inflater> z, const Source& src, std::uint64_t start, std::uint64_t bytes)
        : z_(std::move(z)), in_(src, start), start_(start), bytes_(bytes) {}

    Status read(std::span<std::byte> out) override {
        const std::uint64_t want = out.size();
        while (!out.empty()) {
            if (ended_) VOLIO_TRY(next_member(want - out.size()));
            auto c = in_.chunk();
            if (!c) return c.take_error();
            std::span<const std::byte> in = *c;
            const std::size_t before_out = out.size();
            const std::size_t before_in = in.size();
            if (auto err = z_->step(in, out, ended_)) return corrupt(in_.src(), in_.pos(), *err);
            in_.consume(before_in - in.size());
            produced_ += before_out - out.size();
            if (!ended_ && before_in == 0 && out.size() == before_out)
                return corrupt(in_.src(), in_.pos(),
                               std::string(z_->name()) + " data are truncated (" + std::to_string(produced_) +
                                   " of " + std::to_string(bytes_) + " bytes decoded)");
        }
        return Status::success();
    }

    // Skips decoded bytes through a fixed buffer.
    Status skip(std::uint64_t n) {
        std::vector<std::byte> scratch(std::min<std::uint64_t>(n, kChunk));
        while (n > 0) {
            std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(n, scratch.size()));
            VOLIO_TRY(read(std::span<std::byte>(scratch.data(), k)));
            n -= k;
        }
        produced_ = 0;
        return Status::success();
    }

    // Decodes to the end (at most `cap` bytes) and returns it all (byte skip -1).
    Result<std::vector<std::byte>> read_to_end(std::uint64_t cap) {
        std::vector<std::byte> all;
        std::array<std::byte, 65536> probe{};
        for (;;) {
            if (ended_) {
                auto c = in_.chunk();
                if (!c) return c.take_error();
                if (!z_->member_magic(*c) || !z_->restart()) break;
                ended_ = false;
            }
            auto c = in_.chunk();
            if (!c) return c.take_error();
            std::span<const std::byte> in = *c;
            std::span<std::byte> out(probe);
            const std::size_t before_in = in.size();
            if (auto err = z_->step(in, out, ended_)) return corrupt(in_.src(), in_.pos(), *err);
            in_.consume(before_in - in.size());
            const std::size_t got = probe.size() - out.size();
            if (all.size() + got > cap)
                return in_.src().error(Errc::limit_exceeded, start_,
                                       std::string(z_->name()) + " data with byte skip -1 decode to more than " +
                                           std::to_string(cap) + " bytes (the declared data plus the header limit)");
            all.insert(all.end(), probe.begin(), probe.begin() + static_cast<std::ptrdiff_t>(got));
            if (!ended_ && before_in == 0 && got == 0) break;  // input exhausted
        }
        return all;
    }

    bool has_surplus() override {
        if (ended_) return false;
        std::byte one{};
        std::span<std::byte> out(&one, 1);
        for (int i = 0; i < 64 && !out.empty() && !ended_; ++i) {
            auto c = in_.chunk();
            if (!c || c->empty()) return false;
            std::span<const std::byte> in = *c;
            const std::size_t before = in.size();
            if (z_->step(in, out, ended_)) return false;
            in_.consume(before - in.size());
        }
        return out.empty();
    }

private:
    Status next_member(std::uint64_t got_now) {
        auto c = in_.chunk();
        if (!c) return c.take_error();
        if (c->size() < 3 && !c->empty()) {
            // The magic may straddle a chunk: a fresh read at this position.
            in_.reset();
            c = in_.chunk();
            if (!c) return c.take_error();
        }
        if (!z_->member_magic(*c) || !z_->restart())
            return corrupt(in_.src(), in_.pos(),
                           std::string(z_->name()) + " data end after " + std::to_string(produced_) + " of " +
                               std::to_string(bytes_) + " bytes" + (c->empty() ? "" : " (followed by other bytes)"));
        (void)got_now;
        ended_ = false;
        return Status::success();
    }

    std::unique_ptr<Inflater> z_;
    Input in_;
    std::uint64_t start_;
    std::uint64_t bytes_;
    std::uint64_t produced_ = 0;
    bool ended_ = false;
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
    Input in_;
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
    std::unique_ptr<Inflater> z;
    if (p.encoding == Encoding::gzip) {
        auto g = std::make_unique<Zlib>();
        if (!g->ok()) return src.error(Errc::internal, *after, "zlib: cannot initialise");
        z = std::move(g);
    } else {
        auto b = std::make_unique<Bzip2>();
        if (!b->ok()) return src.error(Errc::internal, *after, "libbz2: cannot initialise");
        z = std::move(b);
    }
    auto dec = std::make_unique<CompressedDecoder>(std::move(z), src, *after, p.bytes);
    if (p.byte_skip > 0) VOLIO_TRY(dec->skip(static_cast<std::uint64_t>(p.byte_skip)));
    if (p.byte_skip == -1) {
        auto all = dec->read_to_end(p.bytes + p.max_prefix);
        if (!all) return all.take_error();
        if (all->size() < p.bytes)
            return corrupt(src, *after, std::string(encoding_name(p.encoding)) + " data decode to " +
                                            std::to_string(all->size()) + " bytes, the header declares " +
                                            std::to_string(p.bytes));
        const std::size_t start = all->size() - static_cast<std::size_t>(p.bytes);
        return std::unique_ptr<PieceDecoder>(new BufferDecoder(std::move(*all), start));
    }
    return std::unique_ptr<PieceDecoder>(std::move(dec));
}

}  // namespace volio::nrrd
