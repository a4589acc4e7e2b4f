// The camera of spec/render.md: eye direction, image axes, pixel rays.
#pragma once

#include <array>

#include "volio/render.h"

namespace volio::render {

using V3 = std::array<double, 3>;

inline V3 operator+(V3 a, V3 b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline V3 operator-(V3 a, V3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline V3 operator*(double k, V3 a) { return {k * a[0], k * a[1], k * a[2]}; }
inline double dot(V3 a, V3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

struct Field;

struct View {
    V3 d{}, r{}, u{};    // origin -> eye (unit), image right, image up
    double S = 1;        // orthographic half-height (mm)
    int W = 1, H = 1;
    bool perspective = false;
    double D = 0;        // eye distance (mm)
    double tan_half = 0; // tan(fov / 2)

    V3 eye() const { return D * d; }
    // The ray of pixel centre (c + fc, r + fr): origin, unit direction and the
    // smallest ray parameter that counts (-inf orthographic, 0 at the eye).
    void ray(double c, double row, V3& origin, V3& dir, double& tmin) const;
    // Normalised image coordinates of a pixel centre: x in [-W/H, W/H], y in [-1, 1].
    double nx(double c) const { return ((c + 0.5) / W * 2 - 1) * W / H; }
    double ny(double row) const { return 1 - (row + 0.5) / H * 2; }
};

// S defaults to half the diagonal of the voxel-centre box.
View make_view(const Camera& cam, int W, int H, const Field& f);

}  // namespace volio::render
