#include "formats/tiff/tiff_imagej.h"

#include <charconv>
#include <cmath>

namespace volio::tiff {

namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\0'))
        s.remove_suffix(1);
    return s;
}

std::optional<std::uint64_t> count(std::string_view v) {
    std::uint64_t n = 0;
    auto r = std::from_chars(v.data(), v.data() + v.size(), n);
    if (r.ec != std::errc{} || r.ptr != v.data() + v.size() || n == 0) return std::nullopt;
    return n;
}

std::optional<double> real(std::string_view v) {
    double d = 0;
    auto r = std::from_chars(v.data(), v.data() + v.size(), d);
    if (r.ec != std::errc{} || r.ptr != v.data() + v.size() || !std::isfinite(d) || d <= 0) return std::nullopt;
    return d;
}

std::string number(double d) {
    char b[32];
    auto r = std::to_chars(b, b + sizeof b, d);  // shortest form that reads back exactly
    return std::string(b, r.ptr);
}

}  // namespace

std::optional<ImageJ> parse_imagej(std::string_view text) {
    if (text.substr(0, 7) != "ImageJ=") return std::nullopt;
    ImageJ ij;
    constexpr std::size_t kMaxLines = 4096;
    std::size_t lines = 0;
    while (!text.empty() && lines++ < kMaxLines) {
        auto nl = text.find('\n');
        std::string_view line = text.substr(0, nl);
        text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
        auto eq = line.find('=');
        if (eq == std::string_view::npos) continue;
        std::string_view key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
        if (key.empty()) continue;
        ij.pairs.emplace_back(std::string(key), std::string(value));
        auto take = [&](std::uint64_t& field, bool& given) {
            if (auto n = count(value)) {
                field = *n;
                given = true;
            }
        };
        if (key == "ImageJ") ij.version = value;
        else if (key == "images") take(ij.images, ij.images_given);
        else if (key == "channels") take(ij.channels, ij.channels_given);
        else if (key == "slices") take(ij.slices, ij.slices_given);
        else if (key == "frames") take(ij.frames, ij.frames_given);
        else if (key == "spacing") ij.spacing = real(value);
        else if (key == "finterval") ij.finterval = real(value);
        else if (key == "unit") ij.unit = value;
    }
    return ij;
}

std::string imagej_description(std::uint64_t channels, std::uint64_t slices, std::uint64_t frames,
                               double z_spacing, const std::string& unit, double finterval) {
    std::string d = "ImageJ=1.11a\n";
    d += "images=" + std::to_string(channels * slices * frames) + "\n";
    if (channels > 1) d += "channels=" + std::to_string(channels) + "\n";
    if (slices > 1) d += "slices=" + std::to_string(slices) + "\n";
    if (frames > 1) d += "frames=" + std::to_string(frames) + "\n";
    if (channels > 1 || frames > 1) d += "hyperstack=true\n";
    if (channels > 1) d += "mode=composite\n";
    if (!unit.empty()) d += "unit=" + unit + "\n";
    if (slices > 1) d += "spacing=" + number(z_spacing) + "\n";
    if (frames > 1) d += "finterval=" + number(finterval) + "\n";
    d += "loop=false\n";
    return d;
}

}  // namespace volio::tiff
