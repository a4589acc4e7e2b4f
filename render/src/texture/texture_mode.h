// The texture modes (spec/render.md "Texture modes"): view-aligned slices
// through the volume as 3-D textures, drawn by OpenGL through the GL plugin
// (texture/gl_plugin.h), and the GL warp of the shear-warp's intermediate
// image. Entry points of the mode table (modes.h). Internal header.
#pragma once

#include <array>

#include "common/warp.h"
#include "shearwarp/shearwarp_common.h"

namespace volio::render {

Result<Image> draw_texture(const Volume& v, const Options& o, SliceStacks& st);
Result<Image> draw_texture_preint(const Volume& v, const Options& o, SliceStacks& st);
Result<Image> draw_texture_mip(const Volume& v, const Options& o, SliceStacks& st);

// warp() of common/warp.h by OpenGL (one textured quad, bilinear, no footprint
// rule at silhouettes): `out` sized already.
Status gl_warp(const Intermediate& im, const std::array<double, 9>& m, Image& out);

}  // namespace volio::render
