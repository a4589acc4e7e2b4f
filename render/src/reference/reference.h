// The reference integrator: float64, post-classified trilinear ray marching
// (midpoint rule), orthographic and perspective. Slow on purpose.
#pragma once

#include <vector>

#include "common/field.h"
#include "common/tf_table.h"
#include "common/thread_pool.h"
#include "volio/render.h"

namespace volio::render {

// `fine` is the transfer function sampled densely (linear between entries);
// `pixels` the memory the image takes (the caller's, reused between frames).
Result<Image> render_reference(const Field& f, const TfTable& fine, const Options& o, ThreadPool& pool,
                               bool mip, std::vector<float> pixels = {});

}  // namespace volio::render
