// ImageJ's ImageDescription ("ImageJ=1.54f\nimages=60\nchannels=2\nslices=10\n
// frames=3\n..."): how Fiji and tifffile tell z, time and channel pages apart.
// Pages are stored channel fastest, then slice, then frame.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace volio::tiff {

struct ImageJ {
    std::string version;  // the value of "ImageJ="
    std::uint64_t images = 1, channels = 1, slices = 1, frames = 1;
    bool images_given = false, channels_given = false, slices_given = false, frames_given = false;
    std::optional<double> spacing;    // z step, in `unit`
    std::optional<double> finterval;  // seconds per frame
    std::string unit;
    // Every key=value line, in order (the known ones too).
    std::vector<std::pair<std::string, std::string>> pairs;
};

// nullopt when `text` is not an ImageJ description. Bad numbers are ignored
// (as ImageJ does), not errors.
std::optional<ImageJ> parse_imagej(std::string_view text);

// The description volio writes: what ImageJ itself writes for a hyperstack.
std::string imagej_description(std::uint64_t channels, std::uint64_t slices, std::uint64_t frames,
                               double z_spacing, const std::string& unit, double finterval);

}  // namespace volio::tiff
