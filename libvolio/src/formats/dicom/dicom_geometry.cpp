// Series geometry: images ordered by ImagePositionPatient projected on the
// slice normal (never by file name or InstanceNumber), spacing from the
// positions, and every irregularity found reported in words.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <set>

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

// The time keys that order this series: each only when every image has it
// (spec/DICOM.md "Time points"); TriggerTime only where it differs at one position.
struct TimeOrder {
    bool temporal = true, acquired = true, time_of_day = true, trigger = true, instance = true;

    explicit TimeOrder(const std::vector<Place>& places) {
        for (const Place& p : places) {
            const TimeKeys& k = p.values->keys;
            temporal = temporal && k.temporal;
            acquired = acquired && k.acquired;
            time_of_day = time_of_day && k.time_of_day;
            trigger = trigger && k.trigger;
            instance = instance && k.instance;
        }
        if (acquired) time_of_day = false;
    }
    // Keeps TriggerTime only when some group of images (one position) holds different ones.
    void trigger_where_it_differs(const std::vector<Place>& places, const std::vector<std::vector<std::size_t>>& groups) {
        if (!trigger) return;
        bool differs = false;
        for (const auto& gr : groups)
            for (std::size_t k : gr)
                if (*places[k].values->keys.trigger != *places[gr.front()].values->keys.trigger) differs = true;
        trigger = trigger && differs;
    }
    // a before b: the keys in order, then the stored frame order, then SOPInstanceUID.
    bool earlier(const Place& a, const Place& b) const {
        const TimeKeys& x = a.values->keys;
        const TimeKeys& y = b.values->keys;
        auto cmp = [](double u, double v) { return u < v ? -1 : (u > v ? 1 : 0); };
        int c = 0;
        if (!c && temporal) c = cmp(*x.temporal, *y.temporal);
        if (!c && acquired) c = cmp(*x.acquired, *y.acquired);
        if (!c && time_of_day) c = cmp(*x.time_of_day, *y.time_of_day);
        if (!c && trigger) c = cmp(*x.trigger, *y.trigger);
        if (!c && instance) c = cmp(*x.instance, *y.instance);
        if (!c) c = cmp(static_cast<double>(a.frame), static_cast<double>(b.frame));
        if (!c) c = x.uid.compare(y.uid);
        return c < 0;
    }
    std::string words() const {
        std::string w;
        auto add = [&](bool on, const char* what) {
            if (on) w += (w.empty() ? "" : ", ") + std::string(what);
        };
        add(temporal, "TemporalPositionIdentifier/Index");
        add(acquired, "acquisition date and time");
        add(time_of_day, "AcquisitionTime");
        add(trigger, "TriggerTime");
        add(instance, "InstanceNumber");
        return w.empty() ? std::string("no time keys: stored frame order, then SOPInstanceUID") : w;
    }
};

std::string kind_key(const Place& p) {
    std::string k;
    for (const auto& [f, v] : p.values->keys.kind) k += f + '=' + v + '\n';
    return k;
}

