// The gzip and bzip2 streams (see inflate_stream.h): zlib and libbz2 behind one
// member-aware, chunked decoder.
#include "codecs/inflate_stream.h"

#include <bzlib.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <optional>

#include "codecs/source_chunks.h"

namespace volio::codecs {

const char* compression_name(Compression c) {
    return c == Compression::gzip ? "gzip" : c == Compression::zlib ? "zlib" : "bzip2";
}

namespace {

constexpr std::size_t kChunk = SourceChunks::kChunk;
constexpr std::size_t kMaxStep = SourceChunks::kMaxStep;

Error corrupt(const Source& src, std::uint64_t offset, std::string msg) {
    return src.error(Errc::corrupt, offset, std::move(msg));
}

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

class Decoder final : public InflateStream {
public:
    Decoder(std::unique_ptr<Inflater> z, const Source& src, std::uint64_t start, std::uint64_t bytes)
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
    Status skip(std::uint64_t n) override {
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
    Result<std::vector<std::byte>> read_to_end(std::uint64_t cap, const std::string& what,
                                               const std::string& why) override {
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
                                       std::string(z_->name()) + " " + what + " decode to more than " +
                                           std::to_string(cap) + " bytes " + why);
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
    SourceChunks in_;
    std::uint64_t start_;
    std::uint64_t bytes_;
    std::uint64_t produced_ = 0;
    bool ended_ = false;
};

}  // namespace

Result<std::unique_ptr<InflateStream>> open_inflate(Compression c, const Source& src, std::uint64_t start,
                                                    std::uint64_t bytes) {
    std::unique_ptr<Inflater> z;
    if (c != Compression::bzip2) {
        auto g = std::make_unique<Zlib>();
        if (!g->ok()) return src.error(Errc::internal, start, "zlib: cannot initialise");
        z = std::move(g);
    } else {
        auto b = std::make_unique<Bzip2>();
        if (!b->ok()) return src.error(Errc::internal, start, "libbz2: cannot initialise");
        z = std::move(b);
    }
    return std::unique_ptr<InflateStream>(new Decoder(std::move(z), src, start, bytes));
}

}  // namespace volio::codecs
