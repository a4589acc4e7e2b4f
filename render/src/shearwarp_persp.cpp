#include "shearwarp_persp.h"

namespace volio::render {

// Replaced by the perspective shear-warp when that work lands (branch render-persp).
Result<Image> render_shearwarp_perspective(const Volume&, const Options&, SliceStacks&) {
    return make_error(Errc::unsupported, "", std::nullopt, "perspective shear-warp not built yet");
}

}  // namespace volio::render
