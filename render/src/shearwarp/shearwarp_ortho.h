// Orthographic shear-warp (Lacroute's factorisation) for the standard,
// pre-integrated and MIP modes.
#pragma once

#include "shearwarp_common.h"

namespace volio::render {

Result<Image> render_shearwarp_orthographic(const Options& o, SliceStacks& stacks);

}  // namespace volio::render
