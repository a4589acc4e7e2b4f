#include "codecs/endian.h"

#include <algorithm>

namespace volio::endian {

void swap_samples(std::span<std::byte> data, std::size_t sample_size) {
    std::byte* p = data.data();
    std::size_t n = data.size() / sample_size;
    switch (sample_size) {
        case 1: return;
        case 2:
            for (std::size_t i = 0; i < n; ++i) {
                std::uint16_t v;
                std::memcpy(&v, p + 2 * i, 2);
                v = __builtin_bswap16(v);
                std::memcpy(p + 2 * i, &v, 2);
            }
            return;
        case 4:
            for (std::size_t i = 0; i < n; ++i) {
                std::uint32_t v;
                std::memcpy(&v, p + 4 * i, 4);
                v = __builtin_bswap32(v);
                std::memcpy(p + 4 * i, &v, 4);
            }
            return;
        case 8:
            for (std::size_t i = 0; i < n; ++i) {
                std::uint64_t v;
                std::memcpy(&v, p + 8 * i, 8);
                v = __builtin_bswap64(v);
                std::memcpy(p + 8 * i, &v, 8);
            }
            return;
        default:
            for (std::size_t i = 0; i < n; ++i) std::reverse(p + i * sample_size, p + (i + 1) * sample_size);
    }
}

}  // namespace volio::endian
