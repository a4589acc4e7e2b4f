#include "sheet.h"

#include <algorithm>

#include "cut_face.h"
#include "memory.h"
#include "view.h"

namespace volio::render {

Result<Image> render_sheet(const Field& f, int flat, const TfTable& fine, const Options& o, ThreadPool& pool,
                           std::vector<float> pixels) {
    const View view = make_view(o.camera, o.width, o.height, f);
    Image img = transparent_image(o.width, o.height, std::move(pixels));
    // An image has no depth for opacity per unit length to act over: the
    // transfer function's opacity is read relative to its largest, so that the
    // most opaque value shows at full strength (the opacity ramp is the window).
    const float a_max = fine.alpha_max;  // over the TF's whole domain (tf_table.cpp)
    if (!(a_max > 0)) return img;
    V3 lo, hi;
    drawn_box(f, o, lo, hi);  // along the flat axis [0, 0], or empty when a probe misses the plane
    if (!(lo[flat] <= hi[flat])) return img;
    pool.run(o.height, [&](int row, int) {
        for (int c = 0; c < o.width; ++c) {
            V3 org, dir;
            double tmin;
            view.ray(c, row, org, dir, tmin);
            if (dir[flat] == 0) continue;  // edge-on
            const double t = -org[flat] / dir[flat];
            if (!(t >= tmin)) continue;  // behind the eye
            V3 p = org + t * dir;
            p[flat] = 0;
            bool inside = true;
            for (int a = 0; a < 3; ++a) inside = inside && (a == flat || (p[a] >= lo[a] && p[a] <= hi[a]));
            if (!inside || (o.clip && dot(o.clip->normal, p) > o.clip->offset)) continue;
            double q[3], rgb[3] = {0, 0, 0}, e[4];
            for (int a = 0; a < 3; ++a) q[a] = f.voxel(a, p[a]);
            fine.lookup(trilinear(f, q, rgb), e);
            const double alpha = std::min(1.0, e[3] / a_max);
            const double* col = f.data_colour ? rgb : e;
            float* px = img.pixel(c, row);
            for (int k = 0; k < 3; ++k) px[k] = static_cast<float>(col[k] * alpha);
            px[3] = static_cast<float>(alpha);
        }
    });
    return img;
}

}  // namespace volio::render
