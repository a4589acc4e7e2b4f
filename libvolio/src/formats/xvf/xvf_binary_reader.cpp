// Binary XVF reader (spec/XVF.md). open() parses the header, passes the gate,
// walks the frames' length prefixes (4 bytes per frame, no voxel data) and
// reads the small sections after the frames; read_frame() seeks to one frame.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "codecs/endian.h"
#include "codecs/rle.h"
#include "formats/xvf/xvf.h"
#include "formats/xvf/xvf_pins.h"
#include "formats/xvf/xvf_trailer.h"

namespace volio::xvf {

namespace {

// RLE frames are read and decoded this much at a time.
constexpr std::size_t kReadChunk = std::size_t{1} << 20;

// Sequential, bounds-checked reads through a Source with a small window
// (the whole content when the source is in memory).
class Cursor {
public:
    Cursor(const Source& src, std::uint64_t pos) : src_(src), pos_(pos), mem_(src.memory()) {}

    std::uint64_t pos() const { return pos_; }
    std::uint64_t left() const { return pos_ < src_.size() ? src_.size() - pos_ : 0; }

    // The next n bytes (valid until the next call), advancing past them.
    Result<std::span<const std::byte>> take(std::uint64_t n, const std::string& what) {
        auto p = peek(n, what);
        if (p.ok()) pos_ += n;
        return p;
    }

    Result<std::span<const std::byte>> peek(std::uint64_t n, const std::string& what) {
        if (n > left())
            return src_.error(Errc::corrupt, pos_,
                              "file ends inside " + what + " (needs " + std::to_string(n) +
                                  " bytes, " + std::to_string(left()) + " left)");
        if (!mem_.empty()) return mem_.subspan(pos_, n);
        if (pos_ < win_pos_ || pos_ + n > win_pos_ + win_.size()) {
            const std::uint64_t want = std::min<std::uint64_t>(left(), std::max<std::uint64_t>(n, kWindow));
            win_.resize(want);
            VOLIO_TRY(src_.read_exact(pos_, win_, what.c_str()));
            win_pos_ = pos_;
        }
        return std::span<const std::byte>(win_).subspan(pos_ - win_pos_, n);
    }

    Result<std::uint32_t> u32(const std::string& what) {
        auto b = take(4, what);
        if (!b) return b.take_error();
        return endian::load_be32(b->data());
    }

