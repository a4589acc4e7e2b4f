#include "render_compare.h"

#include <algorithm>
#include <limits>

#include "options.h"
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
        const render::ImageContent content = render::image_content(*ia);
        ViewDifference v{az, el, render::rmse(*ia, *ib), render::psnr(*ia, *ib), content.lit_fraction};
        d.min_psnr_db = std::min(d.min_psnr_db, v.psnr_db);
        d.reference_shows = d.reference_shows || render::shows_something(content);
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
        o.set("reference_lit", v.reference_lit);
        views.push(std::move(o));
    }
    j.set("views", std::move(views));
    j.set("min_psnr_db", d.min_psnr_db);
    j.set("reference_shows", d.reference_shows);
    return j;
}

std::string nothing_shown_text(const ImageDifference& d) {
    double most = 0;
    for (const ViewDifference& v : d.views) most = std::max(most, v.reference_lit);
    return cat("the reference's renderings show nothing (at most ", shortest(100 * most),
               " % of the pixels lit in a view, ", shortest(100 * render::kMinLit),
               " % needed): the images cannot tell the volumes apart; pick a transfer function "
               "that shows the data (--tf, --preset)");
}

}  // namespace volio::cli
