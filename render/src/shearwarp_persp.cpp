#include "shearwarp_persp.h"

#include "persp_render.h"

namespace volio::render {

Result<Image> render_shearwarp_perspective(const Volume& v, const Options& o, SliceStacks& stacks) {
    if (o.clip)
        return make_error(Errc::unsupported, "", std::nullopt,
                          "the clip plane is orthographic only in the shear-warps (perspective: mode reference)");
    const double d0 = stacks.field().d0;
    const auto source = [&](int principal) {
        const ClassifiedStack& s = stacks.classified(principal);
        persp::StackView view;
        view.rgba = s.rgba.get();
        view.na = s.na;
        view.nb = s.nb;
        view.nc = s.nc;
        view.run_start = s.run_start.data();
        view.runs = s.runs.data();
        view.alpha_length = d0;
        return view;
    };
    if (o.mode == Mode::preintegrated) {
        persp::PreintSource pre;
        pre.scalars = [&](int principal) {
            const ScalarStack& s = stacks.scalars(principal);
            persp::ScalarView view;
            view.t = s.t.data();
            view.na = s.na;
            view.nb = s.nb;
            view.nc = s.nc;
            view.d0 = d0;
            return view;
        };
        pre.table = &stacks.preint(o.preint_table_size);
        pre.bilinear = o.preint_bilinear;
        return persp::render_perspective(v.spec, o, source, stacks.pool(), stacks.intermediate(), &pre);
    }
    return persp::render_perspective(v.spec, o, source, stacks.pool(), stacks.intermediate());
}

}  // namespace volio::render
