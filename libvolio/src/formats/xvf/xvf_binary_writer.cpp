// Binary XVF writer (spec/XVF.md): the 72-byte header, RLE frames (a frame
// whose RLE is not smaller is stored raw), transfer functions, icon, channel
// names, and the trailing key/value section for whatever the rest cannot hold.
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <limits>
#include <string>
#include <vector>

#include "codecs/endian.h"
#include "codecs/rle.h"
#include "formats/xvf/xvf.h"
#include "formats/xvf/xvf_pins.h"
#include "formats/xvf/xvf_trailer.h"

namespace volio::xvf {

namespace {

// Frames of two parts and more are encoded on all cores and streamed to a
// seekable output (rle::encode_parts), the length prefix written last.
constexpr std::size_t kPartedFrom = 2 * rle::kPartBytes;

// double -> float32 as IEEE rounding does it, without the undefined behaviour
// of a C++ conversion out of range: up to FLT_MAX + half an ulp -> FLT_MAX,
// beyond -> infinity.
float to_f32(double d) {
    constexpr double fmax = std::numeric_limits<float>::max();
    constexpr double limit = fmax + 0x1p103;
    if (std::isfinite(d) && std::fabs(d) > fmax)
        return std::fabs(d) < limit ? std::copysign(std::numeric_limits<float>::max(), static_cast<float>(d > 0 ? 1 : -1))
                                    : std::copysign(std::numeric_limits<float>::infinity(), static_cast<float>(d > 0 ? 1 : -1));
    return static_cast<float>(d);
}

bool has_nul(const std::string& s) { return s.find('\0') != std::string::npos; }

Status unsupported(std::string msg) { return make_error(Errc::unsupported, "", std::nullopt, std::move(msg)); }

class XvfBinaryWriter final : public Writer {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options) {
            if (k == "compression") {
                if (v == "rle") rle_ = true;
                else if (v == "none") rle_ = false;
                else
                    return make_error(Errc::usage, "", std::nullopt,
                                      "binary XVF: compression '" + v + "' is neither 'rle' nor 'none'");
            } else if (k == "flavor" && v == "binary") {
                // the dispatcher's choice, nothing to do here
            } else {
                return make_error(Errc::usage, "", std::nullopt,
                                  "binary XVF takes no option '" + k + "'" +
                                      (k == "flavor" ? " with the value '" + v + "'" : std::string()) +
                                      " (options: compression=rle|none)");
            }
        }
        return Status::success();
    }

