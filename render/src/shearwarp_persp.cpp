#include "shearwarp_persp.h"

#include "persp_render.h"

namespace volio::render {

Result<Image> render_shearwarp_perspective(const Volume& v, const Options& o, SliceStacks& stacks) {
    if (o.mode == Mode::preintegrated)
        return make_error(Errc::unsupported, "", std::nullopt,
                          "pre-integrated shear-warp is orthographic only (perspective: mode shearwarp)");
    const double d0 = stacks.field().d0;
    const auto source = [&](int principal) {
        const ClassifiedStack& s = stacks.classified(principal);
        persp::StackView view;
        view.rgba = s.rgba.data();
        view.na = s.na;
        view.nb = s.nb;
        view.nc = s.nc;
        view.run_start = s.run_start.data();
        view.runs = s.runs.data();
        view.alpha_length = d0;
        return view;
    };
    return persp::render_perspective(v.spec, o, source, stacks.pool(), stacks.intermediate());
}

}  // namespace volio::render
