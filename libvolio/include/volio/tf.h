// Transfer functions: the seed's editor model and Virvo's widgets in one.
//
// A transfer function maps a channel value x, in the channel's mapped units
// (by default the integer range of the sample type onto [0, 1]; float data:
// its value range), to colour and opacity:
//   colour  = the own colour of the widgets whose extent holds x (component-wise
//             maximum), else the colour pins interpolated (RGB or HSV), else white;
//   opacity = the maximum over the opacity widgets, 0 where a blank holds x.
// A transfer function may instead be a lookup table (XVF type 0): then `table`
// holds its RGBA bytes and the widgets are ignored.
// Parameters are float32, as in every file that stores them (XVF pins, .vtf),
// so that a transfer function survives any round trip exactly.
// spec/TF.md is the normative description (and the binary pin encoding).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace volio {

struct Rgb {
    float r = 1.0f, g = 1.0f, b = 1.0f;
    bool operator==(const Rgb&) const = default;
};

struct ColorPin {
    float pos = 0.0;
    Rgb color;
    bool operator==(const ColorPin&) const = default;
};

// Trapezoid: 0 outside [pos - bottom/2, pos + bottom/2], `opacity` on the
// plateau [pos - top/2, pos + top/2], linear on the flanks (top = 0: a peak).
struct Peak {
    float pos = 0.5, top = 0.0, bottom = 0.2;
    float opacity = 1.0f;
    std::optional<Rgb> color;  // own colour over the whole bottom extent
    bool operator==(const Peak&) const = default;
};

// Ramp: linear from 0 at pos - width/2 to `opacity` at pos + width/2
// (ascending; mirrored when descending), constant beyond both ends.
struct Ramp {
    float pos = 0.5, width = 1.0;
    bool ascending = true;
    float opacity = 1.0f;
    bool operator==(const Ramp&) const = default;
};

// Gaussian bell on [pos - width/2, pos + width/2], sigma = width / 5:
// min(peak * exp(-(x-pos)^2 / (2 sigma^2)), 1). `peak` may exceed 1 (Virvo's
// bells do: their height depends on their width), the result is clamped.
struct Bell {
    float pos = 0.5, width = 0.2;
    float peak = 1.0f;
    std::optional<Rgb> color;
    bool operator==(const Bell&) const = default;
};

// Blank: forces opacity 0 on [pos - width/2, pos + width/2]; dominates everything.
struct Blank {
    float pos = 0.5, width = 0.1;
    bool operator==(const Blank&) const = default;
};

// Piecewise linear through points (x relative to pos, opacity) sorted by x,
// with implicit 0 at both edges of [pos - width/2, pos + width/2]; nothing outside.
struct Custom {
    struct Point {
        float x = 0.0;
        float opacity = 0.0f;
        bool operator==(const Point&) const = default;
    };
    float pos = 0.5, width = 1.0;
    std::vector<Point> points;
    bool operator==(const Custom&) const = default;
};

using Widget = std::variant<Peak, Ramp, Bell, Blank, Custom>;

struct NamedWidget {
    std::string name;
    Widget widget;
    bool operator==(const NamedWidget&) const = default;
};

enum class ColorSpace : std::uint8_t { rgb, hsv };

struct TransferFunction {
    std::string name;
    std::vector<ColorPin> colors;
    ColorSpace interpolation = ColorSpace::rgb;
    std::uint32_t discrete_colors = 0;  // n > 0: n bands of constant colour
    std::vector<NamedWidget> widgets;
    // A lookup table instead of widgets: 4 * N bytes, RGBA interleaved, entry i
    // for x = lo + i/(N-1) * (hi - lo) over the channel's mapped range.
    std::vector<std::uint8_t> table;
    bool operator==(const TransferFunction&) const = default;

    bool is_table() const { return !table.empty(); }
    std::size_t table_entries() const { return table.size() / 4; }
};

struct Rgba {
    float r = 0, g = 0, b = 0, a = 0;
};

// Colour and opacity at x (mapped units); `lo`/`hi` is the mapped range, used
// for lookup tables and for the discrete-colour bands.
Rgba evaluate(const TransferFunction& tf, double x, double lo = 0.0, double hi = 1.0);

// RGBA8 lookup table of `entries` entries over [lo, hi], both ends included,
// each component rounded to nearest (not truncated as in Virvo).
std::vector<std::uint8_t> bake(const TransferFunction& tf, std::size_t entries, double lo = 0.0,
                               double hi = 1.0);

// Virvo's bell height for a width (its Gaussian is normalised, times 0.1).
float virvo_bell_peak(float virvo_opacity, float width);
float virvo_bell_opacity(float peak, float width);

}  // namespace volio
