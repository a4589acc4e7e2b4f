// One rank's part of a remote frame (section.h).
#include "remote/section.h"

#include <algorithm>
#include <cmath>

#include "modes.h"

namespace volio::render::remote {

Status check_remote_options(const Spec& spec, const Options& o) {
    if (Status s = check_options(spec, o); !s) return s;
    auto usage = [](std::string m) { return make_error(Errc::usage, "", std::nullopt, std::move(m)); };
    const ModeEntry* e = mode_entry(o.mode);
    if (!e || !e->info.remote || !e->composite)
        return usage("mode " + std::string(mode_info(o.mode).name) + " is not drawn remotely (shearwarp, preint or mip)");
    if (o.clip && o.clip->opaque)
        return usage("the opaque cut face (--clip-opaque) is drawn per output pixel from the volume, not remotely");
    if (flat_axis(spec.dims)) return usage("a 2-D volume is drawn as an image, not remotely");
    return Status::success();
}

RowSection section_of(int height, int rank, int ranks, double root_share) {
    if (ranks <= 1) return {0, height};
    const double share = std::isfinite(root_share) ? std::clamp(root_share, 0.0, 1.0) : 0.5;
    const double total = share + (ranks - 1);
    auto edge = [&](int r) {
        if (r <= 0) return 0;
        if (r >= ranks) return height;
        return static_cast<int>(std::lround(height * ((share + (r - 1)) / total)));
    };
    return {edge(rank), edge(rank + 1)};
}

Result<WarpSetup> SectionRenderer::composite(const Options& o, const SectionOf& section) {
    if (Status s = check_remote_options(volume_.spec, o); !s) return s.error();
    if (Status s = stacks_.prepare(o); !s) return s.error();
    return mode_entry(o.mode)->composite(volume_, o, stacks_, section);
}

void warp_frame(const Intermediate& im, const WarpSetup& setup, int threads, Image& out) {
    out.rgba.assign(static_cast<std::size_t>(out.width) * out.height * 4, 0.0f);
    if (setup.blank) return;
    warp(im, setup.m, out, ThreadPool::shared(resolve_threads(threads)), setup.footprint ? &*setup.footprint : nullptr);
}

}  // namespace volio::render::remote
