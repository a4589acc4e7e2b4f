// Perspective shear-warp (issue 4): called by the Renderer when
// Options::camera.distance is set and the mode is shearwarp, preintegrated or mip.
#pragma once

#include "shearwarp_common.h"

namespace volio::render {

Result<Image> render_shearwarp_perspective(const Volume& v, const Options& o, SliceStacks& stacks);

}  // namespace volio::render
