// What every reader target checks on one input (tests/fuzz/harness.cpp): the
// input opens with the named reader (or by sniffing), or fails with an error
// that has a code and a message; whatever opens is read in full, frame by
// frame and by slice ranges that must agree, and what the same format's writer
// accepts must read back bit-exactly. A broken promise traps (a finding).
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "volio/io.h"

namespace volio::fuzz {

// Small limits keep forged headers on the library's own error path instead of
// the fuzzer's out-of-memory kill, and keep every execution cheap: the largest
// volume an input may decode to is 1 MiB (RLE and gzip still expand a 4 KiB
// input that far), so no input pays for megabytes of pages it never fills.
Limits limits();

void check(bool ok, const char* what);

// The reader options that read back what the writer wrote from `spec`; by
// default none (a format whose header says it all).
using ReadbackOptions = std::function<FormatOptions(const Spec& spec)>;

// `format` empty: sniff (the memory source has no name, so no extension).
void exercise(std::span<const std::byte> data, const std::string& format,
              const FormatOptions& options = {}, const ReadbackOptions& readback = {});

// The input as bytes, and the input less its first `n` bytes (option selectors).
std::span<const std::byte> bytes(const std::uint8_t* data, std::size_t size);

}  // namespace volio::fuzz
