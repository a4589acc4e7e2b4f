// The perspective shear-warp's one row driver: the intermediate rows in bands
// of four over the pool, each row through every drawn slice front to back,
// with the clip plane's kept depths per pixel. The compositing operators
// (standard, pre-integrated, MIP; persp_composite.cpp, persp_preint.cpp,
// persp_mip.cpp) are template arguments, so their loops inline into it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "persp_composite.h"

namespace volio::render::persp {

// An operator `Op` has a `Scratch` type (one per worker) with a `RowClip clip`
// member, and
//   void start(Scratch&)                 a worker's band begins (size its buffers)
//   void begin_row(int v, Scratch&)      row v begins (sc.clip holds its kept depths)
//   bool open(const Scratch&)            whether the row still takes slices
//   void slice(int n, int v, const Taps& a, Taps::Pixel b, Scratch&)
//                                        drawn slice n: its taps along a, row v's along b
//                                        (no taps when a is empty)
//   void end_row(int v, Scratch&)        row v is done
// Only the rows of `rows` are composited (an MPI rank's section).
template <class Op>
void composite_rows(const Op& op, const SliceWeights& w, const SliceRange& slices, const IntermediateGrid& g,
                    const ClipIndex* clip, ThreadPool& pool, RowSection rows = {}) {
    std::vector<typename Op::Scratch> scratch(static_cast<std::size_t>(pool.size()));
    constexpr int rows_per_task = 4;
    const int v_first = std::clamp(rows.first, 0, std::max(g.height, 0));
    const int v_last = std::clamp(rows.end, v_first, std::max(g.height, 0));
    const int tasks = (v_last - v_first + rows_per_task - 1) / rows_per_task;
    pool.run(tasks, [&](int task, int worker) {
        // A copy per task (a few pointers and values): the compiler keeps its
        // fields in registers, as it would the locals of a loop written out.
        const std::remove_const_t<Op> op_here = op;
        typename Op::Scratch& sc = scratch[static_cast<std::size_t>(worker)];
        op_here.start(sc);
        const int v0 = v_first + task * rows_per_task, v_end = std::min(v_last, v0 + rows_per_task);
        for (int v = v0; v < v_end; ++v) {
            if (clip) sc.clip.compute(*clip, g, v);
            op_here.begin_row(v, sc);
            for (int n = 0; n < slices.count && op_here.open(sc); ++n) {
                const Taps& ta = w.a[static_cast<std::size_t>(n)];
                op_here.slice(n, v, ta, ta.empty() ? Taps::Pixel{} : w.b[static_cast<std::size_t>(n)].pixel(v), sc);
            }
            op_here.end_row(v, sc);
        }
    });
}

// Per pixel of intermediate row v: its ray's length per index unit along c,
// in units of `unit` mm (the rays' slopes fix it, the same in every slice).
inline void ray_lengths(const Factorization& f, const IntermediateGrid& g, int v, double unit,
                        std::vector<float>& out) {
    const double sa = f.spacing[0], sb = f.spacing[1], sp_c = f.spacing[2];
    const double q = g.q0 + v * g.pitch;
    for (int u = 0; u < g.width; ++u) {
        const double p = g.p0 + u * g.pitch;
        out[static_cast<std::size_t>(u)] =
            static_cast<float>(std::sqrt(p * p * sa * sa + q * q * sb * sb + sp_c * sp_c) / unit);
    }
}

}  // namespace volio::render::persp
