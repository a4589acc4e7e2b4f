#include "persp_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace volio::render::persp {

namespace {

double radians(double deg) { return deg * std::numbers::pi / 180.0; }

}  // namespace

CameraFrame camera_frame(const Camera& camera) {
    const CameraAxes axes = render::camera_axes(camera);
    CameraFrame f;
    f.d = axes.d;
    f.right = axes.right;
    f.up = axes.up;
    const double dist = camera.distance.value_or(0.0);
    f.eye = {dist * f.d[0], dist * f.d[1], dist * f.d[2]};
    return f;
}

Vec3 index_to_world(const Spec& spec, const Vec3& index) {
    Vec3 w;
    for (int i = 0; i < 3; ++i)
        w[i] = (index[i] - (static_cast<double>(spec.dims[i]) - 1.0) / 2.0) * spec.spacing[i];
    return w;
}

Vec3 world_to_index(const Spec& spec, const Vec3& world) {
    Vec3 o;
    for (int i = 0; i < 3; ++i)
        o[i] = world[i] / spec.spacing[i] + (static_cast<double>(spec.dims[i]) - 1.0) / 2.0;
    return o;
}

std::array<int, 3> axis_permutation(int principal) {
    switch (principal) {
        case 0: return {1, 2, 0};
        case 1: return {2, 0, 1};
        default: return {0, 1, 2};
    }
}

int principal_axis(const Vec3& dir_world, const std::array<double, 3>& spacing) {
    int best = 0;
    double best_len = -1.0;
    for (int i = 0; i < 3; ++i) {
        const double len = std::abs(dir_world[i] / spacing[i]);
        if (len >= best_len) {
            best = i;
            best_len = len;
        }
    }
    return best;
}

Factorization factorize(const Spec& spec, const Camera& camera, const std::optional<Probe>& probe) {
    const CameraFrame cam = camera_frame(camera);
    // The eye looks at the origin, the volume's centre: the eye-to-volume
    // direction is -d whatever the distance, so the axis switches where the
    // orthographic one does (az 45 for a cube).
    const Vec3 view{-cam.d[0], -cam.d[1], -cam.d[2]};
    Factorization f;
    f.principal = principal_axis(view, spec.spacing);
    f.perm = axis_permutation(f.principal);
    const Vec3 eye = world_to_index(spec, cam.eye);
    for (int i = 0; i < 3; ++i) {
        f.eye[i] = eye[f.perm[i]];
        f.dims[i] = static_cast<double>(spec.dims[f.perm[i]]);
        f.spacing[i] = spec.spacing[f.perm[i]];
    }
    f.sigma = view[f.principal] > 0 ? 1 : -1;
    for (int i = 0; i < 3; ++i) {
        const int axis = f.perm[i];
        f.lo[i] = 0;
        f.hi[i] = f.dims[i] - 1;
        if (probe) {
            const double u = world_to_index(spec, probe->min)[axis], w = world_to_index(spec, probe->max)[axis];
            f.lo[i] = std::max(f.lo[i], std::min(u, w));
            f.hi[i] = std::min(f.hi[i], std::max(u, w));
        }
    }
    return f;
}

double slice_depth(const Factorization& f, int k) { return f.sigma * (k - f.eye[2]); }

SliceRange visible_slices(const Factorization& f, double near_depth) {
    SliceRange r;
    r.step = f.sigma;
    if (f.dims[2] < 1 || f.empty_box()) return r;
    const double k_lo = std::ceil(f.lo[2]), k_hi = std::floor(f.hi[2]);
    // Depth > near  <=>  sigma * (k - e_c) > near; done in double so that a
    // far eye cannot overflow an int.
    if (f.sigma > 0) {
        const double lo = std::floor(f.eye[2] + near_depth) + 1.0;  // first k strictly beyond
        const double first = std::max(k_lo, lo);
        if (first > k_hi) return r;
        r.first = static_cast<int>(first);
        r.count = static_cast<int>(k_hi - first + 1);
    } else {
        const double hi = std::ceil(f.eye[2] - near_depth) - 1.0;
        const double first = std::min(k_hi, hi);
        if (first < k_lo) return r;
        r.first = static_cast<int>(first);
        r.count = static_cast<int>(first - k_lo + 1);
    }
    return r;
}

std::vector<double> slice_depths(const Factorization& f, const SliceRange& slices) {
    std::vector<double> depth(static_cast<std::size_t>(std::max(slices.count, 0)));
    for (int n = 0; n < slices.count; ++n) depth[static_cast<std::size_t>(n)] = slice_depth(f, slices.at(n));
    return depth;
}

