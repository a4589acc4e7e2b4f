// One rank's part of a remote frame (spec/remote.md §4): the slice stacks a
// Renderer would keep for the volume, and the compositing half of the
// shear-warp over a section of the intermediate image's scanlines; and the
// client's half, the warp. Internal header.
#pragma once

#include "common/warp.h"
#include "shearwarp/shearwarp_common.h"
#include "volio/render.h"

namespace volio::render::remote {

// The checks of check_options and what the remote path refuses: modes that
// are not remote (the references), the opaque cut face (drawn per output pixel
// from the volume), 2-D volumes (drawn as images, with no intermediate image).
Status check_remote_options(const Spec& spec, const Options& o);

// Rows [y_r, y_{r+1}) of `height` for rank r of `ranks`: the root (rank 0)
// weighs `root_share`, the others 1 (spec/remote.md §4).
RowSection section_of(int height, int rank, int ranks, double root_share);

class SectionRenderer {
public:
    explicit SectionRenderer(const Volume& volume) : volume_(volume), stacks_(volume) {}
    // Composites the section `section` picks into intermediate() (the rest
    // zero) for options checked by check_remote_options.
    Result<WarpSetup> composite(const Options& o, const SectionOf& section);
    Intermediate& intermediate() { return stacks_.intermediate(); }
    std::size_t stack_bytes() const { return stacks_.stack_bytes(); }

private:
    const Volume& volume_;
    SliceStacks stacks_;
};

// The client's half: `setup`'s warp of `im` onto `out` (sized and zeroed here),
// over the shared pool of `threads` threads; what the local renderer does.
void warp_frame(const Intermediate& im, const WarpSetup& setup, int threads, Image& out);

}  // namespace volio::render::remote