    // A NUL-terminated string of at most `max` bytes (the NUL not counted).
    Result<std::string> cstring(std::uint64_t max, const std::string& what) {
        const std::uint64_t start = pos_;
        std::string s;
        for (;;) {
            if (left() == 0)
                return src_.error(Errc::corrupt, start, "file ends inside " + what + " (no NUL terminator)");
            auto chunk = peek(std::min<std::uint64_t>(left(), 4096), what);
            if (!chunk) return chunk.take_error();
            const auto nul = std::find(chunk->begin(), chunk->end(), std::byte{0});
            const bool found = nul != chunk->end();
            const auto n = static_cast<std::size_t>(nul - chunk->begin());
            s.append(reinterpret_cast<const char*>(chunk->data()), n);
            pos_ += n + (found ? 1 : 0);
            if (s.size() > max)
                return src_.error(Errc::corrupt, start,
                                  what + " is longer than " + std::to_string(max) + " bytes");
            if (found) return s;
        }
    }

private:
    static constexpr std::uint64_t kWindow = 64 * 1024;
    const Source& src_;
    std::uint64_t pos_;
    std::span<const std::byte> mem_;
    std::vector<std::byte> win_;
    std::uint64_t win_pos_ = 0;
};

struct FrameLoc {
    std::uint64_t offset = 0;  // first data byte (after the length prefix)
    std::uint64_t rle = 0;     // RLE bytes; 0 = raw frame
};

// The shortest Virvo RLE that fills `bytes` with `symbol`-byte symbols: runs
// of 129 repeats, 1 + symbol bytes each.
std::uint64_t min_rle_bytes(std::uint64_t bytes, std::uint64_t symbol) {
    const std::uint64_t symbols = bytes / symbol;
    return (symbols + 128) / 129 * (1 + symbol);
}

class XvfBinaryReader final : public Reader {
public:
    Result<Spec> open(const Source& src, const Limits& limits) override {
        src_ = &src;
        Header h;
        VOLIO_TRY(parse_header(src, h));

        // The gate, before anything sized by the header is allocated.
        Spec gate;
        gate.dims = {h.dims[0], h.dims[1], h.dims[2]};
        gate.frames = h.frames;
        gate.type = stored_type(h);
        gate.channels.clear();
        gate.set_channels(h.channels);
        VOLIO_TRY(check_spec(gate, limits, {src.size() - h.header_size, h.compression == 1, h.header_size},
                             src.name()));
        frame_bytes_ = gate.bytes_per_frame();
        bpv_ = gate.bytes_per_voxel();
        bpc_ = h.bpc;

        // Frames: offsets only. The 4-byte length prefixes are read one by one
        // (no read-ahead), so open() touches no voxel byte.
        frames_.clear();
        frames_.reserve(h.frames);
        std::uint64_t pos = h.header_size;
        for (std::uint64_t f = 0; f < h.frames; ++f) {
            const std::string what = "frame " + std::to_string(f);
            const std::uint64_t left = src.size() - pos;
            std::uint64_t len = 0;
            if (h.compression == 1) {
                std::array<std::byte, 4> lb{};
                if (left < 4)
                    return src.error(Errc::corrupt, pos, "file ends before the length prefix of " + what);
                VOLIO_TRY(src.read_exact(pos, lb, "length prefix of a frame"));
                len = endian::load_be32(lb.data());
                if (len > frame_bytes_)
                    return src.error(Errc::corrupt, pos,
                                     what + ": RLE length " + std::to_string(len) +
                                         " is larger than the frame (" + std::to_string(frame_bytes_) +
                                         " bytes)");
                if (len != 0 && len < min_rle_bytes(frame_bytes_, bpv_))
                    return src.error(Errc::corrupt, pos,
                                     what + ": " + std::to_string(len) + " bytes of RLE cannot decode to " +
                                         std::to_string(frame_bytes_) + " bytes (at least " +
                                         std::to_string(min_rle_bytes(frame_bytes_, bpv_)) + " needed)");
                pos += 4;
            }
            const std::uint64_t stored = len ? len : frame_bytes_;
            if (stored > src.size() - pos)
                return src.error(Errc::corrupt, pos,
                                 "file ends inside " + what + " (" + std::to_string(stored) +
                                     (len ? " RLE" : " raw") + " bytes, " + std::to_string(src.size() - pos) +
                                     " left)");
            frames_.push_back({pos, len});
            pos += stored;
        }
        Cursor cur(src, pos);

        // Transfer functions.
        std::vector<TransferFunction> tfs;
        for (std::uint32_t t = 0; t < h.tf_count; ++t) {
            const std::string what = "transfer function " + std::to_string(t);
            TransferFunction tf;
            auto name = cur.cstring(limits.max_header_bytes, "the name of " + what);
            if (!name) return name.take_error();
            tf.name = std::move(*name);
            if (h.tf_type == 0) {
                auto b = cur.take(4 * table_entries(h.bpc), "the table of " + what);
                if (!b) return b.take_error();
                tf.table = decode_table(*b);
            } else {
                PinDecoder d(true);
                while (!d.done()) {
                    const std::uint64_t at = cur.pos();
                    auto pin = cur.take(kPinBytes, "the pin list of " + what);
                    if (!pin) return pin.take_error();
                    if (auto e = d.feed(pin->data()))
                        return src.error(Errc::corrupt, at, what + ", pin " + std::to_string(d.pins_read()) + ": " + *e);
                }
                d.apply(tf);
            }
            tfs.push_back(std::move(tf));
        }

        // Icon.
        Icon icon;
        if (h.header_size >= kHeaderBytes && h.icon_size > 0) {
            const std::uint64_t at = cur.pos();
            const std::uint64_t n = std::uint64_t{h.icon_size} * h.icon_size * 4;
            auto len = cur.u32("the icon's length prefix");
            if (!len) return len.take_error();
            if (*len > n)
                return src.error(Errc::corrupt, at,
                                 "icon: RLE length " + std::to_string(*len) + " is larger than the " +
                                     std::to_string(h.icon_size) + "x" + std::to_string(h.icon_size) +
                                     " icon (" + std::to_string(n) + " bytes)");
            if (*len != 0 && *len < min_rle_bytes(n, 4))
                return src.error(Errc::corrupt, at,
                                 "icon: " + std::to_string(*len) + " bytes of RLE cannot decode to " +
                                     std::to_string(n) + " bytes");
            const std::uint64_t data_at = cur.pos();
            auto b = cur.take(*len ? *len : n, *len ? "the icon's RLE data" : "the icon");
            if (!b) return b.take_error();
            icon.size = h.icon_size;
            icon.rgba.resize(n);
            if (*len == 0) {
                std::memcpy(icon.rgba.data(), b->data(), n);
            } else {
                std::size_t bad = 0;
                std::span<std::byte> out(reinterpret_cast<std::byte*>(icon.rgba.data()), n);
                if (auto e = rle::decode(*b, 4, out, bad))
                    return src.error(Errc::corrupt, data_at + bad, "icon: " + *e);
            }
        }

        // Channel names (absent in files Virvo wrote: nothing follows then).
        std::vector<std::string> names;
        if (cur.left() > 0) {
            for (std::uint32_t c = 0; c < h.channels; ++c) {
                auto name = cur.cstring(limits.max_header_bytes, "the name of channel " + std::to_string(c));
                if (!name) return name.take_error();
                names.push_back(std::move(*name));
            }
        }

        // volio's trailing section.
        Entries entries;
        std::vector<std::uint64_t> entry_at;
        if (cur.left() >= kTrailerMagicBytes) {
            auto m = cur.peek(kTrailerMagicBytes, "the trailing section");
            if (!m) return m.take_error();
            if (std::memcmp(m->data(), kTrailerMagic, kTrailerMagicBytes) == 0)
                VOLIO_TRY(read_trailer(cur, entries, entry_at));
        }
        if (cur.left() > 0)
            note("trailing-bytes", cur.pos(),
                 std::to_string(cur.left()) + " bytes after the last section are ignored");

        Spec s;
        std::vector<std::string> unknown;
        if (auto e = build_spec(h, names, tfs, entries, s, &unknown))
            return src.error(Errc::corrupt, entry_at[e->entry], "trailing section: " + e->message);
        for (const auto& k : unknown)
            note("unknown-key", std::nullopt, "trailing section: key '" + k + "' is not known to this version; ignored");
        s.icon = std::move(icon);
        signed_ = s.type == SampleType::i8 || s.type == SampleType::i16;
        spec_ = s;
        return s;
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        if (frame >= frames_.size() || out.size() != frame_bytes_)
            return src_->error(Errc::internal, 0, "XVF: bad frame number or buffer size");
        const FrameLoc& loc = frames_[frame];
        const std::string what = "voxel data of frame " + std::to_string(frame);
        if (loc.rle == 0) {
            VOLIO_TRY(src_->read_exact(loc.offset, out, what.c_str()));
        } else {
            std::size_t bad = 0;
            if (!src_->memory().empty()) {
                auto in = src_->memory().subspan(loc.offset, loc.rle);
                if (auto e = rle::decode(in, bpv_, out, bad))
                    return src_->error(Errc::corrupt, loc.offset + bad, "frame " + std::to_string(frame) + ": " + *e);
            } else {
                // The code a chunk at a time, so that it is never in memory whole
                // (peak memory stays near the volume's). Grown, never zero-filled.
                rle::Decoder dec(bpv_, out);
                const std::size_t chunk = static_cast<std::size_t>(std::min<std::uint64_t>(loc.rle, kReadChunk));
                if (buf_.size() < chunk + dec.max_packet()) buf_ = FrameBuffer(chunk + dec.max_packet());
                std::uint64_t at = loc.offset, left = loc.rle;
                std::size_t held = 0;  // bytes of a packet cut by the last chunk, at the buffer's start
                for (bool last = false; !last;) {
                    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(left, chunk));
                    VOLIO_TRY(src_->read_exact(at, buf_.bytes().subspan(held, n), what.c_str()));
                    at += n;
                    left -= n;
                    last = left == 0;
                    std::size_t used = 0;
                    if (auto e = dec.feed(buf_.bytes().first(held + n), last, used, bad))
                        return src_->error(Errc::corrupt, loc.offset + bad, "frame " + std::to_string(frame) + ": " + *e);
                    held = held + n - used;
                    std::memmove(buf_.data(), buf_.data() + used, held);
                }
            }
        }
        to_host(out);
        return Status::success();
    }

