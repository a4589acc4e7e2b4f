// Two volumes compared by their images: both rendered from the same fixed
// views with the same transfer function, image against image (render::psnr).
// Used by `volio compare` and `volio validate --against`.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "json.h"
#include "volio/render.h"

namespace volio::cli {

// The views: axis-aligned, intermediate, near the 45-degree switch, oblique.
inline constexpr std::array<std::pair<double, double>, 4> kCompareViews{
    {{0, 0}, {30, 0}, {44, 0}, {30, 30}}};
inline constexpr int kCompareSize = 128;

struct ViewDifference {
    double azimuth = 0, elevation = 0;
    double rmse = 0, psnr_db = 0;  // psnr_db: infinity when the images are identical
    double reference_lit = 0;      // the lit fraction of A's image (render::image_content)
};

struct ImageDifference {
    render::Mode mode = render::Mode::shearwarp;
    int size = kCompareSize;
    std::vector<ViewDifference> views;
    double min_psnr_db = 0;
    // The comparison counts only when A (the reference) shows something in at
    // least one view (render::shows_something): two blank images are "identical"
    // whatever the volumes hold.
    bool reference_shows = false;
};

// `a` and `b` rendered with `tf` (channel `channel`, frame 0 of each) at the
// views: one TF for both, in mapped (physical) units, so that the images
// differ only by the data.
Result<ImageDifference> image_difference(const Volume& a, const Volume& b, const TransferFunction& tf,
                                         unsigned channel, render::Mode mode, int size = kCompareSize);

// "views": [...], "min_psnr_db" ... (psnr null when identical).
Json image_difference_json(const ImageDifference& d);

// Why the comparison does not count (A shows nothing), for messages.
std::string nothing_shown_text(const ImageDifference& d);

}  // namespace volio::cli
