// The geometry of the texture modes: planes cut to boxes as triangles, the
// view-aligned slices of a frame and the order the bricks are drawn in.
// Internal header.
#pragma once

#include <vector>

#include "common/view.h"
#include "texture/bricks.h"

namespace volio::render {

// The polygon where the plane dot(n, x) = c meets the box [lo, hi], as a fan
// of triangles appended to `out`: five floats per vertex (x, y, z, depth, first).
void plane_in_box(const V3& n, double c, const V3& lo, const V3& hi, float depth, float first,
                  std::vector<float>& out);

// The view-aligned slices of a frame: planes perpendicular to the view
// direction at depths z_k = z0 + k delta along -d from the eye (orthographic:
// from the origin's plane), k in [first, last], nearest first; z0 keeps them
// fixed to the volume while the camera turns.
struct SliceSet {
    double delta = 1, z0 = 0;
    long long first = 0, last = -1;
    double offset = 0;  // dot(-d, eye): depth z is the plane dot(-d, x) = z + offset
    double margin = 0;  // how far a slice's polygon reaches past the box (its rays' reach)
    long long count() const { return last >= first ? last - first + 1 : 0; }
    double depth(long long k) const { return z0 + static_cast<double>(k) * delta; }
};
// The slices over the box [lo, hi] (with one slice distance to spare each side,
// in front of the near plane `near` in perspective).
SliceSet make_slices(const View& view, const V3& lo, const V3& hi, double delta, double near);

// The slices of `s` over the box [lo, hi] (a brick's part of the drawn box),
// each reaching `s.margin` past it, as triangles nearest first.
void slice_triangles(const View& view, const SliceSet& s, const V3& lo, const V3& hi, std::vector<float>& out);

// The bricks front to back along every ray of the view (`eye_voxel`: the eye
// in voxel coordinates, perspective only).
std::vector<int> brick_order(const BrickGrid& g, const View& view, const V3& eye_voxel);

}  // namespace volio::render
