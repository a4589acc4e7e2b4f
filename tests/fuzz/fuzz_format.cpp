// One reader's target: built once per format with VOLIO_FUZZ_FORMAT naming it
// (tests/fuzz/targets.cmake), so each input reaches that reader alone, forced,
// then through sniffing, which must agree with it or refuse.
#include <cstddef>
#include <cstdint>

#include "harness.h"

#ifndef VOLIO_FUZZ_FORMAT
#error "VOLIO_FUZZ_FORMAT names the reader this target drives"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto in = volio::fuzz::bytes(data, size);
    volio::fuzz::exercise(in, VOLIO_FUZZ_FORMAT);
    return 0;
}
