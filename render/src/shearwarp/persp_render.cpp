#include "persp_render.h"

#include <algorithm>
#include <cmath>

#include "texture/texture_mode.h"

namespace volio::render::persp {

Result<WarpSetup> composite_perspective(const Spec& spec, const Options& options, const StackSource& stacks,
                                        ThreadPool& pool, Intermediate& intermediate, const PreintSource* preint,
                                        const SectionOf& section) {
    const Camera& cam = options.camera;
    // check_options (modes.cpp) has checked the camera, the size and the clip
    // plane; a missing distance is a caller's slip, not the user's.
    if (!cam.distance) return make_error(Errc::internal, "", std::nullopt, "perspective needs an eye distance");
    WarpSetup setup;
    setup.rows = {0, 0};
    const Factorization f = factorize(spec, cam, options.probe);
    const SliceRange slices = visible_slices(f, near_plane_depth);
    const Mat3 ps = pixel_to_slopes(f, spec, cam, options.width, options.height);
    const IntermediateGrid grid =
        intermediate_grid(f, slices, ps, options.width, options.height, options.quality);
    if (grid.empty()) {  // behind the eye or out of view: black
        intermediate.reset(0, 0);
        return setup;
    }
    CompositeSettings settings;
    settings.near_depth = near_plane_depth;
    if (options.clip) settings.clip = clip_index(f, *options.clip);
    settings.ert_threshold = options.ert_threshold >= 1 || !(options.ert_threshold > 0)
                                 ? 2.0f
                                 : static_cast<float>(options.ert_threshold);
    const int height = std::max(grid.height, 0);
    settings.rows = section ? section(height) : RowSection{};
    settings.rows.first = std::clamp(settings.rows.first, 0, height);
    settings.rows.end = std::clamp(settings.rows.end, settings.rows.first, height);
    const auto matches = [&](int na, int nb, int nc) {
        return na == static_cast<int>(f.dims[0]) && nb == static_cast<int>(f.dims[1]) &&
               nc == static_cast<int>(f.dims[2]);
    };
    const Error mismatch = make_error(Errc::internal, "", std::nullopt,
                                      "perspective shear-warp: slice stack does not match the volume");
    if (preint) {
        const ScalarView stack = preint->scalars(f.principal);
        if (!matches(stack.na, stack.nb, stack.nc) || (preint->mip ? !preint->lut : !preint->table))
            return mismatch;
        if (preint->mip)
            composite_mip(stack, *preint->lut, f, slices, grid, settings, intermediate, pool);
        else
            composite_preintegrated(stack, *preint->table, preint->bilinear, f, slices, grid,
                                    settings, intermediate, pool);
    } else {
        const StackView stack = stacks(f.principal);
        if (!matches(stack.na, stack.nb, stack.nc)) return mismatch;
        composite_slices(stack, f, slices, grid, settings, intermediate, pool);
    }
    setup.blank = false;
    setup.m = warp_coefficients(warp_matrix(ps, grid));
    setup.rows = settings.rows;
    return setup;
}

Result<Image> render_perspective(const Spec& spec, const Options& options, const StackSource& stacks,
                                 ThreadPool& pool, Intermediate& intermediate, std::vector<float> pixels,
                                 const PreintSource* preint, const FaceSource* face) {
    Image img = transparent_image(options.width, options.height, std::move(pixels));
    auto setup = composite_perspective(spec, options, stacks, pool, intermediate, preint, {});
    if (!setup) return setup.take_error();
    if (setup->blank) return img;
    if (options.gl_warp) {  // one textured quad (texture/texture_mode.h)
        if (Status st = gl_warp(intermediate, setup->m, img); !st) return st.error();
    } else {
        warp(intermediate, setup->m, img, pool);
    }
    if (options.clip && options.clip->opaque && face && face->lut && !(preint && preint->mip)) {
        const Camera& cam = options.camera;
        const Factorization f = factorize(spec, cam, options.probe);
        const Mat3 ps = pixel_to_slopes(f, spec, cam, options.width, options.height);
        draw_cut_face(face->field, *face->lut, f, clip_index(f, *options.clip), ps, near_plane_depth, img, pool);
    }
    return img;
}

}  // namespace volio::render::persp
