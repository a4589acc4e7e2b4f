#include "shearwarp_persp.h"

#include "persp_render.h"

namespace volio::render {

namespace {

// The renderer's cached stacks and tables as the perspective pipeline takes
// them; `draw(sources, preint or null, face)` runs it.
template <class Draw>
auto with_sources(const Options& o, SliceStacks& stacks, Draw&& draw) {
    const double d0 = stacks.field().d0;
    const auto source = [&](int principal) {
        const ClassifiedStack& s = stacks.classified(principal);
        persp::StackView view;
        view.rgba = s.rgba.get();
        view.index = s.index;
        view.palette = s.indexed() ? s.palette.data() : nullptr;
        view.na = s.na;
        view.nb = s.nb;
        view.nc = s.nc;
        view.run_start = s.run_start.data();
        view.runs = s.runs.data();
        view.alpha_length = d0;
        return view;
    };
    persp::FaceSource face;
    if (o.clip && o.clip->opaque && o.mode != Mode::mip) {
        const Field& field = stacks.field();
        face.field.t = field.t.data();
        face.field.rgb = field.data_colour ? field.rgb.data() : nullptr;
        face.field.n = field.n;
        face.lut = &stacks.classify_table();
    }
    if (o.mode == Mode::preintegrated || o.mode == Mode::mip) {
        persp::PreintSource pre;
        pre.scalars = [&](int principal) {
            const ScalarStack& s = stacks.scalars(principal);
            persp::ScalarView view;
            view.t = s.t.data();
            view.na = s.na;
            view.nb = s.nb;
            view.nc = s.nc;
            view.d0 = d0;
            const bool ranges = s.row_max.size() == static_cast<std::size_t>(s.nc) * s.nb &&
                                s.row_min.size() == s.row_max.size();
            view.row_min = ranges ? s.row_min.data() : nullptr;
            view.row_max = ranges ? s.row_max.data() : nullptr;
            return view;
        };
        pre.mip = o.mode == Mode::mip;
        if (!pre.mip) pre.table = &stacks.preint(o.preint_table_size);
        pre.lut = &stacks.classify_table();
        pre.bilinear = o.preint_bilinear;
        return draw(persp::StackSource(source), &pre, &face);
    }
    return draw(persp::StackSource(source), nullptr, &face);
}

}  // namespace

Result<Image> render_shearwarp_perspective(const Volume& v, const Options& o, SliceStacks& stacks) {
    return with_sources(o, stacks, [&](const persp::StackSource& src, const persp::PreintSource* pre,
                                       const persp::FaceSource* face) {
        return persp::render_perspective(v.spec, o, src, stacks.pool(), stacks.intermediate(), stacks.take_image(0),
                                         pre, face);
    });
}

Result<WarpSetup> composite_shearwarp_perspective(const Volume& v, const Options& o, SliceStacks& stacks,
                                                  const SectionOf& section) {
    return with_sources(o, stacks, [&](const persp::StackSource& src, const persp::PreintSource* pre,
                                       const persp::FaceSource*) {
        return persp::composite_perspective(v.spec, o, src, stacks.pool(), stacks.intermediate(), pre, section);
    });
}

}  // namespace volio::render