    bool random_access_slices(std::uint64_t frame) const override {
        return frame < frames_.size() && frames_[frame].rle == 0;
    }

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                       std::span<std::byte> out) override {
        const std::uint64_t slice = spec_.bytes_per_slice();
        if (frame >= frames_.size() || z0 > z1 || z1 > spec_.dims[2] || out.size() != (z1 - z0) * slice)
            return src_->error(Errc::internal, 0, "XVF: bad frame or slice range");
        const FrameLoc& loc = frames_[frame];
        if (loc.rle != 0) return Reader::read_slices(frame, z0, z1, out);
        const std::string what = "voxel data of frame " + std::to_string(frame);
        VOLIO_TRY(src_->read_exact(loc.offset + z0 * slice, out, what.c_str()));
        to_host(out);
        return Status::success();
    }

private:
    static Status parse_header(const Source& src, Header& h) {
        const std::uint64_t size = src.size();
        std::array<std::byte, kHeaderBytes> b{};
        auto n = src.read_some(0, std::span<std::byte>(b.data(), std::min<std::uint64_t>(size, 11)));
        if (!n) return n.take_error();
        if (*n < kMagicBytes || std::memcmp(b.data(), kBinaryMagic, kMagicBytes) != 0)
            return src.error(Errc::corrupt, 0, "not a binary XVF file (no \"VIRVO-XVF\" magic)");
        if (*n < 11)
            return src.error(Errc::corrupt, *n, "file ends inside the header size (offset 9)");
        const std::uint16_t hs = endian::load_be16(b.data() + 9);
        h.header_size = hs;
        if (hs < kMinHeaderBytes)
            return src.error(Errc::corrupt, 9,
                             "header size " + std::to_string(hs) + " is under the smallest (28)");
        if (hs < kHeaderBytes && hs != 28 && hs != 48 && hs != 69 && hs != 70)
            return src.error(Errc::corrupt, 9,
                             "header size " + std::to_string(hs) +
                                 " is none of the known sizes (28, 48, 69, 70, or 72 and more)");
        if (size < hs)
            return src.error(Errc::corrupt, size,
                             "file ends inside the " + std::to_string(hs) + "-byte header (" +
                                 std::to_string(size) + " bytes)");
        const std::size_t read = std::min<std::size_t>(hs, kHeaderBytes);
        VOLIO_TRY(src.read_exact(0, std::span<std::byte>(b.data(), read), "header"));
        const std::byte* p = b.data();
        h.dims = {endian::load_be32(p + 11), endian::load_be32(p + 15), endian::load_be32(p + 19)};
        h.frames = endian::load_be32(p + 23);
        h.bpc_byte = std::to_integer<std::uint8_t>(p[27]);
        std::uint64_t compression_at = 0, tf_at = 0;
        if (hs >= 48) {
            for (int i = 0; i < 3; ++i) h.dist[i] = endian::load_be_f32(p + 28 + 4 * i);
            h.dt = endian::load_be_f32(p + 40);
        }
        if (hs == 48) {
            // "+ dist + dt + num TF + type TF": no compression byte, the data is raw.
            h.tf_count = endian::load_be16(p + 44);
            h.tf_type = endian::load_be16(p + 46);
            tf_at = 44;
        } else if (hs >= 69) {
            h.has_physical = true;
            h.phys_min = endian::load_be_f32(p + 44);
            h.phys_max = endian::load_be_f32(p + 48);
            for (int i = 0; i < 3; ++i) h.pos[i] = endian::load_be_f32(p + 52 + 4 * i);
            if (hs == 69) {
                compression_at = 64;
                tf_at = 65;
            } else {
                h.channels_byte = std::to_integer<std::uint8_t>(p[64]);
                compression_at = 65;
                tf_at = 66;
            }
            h.compression = std::to_integer<std::uint8_t>(p[compression_at]);
            h.tf_count = endian::load_be16(p + tf_at);
            h.tf_type = endian::load_be16(p + tf_at + 2);
            if (hs >= kHeaderBytes) h.icon_size = endian::load_be16(p + 70);
        }
        if (auto e = derive(h)) return src.error(Errc::corrupt, 27, *e);
        if (h.compression > 1)
            return src.error(Errc::corrupt, compression_at,
                             "compression " + std::to_string(h.compression) + " is unknown (0 raw, 1 RLE)");
        if (h.tf_count > kMaxTransferFunctions)
            return src.error(Errc::corrupt, tf_at,
                             "header declares " + std::to_string(h.tf_count) +
                                 " transfer functions, more than " + std::to_string(kMaxTransferFunctions));
        if (h.tf_count > 0 && h.tf_type > 1)
            return src.error(Errc::corrupt, tf_at + 2,
                             "transfer-function type " + std::to_string(h.tf_type) +
                                 " is unknown (0 tables, 1 pin lists)");
        if (h.icon_size > kMaxIconSize)
            return src.error(Errc::corrupt, 70,
                             "icon size " + std::to_string(h.icon_size) + " is over the limit of " +
                                 std::to_string(kMaxIconSize));
        return Status::success();
    }

