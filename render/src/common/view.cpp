#include "view.h"

#include <cmath>
#include <limits>

#include "field.h"

namespace volio::render {

View make_view(const Camera& cam, int W, int H, const Field& f) {
    const CameraAxes axes = camera_axes(cam);
    View v;
    v.d = axes.d;
    v.r = axes.right;
    v.u = axes.up;
    v.W = W;
    v.H = H;
    double diag2 = 0;
    for (int a = 0; a < 3; ++a) diag2 += std::pow((f.n[a] - 1) * f.s[a], 2);
    v.S = cam.scale > 0 && std::isfinite(cam.scale) ? cam.scale : 0.5 * std::sqrt(diag2);
    if (!(v.S > 0)) v.S = 1;  // a single voxel: any extent shows it
    if (cam.distance) {
        v.perspective = true;
        v.D = *cam.distance;
        v.tan_half = std::tan(cam.fov_deg * M_PI / 360);
    }
    return v;
}

void View::ray(double c, double row, V3& origin, V3& dir, double& tmin) const {
    const double x = nx(c), y = ny(row);
    if (!perspective) {
        origin = (x * S) * r + (y * S) * u;
        dir = -1.0 * d;
        tmin = -std::numeric_limits<double>::infinity();
        return;
    }
    origin = eye();
    V3 w = (-1.0 * d) + (tan_half * x) * r + (tan_half * y) * u;
    dir = (1.0 / std::sqrt(dot(w, w))) * w;
    tmin = 0;
}

}  // namespace volio::render
