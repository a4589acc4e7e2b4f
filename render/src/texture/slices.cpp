#include "texture/slices.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace volio::render {

namespace {

V3 cross(V3 a, V3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }

}  // namespace

void plane_in_box(const V3& n, double c, const V3& lo, const V3& hi, float depth, float first,
                  std::vector<float>& out) {
    V3 pts[12];
    int count = 0;
    // The 12 edges: along axis a, the other two at lo or hi.
    for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, e = (a + 2) % 3;
        for (int m = 0; m < 4; ++m) {
            V3 p0{}, p1{};
            p0[b] = p1[b] = (m & 1) ? hi[b] : lo[b];
            p0[e] = p1[e] = (m & 2) ? hi[e] : lo[e];
            p0[a] = lo[a];
            p1[a] = hi[a];
            const double g0 = dot(n, p0) - c, g1 = dot(n, p1) - c;
            if ((g0 < 0) == (g1 < 0) && g0 != 0) continue;
            const double s = g0 == g1 ? 0.0 : g0 / (g0 - g1);
            pts[count++] = p0 + s * (p1 - p0);
        }
    }
    if (count < 3) return;
    V3 centre{0, 0, 0};
    for (int i = 0; i < count; ++i) centre = centre + pts[i];
    centre = (1.0 / count) * centre;
    // Two axes of the plane, to order the points around the centre.
    const V3 helper = std::abs(n[0]) < 0.9 ? V3{1, 0, 0} : V3{0, 1, 0};
    const V3 e1 = cross(n, helper), e2 = cross(n, e1);
    double angle[12];
    int order[12];
    for (int i = 0; i < count; ++i) {
        const V3 q = pts[i] - centre;
        angle[i] = std::atan2(dot(q, e2), dot(q, e1));
        order[i] = i;
    }
    std::sort(order, order + count, [&](int x, int y) { return angle[x] < angle[y]; });
    auto vertex = [&](const V3& p) {
        out.insert(out.end(), {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]), depth,
                               first});
    };
    for (int i = 1; i + 1 < count; ++i) {
        vertex(pts[order[0]]);
        vertex(pts[order[i]]);
        vertex(pts[order[i + 1]]);
    }
}

SliceSet make_slices(const View& view, const V3& lo, const V3& hi, double delta, double near) {
    SliceSet s;
    s.delta = delta;
    const V3 back = -1.0 * view.d;
    s.offset = view.perspective ? dot(back, view.eye()) : 0.0;
    s.z0 = -s.offset;  // the slice through the origin is k = 0
    double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
    for (int m = 0; m < 8; ++m) {
        const V3 p{(m & 1) ? hi[0] : lo[0], (m & 2) ? hi[1] : lo[1], (m & 4) ? hi[2] : lo[2]};
        const double z = dot(back, p) - s.offset;
        zmin = std::min(zmin, z);
        zmax = std::max(zmax, z);
    }
    if (view.perspective) {
        // The corner rays are the farthest from the view direction.
        const double aspect = static_cast<double>(view.W) / view.H;
        s.margin = delta * (1 + view.tan_half * std::sqrt(1 + aspect * aspect)) * 1.01;
        zmin = std::max(zmin - delta, near * 1.01);
        if (zmax + delta <= zmin) return s;  // all behind the eye
    } else {
        s.margin = delta * 1.01;
        zmin -= delta;
    }
    zmax += delta;
    // At most 65536 slices (16 per voxel of a 4096-voxel diagonal).
    s.first = static_cast<long long>(std::ceil((zmin - s.z0) / delta));
    s.last = static_cast<long long>(std::floor((zmax - s.z0) / delta));
    if (s.last - s.first > 65535) s.last = s.first + 65535;
    return s;
}

void slice_triangles(const View& view, const SliceSet& s, const V3& lo, const V3& hi, std::vector<float>& out) {
    const V3 back = -1.0 * view.d;
    const V3 elo{lo[0] - s.margin, lo[1] - s.margin, lo[2] - s.margin};
    const V3 ehi{hi[0] + s.margin, hi[1] + s.margin, hi[2] + s.margin};
    double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
    for (int m = 0; m < 8; ++m) {
        const V3 p{(m & 1) ? ehi[0] : elo[0], (m & 2) ? ehi[1] : elo[1], (m & 4) ? ehi[2] : elo[2]};
        const double z = dot(back, p) - s.offset;
        zmin = std::min(zmin, z);
        zmax = std::max(zmax, z);
    }
    const long long k0 = std::max(s.first, static_cast<long long>(std::ceil((zmin - s.z0) / s.delta)));
    const long long k1 = std::min(s.last, static_cast<long long>(std::floor((zmax - s.z0) / s.delta)));
    for (long long k = k0; k <= k1; ++k) {
        const double z = s.depth(k);
        plane_in_box(back, z + s.offset, elo, ehi, static_cast<float>(z), k == s.first ? 1.0f : 0.0f, out);
    }
}

std::vector<int> brick_order(const BrickGrid& g, const View& view, const V3& eye_voxel) {
    std::vector<int> key(g.bricks.size(), 0);
    std::array<int, 3> eye_index{};
    if (view.perspective)
        for (int a = 0; a < 3; ++a) {
            int e = 0;
            for (const Brick& b : g.bricks)
                if (b.index[(a + 1) % 3] == 0 && b.index[(a + 2) % 3] == 0 && eye_voxel[a] >= b.lo[a]) e = b.index[a];
            eye_index[a] = e;
        }
    for (std::size_t i = 0; i < g.bricks.size(); ++i) {
        const Brick& b = g.bricks[i];
        for (int a = 0; a < 3; ++a) {
            // Rays advance along -d: a brick nearer the eye along every axis is met first.
            if (view.perspective)
                key[i] += std::abs(b.index[a] - eye_index[a]);
            else if (view.d[a] > 0)
                key[i] += g.count[a] - 1 - b.index[a];
            else if (view.d[a] < 0)
                key[i] += b.index[a];
        }
    }
    std::vector<int> order(g.bricks.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return key[x] < key[y]; });
    return order;
}

}  // namespace volio::render
