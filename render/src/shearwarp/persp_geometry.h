// Perspective shear-warp geometry (Lacroute's §3.2 factorisation, in the
// conventions of spec/render.md): the eye in object space, the principal axis,
// the slices in front of the eye, each slice's scale and shear onto the
// intermediate image, the intermediate image's extent and pitch, and the
// projective warp from the output image back onto the intermediate image.
//
// Coordinates. "Index" coordinates are voxel indices (voxel (i,j,k) at (i,j,k),
// the volume's domain is [0,n-1] on each axis). The principal axis c and the two
// others a, b form a cyclic permutation (c = x: (y,z,x); c = y: (z,x,y); c = z:
// (x,y,z)). A ray from the eye e is described by its slopes (p, q): moving one
// index unit along c, in the direction the rays travel, moves it p along a and
// q along b. A slice k lies at depth delta_k = sigma * (k - e_c) in front of the
// eye and maps index (i, j) to slopes ((i - e_a) / delta_k, (j - e_b) / delta_k):
// a uniform scale about the eye's foot point plus a shift, the same for every
// voxel of the slice. The intermediate image is a regular grid over slopes.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "volio/render.h"
#include "volio/volume.h"

namespace volio::render::persp {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<std::array<double, 3>, 3>;  // row-major

// The camera of spec/render.md in world units (mm).
struct CameraFrame {
    Vec3 eye;    // D * d
    Vec3 d;      // origin -> eye, unit
    Vec3 right;  // image right
    Vec3 up;     // image up
};
CameraFrame camera_frame(const Camera& camera);

// World position (mm) of index coordinates and back (the volume centred at the origin).
Vec3 index_to_world(const Spec& spec, const Vec3& index);
Vec3 world_to_index(const Spec& spec, const Vec3& world);

// The axes (a, b, c) for principal axis c.
std::array<int, 3> axis_permutation(int principal);

// The axis along which a direction (world units) advances most in voxels:
// argmax |dir_i / spacing_i|; ties go to the higher axis (z, then y), as in
// Virvo's perspective vote.
int principal_axis(const Vec3& dir_world, const std::array<double, 3>& spacing);

// Everything the perspective shear factorisation derives from the camera.
struct Factorization {
    int principal = 2;             // c
    std::array<int, 3> perm{0, 1, 2};
    Vec3 eye{};                    // eye in permuted index coordinates (e_a, e_b, e_c)
    int sigma = -1;                // rays advance along +c (1) or -c (-1)
    std::array<double, 3> dims{};  // permuted sizes (n_a, n_b, n_c)
    std::array<double, 3> spacing{};  // permuted spacings (mm)
    // The drawn box (permuted index coordinates): the volume's domain
    // [0, n - 1], cut to the detail probe when there is one.
    std::array<double, 3> lo{}, hi{};
    bool empty_box() const { return !(lo[0] <= hi[0] && lo[1] <= hi[1] && lo[2] <= hi[2]); }
};
Factorization factorize(const Spec& spec, const Camera& camera,
                        const std::optional<Probe>& probe = std::nullopt);

// The slices in front of the eye, front to back: k = first, first + step, ...
// (count slices). A slice is drawn when it lies in the drawn box and its depth
// exceeds `near_depth` (index units along c); count == 0 when the whole
// volume is behind the near plane.
struct SliceRange {
    int first = 0, step = 1, count = 0;
    int at(int n) const { return first + n * step; }
};
SliceRange visible_slices(const Factorization& f, double near_depth);
double slice_depth(const Factorization& f, int k);
std::vector<double> slice_depths(const Factorization& f, const SliceRange& slices);  // of slices.at(0 ..)

// The length along c (index units) of the ray segment a slice stands for: the
// unit cell around it, cut to the drawn box [lo_c, hi_c] and to depths
// beyond the near plane (the trapezoid rule's half cells at the faces). The
// front visible slice also stands for the stretch from the near plane (or the
// front face) to its cell, so that nothing between the eye and it is lost.
double slice_segment(const Factorization& f, int k, double near_depth, bool front = false);
// The same segment as depths [lo, hi] (lo >= hi: empty).
struct DepthRange {
    double lo = 0, hi = 0;
};
DepthRange slice_cell(const Factorization& f, int k, double near_depth, bool front = false);

// The depths [lo, hi] at which the ray of slopes (p, q) lies inside the drawn
// box and beyond the near plane (lo >= hi: it misses).
DepthRange ray_in_box(const Factorization& f, double p, double q, double near_depth);

// The clip plane in permuted index coordinates. Along the ray of slopes (p, q)
// its side function is g(depth) = g0 + depth * (ga p + gb q + gc): linear, so
// each ray keeps one interval of depths (g <= 0 is kept, as in the reference).
struct ClipIndex {
    double g0 = 0, ga = 0, gb = 0, gc = 0;
    bool opaque = false;
    // Kept depths of the ray: [lo, hi] (infinite ends when unbounded; lo > hi:
    // none). `enters` when the ray crosses from the removed side into the kept
    // side (at lo): where the opaque face is drawn.
    DepthRange kept(double p, double q, bool* enters = nullptr) const;
};
ClipIndex clip_index(const Factorization& f, const ClipPlane& clip);

// Intermediate image: pixel (u, v), integers at the pixel centres, sits at
// slopes (p0 + u * pitch, q0 + v * pitch).
struct IntermediateGrid {
    double p0 = 0, q0 = 0, pitch = 1;
    int width = 0, height = 0;
    bool empty() const { return width <= 0 || height <= 0; }
};

// Slice k's mapping from intermediate pixels to its index coordinates:
// i = offset_a + scale * u, j = offset_b + scale * v. scale > 1: the slice
// shrinks on the intermediate image (several voxels per pixel); < 1: it grows.
struct SliceMap {
    double offset_a = 0, offset_b = 0, scale = 1;
};
SliceMap slice_map(const Factorization& f, const IntermediateGrid& g, int k);

// Output pixel (col, row) -> homogeneous slopes (X, Y, Z): p = X / Z, q = Y / Z;
// Z <= 0: the pixel's ray never advances into the slices.
Mat3 pixel_to_slopes(const Factorization& f, const Spec& spec, const Camera& camera, int width,
                     int height);
// The same onto intermediate pixel coordinates: u = X / Z, v = Y / Z.
Mat3 warp_matrix(const Mat3& pixel_to_slope, const IntermediateGrid& g);
Vec3 apply(const Mat3& m, double x, double y);

// The slope distance between neighbouring output pixels, the smallest over the
// image's corners and centre (0 when no such pixel sees the slices).
double output_pixel_pitch(const Mat3& pixel_to_slope, int width, int height);

// Sizing: the pitch is the coarser of the output pixel pitch and the pitch at
// which the farthest visible slice maps one voxel to one pixel, divided by
// `quality`; the extent is the projection of the visible slices cut to the
// output image's frustum, plus one pixel. Sides are capped at `max_side`
// pixels (the pitch grows to fit). Empty when nothing visible is in view.
IntermediateGrid intermediate_grid(const Factorization& f, const SliceRange& slices,
                                   const Mat3& pixel_to_slope, int width, int height,
                                   double quality, int max_side = 4096);

}  // namespace volio::render::persp
