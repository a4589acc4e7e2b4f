// AVF: Virvo's ASCII volume file. A header of `KEYWORD value` pairs, then
// every sample as a decimal number separated by white space.
// spec/AVF.md is the normative description.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "volio/format.h"

namespace volio::avf {

// The header keywords that take a value (upper case; the reader ignores case).
// DATA (ends the header, no value) is not in this list.
constexpr std::array<std::string_view, 16> kKeywords{
    "WIDTH", "HEIGHT", "SLICES", "FRAMES", "MIN",  "MAX",  "XDIST", "YDIST",
    "ZDIST", "XPOS",   "YPOS",   "ZPOS",   "TIME", "BPC",  "CHANNELS", "FORMAT"};

// The longest token (keyword or number) the reader accepts, in bytes.
constexpr std::size_t kMaxToken = 4096;

// Character classes of the tokenizer: token byte, separator (white space and
// '='), or '#' (a comment to the end of the line).
enum CharClass : unsigned char { kToken = 0, kSeparator = 1, kComment = 2 };

struct CharTable {
    std::array<unsigned char, 256> c{};
    constexpr CharTable() {
        for (auto& x : c) x = kToken;
        for (unsigned char s : {' ', '\t', '\n', '\r', '\v', '\f', '='}) c[s] = kSeparator;
        c[static_cast<unsigned char>('#')] = kComment;
    }
    constexpr unsigned char operator[](char ch) const { return c[static_cast<unsigned char>(ch)]; }
};
inline constexpr CharTable kClass{};

int sniff(std::span<const std::byte> head, std::uint64_t size);
std::unique_ptr<Reader> make_reader();
std::unique_ptr<Writer> make_writer();

}  // namespace volio::avf
