// The raw reader: an input's first line, when it has one within 64 bytes, is
// the layout (`--raw WxHxD[xT]:TYPE[:cN][:big|little][:skipN]`, so the layout
// parser is fuzzed too) and the rest the file; without one the reader guesses
// from the size alone, as `volio info file.raw` does.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "formats/raw/raw.h"
#include "harness.h"

namespace {

// The writer dumps the voxels with no header: reading them back needs their
// layout, as `volio convert out.raw` would state it.
volio::FormatOptions layout_of(const volio::Spec& s) {
    volio::raw::Layout l;
    l.dims = {s.dims[0], s.dims[1], s.dims[2]};
    l.frames = s.frames;
    l.type = s.type;
    l.channels = s.channel_count();
    return {{"raw", l.text()}};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto* nl = static_cast<const std::uint8_t*>(std::memchr(data, '\n', size < 64 ? size : 64));
    if (nl == nullptr) {
        volio::fuzz::exercise(volio::fuzz::bytes(data, size), "raw", {}, layout_of);
        return 0;
    }
    const std::size_t line = static_cast<std::size_t>(nl - data);
    volio::FormatOptions options;
    options.emplace_back("raw", std::string(reinterpret_cast<const char*>(data), line));
    volio::fuzz::exercise(volio::fuzz::bytes(nl + 1, size - line - 1), "raw", options, layout_of);
    return 0;
}
