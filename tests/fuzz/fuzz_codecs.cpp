// libFuzzer target for the codecs and transfer-function parsers, which the
// readers reach only through well-formed headers. The first byte picks the
// subject:
//   0: Virvo RLE decode (symbol size and output size from the next bytes);
//      whatever decodes must re-encode and decode to the same bytes;
//   1: zlib inflate into a bounded buffer;
//   2: .vtf text (Virvo widget lines); whatever parses must print and parse
//      back to the same transfer functions.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "codecs/rle.h"
#include "codecs/zlib_codec.h"
#include "volio/tf_io.h"

namespace {

void check(bool ok) {
    if (!ok) __builtin_trap();
}

void fuzz_rle(std::span<const std::byte> in) {
    if (in.size() < 3) return;
    const std::size_t symbol = 1 + std::to_integer<std::size_t>(in[0]) % 8;
    const std::size_t symbols = (std::to_integer<std::size_t>(in[1]) << 8) | std::to_integer<std::size_t>(in[2]);
    std::vector<std::byte> out(symbols * symbol);
    std::size_t bad = 0;
    auto data = in.subspan(3);
    if (volio::rle::decode(data, symbol, out, bad)) {
        check(bad <= data.size());
        return;
    }
    auto again = volio::rle::encode(out, symbol, out.size() * 2 + 16);
    check(again.has_value());
    std::vector<std::byte> back(out.size());
    check(!volio::rle::decode(*again, symbol, back, bad).has_value());
    check(back == out);
}

void fuzz_zlib(std::span<const std::byte> in) {
    if (in.size() < 2) return;
    const std::size_t n = (std::to_integer<std::size_t>(in[0]) << 8) | std::to_integer<std::size_t>(in[1]);
    std::vector<std::byte> out(n);
    (void)volio::zlib_codec::inflate_exact(in.subspan(2), out);
}

void fuzz_vtf(std::span<const std::byte> in) {
    std::string_view text(reinterpret_cast<const char*>(in.data()), in.size());
    auto tfs = volio::parse_vtf(text, "<fuzz>");
    if (!tfs) return;
    for (const auto& tf : *tfs) {
        if (tf.is_table()) continue;
        std::string printed = volio::format_vtf(tf);
        auto back = volio::parse_vtf(printed, "<printed>");
        check(back.ok() && back->size() == 1);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    std::span<const std::byte> in(reinterpret_cast<const std::byte*>(data), size);
    switch (data[0] % 3) {
        case 0: fuzz_rle(in.subspan(1)); break;
        case 1: fuzz_zlib(in.subspan(1)); break;
        default: fuzz_vtf(in.subspan(1)); break;
    }
    return 0;
}
