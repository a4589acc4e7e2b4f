#include "compare_report.h"

#include <algorithm>
#include <cstdio>

#include "options.h"

namespace volio::cli {

std::string sig4(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", x);
    return b;
}

std::string fixed2(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", x);
    return b;
}

// "  compared: exact, every sample equal (N samples); not held by rvf: spacing, position"
std::string comparison_text(const VolumeComparison& c) {
    std::string s = cat("  compared: ", compare_check_name(c.check), ", ");
    if (!c.voxels_compared) {
        s += "voxels not compared";
    } else if (c.differing_samples == 0) {
        s += cat(c.check == CompareCheck::exact ? "every sample equal (" : "every sample within one step (",
                 std::to_string(c.samples_compared), " samples");
        if (c.check == CompareCheck::values)
            s += cat(", max error ", sig4(c.max_abs_error), ", step ", sig4(c.step));
        s += ")";
    } else {
        s += cat(std::to_string(c.differing_samples), " of ", std::to_string(c.samples_compared),
                 " samples differ (max error ", sig4(c.max_abs_error), ", rmse ", sig4(c.rmse), ")");
    }
    std::string not_held;
    for (const FieldCheck& f : c.fields)
        if (f.outcome == FieldCheck::Outcome::not_held) not_held += cat(not_held.empty() ? "" : ", ", f.field);
    if (!not_held.empty()) {
        const std::string& d = std::find_if(c.fields.begin(), c.fields.end(), [](const FieldCheck& f) {
                                   return f.outcome == FieldCheck::Outcome::not_held;
                               })->detail;
        s += cat("; ", d, ": ", not_held);
    }
    s += "\n";
    for (const std::string& n : c.notes) s += cat("  note: ", printable(n), "\n");
    return s;
}

std::string first_difference_text(const VolumeComparison& c) {
    if (!c.first_difference) return "";
    const FirstDifference& d = *c.first_difference;
    std::string s = cat("; first at frame ", std::to_string(d.frame), ", voxel (", std::to_string(d.voxel[0]), ", ",
                        std::to_string(d.voxel[1]), ", ", std::to_string(d.voxel[2]), ")");
    if (d.channel) s += cat(" channel ", std::to_string(d.channel));
    s += cat(": ", shortest(d.original.stored), " in the original, ", shortest(d.converted.stored), " here");
    if (c.check == CompareCheck::values)
        s += cat(" (", sig4(d.original.physical), " and ", sig4(d.converted.physical), " mapped)");
    return s;
}

Json comparison_json(const VolumeComparison& c) {
    Json j = Json::object();
    j.set("check", std::string(compare_check_name(c.check)));
    j.set("passed", c.passed());
    Json fields = Json::array();
    for (const FieldCheck& f : c.fields) {
        Json o = Json::object();
        o.set("field", f.field);
        o.set("outcome", std::string(field_outcome_name(f.outcome)));
        o.set("detail", f.detail);
        fields.push(std::move(o));
    }
    j.set("fields", std::move(fields));
    Json problems = Json::array();
    for (const std::string& p : c.problems) problems.push(Json(p));
    j.set("problems", std::move(problems));
    Json notes = Json::array();
    for (const std::string& n : c.notes) notes.push(Json(n));
    j.set("notes", std::move(notes));
    j.set("voxels_compared", c.voxels_compared);
    j.set("frames_compared", c.frames_compared);
    j.set("samples_compared", c.samples_compared);
    j.set("differing_samples", c.differing_samples);
    j.set("differing_voxels", c.differing_voxels);
    if (c.first_difference) {
        const FirstDifference& d = *c.first_difference;
        Json o = Json::object();
        o.set("frame", d.frame);
        Json xyz = Json::array();
        for (std::uint64_t x : d.voxel) xyz.push(Json(x));
        o.set("voxel", std::move(xyz));
        o.set("channel", d.channel);
        for (const auto& [name, sv] : {std::pair{"original", d.original}, std::pair{"converted", d.converted}}) {
            Json s = Json::object();
            s.set("stored", sv.stored);
            s.set("physical", sv.physical);
            o.set(name, std::move(s));
        }
        j.set("first_difference", std::move(o));
    } else {
        j.set("first_difference", Json());
    }
    j.set("max_abs_error", c.max_abs_error);
    j.set("rmse", c.rmse);
    j.set("step", c.step);
    return j;
}

}  // namespace volio::cli