    Status read_trailer(Cursor& cur, Entries& entries, std::vector<std::uint64_t>& entry_at) {
        const std::uint64_t start = cur.pos();
        std::uint32_t crc = 0;
        auto head = cur.take(kTrailerMagicBytes + 4, "the trailing section's header");
        if (!head) return head.take_error();
        crc = crc32(crc, *head);
        const std::uint32_t count = endian::load_be32(head->data() + kTrailerMagicBytes);
        if (count > cur.left() / 8)
            return src_->error(Errc::corrupt, start + kTrailerMagicBytes,
                               "trailing section declares " + std::to_string(count) +
                                   " entries, more than its " + std::to_string(cur.left()) + " bytes can hold");
        std::uint64_t total = 0;
        auto field = [&](std::uint64_t max, const char* what, std::string& out) -> Status {
            const std::uint64_t at = cur.pos();
            auto lb = cur.take(4, std::string("the length of a trailing-section ") + what);
            if (!lb) return lb.take_error();
            crc = crc32(crc, *lb);
            const std::uint32_t len = endian::load_be32(lb->data());
            if (len > cur.left())
                return src_->error(Errc::corrupt, at,
                                   std::string("trailing section: ") + what + " of " + std::to_string(len) +
                                       " bytes, only " + std::to_string(cur.left()) + " left");
            total += len;
            if (len > max || total > kMaxTrailerBytes)
                return src_->error(Errc::limit_exceeded, at,
                                   std::string("trailing section: ") + what + " of " + std::to_string(len) +
                                       " bytes is over the limit");
            auto b = cur.take(len, std::string("a trailing-section ") + what);
            if (!b) return b.take_error();
            crc = crc32(crc, *b);
            out.assign(reinterpret_cast<const char*>(b->data()), b->size());
            return Status::success();
        };
        for (std::uint32_t i = 0; i < count; ++i) {
            entry_at.push_back(cur.pos());
            std::string k, v;
            VOLIO_TRY(field(kMaxKeyBytes, "key", k));
            VOLIO_TRY(field(kMaxValueBytes, "value", v));
            entries.emplace_back(std::move(k), std::move(v));
        }
        const std::uint64_t crc_at = cur.pos();
        auto stored = cur.u32("the trailing section's CRC-32");
        if (!stored) return stored.take_error();
        if (*stored != crc) {
            char msg[160];
            std::snprintf(msg, sizeof msg,
                          "trailing section is damaged: its CRC-32 is %08x, its bytes give %08x", *stored, crc);
            return src_->error(Errc::corrupt, crc_at, msg);
        }
        return Status::success();
    }

    // Big-endian stored samples -> host order; signed types back from their offset.
    void to_host(std::span<std::byte> d) const {
        if (bpc_ > 1) endian::big_to_host(d, bpc_);
        if (!signed_) return;
        if (bpc_ == 1) {
            for (auto& b : d) b ^= std::byte{0x80};
        } else {
            const std::size_t hi = endian::host_is_little ? 1 : 0;  // the high byte of each sample
            for (std::size_t i = hi; i < d.size(); i += 2) d[i] ^= std::byte{0x80};
        }
    }

    const Source* src_ = nullptr;
    std::vector<FrameLoc> frames_;
    std::uint64_t frame_bytes_ = 0;
    std::size_t bpv_ = 1, bpc_ = 1;
    bool signed_ = false;
    FrameBuffer buf_;
};

}  // namespace

std::unique_ptr<Reader> make_binary_reader() { return std::make_unique<XvfBinaryReader>(); }

}  // namespace volio::xvf
