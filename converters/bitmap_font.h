// A tiny built-in 5x7 bitmap font for the labels of contact sheets (no font
// files, no dependency). Upper-case letters, digits and common punctuation;
// lower-case letters are drawn as capitals, any other byte as '?'.
#pragma once

#include <cstdint>
#include <string_view>

#include "image_out.h"

namespace volio::cli {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;

// The 7 rows of the glyph for `c`, bit 4 the leftmost pixel.
const std::uint8_t* glyph(char c);
// Width in pixels of `text` (kGlyphAdvance per character, no trailing gap).
int text_width(std::string_view text);
// Draws `text` with its top-left corner at (x, y); pixels outside are clipped.
void draw_text(Rgb8& img, int x, int y, std::string_view text, std::uint8_t grey = 255);

}  // namespace volio::cli
