// What both shear-warps (orthographic here, perspective in shearwarp_persp.*)
// share: classification through the transfer function, the three permuted
// slice stacks built when first needed, opacity correction and compositing
// into the intermediate image (common/warp.h warps it). Internal header.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "common/field.h"
#include "common/memory.h"
#include "common/tf_table.h"
#include "common/thread_pool.h"
#include "common/warp.h"
#include "volio/render.h"

namespace volio::render {

// Slice axes: a (columns), b (rows) and c (the principal axis, slice index k).
// Permutations keep the frame right-handed: c = x -> (y, z, x), c = y -> (z, x, y).
struct Permutation {
    int a = 0, b = 1, c = 2;
};
Permutation permutation_for(int principal_axis);

// Pre-classified voxels of one permuted stack, opacity per unit length d0, and
// per row the runs of non-transparent voxels (empty-space skipping). Stored one
// of two ways:
// - indexed (8-bit single-channel data): one byte per voxel, the data value,
//   classified through `palette` when composited. The stack along z is the
//   volume's own bytes (no copy); along x and y a permuted copy. One byte
//   instead of eight per voxel, and the same 16-bit values as `rgba` would hold.
// - `rgba` (everything else): premultiplied RGBA, 16 bits per component (65535 = 1).
struct ClassifiedStack {
    Permutation p;
    int na = 0, nb = 0, nc = 0;
    // [k][b][a][4]; not zero-filled first: classification writes every voxel.
    std::unique_ptr<std::uint16_t[], HugeFree> rgba;
    // Indexed: [k][b][a] data bytes, into `owned_index` or the volume itself.
    const std::uint8_t* index = nullptr;
    std::unique_ptr<std::uint8_t[], HugeFree> owned_index;
    // Indexed: per byte value the premultiplied RGBA in 16-bit units (as `rgba`
    // would store it, held as float: exact, and no conversion per voxel).
    std::vector<float> palette;  // 256 * 4
    // Per row k * nb + b: index of its first run; nc * nb + 1 entries (empty:
    // not classified for the current transfer function yet).
    std::vector<std::uint32_t> run_start;
    std::vector<std::uint32_t> runs;       // [begin, end) voxel index pairs

    bool indexed() const { return index != nullptr; }
    const std::uint16_t* row(int k, int b) const {
        return rgba.get() + (static_cast<std::size_t>(k) * nb + b) * na * 4;
    }
    const std::uint8_t* index_row(int k, int b) const {
        return index + (static_cast<std::size_t>(k) * nb + b) * na;
    }
    std::size_t row_id(int k, int b) const { return static_cast<std::size_t>(k) * nb + b; }
    std::size_t bytes() const;  // the memory it holds (not the volume it points into)
};
// The two stores of a ClassifiedStack behind one interface, for code templated
// on it: row(k, b) is a slice row, at(row, i) the four 16-bit-unit components
// of its voxel i.
struct RgbaVoxels {
    const ClassifiedStack& s;
    using Row = const std::uint16_t*;
    Row row(int k, int b) const { return s.row(k, b); }
    const std::uint16_t* at(Row r, int i) const { return r + 4 * static_cast<std::size_t>(i); }
};
struct IndexedVoxels {
    const ClassifiedStack& s;
    using Row = const std::uint8_t*;
    Row row(int k, int b) const { return s.index_row(k, b); }
    const float* at(Row r, int i) const { return s.palette.data() + 4 * static_cast<std::size_t>(r[i]); }
};
// fn(RgbaVoxels or IndexedVoxels), as `s` is stored.
template <class Fn>
decltype(auto) with_voxels(const ClassifiedStack& s, Fn&& fn) {
    if (s.indexed()) return fn(IndexedVoxels{s});
    return fn(RgbaVoxels{s});
}

// The scalar t per voxel in stack order, with each row's min and max (for the
// pre-integrated and MIP shear-warps).
struct ScalarStack {
    Permutation p;
    int na = 0, nb = 0, nc = 0;
    std::vector<float> t;               // [k][b][a]
    std::vector<float> row_min, row_max;  // per row k * nb + b

