// The front door: the options checked once, the cache prepared, then the
// mode's entry in the table (modes.cpp) draws.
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

Result<Image> Renderer::render(const Options& o) {
    if (Status s = check_options(volume_.spec, o); !s) return s.error();
    if (o.stats) *o.stats = RenderStats{};  // the modes that count fill it in
    SliceStacks& st = cache_->stacks;
    if (Status s = st.prepare(o); !s) return s.error();
    // A 2-D volume is drawn as the image it is, in every mode.
    if (const auto flat = flat_axis(volume_.spec.dims))
        return render_sheet(st.values(), *flat, st.fine_table(), o, st.pool(), st.take_image(0));
    return mode_entry(o.mode)->draw(volume_, o, st);  // check_options found the entry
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
