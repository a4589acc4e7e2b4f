// A converted volume against its original (spec/compare.md): header fields
// within stated tolerances, then every sample, bit for bit where the type and
// mapping agree, in physical values within one quantisation step otherwise.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "formats/xvf/xvf.h"
#include "model/dispatch.h"
#include "volio/compare.h"
#include "volio/ops.h"

namespace volio {

const char* compare_check_name(CompareCheck c) { return c == CompareCheck::exact ? "exact" : "values"; }

const char* field_outcome_name(FieldCheck::Outcome o) {
    switch (o) {
        case FieldCheck::Outcome::agree: return "agree";
        case FieldCheck::Outcome::differs: return "differs";
        case FieldCheck::Outcome::not_held: return "not held";
    }
    return "agree";
}

namespace {

// The tolerances of spec/compare.md.
constexpr double kSpacingRel = 1e-6;
constexpr double kPositionMm = 1e-3;
constexpr double kPositionRel = 1e-6;  // of the original's largest extent
constexpr double kDirection = 1e-6;
constexpr double kDurationRel = 1e-6;
constexpr double kMappingRel = 1e-6;   // of the larger mapped span
constexpr double kRescaleRel = 1e-6;
constexpr double kValueRel = 1e-6;     // values check: on top of one step

std::string num(double v) {
    char b[32];
    auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
}

template <std::size_t N>
std::string nums(const std::array<double, N>& a) {
    std::string out;
    for (std::size_t i = 0; i < N; ++i) {
        if (i) out += ' ';
        out += num(a[i]);
    }
    return out;
}

std::string dims_text(const Spec& s) {
    return std::to_string(s.dims[0]) + "x" + std::to_string(s.dims[1]) + "x" + std::to_string(s.dims[2]);
}

std::string range_text(const Range& r) { return num(r.min) + ".." + num(r.max); }

std::string rescale_text(const std::optional<Rescale>& r) {
    return r ? "slope " + num(r->slope) + ", intercept " + num(r->intercept) : std::string("none");
}

bool near(double a, double b, double tol) { return a == b || std::fabs(a - b) <= tol; }

bool near_rel(double a, double b, double rel) {
    return near(a, b, rel * std::max(std::fabs(a), std::fabs(b)));
}

// The mapping of channel c, as the sample -> physical affine map of spec/compare.md.
struct Affine {
    double lo = 0.0, scale = 1.0, type_lo = 0.0;
    double operator()(double stored) const { return lo + (stored - type_lo) * scale; }
};

Affine affine(const Spec& s, std::uint32_t c) {
    if (is_float(s.type)) return {};
    const auto [tlo, thi] = natural_range(s.type);
    const Range& m = s.channels[c].mapped;
    return {m.min, (m.max - m.min) / (thi - tlo), tlo};
}

bool same_mapping(const Range& a, const Range& b) {
    const double tol = kMappingRel * std::max(std::fabs(a.max - a.min), std::fabs(b.max - b.min));
    return near(a.min, b.min, tol) && near(a.max, b.max, tol);
}

template <class T>
T load(const std::byte* p, std::size_t i) {
    T x;
    std::memcpy(&x, p + i * sizeof(T), sizeof(T));
    return x;
}

}  // namespace

unsigned held_fields(const FormatInfo& format, const Spec& original, const FormatOptions& writer_options) {
    if (!format.make_writer) return keeps_everything;
    auto writer = format.make_writer();
    if (!writer || !writer->configure(writer_options).ok()) return keeps_everything;
    // A probe whose fields all differ from the defaults: whatever the writer
    // says it drops of it, the format does not hold. unkept() names them.
    const Spec d;
    Spec probe = original;
    if (probe.spacing == d.spacing) probe.spacing = {0.5, 0.75, 1.25};
    if (probe.position == d.position) probe.position = {1.5, -2.5, 3.5};
    if (probe.orientation == d.orientation) probe.orientation = {0, 1, 0, -1, 0, 0, 0, 0, 1};
    if (probe.frame == d.frame) probe.frame = Frame::lps;
    if (probe.frame_duration == d.frame_duration) probe.frame_duration = 0.25;
    Spec typed = original;
    typed.reset_ranges();
    for (std::size_t c = 0; c < probe.channels.size(); ++c)
        if (probe.channels[c].mapped == typed.channels[c].mapped) probe.channels[c].mapped = Range{0.25, 0.75};
    if (!probe.rescale) probe.rescale = Rescale{2.0, 3.0};
    unsigned held = keeps_everything;
    for (const std::string& what : writer->drops(probe)) {
        if (what == "spacing") held &= ~unsigned{keeps_spacing};
        else if (what == "position") held &= ~unsigned{keeps_position};
        else if (what == "orientation") held &= ~unsigned{keeps_orientation};
        else if (what == "anatomical frame") held &= ~unsigned{keeps_frame};
        else if (what == "time-step duration") held &= ~unsigned{keeps_frame_duration};
        else if (what.starts_with("value ranges") || what.starts_with("per-channel ranges"))
            held &= ~unsigned{keeps_ranges};
        else if (what.starts_with("rescale")) held &= ~unsigned{keeps_rescale};
    }
    return held;
}

CompareOptions compare_options_for(const FormatInfo& format, const Spec& original,
                                   const FormatOptions& writer_options) {
    return {held_fields(format, original, writer_options), std::string(format.name), std::nullopt};
}

CompareOptions compare_options_for(const OpenedVolume& converted, const Spec& original) {
    if (!converted.format) return {};
    FormatOptions writer;
    if (converted.format->name == "xvf" && converted.source) {
        // Text XVF holds less than binary XVF (no orientation, no rescale).
        std::array<std::byte, 9> head{};
        auto n = converted.source->read_some(0, head);
        if (n && (*n < head.size() || std::memcmp(head.data(), xvf::kBinaryMagic, head.size()) != 0))
            writer = {{"flavor", "virvo"}};
    }
    return compare_options_for(*converted.format, original, writer);
}

VolumeComparer::VolumeComparer(const Spec& original, const Spec& converted, const CompareOptions& options)
    : a_(original), b_(converted) {
    VolumeComparison& r = report_;
    const std::string target = options.target_format.empty() ? std::string("the target format")
                                                              : options.target_format;
    auto field = [&](const std::string& name, bool agree, const std::string& detail, bool fails = true) {
        r.fields.push_back({name, agree ? FieldCheck::Outcome::agree : FieldCheck::Outcome::differs, detail});
        if (!agree && fails) r.problems.push_back(name + ": " + detail);
    };
    auto held = [&](unsigned bit, const std::string& name) {
        if (options.held & bit) return true;
        r.fields.push_back({name, FieldCheck::Outcome::not_held, "not held by " + target});
        return false;
    };
    auto pair = [](const std::string& a, const std::string& b) {
        return a + " (original) and " + b + " (converted)";
    };

    field("dims", a_.dims == b_.dims, pair(dims_text(a_), dims_text(b_)));
    field("frames", a_.frames == b_.frames, pair(std::to_string(a_.frames), std::to_string(b_.frames)));
    field("channels", a_.channel_count() == b_.channel_count(),
          pair(std::to_string(a_.channel_count()), std::to_string(b_.channel_count())));
    if (held(keeps_spacing, "spacing")) {
        bool ok = true;
        for (int i = 0; i < 3; ++i) ok = ok && near_rel(a_.spacing[i], b_.spacing[i], kSpacingRel);
        field("spacing", ok, pair(nums(a_.spacing), nums(b_.spacing)));
    }
    // Geometry compared in the original's patient frame (a frameless original: LPS,
    // the frame writers that must state one give it). A frameless original has no frame to keep.
    Spec bg = b_;
    if (is_patient(bg.frame)) convert_frame(bg, is_patient(a_.frame) ? a_.frame : Frame::lps);
    if (a_.frame != Frame::none && held(keeps_frame, "frame"))
        field("frame", a_.frame == b_.frame || (is_patient(a_.frame) && is_patient(b_.frame)),
              pair(frame_name(a_.frame), frame_name(b_.frame)));
    if (held(keeps_position, "position")) {
        double extent = 0.0;
        for (int i = 0; i < 3; ++i)
            extent = std::max(extent, static_cast<double>(a_.dims[i]) * std::fabs(a_.spacing[i]));
        const double tol = std::max(kPositionMm, kPositionRel * extent);
        bool ok = true;
        for (int i = 0; i < 3; ++i) ok = ok && near(a_.position[i], bg.position[i], tol);
        field("position", ok, pair(nums(a_.position), nums(bg.position)));
    }
    if (held(keeps_orientation, "orientation")) {
        bool ok = true;
        for (int i = 0; i < 9; ++i) ok = ok && near(a_.orientation[i], bg.orientation[i], kDirection);
        field("orientation", ok, pair(nums(a_.orientation), nums(bg.orientation)));
    }
    if (a_.frames > 1 && held(keeps_frame_duration, "frame_duration"))
        field("frame_duration", near_rel(a_.frame_duration, b_.frame_duration, kDurationRel),
              pair(num(a_.frame_duration), num(b_.frame_duration)));

    // The check: exact unless the type or a held mapping changed.
    const bool same_type = a_.type == b_.type;
    field("type", same_type, pair(sample_type_name(a_.type), sample_type_name(b_.type)), false);
    bool same_map = true;
    if (held(keeps_ranges, "mapping")) {
        std::string detail;
        if (a_.channel_count() == b_.channel_count() && !is_float(a_.type) && !is_float(b_.type)) {
            for (std::uint32_t c = 0; c < a_.channel_count(); ++c) {
                if (same_mapping(a_.channels[c].mapped, b_.channels[c].mapped)) continue;
                same_map = false;
                detail = "channel " + std::to_string(c) + ": " +
                         pair(range_text(a_.channels[c].mapped), range_text(b_.channels[c].mapped));
                break;
            }
        }
        field("mapping", same_map, same_map ? std::string("the same mapping") : detail, false);
    } else if (!same_type && !is_float(b_.type) && !b_.channels.empty()) {
        if (options.implied_stored_range && a_.channel_count() == b_.channel_count()) {
            for (std::uint32_t c = 0; c < b_.channel_count(); ++c)
                b_.channels[c].mapped = requantised_mapping(a_, c, *options.implied_stored_range);
            r.notes.push_back(target + " holds no value mapping: the converted samples are taken as volio's "
                                       "--type maps them, the original's " +
                              range_text(*options.implied_stored_range) + " onto the full range of " +
                              sample_type_name(b_.type) + " (" + range_text(b_.channels.at(0).mapped) + ")");
        } else {
            r.notes.push_back(target + " holds no value mapping: the converted samples are taken with the "
                                       "mapping it reads back (" + range_text(b_.channels.at(0).mapped) + ")");
        }
    }
    r.check = same_type && same_map ? CompareCheck::exact : CompareCheck::values;
    if (held(keeps_rescale, "rescale")) {
        const bool ok = a_.rescale.has_value() == b_.rescale.has_value() &&
                        (!a_.rescale || (near_rel(a_.rescale->slope, b_.rescale->slope, kRescaleRel) &&
                                         near_rel(a_.rescale->intercept, b_.rescale->intercept, kRescaleRel)));
        field("rescale", ok, pair(rescale_text(a_.rescale), rescale_text(b_.rescale)));
    }

    r.voxels_compared = a_.dims == b_.dims && a_.channel_count() == b_.channel_count();
    if (!r.voxels_compared) {
        r.problems.push_back("voxels: not compared (the dims or channel counts differ)");
        return;
    }
    frames_ = std::min(a_.frames, b_.frames);
    fed_.assign(frames_, false);
    for (std::uint32_t c = 0; c < a_.channel_count(); ++c) {
        const Affine fa = affine(a_, c);
        // exact: one type, so both sides are read with the original's mapping.
        const Affine fb = r.check == CompareCheck::exact ? fa : affine(b_, c);
        const double step = r.check == CompareCheck::exact
                                ? 0.0
                                : std::max(is_float(a_.type) ? 0.0 : std::fabs(fa.scale),
                                           is_float(b_.type) ? 0.0 : std::fabs(fb.scale));
        channels_.push_back({fa.lo - fa.type_lo * fa.scale, fa.scale, fb.lo - fb.type_lo * fb.scale, fb.scale,
                             !is_float(a_.type), !is_float(b_.type), step});
        r.step = std::max(r.step, step);
    }
}

Status VolumeComparer::add_frame(std::uint64_t frame, std::span<const std::byte> original,
                                 std::span<const std::byte> converted) {
    auto usage = [](std::string m) { return Status(make_error(Errc::usage, "", std::nullopt, std::move(m))); };
    if (!report_.voxels_compared) return usage("the volumes' voxels cannot be compared (dims or channels differ)");
    if (frame >= frames_) return usage("frame " + std::to_string(frame) + " is not one both volumes have");
    if (fed_[frame]) return usage("frame " + std::to_string(frame) + " was compared already");
    if (original.size() != a_.bytes_per_frame() || converted.size() != b_.bytes_per_frame())
        return usage("frame " + std::to_string(frame) + ": a buffer is not one frame long");
    fed_[frame] = true;
    VolumeComparison& r = report_;
    const std::uint32_t nch = a_.channel_count();
    const std::uint64_t voxels = a_.voxels_per_frame();
    r.frames_compared += 1;
    r.samples_compared += voxels * nch;
    const bool exact = r.check == CompareCheck::exact;
    // The common case of an exact check: nothing differs.
    if (exact && std::memcmp(original.data(), converted.data(), original.size()) == 0) return Status::success();

    const std::byte* pa = original.data();
    const std::byte* pb = converted.data();
    visit_sample_type(a_.type, [&](auto ta) {
        using A = decltype(ta);
        visit_sample_type(b_.type, [&](auto tb) {
            using B = decltype(tb);
            for (std::uint64_t v = 0; v < voxels; ++v) {
                bool voxel_differs = false;
                for (std::uint32_t c = 0; c < nch; ++c) {
                    const std::size_t i = v * nch + c;
                    const A sa = load<A>(pa, i);
                    const B sb = load<B>(pb, i);
                    const Channel& ch = channels_[c];
                    const double xa = static_cast<double>(sa), xb = static_cast<double>(sb);
                    const double ya = ch.a_offset + xa * ch.a_scale, yb = ch.b_offset + xb * ch.b_scale;
                    const double phys_a = ch.a_int ? ya : xa, phys_b = ch.b_int ? yb : xb;
                    double err = 0.0;
                    if (std::isnan(phys_a) || std::isnan(phys_b))
                        err = std::isnan(phys_a) && std::isnan(phys_b) ? 0.0 : std::numeric_limits<double>::infinity();
                    else if (phys_a != phys_b)
                        err = std::fabs(phys_a - phys_b);
                    bool differs;
                    if (exact) {
                        if constexpr (std::is_same_v<A, B>)
                            differs = std::memcmp(&sa, &sb, sizeof(A)) != 0 && !(std::isnan(xa) && std::isnan(xb));
                        else
                            differs = true;  // not reached: exact means one type
                    } else {
                        const double tol = ch.step * (1.0 + kValueRel) +
                                           kValueRel * std::max(std::fabs(phys_a), std::fabs(phys_b));
                        differs = err > tol;  // false for two NaNs (err 0); true for NaN against a number
                    }
                    sum_sq_ += err * err;
                    r.max_abs_error = std::max(r.max_abs_error, err);
                    if (!differs) continue;
                    voxel_differs = true;
                    r.differing_samples += 1;
                    if (!r.first_difference || frame < r.first_difference->frame) {
                        FirstDifference d;
                        d.frame = frame;
                        d.voxel = {v % a_.dims[0], (v / a_.dims[0]) % a_.dims[1], v / (a_.dims[0] * a_.dims[1])};
                        d.channel = c;
                        d.original = {xa, phys_a};
                        d.converted = {xb, phys_b};
                        r.first_difference = d;
                    }
                }
                if (voxel_differs) r.differing_voxels += 1;
            }
        });
    });
    return Status::success();
}

VolumeComparison VolumeComparer::finish() const {
    VolumeComparison r = report_;
    r.rmse = r.samples_compared ? std::sqrt(sum_sq_ / static_cast<double>(r.samples_compared)) : 0.0;
    if (!r.voxels_compared) return r;
    std::uint64_t missing = 0, first_missing = 0;
    for (std::uint64_t f = fed_.size(); f-- > 0;)
        if (!fed_[f]) {
            ++missing;
            first_missing = f;
        }
    if (missing)
        r.problems.push_back("voxels: " + std::to_string(missing) + " of " + std::to_string(frames_) +
                             " frames not compared (first: frame " + std::to_string(first_missing) + ")");
    if (r.differing_samples) {
        const FirstDifference& d = *r.first_difference;
        std::string what = r.check == CompareCheck::exact
                               ? " samples differ"
                               : " samples differ by more than one step (" + num(r.step) + ")";
        r.problems.push_back(
            "voxels: " + std::to_string(r.differing_samples) + " of " + std::to_string(r.samples_compared) + what +
            ", in " + std::to_string(r.differing_voxels) + " voxels; first at frame " + std::to_string(d.frame) +
            ", voxel (" + std::to_string(d.voxel[0]) + ", " + std::to_string(d.voxel[1]) + ", " +
            std::to_string(d.voxel[2]) + "), channel " + std::to_string(d.channel) + ": " + num(d.original.stored) +
            " (physical " + num(d.original.physical) + ") and " + num(d.converted.stored) + " (physical " +
            num(d.converted.physical) + "); max error " + num(r.max_abs_error) + ", RMSE " + num(r.rmse));
    }
    return r;
}

Result<VolumeComparison> compare_volumes(OpenedVolume& original, OpenedVolume& converted,
                                         const CompareOptions& options) {
    VolumeComparer cmp(original.spec, converted.spec, options);
    if (cmp.comparable()) {
        FrameBuffer fa(original.spec.bytes_per_frame()), fb(converted.spec.bytes_per_frame());
        for (std::uint64_t f = 0; f < cmp.frames(); ++f) {
            VOLIO_TRY(original.read_frame(f, fa.bytes()));
            VOLIO_TRY(converted.read_frame(f, fb.bytes()));
            VOLIO_TRY(cmp.add_frame(f, fa.bytes(), fb.bytes()));
        }
    }
    return cmp.finish();
}

Result<VolumeComparison> compare_volumes(const Volume& original, const Volume& converted,
                                         const CompareOptions& options) {
    VolumeComparer cmp(original.spec, converted.spec, options);
    if (cmp.comparable())
        for (std::uint64_t f = 0; f < cmp.frames(); ++f)
            VOLIO_TRY(cmp.add_frame(f, original.frames.at(f).bytes(), converted.frames.at(f).bytes()));
    return cmp.finish();
}

}  // namespace volio