    const float* row(int k, int b) const { return t.data() + (static_cast<std::size_t>(k) * nb + b) * na; }
    std::size_t bytes() const { return (t.size() + row_min.size() + row_max.size()) * sizeof(float); }
};

// The pre-integration table over (front, back) scalar pairs on an n x n grid:
// the mean extinction of the linear scalar segment (exact from the transfer
// function's integral) and its extinction-weighted colour, for each half of the
// segment; for_length() turns them into premultiplied RGBA for a slab length.
struct PreintTable {
    int n = 0;
    std::vector<float> tau;     // n*n*2: mean extinction per d0 of the front and back half
    std::vector<float> colour;  // n*n*6: mean colour (RGB) of the front and back half
    std::vector<std::uint8_t> visible;  // n*n: any opacity in the cell's scalar interval
    std::vector<float> rgba;    // n*n*4 for `length`
    double length = -1;         // slab length in units of d0 of `rgba`

    void for_length(double k, ThreadPool* pool = nullptr);  // once per view: over the pool's threads
    const float* entry(int i, int j) const { return rgba.data() + (static_cast<std::size_t>(i) * n + j) * 4; }
    // Is any opacity possible for front and back scalars both in [lo, hi]?
    bool any_visible(float lo, float hi) const;
    std::vector<std::uint32_t> visible_prefix;  // (n+1)*(n+1) summed-area table of `visible`
    // Scalars whose slabs may hold opacity, widened by one table cell: a slab
    // with both ends below `visible_lo` or both above `visible_hi` looks up zeros.
    float visible_lo = 2, visible_hi = -1;
};
PreintTable make_preint_table(const TransferFunction& tf, double lo, double hi, int n, double dom_lo, double dom_hi);
inline PreintTable make_preint_table(const TransferFunction& tf, double lo, double hi, int n) {
    return make_preint_table(tf, lo, hi, n, lo, hi);
}

// 2^x for x <= 0 (relative error below 1e-7; 0 below -126). Inline, and the
// integer part by truncation (x - 1/2 < 0 truncates to round-to-nearest):
// std::nearbyint is a library call without SSE4.1, 15% of a frame.
inline float exp2_negative(float x) {
    // Branch-free (selects), so that loops over it vectorise.
    const bool in_range = x > -126.0f;  // false for NaN
    const float xc = in_range ? x : 0.0f;
    const int xi = static_cast<int>(xc - 0.5f);
    const float f = xc - static_cast<float>(xi);  // in [-1/2, 1/2]
    const float p =
        1.0f + f * (0.69314718f + f * (0.24022651f + f * (0.05550411f + f * (0.00961813f + f * (0.00133336f + f * 0.00015404f)))));
    const float v = p * std::bit_cast<float>(static_cast<std::uint32_t>(xi + 127) << 23);
    return in_range ? v : 0.0f;
}

// 1 - 2^x for x <= 0 to a relative 4e-7: near 0 from the series of -expm1
// (1 - exp2_negative(x) would lose the digits there to cancellation).
inline float one_minus_exp2(float x) {
    const float y = x * 0.69314718f;
    const float series =
        -y * (1.0f + y * (0.5f + y * (1.0f / 6 + y * (1.0f / 24 + y * (1.0f / 120 + y * (1.0f / 720 + y * (1.0f / 5040)))))));
    const float direct = 1.0f - exp2_negative(x);
    return x > -0.5f ? series : direct;
}

// alpha' / alpha for alpha' = 1 - (1 - alpha)^k (opacity correction for a
// segment k unit lengths long); colour scales by the same ratio.
class OpacityCorrection {
public:
    void set(double k);
    // The table for k / 2 from the one for k: (1 - a)^(k/2) = sqrt((1 - a)^k),
    // so ratio_half = ratio / (1 + sqrt(1 - a ratio)), without cancellation.
    void set_half_of(const OpacityCorrection& full);
    float ratio(float alpha) const {
        float x = alpha * N;
        int i = std::min(static_cast<int>(x), N - 1);
        float f = x - static_cast<float>(i);
        return table_[i] + f * (table_[i + 1] - table_[i]);
    }

private:
    static constexpr int N = 2048;
    std::array<float, N + 1> table_{};
};

// Front-to-back "under": the pixel (premultiplied) receives a premultiplied sample behind it.
inline void composite_under(float* px, float r, float g, float b, float a) {
    const float t = 1.0f - px[3];
    px[0] += t * r;
    px[1] += t * g;
    px[2] += t * b;
    px[3] += t * a;
}

// Composites one resampled slice row into intermediate row `I`, front to back:
// pixel x in [x0, x1] samples slice k of `s` at (a0 + x * da, b), bilinear over the
// premultiplied voxels (positions clamped to the slice), opacity-corrected by
// `corr`; pixels at `ert` opacity or above take nothing. For the perspective
// shear-warp's magnified slices (da < 1); minified slices need footprints.
void composite_slice_row(const ClassifiedStack& s, int k, double b, double a0, double da, int x0, int x1,
                         const OpacityCorrection& corr, float ert, float* I);

// What a mode outside the shear-warp keeps between frames (the texture modes'
// bricks, texture/texture_mode.cpp); it checks itself whether it still fits.
struct ModeState {
    virtual ~ModeState() = default;
};

// Everything the shear-warps build once per volume, frame, channel and transfer
// function, kept by the Renderer between frames. The builders use the pool
// themselves: call them before pool().run(), never from inside a task.
class SliceStacks {
public:
    explicit SliceStacks(const Volume& v) : volume_(v) {}
    const Volume& volume() const { return volume_; }

