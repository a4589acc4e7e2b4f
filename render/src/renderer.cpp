// The front door: the options checked once, the cache prepared, then the
// mode's entry in the table (modes.cpp) draws.
#include <algorithm>

#include "common/sheet.h"
#include "modes.h"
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

// Camera::mirror: columns reversed in every row.
Result<Image> mirrored(Result<Image> img, bool mirror) {
    if (!img || !mirror) return img;
    for (int r = 0; r < img->height; ++r)
        for (int c = 0, e = img->width - 1; c < e; ++c, --e)
            std::swap_ranges(img->pixel(c, r), img->pixel(c, r) + 4, img->pixel(e, r));
    return img;
}

}  // namespace

Result<Image> Renderer::render(const Options& o) {
    if (Status s = check_options(volume_.spec, o); !s) return s.error();
    if (o.stats) *o.stats = RenderStats{};  // the modes that count fill it in
    SliceStacks& st = cache_->stacks;
    if (Status s = st.prepare(o); !s) return s.error();
    // A 2-D volume is drawn as the image it is, in every mode.
    if (const auto flat = flat_axis(volume_.spec.dims))
        return mirrored(render_sheet(st.values(), *flat, st.fine_table(), o, st.pool(), st.take_image(0)),
                        o.camera.mirror);
    return mirrored(mode_entry(o.mode)->draw(volume_, o, st), o.camera.mirror);  // check_options found the entry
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
