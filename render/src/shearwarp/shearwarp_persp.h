// Perspective shear-warp (issue 4): called by the Renderer when
// Options::camera.distance is set and the mode is shearwarp, preintegrated or mip.
#pragma once

#include "shearwarp_common.h"

namespace volio::render {

Result<Image> render_shearwarp_perspective(const Volume& v, const Options& o, SliceStacks& stacks);
// Its compositing half (persp::composite_perspective): the rows `section` picks
// of stacks.intermediate(), and the warp.
Result<WarpSetup> composite_shearwarp_perspective(const Volume& v, const Options& o, SliceStacks& stacks,
                                                  const SectionOf& section);

}  // namespace volio::render
