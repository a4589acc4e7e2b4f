// Maximum-intensity projection in the perspective shear-warp (see persp_composite.h):
// the scalar stack resampled with the slices' weights, as the pre-integrated mode
// does, plus trilinear samples at both ends of each ray's drawn part, and the
// largest value per intermediate ray classified once.
#include <algorithm>
#include <cmath>

#include "persp_composite.h"
#include "persp_rows.h"

namespace volio::render::persp {

namespace {

constexpr float none = -1.0f;  // no sample yet

struct MipScratch {
    std::vector<float> row;   // one slice row of scalars filtered along b
    std::vector<float> best;  // per pixel: the largest scalar so far
    RowClip clip;
};

// The MIP operator: per pixel the largest resampled scalar along its ray,
// classified once when the row is done.
struct MipOp {
    using Scratch = MipScratch;
    const ScalarView& stack;
    const TfTable& lut;
    const Factorization& f;
    const IntermediateGrid& g;
    const SliceRange& slices;
    const CompositeSettings& s;
    Intermediate& out;
    const ClipIndex* clip;
    const std::vector<double>& depth;
    std::size_t columns;

    void start(Scratch& sc) const {
        sc.row.resize(columns);
        sc.best.resize(static_cast<std::size_t>(g.width));
    }
    void begin_row(int v, Scratch& sc) const {
        // The ends of each ray's drawn part (where it enters and leaves the
        // box, the probe or the kept side of the clip plane; the eye itself
        // when inside) are sampled too, as the reference's first and last
        // steps: the maximum often sits on a cut, between two slices.
        const double q = g.q0 + v * g.pitch;
        for (int u = 0; u < g.width; ++u) {
            float& best = sc.best[static_cast<std::size_t>(u)];
            best = none;
            const double p = g.p0 + u * g.pitch;
            DepthRange r = ray_in_box(f, p, q, s.near_depth);
            if (clip) {
                r.lo = std::max(r.lo, sc.clip.lo[static_cast<std::size_t>(u)]);
                r.hi = std::min(r.hi, sc.clip.hi[static_cast<std::size_t>(u)]);
            }
            if (!(r.hi > r.lo)) continue;
            for (double d : {r.lo, r.hi}) {
                const Vec3 at{std::clamp(f.eye[0] + d * p, f.lo[0], f.hi[0]),
                              std::clamp(f.eye[1] + d * q, f.lo[1], f.hi[1]),
                              std::clamp(f.eye[2] + d * f.sigma, f.lo[2], f.hi[2])};
                float t = none;
                if (stack_sample(stack.t, stack.na, stack.nb, stack.nc, 1, at, &t))
                    best = std::max(best, std::clamp(t, 0.0f, 1.0f));
            }
        }
    }
    bool open(const Scratch&) const { return true; }
    void slice(int n, int, const Taps& ta, Taps::Pixel rb, Scratch& sc) const {
        if (rb.count == 0 || ta.empty()) return;
        // Locals, not members: the stores below cannot alias them.
        const std::size_t na = columns;
        float* const best = sc.best.data();
        const int rows = rb.count, j0 = rb.start;
        const float* wv = rb.weight;
        const int lo = ta.start[0];
        const std::size_t last = static_cast<std::size_t>(ta.last - ta.first);
        const int hi = ta.start[last] + std::max(ta.count[last], 1) - 1;
        const std::size_t row0 = static_cast<std::size_t>(slices.at(n)) * stack.nb;
        if (stack.row_max) {
            // A resampled value (a weighted mean) is at most its rows' maximum:
            // rows that cannot raise any pixel's maximum are skipped.
            float top = -1;
            for (int t = 0; t < rows; ++t) top = std::max(top, stack.row_max[row0 + static_cast<std::size_t>(j0 + t)]);
            float lowest = 2;
            for (int u = ta.first; u <= ta.last; ++u) lowest = std::min(lowest, best[u]);
            if (top <= lowest) return;
        }
        const float coverage_b = blend_rows(stack.t + (row0 + static_cast<std::size_t>(j0)) * na, na, wv, rows,
                                            lo, hi, sc.row.data());
        const double dn = depth[static_cast<std::size_t>(n)];
        for (int u = ta.first; u <= ta.last; ++u) {
            if (clip && !(dn >= sc.clip.lo[u] && dn <= sc.clip.hi[u])) continue;
            float coverage = 0;
            const float value = ta.sum(u, sc.row.data(), coverage);
            coverage *= coverage_b;
            // A footprint mostly outside the volume: no sample (as pre-integration).
            if (!(coverage >= 0.5f)) continue;
            const float t = coverage > 0.99999f ? value : value / coverage;  // no division inside
            best[u] = std::max(best[u], std::clamp(t, 0.0f, 1.0f));
        }
    }
    void end_row(int v, Scratch& sc) const { lut.classify_maxima(sc.best.data(), g.width, out.row(v)); }
};

}  // namespace

void composite_mip(const ScalarView& stack, const TfTable& lut, const Factorization& f,
                   const SliceRange& slices, const IntermediateGrid& g, const CompositeSettings& s,
                   Intermediate& out, ThreadPool& pool) {
    out.reset(std::max(g.width, 0), std::max(g.height, 0));
    if (g.empty() || slices.count <= 0 || !stack.t || lut.n < 2) return;
    const SliceWeights weights = slice_weights(f, slices, g, stack.na, stack.nb, s.near_depth);
    const ClipIndex* clip = s.clip ? &*s.clip : nullptr;
    const std::vector<double> depth = slice_depths(f, slices);
    const MipOp op{stack, lut, f, g, slices, s, out, clip, depth, static_cast<std::size_t>(stack.na)};
    composite_rows(op, weights, slices, g, clip, pool, s.rows);
}

}  // namespace volio::render::persp
