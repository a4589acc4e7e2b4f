// The .vtf transfer-function text (Virvo's widget lines): whatever parses must
// print and parse back to as many transfer functions.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "harness.h"
#include "volio/tf_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using volio::fuzz::check;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto tfs = volio::parse_vtf(text, "<fuzz>");
    if (!tfs) {
        check(!tfs.error().message.empty(), "error without a message");
        return 0;
    }
    for (const auto& tf : *tfs) {
        if (tf.is_table()) continue;
        const std::string printed = volio::format_vtf(tf);
        auto back = volio::parse_vtf(printed, "<printed>");
        check(back.ok() && back->size() == 1, "printed transfer function does not parse");
    }
    return 0;
}
