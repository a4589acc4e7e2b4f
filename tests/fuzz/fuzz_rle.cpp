// Virvo's RLE codec: the first byte picks the symbol size (1..8), the next two
// the decoded size in symbols; the rest is encoded data. Whatever decodes must
// encode and decode back to the same bytes.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "codecs/rle.h"
#include "harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using volio::fuzz::check;
    if (size < 3) return 0;
    const std::size_t symbol = 1 + data[0] % 8;
    const std::size_t symbols = (std::size_t{data[1]} << 8) | data[2];
    std::vector<std::byte> out(symbols * symbol);
    std::size_t bad = 0;
    const auto in = volio::fuzz::bytes(data + 3, size - 3);
    if (volio::rle::decode(in, symbol, out, bad)) {
        check(bad <= in.size(), "error offset past the input");
        return 0;
    }
    auto again = volio::rle::encode(out, symbol, out.size() * 2 + 16);
    check(again.has_value(), "decoded bytes do not encode");
    std::vector<std::byte> back(out.size());
    check(!volio::rle::decode(*again, symbol, back, bad).has_value(), "encoded bytes do not decode");
    check(back == out, "RLE round trip changed the bytes");
    return 0;
}
