// Byte order: loads and stores of big/little-endian integers and floats, and
// in-place swapping of sample arrays. The model holds host order.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace volio::endian {

inline constexpr bool host_is_little = std::endian::native == std::endian::little;

inline std::uint16_t load_be16(const std::byte* p) {
    return static_cast<std::uint16_t>((std::to_integer<unsigned>(p[0]) << 8) |
                                      std::to_integer<unsigned>(p[1]));
}
inline std::uint32_t load_be32(const std::byte* p) {
    return (std::to_integer<std::uint32_t>(p[0]) << 24) | (std::to_integer<std::uint32_t>(p[1]) << 16) |
           (std::to_integer<std::uint32_t>(p[2]) << 8) | std::to_integer<std::uint32_t>(p[3]);
}
inline std::uint64_t load_be64(const std::byte* p) {
    return (std::uint64_t{load_be32(p)} << 32) | load_be32(p + 4);
}
inline float load_be_f32(const std::byte* p) { return std::bit_cast<float>(load_be32(p)); }

inline void store_be16(std::byte* p, std::uint16_t v) {
    p[0] = std::byte(v >> 8);
    p[1] = std::byte(v & 0xff);
}
inline void store_be32(std::byte* p, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) p[i] = std::byte((v >> (24 - 8 * i)) & 0xff);
}
inline void store_be64(std::byte* p, std::uint64_t v) {
    store_be32(p, static_cast<std::uint32_t>(v >> 32));
    store_be32(p + 4, static_cast<std::uint32_t>(v));
}
inline void store_be_f32(std::byte* p, float v) { store_be32(p, std::bit_cast<std::uint32_t>(v)); }

// Reverses the bytes of every `sample_size`-byte sample (1 = no-op).
void swap_samples(std::span<std::byte> data, std::size_t sample_size);

// Converts between host order and little/big endian in place (no-op when equal).
inline void host_to_little(std::span<std::byte> d, std::size_t s) { if (!host_is_little) swap_samples(d, s); }
inline void little_to_host(std::span<std::byte> d, std::size_t s) { if (!host_is_little) swap_samples(d, s); }
inline void host_to_big(std::span<std::byte> d, std::size_t s) { if (host_is_little) swap_samples(d, s); }
inline void big_to_host(std::span<std::byte> d, std::size_t s) { if (host_is_little) swap_samples(d, s); }

}  // namespace volio::endian
