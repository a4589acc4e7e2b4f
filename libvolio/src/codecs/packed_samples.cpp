#include "codecs/packed_samples.h"

#include <bit>
#include <cstring>

namespace volio::packed {

void unpack_bits(const std::byte* src, std::size_t n, unsigned bits, std::byte* dst) {
    const std::uint32_t mask = (std::uint32_t{1} << bits) - 1;
    std::uint32_t acc = 0;  // the bits read and not yet taken: the low `have` of them
    unsigned have = 0;
    for (std::size_t i = 0; i < n; ++i) {
        while (have < bits) {
            acc = (acc << 8) | std::to_integer<std::uint32_t>(*src++);
            have += 8;
        }
        have -= bits;
        const std::uint32_t v = (acc >> have) & mask;
        acc &= (std::uint32_t{1} << have) - 1;
        if (bits <= 8) {
            dst[i] = static_cast<std::byte>(v);
        } else {
            const auto s = static_cast<std::uint16_t>(v);
            std::memcpy(dst + 2 * i, &s, 2);
        }
    }
}

float half_to_float(std::uint16_t h) {
    const std::uint32_t sign = std::uint32_t{h & 0x8000u} << 16;
    const std::uint32_t exp = (h >> 10) & 0x1fu;
    std::uint32_t man = h & 0x3ffu;
    std::uint32_t f = sign;
    if (exp == 0x1f) {
        f |= 0x7f800000u | (man << 13);  // infinity, or NaN with its payload
    } else if (exp != 0) {
        f |= ((exp + 112) << 23) | (man << 13);  // rebias 15 -> 127
    } else if (man != 0) {
        // Subnormal: man * 2^-24, normalised into float's range.
        std::uint32_t e = 113;
        while (!(man & 0x400u)) {
            man <<= 1;
            --e;
        }
        f |= (e << 23) | ((man & 0x3ffu) << 13);
    }
    return std::bit_cast<float>(f);
}

void halves_to_floats(const std::byte* src, std::size_t n, std::byte* dst) {
    // Backwards, so that dst may start where src does (each float is wider).
    for (std::size_t i = n; i-- > 0;) {
        std::uint16_t h;
        std::memcpy(&h, src + 2 * i, 2);
        const float f = half_to_float(h);
        std::memcpy(dst + 4 * i, &f, 4);
    }
}

}  // namespace volio::packed
