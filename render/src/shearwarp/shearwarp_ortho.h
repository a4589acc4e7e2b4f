// Orthographic shear-warp (Lacroute's factorisation) for the standard,
// pre-integrated and MIP modes.
#pragma once

#include "shearwarp_common.h"

namespace volio::render {

Result<Image> render_shearwarp_orthographic(const Options& o, SliceStacks& stacks);
// Its compositing half: the rows `section` picks (all when empty) of
// stacks.intermediate(), the rest zero, and the warp render_shearwarp_orthographic
// applies (without the opaque cut face, which it draws per output pixel).
WarpSetup composite_shearwarp_orthographic(const Options& o, SliceStacks& stacks, const SectionOf& section);

}  // namespace volio::render
