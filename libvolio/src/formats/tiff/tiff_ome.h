// OME-TIFF's ImageDescription: an OME-XML document whose <Pixels> element
// says how the pages map onto z, channels and time (DimensionOrder, SizeZ/C/T)
// and the physical pixel size (PhysicalSizeX/Y/Z with their units,
// TimeIncrement). Only that element's attributes are read: volio needs the
// geometry, not the document (instrument, annotations ...).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace volio::tiff {

struct OmePixels {
    std::string order = "XYZCT";  // DimensionOrder: the first of Z, C, T after XY varies fastest
    std::uint64_t size_x = 0, size_y = 0, size_z = 1, size_c = 1, size_t = 1;
    // Physical sizes converted to micrometres (OME's default unit); seconds for time.
    std::optional<double> um_x, um_y, um_z;
    std::optional<double> seconds_per_t;
    // Where the document names other files (TiffData FileName / UUID): this
    // file holds only part of the image.
    bool multi_file = false;
};

// nullopt when `text` is not OME-XML with a usable <Pixels> element (sizes
// missing, zero or absurd, an unknown DimensionOrder). Unknown units leave
// that size unset.
std::optional<OmePixels> parse_ome(std::string_view text);

// Page index of (c, z, t) under `order`.
std::uint64_t ome_page(const OmePixels& p, std::uint64_t c, std::uint64_t z, std::uint64_t t);

}  // namespace volio::tiff
