// Every reader on every input: each registered format that can read is forced
// onto the input, then the input is sniffed. Slower than the per-format targets
// (DICOM and OpenImageIO see every input) but the one that finds a reader
// misbehaving on another format's bytes, or a sniffer claiming what its reader
// then mishandles.
#include <cstddef>
#include <cstdint>
#include <string>

#include "harness.h"
#include "volio/format.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto in = volio::fuzz::bytes(data, size);
    for (const volio::FormatInfo* f : volio::formats())
        if (f->make_reader) volio::fuzz::exercise(in, std::string(f->name));
    volio::fuzz::exercise(in, "");
    return 0;
}