DepthRange slice_cell(const Factorization& f, int k, double near_depth, bool front) {
    const double depth = slice_depth(f, k);
    const double d0 = f.sigma * (f.lo[2] - f.eye[2]), d1 = f.sigma * (f.hi[2] - f.eye[2]);
    const double lo = std::max({front ? -std::numeric_limits<double>::infinity() : depth - 0.5,
                                std::min(d0, d1), near_depth});
    const double hi = std::min(depth + 0.5, std::max(d0, d1));
    return {lo, std::max(lo, hi)};
}

double slice_segment(const Factorization& f, int k, double near_depth, bool front) {
    const DepthRange r = slice_cell(f, k, near_depth, front);
    return r.hi - r.lo;
}

DepthRange ray_in_box(const Factorization& f, double p, double q, double near_depth) {
    double lo = near_depth, hi = std::numeric_limits<double>::infinity();
    const double slope[3] = {p, q, static_cast<double>(f.sigma)};
    for (int x = 0; x < 3; ++x) {
        // index = eye + depth * slope must lie in [lo_x, hi_x]
        if (slope[x] == 0) {
            if (!(f.eye[x] >= f.lo[x] && f.eye[x] <= f.hi[x])) return {0, 0};
            continue;
        }
        double a = (f.lo[x] - f.eye[x]) / slope[x], b = (f.hi[x] - f.eye[x]) / slope[x];
        if (a > b) std::swap(a, b);
        lo = std::max(lo, a);
        hi = std::min(hi, b);
    }
    if (!(hi > lo)) return {0, 0};
    return {lo, hi};
}

DepthRange ClipIndex::kept(double p, double q, bool* enters) const {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const double g = ga * p + gb * q + gc;
    if (enters) *enters = false;
    if (g == 0 || !std::isfinite(g0 / g)) {  // parallel to the plane (or as good as)
        if (g0 <= 0) return {-inf, inf};
        return {inf, -inf};
    }
    const double cross = -g0 / g;
    if (g > 0) return {-inf, cross};
    if (enters) *enters = true;
    return {cross, inf};
}

ClipIndex clip_index(const Factorization& f, const ClipPlane& clip) {
    // World x = (index - (n - 1) / 2) * spacing per axis, so along the permuted
    // axes the plane's coefficients are normal * spacing.
    ClipIndex c;
    c.opaque = clip.opaque;
    double m[3];
    for (int x = 0; x < 3; ++x) m[x] = clip.normal[f.perm[x]] * f.spacing[x];
    c.g0 = -clip.offset;
    for (int x = 0; x < 3; ++x) c.g0 += m[x] * (f.eye[x] - (f.dims[x] - 1) / 2);
    c.ga = m[0];
    c.gb = m[1];
    c.gc = f.sigma * m[2];
    return c;
}

SliceMap slice_map(const Factorization& f, const IntermediateGrid& g, int k) {
    const double depth = slice_depth(f, k);
    return {f.eye[0] + depth * g.p0, f.eye[1] + depth * g.q0, depth * g.pitch};
}

Mat3 pixel_to_slopes(const Factorization& f, const Spec& spec, const Camera& camera, int width,
                     int height) {
    const CameraFrame cam = camera_frame(camera);
    const double t = std::tan(radians(camera.fov_deg) / 2.0);
    const double w = width, h = height;
    // Ray direction (world) of pixel (c, r) = c * gc + r * gr + g1, rays through
    // the pixel centres of spec/render.md: x = ((c+1/2)/W*2-1)*W/H, y = 1-(r+1/2)/H*2.
    Vec3 gc, gr, g1;
    for (int i = 0; i < 3; ++i) {
        gc[i] = 2.0 * t / h * cam.right[i];
        gr[i] = -2.0 * t / h * cam.up[i];
        g1[i] = -cam.d[i] + (1.0 - w) / h * t * cam.right[i] + (1.0 - 1.0 / h) * t * cam.up[i];
    }
    Mat3 m{};
    for (int row = 0; row < 3; ++row) {
        const int axis = f.perm[row];
        const double s = (row == 2 ? f.sigma : 1.0) / spec.spacing[axis];
        m[row] = {gc[axis] * s, gr[axis] * s, g1[axis] * s};
    }
    return m;
}

