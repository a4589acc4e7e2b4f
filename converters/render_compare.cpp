#include "render_compare.h"

#include <algorithm>
#include <limits>

#include "render_setup.h"

namespace volio::cli {

Result<ImageDifference> image_difference(const Volume& a, const Volume& b, const TransferFunction& tf,
                                         unsigned channel, render::Mode mode, int size) {
    ImageDifference d;
    d.mode = mode;
    d.size = size;
    d.min_psnr_db = std::numeric_limits<double>::infinity();
    render::Renderer ra(a), rb(b);
    render::Options o;
    o.mode = mode;
    o.width = o.height = size;
    o.channel = channel;
    o.tf = tf;
    for (const auto& [az, el] : kCompareViews) {
        o.camera.azimuth_deg = az;
        o.camera.elevation_deg = el;
        auto ia = ra.render(o);
        if (!ia) return ia.take_error();
        auto ib = rb.render(o);
        if (!ib) return ib.take_error();
        ViewDifference v{az, el, render::rmse(*ia, *ib), render::psnr(*ia, *ib)};
        d.min_psnr_db = std::min(d.min_psnr_db, v.psnr_db);
        d.views.push_back(v);
    }
    return d;
}

Json image_difference_json(const ImageDifference& d) {
    Json j = Json::object();
    j.set("mode", std::string(mode_name(d.mode)));
    j.set("width", d.size);
    j.set("height", d.size);
    Json views = Json::array();
    for (const ViewDifference& v : d.views) {
        Json o = Json::object();
        o.set("azimuth", v.azimuth);
        o.set("elevation", v.elevation);
        o.set("rmse", v.rmse);
        o.set("psnr_db", v.psnr_db);  // null when identical (infinite)
        views.push(std::move(o));
    }
    j.set("views", std::move(views));
    j.set("min_psnr_db", d.min_psnr_db);
    return j;
}

}  // namespace volio::cli
