// The perspective shear-warp pipeline over classified stacks, independent of
// how they were built: factorise the camera, size the intermediate image,
// composite the slices in front of the eye, warp. shearwarp_persp.cpp feeds it
// the renderer's cached stacks; tests feed it stacks with known answers.
#pragma once

#include <vector>

#include <functional>

#include "persp_composite.h"
#include "volio/error.h"
#include "volio/render.h"

namespace volio::render::persp {

// The stack for principal axis c (0 x, 1 y, 2 z), in persp_geometry's permutation.
using StackSource = std::function<StackView(int principal)>;
// The modes over the scalar stack for principal axis c: pre-integration (its
// table) or, with `mip`, maximum-intensity projection. `lut` classifies the
// MIP maximum.
struct PreintSource {
    std::function<ScalarView(int principal)> scalars;
    const PreintTable* table = nullptr;
    const TfTable* lut = nullptr;
    bool bilinear = true;
    bool mip = false;
};

// What the opaque cut face of the clip plane samples (null t: no face drawn).
struct FaceSource {
    FieldView field;
    const TfTable* lut = nullptr;
};

// Depth of the near plane in index units along the principal axis: the eye
// itself; slices at the eye or behind it are not drawn.
inline constexpr double near_plane_depth = 0.0;

// `spec` gives the dims and spacing; `options` the camera (distance set), size,
// quality, early ray termination, clip plane and probe, checked by check_options.
// With `preint` set, the pre-integrated or MIP mode (its stacks and tables); else `stacks`.
// `face` draws the clip plane's opaque cut face (not in MIP, as the reference).
// `pixels` is the memory the image takes (the caller's, reused between frames).
// The compositing half of render_perspective: the rows `section` picks (all
// when empty) of `intermediate`, the rest zero, and the warp it applies (the
// opaque cut face is drawn per output pixel afterwards, not here).
Result<WarpSetup> composite_perspective(const Spec& spec, const Options& options, const StackSource& stacks,
                                        ThreadPool& pool, Intermediate& intermediate, const PreintSource* preint,
                                        const SectionOf& section);

Result<Image> render_perspective(const Spec& spec, const Options& options, const StackSource& stacks,
                                 ThreadPool& pool, Intermediate& intermediate, std::vector<float> pixels,
                                 const PreintSource* preint = nullptr,
                                 const FaceSource* face = nullptr);

}  // namespace volio::render::persp
