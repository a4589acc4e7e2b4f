// Perspective shear-warp (issue 4, item 1c): called by the Renderer when
// Options::camera.distance is set and the mode is shearwarp or preintegrated.
#pragma once

#include "shearwarp_common.h"

namespace volio::render {

Result<Image> render_shearwarp_perspective(const Volume& v, const Options& o, SliceStacks& stacks);

}  // namespace volio::render
