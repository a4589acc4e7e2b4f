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

}  // namespace volio::render