Mat3 warp_matrix(const Mat3& ps, const IntermediateGrid& g) {
    Mat3 m{};
    for (int col = 0; col < 3; ++col) {
        m[0][col] = (ps[0][col] - g.p0 * ps[2][col]) / g.pitch;
        m[1][col] = (ps[1][col] - g.q0 * ps[2][col]) / g.pitch;
        m[2][col] = ps[2][col];
    }
    return m;
}

Vec3 apply(const Mat3& m, double x, double y) {
    return {m[0][0] * x + m[0][1] * y + m[0][2], m[1][0] * x + m[1][1] * y + m[1][2],
            m[2][0] * x + m[2][1] * y + m[2][2]};
}

double output_pixel_pitch(const Mat3& ps, int width, int height) {
    const double samples[5][2] = {{0, 0},
                                  {width - 1.0, 0},
                                  {0, height - 1.0},
                                  {width - 1.0, height - 1.0},
                                  {std::floor(width / 2.0), std::floor(height / 2.0)}};
    double best = std::numeric_limits<double>::infinity();
    for (const auto& s : samples) {
        const Vec3 a = apply(ps, s[0], s[1]), b = apply(ps, s[0] + 1, s[1]),
                   c = apply(ps, s[0], s[1] + 1);
        if (a[2] <= 0 || b[2] <= 0 || c[2] <= 0) continue;
        const double pa = a[0] / a[2], qa = a[1] / a[2];
        best = std::min({best, std::hypot(b[0] / b[2] - pa, b[1] / b[2] - qa),
                         std::hypot(c[0] / c[2] - pa, c[1] / c[2] - qa)});
    }
    return std::isfinite(best) ? best : 0.0;
}

IntermediateGrid intermediate_grid(const Factorization& f, const SliceRange& slices,
                                   const Mat3& ps, int width, int height, double quality,
                                   int max_side) {
    IntermediateGrid g;
    if (slices.count <= 0 || width <= 0 || height <= 0) return g;
    const double front = slice_depth(f, slices.first);
    const double back = slice_depth(f, slices.at(slices.count - 1));
    if (!(front > 0) || !(back > 0)) return g;

    // The visible slices' slopes: extremes at the box corners of the nearest
    // and the farthest slice (p is monotone in i and in 1/depth).
    double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    double hi[2] = {-lo[0], -lo[1]};
    for (int axis = 0; axis < 2; ++axis)
        for (double idx : {f.lo[axis], f.hi[axis]})
            for (double depth : {front, back}) {
                const double s = (idx - f.eye[axis]) / depth;
                lo[axis] = std::min(lo[axis], s);
                hi[axis] = std::max(hi[axis], s);
            }
    // Cut to the frustum (the output image's outer corners) when every corner
    // ray advances into the slices; otherwise the frustum is unbounded there.
    const double corners[4][2] = {
        {-0.5, -0.5}, {width - 0.5, -0.5}, {-0.5, height - 0.5}, {width - 0.5, height - 0.5}};
    bool bounded = true;
    double flo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    double fhi[2] = {-flo[0], -flo[1]};
    for (const auto& c : corners) {
        const Vec3 h = apply(ps, c[0], c[1]);
        if (!(h[2] > 0)) {
            bounded = false;
            break;
        }
        for (int axis = 0; axis < 2; ++axis) {
            flo[axis] = std::min(flo[axis], h[axis] / h[2]);
            fhi[axis] = std::max(fhi[axis], h[axis] / h[2]);
        }
    }
    if (bounded)
        for (int axis = 0; axis < 2; ++axis) {
            lo[axis] = std::max(lo[axis], flo[axis]);
            hi[axis] = std::min(hi[axis], fhi[axis]);
        }
    if (!(lo[0] <= hi[0]) || !(lo[1] <= hi[1])) return g;

    const double q = quality > 0 ? quality : 1.0;
    double pitch = std::max(output_pixel_pitch(ps, width, height), 1.0 / back) / q;
    const double extent = std::max(hi[0] - lo[0], hi[1] - lo[1]);
    const int side = std::max(max_side, 4);
    if (!(extent / pitch + 3 <= side)) pitch = extent / (side - 3);
    if (!(pitch > 0) || !std::isfinite(pitch)) return g;
    g.pitch = pitch;
    g.p0 = lo[0] - pitch;
    g.q0 = lo[1] - pitch;
    g.width = static_cast<int>(std::ceil((hi[0] - lo[0]) / pitch)) + 3;
    g.height = static_cast<int>(std::ceil((hi[1] - lo[1]) / pitch)) + 3;
    g.width = std::min(g.width, side);
    g.height = std::min(g.height, side);
    return g;
}

}  // namespace volio::render::persp
