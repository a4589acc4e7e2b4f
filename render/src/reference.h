// The reference integrator: float64, post-classified trilinear ray marching
// (midpoint rule), orthographic and perspective. Slow on purpose.
#pragma once

#include "field.h"
#include "tf_table.h"
#include "thread_pool.h"
#include "volio/render.h"

namespace volio::render {

// `fine` is the transfer function sampled densely (linear between entries).
Result<Image> render_reference(const Field& f, const TfTable& fine, const Options& o, ThreadPool& pool,
                               bool mip);

}  // namespace volio::render