    Status accepts(const Spec& s) const override {
        switch (s.type) {
            case SampleType::u8:
            case SampleType::i8:
            case SampleType::u16:
            case SampleType::i16:
            case SampleType::f32: break;
            case SampleType::f64:
                return unsupported("binary XVF holds uint8, int8, uint16, int16 and float32 samples, the volume is "
                                   "float64: convert with --type float32");
            default:
                return unsupported(std::string("binary XVF holds uint8, int8, uint16, int16 and float32 samples, "
                                               "the volume is ") +
                                   sample_type_name(s.type) +
                                   ": convert with --type float32, or --type uint16 (and --range MIN MAX)");
        }
        if (s.channels.empty() || s.channels.size() > 255)
            return unsupported("binary XVF holds 1 to 255 channels, the volume has " +
                               std::to_string(s.channels.size()) + ": pick one with --channel N");
        for (auto d : s.dims)
            if (d == 0 || d > 0xffffffffu)
                return unsupported("binary XVF holds 1 to 4294967295 voxels per side, the volume is " +
                                   std::to_string(s.dims[0]) + "x" + std::to_string(s.dims[1]) + "x" +
                                   std::to_string(s.dims[2]));
        if (s.frames == 0 || s.frames > 0xffffffffu)
            return unsupported("binary XVF holds 1 to 4294967295 time steps, the volume has " +
                               std::to_string(s.frames) + ": pick some with --frame N");
        if (s.icon.size > kMaxIconSize)
            return unsupported("binary XVF holds icons up to " + std::to_string(kMaxIconSize) + "x" +
                               std::to_string(kMaxIconSize) + " pixels, the icon is " +
                               std::to_string(s.icon.size) + "x" + std::to_string(s.icon.size));
        if (s.icon.rgba.size() != std::uint64_t{s.icon.size} * s.icon.size * 4)
            return make_error(Errc::internal, "", std::nullopt,
                              "icon of size " + std::to_string(s.icon.size) + " has " +
                                  std::to_string(s.icon.rgba.size()) + " bytes, not size*size*4");
        if (s.transfer_functions.size() > kMaxTransferFunctions)
            return unsupported("binary XVF holds up to " + std::to_string(kMaxTransferFunctions) +
                               " transfer functions, the volume has " + std::to_string(s.transfer_functions.size()));
        for (const auto& tf : s.transfer_functions)
            for (const auto& w : tf.widgets)
                if (const auto* c = std::get_if<Custom>(&w.widget); c && c->points.size() > kMaxExactCount)
                    return unsupported("binary XVF holds custom widgets of up to " + std::to_string(kMaxExactCount) +
                                       " points, transfer function '" + tf.name + "' has one of " +
                                       std::to_string(c->points.size()));
        // What the default reader takes back (names up to 1 MiB, the section's limits).
        constexpr std::size_t kMaxName = std::size_t{1} << 20;
        for (const auto& c : s.channels)
            if (c.name.size() > kMaxName)
                return unsupported("binary XVF holds channel names of up to 1 MiB, one has " +
                                   std::to_string(c.name.size()) + " bytes");
        std::uint64_t section = 0;
        for (const auto& tf : s.transfer_functions) {
            if (tf.name.size() > kMaxName)
                return unsupported("binary XVF holds transfer-function names of up to 1 MiB, one has " +
                                   std::to_string(tf.name.size()) + " bytes");
            section += 2 * tf.table.size();
        }
        for (const auto& [k, val] : s.metadata) {
            if (k.size() + 5 > kMaxKeyBytes || val.size() > kMaxValueBytes)
                return unsupported("binary XVF holds metadata keys of up to " + std::to_string(kMaxKeyBytes - 5) +
                                   " bytes and values of up to 64 MiB; '" + k.substr(0, 40) + "' is larger");
            section += val.size();
        }
        if (section > kMaxTrailerBytes)
            return unsupported("binary XVF's trailing section holds up to 256 MiB, this volume's metadata and "
                               "tables need more");
        return Status::success();
    }