// The images at each position (`groups`, equally many) put in time-point order:
// afterwards groups[z][t] is time point t at position z. Images that differ in
// kind go by kind, the same kind in the same time point everywhere (when every
// position holds the same kinds); time points are ordered by their earliest image.
void order_time_points(const std::vector<Place>& places, std::vector<std::vector<std::size_t>>& groups,
                       const TimeOrder& order, Geometry& g) {
    std::vector<std::string> kinds(places.size());
    std::map<std::string, std::size_t> distinct;
    for (const auto& gr : groups)
        for (std::size_t k : gr) ++distinct[kinds[k] = kind_key(places[k])];
    bool split = distinct.size() > 1;
    if (split) {
        // Every position must hold the same kinds, as often.
        auto count = [&](const std::vector<std::size_t>& gr) {
            std::map<std::string, std::size_t> c;
            for (std::size_t k : gr) ++c[kinds[k]];
            return c;
        };
        const auto first = count(groups.front());
        for (const auto& gr : groups)
            if (count(gr) != first) split = false;
    }
    // The fields whose values differ between the kinds.
    std::vector<std::string> fields;
    if (distinct.size() > 1) {
        std::map<std::string, std::set<std::string>> values;
        std::set<std::string> all;
        for (const auto& gr : groups)
            for (std::size_t k : gr)
                for (const auto& [f, v] : places[k].values->keys.kind) all.insert(f);
        for (const auto& gr : groups)
            for (std::size_t k : gr)
                for (const std::string& f : all) {
                    std::string v = "(none)";
                    for (const auto& [kf, kv] : places[k].values->keys.kind)
                        if (kf == f) v = kv;
                    values[f].insert(v);
                }
        for (const std::string& f : all)
            if (values[f].size() > 1) fields.push_back(f);
    }
    std::string field_list;
    for (const auto& f : fields) field_list += (field_list.empty() ? "" : ", ") + f;
    if (distinct.size() > 1 && !split)
        g.findings.push_back({"image-kinds", "images at one position differ in " + field_list +
                                                 ", but not alike at every position: time order alone makes the time points"});

    // At each position: by kind, then in time; the n-th image of a kind is that kind's n-th repetition.
    using Volume = std::pair<std::string, std::size_t>;  // kind, repetition
    std::map<Volume, std::size_t> earliest;              // -> place index
    std::vector<std::map<Volume, std::size_t>> at(groups.size());
    for (std::size_t z = 0; z < groups.size(); ++z) {
        auto& gr = groups[z];
        std::stable_sort(gr.begin(), gr.end(), [&](std::size_t a, std::size_t b) {
            if (split && kinds[a] != kinds[b]) return kinds[a] < kinds[b];
            return order.earlier(places[a], places[b]);
        });
        std::map<std::string, std::size_t> seen;
        for (std::size_t i = 0; i < gr.size(); ++i) {
            const Volume v{split ? kinds[gr[i]] : std::string(), split ? seen[kinds[gr[i]]]++ : i};
            at[z][v] = gr[i];
            auto [it, fresh] = earliest.try_emplace(v, gr[i]);
            if (!fresh && order.earlier(places[gr[i]], places[it->second])) it->second = gr[i];
        }
    }
    std::vector<Volume> volumes;
    for (const auto& [v, k] : earliest) volumes.push_back(v);
    std::stable_sort(volumes.begin(), volumes.end(), [&](const Volume& a, const Volume& b) {
        const Place& pa = places[earliest[a]];
        const Place& pb = places[earliest[b]];
        if (order.earlier(pa, pb)) return true;
        if (order.earlier(pb, pa)) return false;
        return a < b;
    });
    for (std::size_t z = 0; z < groups.size(); ++z)
        for (std::size_t t = 0; t < volumes.size(); ++t) groups[z][t] = at[z][volumes[t]];

    std::string msg = std::to_string(volumes.size()) + " images at each of " + std::to_string(groups.size()) +
                      " positions: read as " + std::to_string(volumes.size()) + " time steps, ordered by " +
                      order.words();
    g.metadata.emplace_back("dicom.time_order", order.words());
    if (split) {
        msg += "; they differ in " + field_list;
        std::string list;
        for (std::size_t t = 0; t < volumes.size(); ++t) {
            list += (t ? "; " : "") + std::to_string(t + 1) + ":";
            for (const std::string& f : fields) {
                std::string v = "(none)";
                for (const auto& [kf, kv] : places[groups.front()[t]].values->keys.kind)
                    if (kf == f) v = kv;
                list += " " + f + "=" + v;
            }
        }
        g.metadata.emplace_back("dicom.time_point_kinds", list);
    }
    g.findings.push_back({"time-points", msg});
}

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
    g.patient = in.has_orientation ||
                std::any_of(places.begin(), places.end(), [](const Place& p) { return p.position.has_value(); });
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

    if (!all_placed && (in.keep_stored_order || places.size() < 2)) {
        // One file without positions: its frames in stored order, the slice spacing it states.
        g.depth = places.size();
        g.order = places;
        if (places.size() > 1)
            g.findings.push_back({"no-positions", "images carry no ImagePositionPatient: kept in stored order"});
        Vec first = places.empty() || !places[0].position ? Vec{0, 0, 0} : *places[0].position;
        finish(first, nn > 1e-6 ? normal : Vec{0, 0, 1}, in.lone_spacing.value_or(1.0), g.depth);
        return g;
    }
    if (!all_placed) {
        // Files without positions are no stack of slices: their z spacing is not known.
        TimeOrder order(places);
        std::vector<std::size_t> idx(places.size());
        for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
        order.trigger_where_it_differs(places, {idx});
        std::map<std::size_t, std::vector<std::size_t>> by_file;  // source -> its images, stored order
        for (std::size_t i = 0; i < places.size(); ++i) by_file[places[i].source].push_back(i);
        const bool none_placed =
            std::none_of(places.begin(), places.end(), [](const Place& p) { return p.position.has_value(); });
        const std::size_t per = by_file.begin()->second.size();
        const bool even = std::all_of(by_file.begin(), by_file.end(), [&](const auto& f) { return f.second.size() == per; });
        if (none_placed && even) {
            // Each file one time point, in time order; a multi-frame file's frames its slices.
            std::vector<std::size_t> files;
            for (const auto& [src, images] : by_file) files.push_back(src);
            std::stable_sort(files.begin(), files.end(), [&](std::size_t a, std::size_t b) {
                return order.earlier(places[by_file[a].front()], places[by_file[b].front()]);
            });
            for (std::size_t f : files)
                for (std::size_t i : by_file[f]) g.order.push_back(places[i]);
            g.depth = per;
            g.time_points = files.size();
            g.findings.push_back({"no-positions", std::to_string(files.size()) +
                                                      " files carry no ImagePositionPatient: read as " +
                                                      std::to_string(files.size()) + " time points, ordered by " +
                                                      order.words() + ", not as slices"});
            g.metadata.emplace_back("dicom.time_order", order.words());
            finish(Vec{0, 0, 0}, nn > 1e-6 ? normal : Vec{0, 0, 1}, per > 1 ? in.lone_spacing.value_or(1.0) : 1.0, per);
            return g;
        }
        std::stable_sort(idx.begin(), idx.end(),
                         [&](std::size_t a, std::size_t b) { return order.earlier(places[a], places[b]); });
        for (std::size_t i : idx) g.order.push_back(places[i]);
        g.depth = places.size();
        g.findings.push_back({"no-positions", "some images carry no ImagePositionPatient: stacked in the order of " +
                                                  order.words() + "; the z spacing is unknown (1)"});
        finish(Vec{0, 0, 0}, nn > 1e-6 ? normal : Vec{0, 0, 1}, 1.0, g.depth);
        return g;
    }

    // Project, order by position, group; the images at one position are put in time order then.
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
        // By position; images at one position are put in time order below.
        std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
            return std::fabs(proj[a] - proj[b]) > kSamePosition && proj[a] < proj[b];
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
    TimeOrder time_order(places);
    time_order.trigger_where_it_differs(places, groups);
    const std::size_t per = groups.front().size();
    const bool even = std::all_of(groups.begin(), groups.end(), [&](const auto& gr) { return gr.size() == per; });
    bool duplicates = false;
    if (per > 1 && even) {
        // Several time points at the same positions: they become time steps.
        g.time_points = per;
        g.depth = groups.size();
        order_time_points(places, groups, time_order, g);
    } else if (!even) {
        duplicates = true;
        for (auto& gr : groups)
            std::stable_sort(gr.begin(), gr.end(),
                             [&](std::size_t a, std::size_t b) { return time_order.earlier(places[a], places[b]); });
        idx.clear();
        for (const auto& gr : groups) idx.insert(idx.end(), gr.begin(), gr.end());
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
