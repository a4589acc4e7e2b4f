// The camera's axes, 2-D volumes and the default views of spec/render.md §1.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "volio/render.h"

namespace volio::render {

namespace {

using V = std::array<double, 3>;

double radians(double deg) { return deg * std::numbers::pi / 180; }
double degrees(double rad) { return rad * 180 / std::numbers::pi; }
double dot3(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V cross(const V& a, const V& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V mix(double p, const V& a, double q, const V& b, double r = 0, const V& c = {}) {
    return {p * a[0] + q * b[0] + r * c[0], p * a[1] + q * b[1] + r * c[1], p * a[2] + q * b[2] + r * c[2]};
}

// As the renderer reads spacing (render/src/common/field.cpp): not finite and positive is 1 mm.
double spacing_of(const Spec& s, int a) {
    return s.spacing[a] > 0 && std::isfinite(s.spacing[a]) ? s.spacing[a] : 1.0;
}

}  // namespace

CameraAxes camera_axes(const Camera& camera) {
    const double az = radians(camera.azimuth_deg), el = radians(camera.elevation_deg);
    CameraAxes a;
    a.d = {std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el)};
    a.right = {std::cos(az), 0, -std::sin(az)};
    a.up = {-std::sin(el) * std::sin(az), std::cos(el), -std::sin(el) * std::cos(az)};
    if (camera.roll_deg != 0) {
        const double ro = radians(camera.roll_deg), c = std::cos(ro), s = std::sin(ro);
        const V r = a.right, u = a.up;
        a.right = mix(c, r, s, u);
        a.up = mix(c, u, -s, r);
    }
    return a;
}

Camera camera_with_axes(const V& d, const V& right) {
    Camera cam;
    cam.elevation_deg = degrees(std::asin(std::clamp(d[1], -1.0, 1.0)));
    cam.azimuth_deg = degrees(std::atan2(d[0], d[2]));  // any azimuth serves straight up or down
    const CameraAxes base = camera_axes(cam);
    cam.roll_deg = degrees(std::atan2(dot3(right, base.up), dot3(right, base.right)));
    return cam;
}

std::optional<int> flat_axis(const std::array<std::uint64_t, 3>& dims) {
    int flat = -1, ones = 0;
    for (int a = 0; a < 3; ++a)
        if (dims[a] == 1) {
            flat = a;
            ++ones;
        }
    if (ones != 1) return std::nullopt;
    return flat;
}

Camera facing_view(const std::array<std::uint64_t, 3>& dims) {
    Camera cam;
    const auto flat = flat_axis(dims);
    if (flat == 0) cam.azimuth_deg = 90;
    if (flat == 1) cam.elevation_deg = 90;
    return cam;
}

Camera image_view(const Spec& spec, double az_deg, double el_deg, int width, int height) {
    // The viewer's frame: columns to the right, rows downwards, the first slice
    // nearest (the eye on the side of slice 0). Columns and rows are the axes
    // left after the flat one, in file order.
    const auto flat = flat_axis(spec.dims);
    const int col = flat == 0 ? 1 : 0, row = flat && *flat != 2 ? 2 : 1;
    V r0{}, u0{};
    r0[col] = 1;
    u0[row] = -1;
    const V d0 = cross(r0, u0);
    const double az = radians(az_deg), el = radians(el_deg);
    const V d = mix(std::sin(az) * std::cos(el), r0, std::sin(el), u0, std::cos(az) * std::cos(el), d0);
    const V r = mix(std::cos(az), r0, -std::sin(az), d0);
    Camera cam = camera_with_axes(d, r);
    if (flat && az_deg == 0 && el_deg == 0 && width > 0 && height > 0) {
        const double half_cols = (static_cast<double>(spec.dims[col]) - 1) * spacing_of(spec, col) / 2;
        const double half_rows = (static_cast<double>(spec.dims[row]) - 1) * spacing_of(spec, row) / 2;
        cam.scale = std::max(half_rows, half_cols * height / width);
    }
    return cam;
}

std::optional<Camera> patient_view(const Spec& spec, double az_deg, double el_deg, double roll_deg) {
    if (!is_patient(spec.frame)) return std::nullopt;
    Spec s = spec;
    convert_frame(s, Frame::lps);
    // The view in LPS: from the front (anterior, -y), superior (+z) up, the patient's left (+x) right.
    const V r0{1, 0, 0}, u0{0, 0, 1}, d0{0, -1, 0};
    const double az = radians(az_deg), el = radians(el_deg), ro = radians(roll_deg);
    const V d = mix(std::sin(az) * std::cos(el), r0, std::sin(el), u0, std::cos(az) * std::cos(el), d0);
    const V r1 = mix(std::cos(az), r0, -std::sin(az), d0);
    const V u1 = cross(d, r1);
    const V r = mix(std::cos(ro), r1, std::sin(ro), u1);
    // World directions to the renderer's (the volume's axes): the inverse of the
    // matrix whose columns are the axes' directions, row i = (a[i+1] x a[i+2]) / det.
    const V a[3] = {{s.orientation[0], s.orientation[1], s.orientation[2]},
                    {s.orientation[3], s.orientation[4], s.orientation[5]},
                    {s.orientation[6], s.orientation[7], s.orientation[8]}};
    const double det = dot3(a[0], cross(a[1], a[2]));
    if (!std::isfinite(det) || std::fabs(det) < 1e-6) return std::nullopt;
    auto to_volume = [&](const V& w) {
        V v{};
        for (int i = 0; i < 3; ++i) v[i] = dot3(cross(a[(i + 1) % 3], a[(i + 2) % 3]), w) / det;
        return v;
    };
    auto unit = [](const V& v) {
        const double n = std::sqrt(dot3(v, v));
        return V{v[0] / n, v[1] / n, v[2] / n};
    };
    const V dv = unit(to_volume(d));
    const V rw = to_volume(r);
    V rv = unit(mix(1, rw, -dot3(rw, dv), dv));  // square to d where the axes are sheared (gantry tilt)
    // Left-handed axes: the renderer's right-handed camera sees the mirror image;
    // its right is turned round and the finished image flipped back.
    const bool mirror = det < 0;
    if (mirror) rv = {-rv[0], -rv[1], -rv[2]};
    Camera cam = camera_with_axes(dv, rv);
    cam.mirror = mirror;
    return cam;
}

}  // namespace volio::render
