// The scalar field every mode renders: one channel of one time step, mapped
// onto the transfer function's domain [0, 1], plus RGB from the data for
// colour volumes. Built once per (frame, channel) and shared by all modes.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "volio/error.h"
#include "volio/volume.h"

namespace volio::render {

struct Field {
    std::array<int, 3> n{};         // voxels per axis (x, y, z)
    std::array<double, 3> s{};      // spacing, mm
    double d0 = 1;                  // the smallest spacing: the TF's opacity unit length
    double lo = 0, hi = 1;          // the TF domain in mapped units (t = 0 .. 1)
    // Stored sample -> t = (sample - raw_lo) * raw_inv, clamped: over the type's
    // range (integers up to 8 bits), the frame's data (wider integers whose
    // samples differ) or the channel's value range (floats).
    double raw_lo = 0, raw_inv = 1;
    // The channel's whole mapped range (= lo, hi unless t spans the data): where
    // a lookup-table TF and discrete colour bands lie.
    double dom_lo = 0, dom_hi = 1;
    std::vector<float> t;           // normalised scalar per voxel, x fastest; finite, in [0, 1]
                                    // (empty until fill_values(): the classification of 8-bit
                                    // data reads the bytes)
    bool data_colour = false;       // 3+ channels: colour from channels 0..2
    std::vector<float> rgb;         // 3 per voxel when data_colour, each in [0, 1]
    std::uint64_t frame = 0;
    unsigned channel = 0;
    // 8-bit data: t takes only the values i / 255 (classification can use a table per value).
    bool eight_bit = false;
    const std::uint8_t* bytes = nullptr;  // 8-bit data: the channel's first byte, `byte_stride` apart
    std::size_t byte_stride = 1;
    std::array<float, 256> t_of_byte{};   // 8-bit data: t of each byte value

    std::size_t index(int i, int j, int k) const {
        return (static_cast<std::size_t>(k) * n[1] + j) * n[0] + i;
    }
    // World position (mm) of a voxel coordinate along axis `ax` (centred convention).
    double world(int ax, double q) const { return (q - (n[ax] - 1) * 0.5) * s[ax]; }
    double voxel(int ax, double w) const { return w / s[ax] + (n[ax] - 1) * 0.5; }
};

// With values = false the field holds the geometry and the 8-bit byte view
// only; fill_values() adds t (and rgb) later.
Result<Field> make_field(const Volume& v, std::uint64_t frame, unsigned channel, bool values = true);
void fill_values(const Volume& v, Field& f);

}  // namespace volio::render
