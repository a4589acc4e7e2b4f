// The mode table's internal half: each mode's entry point beside its
// description (volio/render_modes.h). Internal header.
#pragma once

#include "shearwarp/shearwarp_common.h"
#include "volio/render_modes.h"

namespace volio::render {

// Draws one frame of a mode: options checked (check_options), the cache
// prepared for the options' frame, channel and transfer function, the volume 3-D.
using DrawFn = Result<Image> (*)(const Volume& volume, const Options& options, SliceStacks& cache);

// The compositing half of a remote mode (ModeInfo::remote): the rows `section`
// picks of cache.intermediate(), and the warp that finishes the frame.
using CompositeFn = Result<WarpSetup> (*)(const Volume& volume, const Options& options, SliceStacks& cache,
                                          const SectionOf& section);

struct ModeEntry {
    ModeInfo info;
    DrawFn draw = nullptr;
    CompositeFn composite = nullptr;  // set for the remote modes
};

// The entry of `m`; null for a value outside the table.
const ModeEntry* mode_entry(Mode m);

}  // namespace volio::render
