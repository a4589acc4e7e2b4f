// Binary XVF: what the fixed header says about the model, and volio's
// trailing key/value section ("VOLIO-KV") that holds everything else, so that
// nothing of the model is lost (spec/XVF.md §2 and §8).
//
// The section is defined as a difference: a reader builds the spec from the
// header, the channel names and the header's transfer functions
// (build_spec without entries), then lets the entries override it. The writer
// computes the entries the same way (trailer_entries), so the two agree by
// construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "volio/volume.h"

namespace volio::xvf {

inline constexpr std::size_t kHeaderBytes = 72;     // what volio writes
inline constexpr std::size_t kMinHeaderBytes = 28;
inline constexpr std::size_t kMagicBytes = 9;       // "VIRVO-XVF"
inline constexpr std::uint32_t kMaxTransferFunctions = 1024;
inline constexpr std::uint32_t kMaxIconSize = 4096;

// The fixed header's fields, for every header size (absent fields keep the
// defaults below).
struct Header {
    std::uint16_t header_size = kHeaderBytes;
    std::array<std::uint32_t, 3> dims{0, 0, 0};
    std::uint32_t frames = 1;
    std::uint8_t bpc_byte = 1;                 // as stored (1, 2, 4 or 8, 16, 24, 32 bits)
    std::array<float, 3> dist{1, 1, 1};
    float dt = 1;
    bool has_physical = false;                 // header >= 69 bytes
    float phys_min = 0, phys_max = 1;
    std::array<float, 3> pos{0, 0, 0};
    std::uint8_t channels_byte = 0;            // 0: absent (header < 70) or 0
    std::uint8_t compression = 0;              // 0 raw, 1 RLE
    std::uint16_t tf_count = 0, tf_type = 0;
    std::uint16_t icon_size = 0;               // header >= 72

    // Derived by derive(): bytes per channel (1, 2, 4) and channel count.
    std::uint32_t bpc = 1, channels = 1;
};

// Computes bpc/channels from bpc_byte/channels_byte (Virvo's rule: bits
// 8/16/24/32 are divided by 8; with no channel count, 3 or 4 bytes mean 8-bit
// RGB/RGBA). Returns the reason when the combination is invalid.
std::optional<std::string> derive(Header& h);

// The stored sample type of a header (uint8, uint16, float32).
SampleType stored_type(const Header& h);

// What the header's physical range (offset 44) describes.
enum class PhysicalRange { mapping, range };
inline PhysicalRange default_physical(SampleType t) {
    return is_float(t) ? PhysicalRange::range : PhysicalRange::mapping;
}

using Entries = std::vector<std::pair<std::string, std::string>>;

inline constexpr char kTrailerMagic[] = "VOLIO-KV";  // 8 bytes, no NUL in the file
inline constexpr std::size_t kTrailerMagicBytes = 8;
inline constexpr std::size_t kMaxKeyBytes = std::size_t{1} << 16;
inline constexpr std::size_t kMaxValueBytes = std::size_t{64} << 20;
inline constexpr std::size_t kMaxTrailerBytes = std::size_t{256} << 20;

// The whole section: magic, u32 count, entries (u32 key length, key, u32 value
// length, value), u32 CRC-32 of everything before it.
std::vector<std::byte> encode_trailer(const Entries& entries);

// A malformed entry: the reason and which entry (index into Entries).
struct EntryError {
    std::size_t entry = 0;
    std::string message;
};

// The spec a reader builds: the header (dims, frames, spacing ...), `names`
// (the channel-name section; may be empty = absent), `tfs` (the header's
// transfer functions) and then the section's entries. Keys this version does
// not know are returned in `unknown` and otherwise ignored.
std::optional<EntryError> build_spec(const Header& h, const std::vector<std::string>& names,
                                     const std::vector<TransferFunction>& tfs,
                                     const Entries& entries, Spec& out,
                                     std::vector<std::string>* unknown = nullptr);

// The entries that make build_spec(h, names, tfs, entries) equal `spec`
// (empty when the rest of the file already holds everything).
Entries trailer_entries(const Spec& spec, const Header& h, const std::vector<std::string>& names,
                        const std::vector<TransferFunction>& tfs);

// CRC-32 (ISO-HDLC, zlib's crc32), continued from `crc` (start with 0).
std::uint32_t crc32(std::uint32_t crc, std::span<const std::byte> bytes);

// Text forms used by the entries (exposed for tests).
std::string number_text(double v);        // shortest round trip; nan, inf, -inf
std::string hex_text(std::span<const std::byte> b);

}  // namespace volio::xvf