    Status write(const Volume& v, Sink& out) override {
        VOLIO_TRY(accepts(v.spec));
        const Spec& s = v.spec;
        const std::size_t bpc = sample_size(s.type);
        const std::size_t bpv = s.bytes_per_voxel();
        const std::uint64_t frame_bytes = s.bytes_per_frame();
        if (v.frames.size() != s.frames)
            return make_error(Errc::internal, out.name(), std::nullopt, "volume has fewer frame buffers than frames");

        Header h;
        h.header_size = kHeaderBytes;
        h.dims = {static_cast<std::uint32_t>(s.dims[0]), static_cast<std::uint32_t>(s.dims[1]),
                  static_cast<std::uint32_t>(s.dims[2])};
        h.frames = static_cast<std::uint32_t>(s.frames);
        h.bpc_byte = static_cast<std::uint8_t>(bpc);
        for (int i = 0; i < 3; ++i) h.dist[i] = to_f32(s.spacing[i]);
        h.dt = to_f32(s.frame_duration);
        h.has_physical = true;
        const Range phys = is_float(s.type) ? s.channels[0].range : s.channels[0].mapped;
        h.phys_min = to_f32(phys.min);
        h.phys_max = to_f32(phys.max);
        for (int i = 0; i < 3; ++i) h.pos[i] = to_f32(s.position[i]);
        h.channels_byte = static_cast<std::uint8_t>(s.channels.size());
        h.compression = rle_ ? 1 : 0;
        h.tf_count = static_cast<std::uint16_t>(s.transfer_functions.size());
        bool all_tables = !s.transfer_functions.empty();
        for (const auto& tf : s.transfer_functions) all_tables = all_tables && tf.is_table();
        h.tf_type = all_tables ? 0 : 1;
        h.icon_size = static_cast<std::uint16_t>(s.icon.size);
        (void)derive(h);

        // Transfer functions as the header's type holds them, and what a reader gets back.
        std::vector<std::byte> tf_bytes;
        std::vector<TransferFunction> tf_read;
        const std::size_t entries = table_entries(bpc);
        for (const auto& tf : s.transfer_functions) {
            TransferFunction r;
            r.name = has_nul(tf.name) ? std::string() : tf.name;
            tf_bytes.insert(tf_bytes.end(), reinterpret_cast<const std::byte*>(r.name.data()),
                            reinterpret_cast<const std::byte*>(r.name.data() + r.name.size()));
            tf_bytes.push_back(std::byte{0});
            const std::size_t at = tf_bytes.size();
            if (h.tf_type == 0) {
                encode_table(tf, entries, tf_bytes);
                r.table = decode_table(std::span<const std::byte>(tf_bytes).subspan(at));
            } else {
                // A TF a pin list cannot hold is written empty; the trailing section has it.
                encode_pins(pins_hold(tf) ? tf : TransferFunction{}, tf_bytes);
                std::size_t bad = 0;
                (void)decode_pins(std::span<const std::byte>(tf_bytes).subspan(at), true, r, bad);
            }
            tf_read.push_back(std::move(r));
        }
        std::vector<std::string> names;
        for (const auto& c : s.channels) names.push_back(has_nul(c.name) ? std::string() : c.name);
        const Entries trailer = trailer_entries(s, h, names, tf_read);

        // Header.
        std::array<std::byte, kHeaderBytes> b{};
        std::memcpy(b.data(), kBinaryMagic, kMagicBytes);
        endian::store_be16(b.data() + 9, h.header_size);
        for (int i = 0; i < 3; ++i) endian::store_be32(b.data() + 11 + 4 * i, h.dims[i]);
        endian::store_be32(b.data() + 23, h.frames);
        b[27] = std::byte(h.bpc_byte);
        for (int i = 0; i < 3; ++i) endian::store_be_f32(b.data() + 28 + 4 * i, h.dist[i]);
        endian::store_be_f32(b.data() + 40, h.dt);
        endian::store_be_f32(b.data() + 44, h.phys_min);
        endian::store_be_f32(b.data() + 48, h.phys_max);
        for (int i = 0; i < 3; ++i) endian::store_be_f32(b.data() + 52 + 4 * i, h.pos[i]);
        b[64] = std::byte(h.channels_byte);
        b[65] = std::byte(h.compression);
        endian::store_be16(b.data() + 66, h.tf_count);
        endian::store_be16(b.data() + 68, h.tf_type);
        endian::store_be16(b.data() + 70, h.icon_size);
        VOLIO_TRY(out.write(b));

        // Frames: big-endian, signed types offset to unsigned.
        const bool is_signed_type = s.type == SampleType::i8 || s.type == SampleType::i16;
        const bool convert = is_signed_type || (bpc > 1 && endian::host_is_little);
        const std::size_t sign_byte = bpc == 1 ? 0 : (endian::host_is_little ? 1 : 0);
        // src -> dst (same size, whole samples) in the file's byte order and offset.
        auto to_file_order = [&](std::span<const std::byte> src, std::byte* dst) {
            std::memcpy(dst, src.data(), src.size());
            if (is_signed_type)
                for (std::size_t i = sign_byte; i < src.size(); i += bpc) dst[i] ^= std::byte{0x80};
            if (bpc > 1) endian::host_to_big({dst, src.size()}, bpc);
        };
        // Scratch buffers reused for every frame and never zero-filled. A frame
        // to convert is converted whole only when it is small or the output
        // cannot seek; big ones a part at a time (peak memory stays near the
        // volume's instead of twice it for 16-bit data). The RLE output of a
        // frame encoded whole is a FrameBuffer too, made when a frame first needs
        // it (streamed frames do not): only the pages the encoder writes are ever
        // touched, and large ones take 2 MiB pages, one fault each instead of 512.
        const bool streamed = frame_bytes >= kPartedFrom && (out.seekable() || !rle_);
        FrameBuffer tmp(convert ? static_cast<std::size_t>(streamed ? rle::kPartBytes : frame_bytes) : 0);
        // `data` to the output as the file holds it.
        auto write_frame_bytes = [&](std::span<const std::byte> data) -> Status {
            if (!convert) return out.write(data);
            for (std::size_t at = 0; at < data.size(); at += tmp.size()) {
                const auto piece = data.subspan(at, std::min(tmp.size(), data.size() - at));
                to_file_order(piece, tmp.data());
                VOLIO_TRY(out.write(tmp.bytes().first(piece.size())));
            }
            return Status::success();
        };
        const std::uint64_t max_rle = std::min<std::uint64_t>(frame_bytes - 1, 0xffffffffu);
        FrameBuffer rle_buf;  // made when a frame first needs it (not for streamed frames)
        for (std::uint64_t f = 0; f < s.frames; ++f) {
            std::span<const std::byte> data = v.frames[f].bytes();
            if (data.size() != frame_bytes)
                return make_error(Errc::internal, out.name(), std::nullopt,
                                  "frame " + std::to_string(f) + " buffer has the wrong size");
            if (!rle_) {
                VOLIO_TRY(write_frame_bytes(data));
                continue;
            }
            std::array<std::byte, 4> len{};
            if (streamed) {
                const std::uint64_t len_at = out.written();
                VOLIO_TRY(out.write(len));  // 0 for now: a raw frame if the code is not smaller
                Status wrote;
                auto n = rle::encode_parts(
                    data, bpv, static_cast<std::size_t>(max_rle),
                    [&](std::span<const std::byte> piece) {
                        wrote = out.write(piece);
                        return wrote.ok();
                    },
                    convert ? rle::PreparePart(to_file_order) : rle::PreparePart{});
                if (!wrote) return wrote;
                if (n) {
                    endian::store_be32(len.data(), static_cast<std::uint32_t>(*n));
                    VOLIO_TRY(out.overwrite(len_at, len));
                    continue;
                }
                VOLIO_TRY(out.truncate(len_at + len.size()));  // the prefix stays 0
                VOLIO_TRY(write_frame_bytes(data));
                continue;
            }
            if (convert) {
                to_file_order(data, tmp.data());
                data = tmp.bytes();
            }
            if (rle_buf.size() == 0) rle_buf = FrameBuffer(static_cast<std::size_t>(max_rle));
            if (auto n = rle::encode_into(data, bpv, rle_buf.bytes())) {
                endian::store_be32(len.data(), static_cast<std::uint32_t>(*n));
                VOLIO_TRY(out.write(len));
                VOLIO_TRY(out.write(rle_buf.bytes().first(*n)));
                continue;
            }
            VOLIO_TRY(out.write(len));  // 0: a raw frame follows
            VOLIO_TRY(out.write(data));
        }

        VOLIO_TRY(out.write(tf_bytes));

        // Icon.
        if (s.icon.size > 0) {
            std::span<const std::byte> px(reinterpret_cast<const std::byte*>(s.icon.rgba.data()), s.icon.rgba.size());
            std::array<std::byte, 4> len{};
            auto enc = rle::encode(px, 4, px.size() - 1);
            if (enc) endian::store_be32(len.data(), static_cast<std::uint32_t>(enc->size()));
            VOLIO_TRY(out.write(len));
            VOLIO_TRY(out.write(enc ? std::span<const std::byte>(*enc) : px));
        }

        // Channel names.
        std::vector<std::byte> nb;
        for (const auto& n : names) {
            nb.insert(nb.end(), reinterpret_cast<const std::byte*>(n.data()),
                      reinterpret_cast<const std::byte*>(n.data() + n.size()));
            nb.push_back(std::byte{0});
        }
        VOLIO_TRY(out.write(nb));

        if (!trailer.empty()) VOLIO_TRY(out.write(encode_trailer(trailer)));
        return Status::success();
    }

private:
    bool rle_ = true;
};

}  // namespace

std::unique_ptr<Writer> make_binary_writer() { return std::make_unique<XvfBinaryWriter>(); }

}  // namespace volio::xvf
