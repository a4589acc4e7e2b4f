// The volume as 3-D textures: the texel format of a field (8/16-bit
// normalised or float, one channel or the data colour and t), and its cut into
// bricks when a side exceeds the GL limit or the texture memory budget.
// Internal header.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/field.h"
#include "volio/volume.h"

namespace volio::render {

// How a field becomes texels: t = clamp(texel * raw_scale + raw_offset, 0, 1)
// with the texel normalised to [0, 1] (8 and 16 bits) or the float itself.
struct TexelFormat {
    int type = 0;      // VOLIO_GL_U8, _U16 or _F32
    int channels = 1;  // 1: the scalar; 4: the data colour (RGB) and the scalar (A)
    double raw_scale = 1, raw_offset = 0;
    bool needs_values = false;  // the texels come from the field's t (and rgb)
    std::size_t bytes_per_voxel() const;
};
TexelFormat texel_format(const Volume& v, const Field& f);

// Bricks overlap by one voxel, so that each one's trilinear samples inside its
// voxel-centre box are the whole volume's.
struct Brick {
    std::array<int, 3> lo{}, hi{};  // voxel range, both included
    std::array<int, 3> index{};     // place in the grid of bricks
    std::array<int, 3> dims() const { return {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1}; }
};
struct BrickGrid {
    std::array<int, 3> count{1, 1, 1};
    std::vector<Brick> bricks;  // x fastest
    std::size_t max_brick_bytes = 0;
};
// Bricks of at most `max_side` voxels a side (>= 2), each within
// `budget` bytes at `bytes_per_voxel` (0: no budget), the fewest that fit.
BrickGrid make_bricks(const std::array<int, 3>& n, int max_side, std::size_t bytes_per_voxel, std::uint64_t budget);

// The texels of one brick in `format` (x fastest, channels interleaved).
void brick_texels(const Volume& v, const Field& f, const TexelFormat& format, const Brick& b,
                  std::vector<std::byte>& out);

}  // namespace volio::render
