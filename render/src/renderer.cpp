#include <cmath>
#include <string>

#include "reference.h"
#include "shearwarp_common.h"
#include "shearwarp_ortho.h"
#include "shearwarp_persp.h"
#include "sheet.h"
#include "volio/render.h"

namespace volio::render {

struct Renderer::Cache {
    explicit Cache(const Volume& v) : stacks(v) {}
    SliceStacks stacks;
};

Renderer::Renderer(const Volume& volume) : volume_(volume), cache_(std::make_unique<Cache>(volume)) {}
Renderer::~Renderer() = default;

std::size_t Renderer::stack_bytes() const { return cache_->stacks.stack_bytes(); }

namespace {

Error usage(std::string msg) { return make_error(Errc::usage, "", std::nullopt, std::move(msg)); }

bool finite(double v) { return std::isfinite(v); }

}  // namespace

Result<Image> Renderer::render(const Options& o) {
    if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384)
        return usage("image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                     " is not in 1..16384");
    const Camera& cam = o.camera;
    if (!finite(cam.azimuth_deg) || !finite(cam.elevation_deg) || !finite(cam.roll_deg) || !finite(cam.scale) ||
        cam.scale < 0)
        return usage("the view needs finite angles and a scale >= 0");
    if (cam.distance && (!finite(*cam.distance) || !finite(cam.fov_deg) ||
                         cam.fov_deg <= 0 || cam.fov_deg >= 180))
        return usage("perspective needs a finite eye distance and a field of view in (0, 180) degrees");
    if (o.clip) {
        const auto& n = o.clip->normal;
        if (!finite(n[0]) || !finite(n[1]) || !finite(n[2]) || !finite(o.clip->offset) ||
            n[0] * n[0] + n[1] * n[1] + n[2] * n[2] == 0)
            return usage("the clip plane needs a finite, non-zero normal and a finite offset");
    }
    if (o.probe)
        for (int a = 0; a < 3; ++a)
            if (!finite(o.probe->min[a]) || !finite(o.probe->max[a])) return usage("the probe box must be finite");
    if (o.stats) *o.stats = RenderStats{};  // the modes that count fill it in
    SliceStacks& st = cache_->stacks;
    if (Status s = st.prepare(o); !s) return s.error();
    // A 2-D volume is drawn as the image it is, in every mode.
    if (const auto flat = flat_axis(volume_.spec.dims))
        return render_sheet(st.values(), *flat, st.fine_table(), o, st.pool(), st.take_image(0));

    switch (o.mode) {
        case Mode::reference:
        case Mode::reference_mip:
            return render_reference(st.values(), st.fine_table(), o, st.pool(), o.mode == Mode::reference_mip,
                                    st.take_image(0));
        case Mode::shearwarp:
        case Mode::preintegrated:
        case Mode::mip:
            if (cam.distance) return render_shearwarp_perspective(volume_, o, st);
            return render_shearwarp_orthographic(o, st);
    }
    return usage("unknown render mode");
}

Status Renderer::render(const Options& o, Image& out) {
    cache_->stacks.keep_image(std::move(out.rgba));
    out = Image{};
    auto img = render(o);
    if (!img) return img.take_error();
    out = std::move(*img);
    return Status::success();
}

}  // namespace volio::render