    // Makes the field for the options' frame and channel and drops what a new
    // transfer function or frame invalidates.
    Status prepare(const Options& o);
    const Field& field() const { return *field_; }  // geometry; t may still be empty
    const Field& values();                           // the field with t (and rgb) filled
    const TransferFunction& tf() const { return tf_; }

    const TfTable& classify_table();  // 4096 entries: classification of voxels
    const TfTable& fine_table();      // 65537 entries: the reference integrator
    // The stacks are built when a frame first needs them and kept within the
    // options' memory_budget: before one is built the least recently used
    // others are freed until it fits (the one asked for is built regardless).
    const ClassifiedStack& classified(int principal_axis);
    const ScalarStack& scalars(int principal_axis);
    std::size_t stack_bytes() const;  // what the kept stacks hold
    PreintTable& preint(int n);
    ThreadPool& pool() { return *pool_; }
    Intermediate& intermediate() { return intermediate_; }
    // Output pixels in the memory of the last image handed back: n zeros, or
    // (`zero` false, for a warp that writes every pixel) n values of no meaning;
    // take_image(0): the memory alone, for a renderer that sizes it itself.
    std::vector<float> take_image(std::size_t n, bool zero = true) {
        std::vector<float> v = std::move(spare_image_);
        resize_prefaulted(v, n);
        if (zero) std::fill(v.begin(), v.end(), 0.0f);
        return v;
    }
    void keep_image(std::vector<float>&& v) { spare_image_ = std::move(v); }
    std::unique_ptr<ModeState>& mode_state() { return mode_state_; }

private:
    const Volume& volume_;
    std::optional<Field> field_;
    double opacity_unit_ = 0;  // Options::opacity_unit the field was made for
    TransferFunction tf_;
    bool have_tf_ = false;
    std::optional<TfTable> classify_, fine_;
    std::array<std::unique_ptr<ClassifiedStack>, 3> classified_;
    std::array<std::unique_ptr<ScalarStack>, 3> scalars_;
    // Least recently used first out: per stack (classified 0..2, scalars 3..5)
    // the tick of its last use.
    std::array<std::uint64_t, 6> last_use_{};
    std::uint64_t tick_ = 0;
    std::uint64_t budget_ = 0;  // 0: no limit
    void make_room(std::size_t bytes, int keep);  // frees stacks other than `keep` (0..5)
    std::unique_ptr<PreintTable> preint_;
    ThreadPool* pool_ = nullptr;  // the process's pool for the options' thread count
    Intermediate intermediate_;
    std::vector<float> spare_image_;
    std::unique_ptr<ModeState> mode_state_;
};

}  // namespace volio::render
