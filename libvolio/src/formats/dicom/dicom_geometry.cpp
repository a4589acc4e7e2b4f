// Series geometry: images ordered by ImagePositionPatient projected on the
// slice normal (never by file name or InstanceNumber), spacing from the
// positions, and every irregularity found reported in words.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>

#include "formats/dicom/dicom.h"

namespace volio::dicom {

namespace {

using Vec = std::array<double, 3>;

Vec cross(const Vec& a, const Vec& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec& a) { return std::sqrt(dot(a, a)); }
Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec add_scaled(const Vec& a, const Vec& b, double s) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }

std::string num(double d) {
    if (std::fabs(d) < 5e-7) d = 0;
    char b[32];
    auto r = std::to_chars(b, b + sizeof b, std::round(d * 1e6) / 1e6);
    return std::string(b, r.ptr);
}

// Positions closer than this along the normal are the same position (mm).
constexpr double kSamePosition = 1e-3;

}  // namespace

Result<Geometry> assemble(GeometryInput in, const std::string& name) {
    Geometry g;
    const Vec row{in.orientation[0], in.orientation[1], in.orientation[2]};
    const Vec col{in.orientation[3], in.orientation[4], in.orientation[5]};
    Vec normal = cross(row, col);
    const double nn = norm(normal);
    if (in.has_orientation && (nn < 1e-6 || std::fabs(norm(row) - 1) > 1e-2 || std::fabs(norm(col) - 1) > 1e-2))
        return make_error(Errc::corrupt, name, std::nullopt, "ImageOrientationPatient is not two unit vectors");
    if (nn > 1e-6) normal = {normal[0] / nn, normal[1] / nn, normal[2] / nn};
    const double sx = in.pixel_spacing[0], sy = in.pixel_spacing[1];

    auto& places = in.places;
    const bool all_placed =
        !places.empty() && std::all_of(places.begin(), places.end(), [](const Place& p) { return p.position.has_value(); });
    auto finish = [&](const Vec& first, const Vec& step_dir, double sz, std::uint64_t depth) {
        g.spacing = {sx, sy, sz};
        g.first_position = first;
        g.orientation = {row[0], row[1], row[2], col[0], col[1], col[2], step_dir[0], step_dir[1], step_dir[2]};
        Vec c = add_scaled(first, row, sx * (static_cast<double>(in.cols) - 1) / 2);
        c = add_scaled(c, col, sy * (static_cast<double>(in.rows) - 1) / 2);
        g.centre = add_scaled(c, step_dir, sz * (static_cast<double>(depth) - 1) / 2);
    };

    if (!all_placed) {
        // No positions: stored order, the slice spacing the file states.
        g.depth = places.size();
        g.order = places;
        if (places.size() > 1)
            g.findings.push_back({"no-positions", "images carry no ImagePositionPatient: kept in stored order"});
        Vec first = places.empty() || !places[0].position ? Vec{0, 0, 0} : *places[0].position;
        finish(first, nn > 1e-6 ? normal : Vec{0, 0, 1}, in.lone_spacing.value_or(1.0), g.depth);
        return g;
    }

    // Project, order (stable: equal positions keep their time order), group.
    std::vector<double> proj(places.size());
    for (std::size_t i = 0; i < places.size(); ++i) proj[i] = dot(*places[i].position, normal);
    std::vector<std::size_t> idx(places.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    bool monotonic = true;
    if (in.keep_stored_order && places.size() > 1) {
        const double dir = proj.back() - proj.front();
        for (std::size_t i = 1; i < proj.size(); ++i)
            if ((proj[i] - proj[i - 1]) * dir < -kSamePosition) monotonic = false;
    }
    if (!in.keep_stored_order || !monotonic) {
        std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
            if (std::fabs(proj[a] - proj[b]) > kSamePosition) return proj[a] < proj[b];
            return places[a].time_key < places[b].time_key;
        });
        if (in.keep_stored_order)
            g.findings.push_back({"frames-reordered", "frames are not stored in position order: sorted along the normal"});
    }
    // Groups of images at one position.
    std::vector<std::vector<std::size_t>> groups;
    for (std::size_t k : idx) {
        if (!groups.empty() && std::fabs(proj[k] - proj[groups.back().front()]) <= kSamePosition)
            groups.back().push_back(k);
        else
            groups.push_back({k});
    }
    if (in.keep_stored_order && monotonic && groups.size() > 1) {
        // Same-position images of a multi-frame file in stored order (time order).
        for (auto& gr : groups) std::stable_sort(gr.begin(), gr.end());
    }
    const std::size_t per = groups.front().size();
    const bool even = std::all_of(groups.begin(), groups.end(), [&](const auto& gr) { return gr.size() == per; });
    bool duplicates = false;
    if (per > 1 && even) {
        // Several time points at the same positions: they become time steps.
        g.time_points = per;
        g.depth = groups.size();
        if (g.time_points > 1)
            g.findings.push_back({"time-points", std::to_string(per) + " images at each of " +
                                                     std::to_string(groups.size()) + " positions: read as " +
                                                     std::to_string(per) + " time steps"});
    } else if (!even) {
        duplicates = true;
        std::size_t extra = 0;
        for (const auto& gr : groups) extra += gr.size() - 1;
        g.findings.push_back({"duplicate-positions", std::to_string(extra) + " image(s) share a position with another"});
        g.depth = places.size();
    } else {
        g.depth = groups.size();
    }

    // z order of representatives (first image of each group, or every image when duplicates).
    std::vector<std::size_t> zrep;
    if (duplicates) zrep = idx;
    else for (const auto& gr : groups) zrep.push_back(gr.front());
    const Vec first = *places[zrep.front()].position, last = *places[zrep.back()].position;
    double sz = in.lone_spacing.value_or(1.0);
    Vec step_dir = nn > 1e-6 ? normal : Vec{0, 0, 1};
    bool irregular = duplicates;
    if (zrep.size() > 1) {
        const Vec span = sub(last, first);
        const double along = dot(span, normal);
        sz = along / static_cast<double>(zrep.size() - 1);
        if (in.keep_stored_order && along < 0) {
            step_dir = {-normal[0], -normal[1], -normal[2]};
            sz = -sz;
        }
        // Gantry tilt: the slices' origins do not move along the normal.
        const Vec inplane = add_scaled(span, normal, -along);
        const double off = norm(inplane);
        if (off > 1e-3 * std::max(1.0, norm(span)) && std::fabs(along) > 0) {
            const double deg = std::atan2(off, std::fabs(along)) * 180.0 / 3.14159265358979323846;
            g.findings.push_back({"gantry-tilt", "slices are sheared by " + num(deg) +
                                                     " degrees (gantry tilt): the z axis follows the slice positions"});
            const double len = norm(span);
            step_dir = {span[0] / len, span[1] / len, span[2] / len};
            sz = len / static_cast<double>(zrep.size() - 1);
        }
        // Uniform spacing? List what was found.
        std::vector<double> d;
        for (std::size_t i = 1; i < zrep.size(); ++i) d.push_back(std::fabs(proj[zrep[i]] - proj[zrep[i - 1]]));
        const double mean = std::fabs(along) / static_cast<double>(d.size());
        const double tol = std::max(1e-3, 1e-2 * mean);
        const bool uniform = std::all_of(d.begin(), d.end(), [&](double x) { return std::fabs(x - mean) <= tol; });
        if (!uniform && !duplicates) {
            irregular = true;
            std::string list;
            for (double x : d) {
                if (!list.empty()) list += ' ';
                list += num(x);
            }
            g.findings.push_back({"non-uniform-spacing", "slice spacing is not uniform: " + list + " mm"});
            const double smallest = *std::min_element(d.begin(), d.end());
            std::uint64_t missing = 0;
            if (smallest > kSamePosition)
                for (double x : d) {
                    const double k = std::round(x / smallest);
                    if (k >= 2 && std::fabs(x - k * smallest) <= std::max(1e-3, 1e-2 * smallest))
                        missing += static_cast<std::uint64_t>(k) - 1;
                }
            if (missing)
                g.findings.push_back({"missing-slices", "about " + std::to_string(missing) +
                                                            " slice(s) missing at a spacing of " + num(smallest) + " mm"});
        }
    }
    if (irregular) {
        g.irregular = true;
        std::string pos;
        for (std::size_t k : zrep) {
            if (!pos.empty()) pos += ' ';
            pos += num(proj[k]);
        }
        if (!in.allow_irregular) {
            std::string why;
            for (const auto& f : g.findings) why += "; " + f.message;
            return make_error(Errc::unsupported, name, std::nullopt,
                              "irregular series" + why + " (--allow-irregular keeps it, with the real positions)");
        }
        g.metadata.emplace_back("dicom.slice_positions", pos);
    }

    g.order.clear();
    for (std::uint64_t t = 0; t < g.time_points; ++t)
        for (std::size_t z = 0; z < zrep.size(); ++z)
            g.order.push_back(places[duplicates ? zrep[z] : groups[z][t]]);
    finish(first, step_dir, sz, zrep.size());
    return g;
}

}  // namespace volio::dicom
