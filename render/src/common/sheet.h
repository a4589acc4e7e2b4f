// 2-D volumes (one axis of one voxel): every mode draws the sheet as the image
// it is (spec/render.md "2-D volumes"). A box of no thickness holds no ray
// segment of positive length, so opacity per unit length would make it empty.
#pragma once

#include <vector>

#include "field.h"
#include "tf_table.h"
#include "thread_pool.h"
#include "volio/render.h"

namespace volio::render {

// Where a pixel's ray pierces the sheet (the plane of `flat`) inside the drawn
// box and on the kept side of the clip plane: the bilinear scalar classified
// with the transfer function's opacity over its largest opacity,
// (c * a / a_max, a / a_max); the data colour for colour volumes. `f.t` must be filled.
Result<Image> render_sheet(const Field& f, int flat, const TfTable& fine, const Options& o, ThreadPool& pool,
                           std::vector<float> pixels);

}  // namespace volio::render
