// Rays against the drawn box and the clip plane, and the clip plane's opaque
// cut face drawn per output pixel. One definition for the reference integrator
// and the orthographic shear-warps, so that all of them cut and draw the face
// alike (spec/render.md, "Clip plane").
#pragma once

#include <limits>
#include <optional>

#include "field.h"
#include "tf_table.h"
#include "thread_pool.h"
#include "view.h"
#include "volio/render.h"

namespace volio::render {

// The domain: the box of voxel centres (world mm), cut to the probe.
void drawn_box(const Field& f, const Options& o, V3& lo, V3& hi);

// The drawn part [t0, t1] of the ray of pixel (c, row): inside the box and on
// the kept side of the clip plane (dot(n, x) <= offset). `face` is where the ray
// enters the kept side through the plane inside the box (-inf: it does not).
struct RaySpan {
    V3 org{}, dir{};
    double t0 = 0, t1 = -std::numeric_limits<double>::infinity();
    double face = -std::numeric_limits<double>::infinity();
    bool drawn() const { return t1 > t0; }
};
RaySpan ray_span(const View& view, double c, double row, const V3& lo, const V3& hi,
                 const std::optional<ClipPlane>& clip);

// Trilinear t (and the data colour into rgb, when the field has one) at voxel
// coordinate q, clamped into the box. `f.t` must be filled.
double trilinear(const Field& f, const double q[3], double rgb[3]);

// The opaque cut face: every pixel whose ray enters the kept side through the
// plane inside the box, where the transfer function's opacity at the
// crossing's trilinear scalar is > 0, becomes that colour with opacity 1
// (nothing before the crossing is drawn, nothing behind it shows).
void draw_cut_face(const Field& f, const TfTable& fine, const View& view, const Options& o, Image& img,
                   ThreadPool& pool);

}  // namespace volio::render
