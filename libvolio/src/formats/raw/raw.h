// Raw: headerless voxels. The writer dumps the model's layout (little-endian);
// the reader takes a stated layout (the `raw` reader option, `--raw`) or guesses
// one from the file size as Virvo's automatic detection does. spec/raw.md.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "volio/format.h"

namespace volio::raw {

struct Layout {
    std::array<std::uint64_t, 3> dims{0, 0, 0};
    std::uint64_t frames = 1;
    SampleType type = SampleType::u8;
    std::uint64_t channels = 1;
    bool big_endian = false;
    std::uint64_t skip = 0;  // header bytes before the voxels

    // "128x128x84:uint8:skip62" (what parse_layout() reads back).
    std::string text() const;
};

// WxHxD[xT]:TYPE[:cN][:big|little][:skipN]; the parts after TYPE in any order.
Result<Layout> parse_layout(std::string_view spec);

struct Guess {
    Layout layout;
    double confidence = 0;  // 0..1
    std::string why;        // "a cube of 32^3 1-byte voxels"
    std::vector<std::string> others;  // runners-up, as layout texts
};

// Dims and sample size from the byte count alone; an error when nothing fits.
Result<Guess> guess_layout(std::uint64_t size, const std::string& file);
// "high" (>= 0.8), "medium" (>= 0.5) or "low".
const char* confidence_word(double c);
// Below this a guess is not used: the reader refuses it and names --raw.
constexpr double kLeastConfidence = 0.5;

std::unique_ptr<Reader> make_reader();

}  // namespace volio::raw
