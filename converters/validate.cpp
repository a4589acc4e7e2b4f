// volio validate: open each file, decode every frame (into one reused frame
// buffer), collect the reader's notes and, for float data, count NaN and
// infinite samples. The verdict is the command's output, so it goes to stdout.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "json.h"
#include "options.h"
#include "compare_report.h"
#include "render_compare.h"
#include "render_setup.h"
#include "volio/compare.h"
#include "volio/io.h"
#include "volio/ops.h"

namespace volio::cli {

namespace {

struct Problem {
    std::string code;  // errc_name() for the error, the note's code otherwise
    bool error = false;
    std::optional<std::uint64_t> offset;
    std::string message;
};

// Which volume of an input of several (DICOM series) a verdict is about.
struct Lead {
    std::size_t index = 0, count = 0;  // its place (1-based) among `count`
    Part part;
};

struct Verdict {
    std::string path;
    std::optional<Lead> lead;  // a part of `path`; none for an input of one volume
    std::string format;  // empty when the file could not be opened
    Spec spec;
    std::vector<Problem> problems;
    std::optional<Error> error;
    int status = 0;
    std::optional<VolumeComparison> compared;  // --against: header and voxels (spec/compare.md)
    std::optional<ImageDifference> against;    // --against: the images' differences, when rendered
};

// Where the first non-finite sample is, for the note.
struct Finding {
    std::uint64_t count = 0;
    std::uint64_t frame = 0, index = 0;  // index of the first one in its frame, in samples
};

template <class T>
void scan(const std::byte* data, std::size_t bytes, std::uint64_t frame, Finding& nan,
          Finding& inf) {
    const std::size_t n = bytes / sizeof(T);
    for (std::size_t i = 0; i < n; ++i) {
        T x;
        std::memcpy(&x, data + i * sizeof(T), sizeof(T));
        if (std::isfinite(x)) [[likely]]
            continue;
        Finding& f = std::isnan(x) ? nan : inf;
        if (f.count++ == 0) {
            f.frame = frame;
            f.index = i;
        }
    }
}

std::string where(const Spec& s, const Finding& f) {
    const std::uint64_t nch = s.channel_count(), voxel = f.index / nch;
    const std::uint64_t x = voxel % s.dims[0], y = voxel / s.dims[0] % s.dims[1],
                        z = voxel / (s.dims[0] * s.dims[1]);
    std::string w = "first in frame " + std::to_string(f.frame) + " at voxel (" + std::to_string(x) +
                    ", " + std::to_string(y) + ", " + std::to_string(z) + ")";
    if (nch > 1) w += " channel " + std::to_string(f.index % nch);
    return w;
}

void fail(Verdict& v, const Error& e) {
    v.error = e;
    v.problems.push_back({errc_name(e.code), true, e.offset, e.message});
    v.status = exit_code(e.code);
}

// Decodes every frame of an opened volume (one frame buffer, reused): the notes,
// the NaN and infinite samples, and the verdict.
void check_volume(Verdict& v, OpenedVolume& ov, bool strict) {
    v.format = std::string(ov.format->name);
    v.spec = ov.spec;
    const Spec& s = ov.spec;
    Finding nan, inf;
    Status read_status;
    {
        FrameBuffer buf(s.bytes_per_frame());
        for (std::uint64_t f = 0; f < s.frames && read_status.ok(); ++f) {
            read_status = ov.read_frame(f, buf.bytes());
            if (!read_status.ok()) break;
            if (s.type == SampleType::f32) scan<float>(buf.data(), buf.size(), f, nan, inf);
            else if (s.type == SampleType::f64) scan<double>(buf.data(), buf.size(), f, nan, inf);
        }
    }
    for (const Note& n : ov.reader->notes()) v.problems.push_back({n.code, false, n.offset, n.message});
    const std::uint64_t samples = s.voxels_per_frame() * s.channel_count() * s.frames;
    if (nan.count)
        v.problems.push_back({"nan-samples", false, std::nullopt,
                              std::to_string(nan.count) + " of " + std::to_string(samples) +
                                  " samples are NaN (" + where(s, nan) + ")"});
    if (inf.count)
        v.problems.push_back({"inf-samples", false, std::nullopt,
                              std::to_string(inf.count) + " of " + std::to_string(samples) +
                                  " samples are infinite (" + where(s, inf) + ")"});
    if (!read_status.ok()) {
        fail(v, read_status.error());
    } else if (strict && !v.problems.empty()) {
        v.status = exit_code(Errc::validation_failed);
    }
}

// One verdict per volume of the input: one, or one per part (the series of a
// folder, a DICOMDIR or DICOM files named together), each checked as if it were
// an input of its own.
std::vector<Verdict> check(const Input& in, const ReadOptions& ro, bool strict) {
    Verdict v;
    v.path = in.name;
    if (in.error) {
        fail(v, *in.error);
        return {v};
    }
    auto opened = open_input_parts(in.paths, ro);
    if (!opened) {
        fail(v, opened.error());
        return {v};
    }
    if (opened->parts.empty()) {
        check_volume(v, *opened->volumes.front(), strict);
        return {v};
    }
    std::vector<Verdict> out;
    for (std::size_t i = 0; i < opened->parts.size(); ++i) {
        Verdict pv;
        pv.path = in.name;
        pv.lead = Lead{i + 1, opened->parts.size(), opened->parts[i]};
        auto& ov = opened->volumes[i];
        if (ov) check_volume(pv, *ov, strict);
        else fail(pv, ov.error());
        out.push_back(std::move(pv));
    }
    return out;
}

// " [series #2 of 3, number 5]" for a part, "" otherwise.
std::string lead_text(const Verdict& v) {
    if (!v.lead) return "";
    return cat(" [", v.lead->part.kind, " #", std::to_string(v.lead->index), " of ", std::to_string(v.lead->count),
               v.lead->part.number.empty() ? "" : cat(", number ", printable(v.lead->part.number)), "]");
}

std::string text_report(const Verdict& v, bool strict) {
    std::string s = printable(v.path) + lead_text(v) + ": ";
    if (v.error) {
        Error e = *v.error;
        if (e.file == v.path) e.file.clear();  // the path leads the line already
        s += "FAILED: " + printable(e.to_string()) + "\n";
    } else if (v.status != 0) {
        s += "FAILED: " + std::to_string(v.problems.size()) + " note" +
             (v.problems.size() == 1 ? "" : "s") + " under --strict (" + v.format + ", " +
             dims_text(v.spec) + ")\n";
    } else {
        s += "ok (" + v.format + ", " + dims_text(v.spec) + ", " + std::to_string(v.spec.frames) +
             (v.spec.frames == 1 ? " frame)" : " frames)") + "\n";
    }
    for (const Problem& p : v.problems) {
        if (p.error) continue;  // it is on the FAILED line
        s += std::string("  ") + (strict ? "error" : "warning") + ": " + printable(p.code);
        if (p.offset) s += " (offset " + std::to_string(*p.offset) + ")";
        s += ": " + printable(p.message) + "\n";
    }
    if (v.compared) s += comparison_text(*v.compared);
    if (v.against && v.status == 0)
        s += "  rendered: lowest PSNR " + (std::isinf(v.against->min_psnr_db) ? std::string("inf (identical images)")
                                                                               : fixed2(v.against->min_psnr_db) + " dB") + "\n";
    return s;
}

Json json_report(const Verdict& v, bool strict) {
    Json j = Json::object();
    j.set("schema", "volio-validate/1");
    j.set("path", v.path);
    if (v.lead) {
        // As volio-info/1 leads a part: what picks it.
        j.set("index", v.lead->index);
        j.set("number", v.lead->part.number.empty() ? Json() : Json(v.lead->part.number));
        j.set("id", v.lead->part.id);
        Json sel = Json::object();
        for (const auto& [k, val] : v.lead->part.select) sel.set(k, val);
        j.set("select", std::move(sel));
    }
    j.set("format", v.format.empty() ? Json() : Json(v.format));
    j.set("ok", v.status == 0);
    j.set("exit_code", v.status);
    Json problems = Json::array();
    for (const Problem& p : v.problems) {
        Json o = Json::object();
        o.set("code", p.code);
        o.set("severity", p.error || strict ? "error" : "warning");
        o.set("offset", p.offset ? Json(*p.offset) : Json());
        o.set("message", p.message);
        problems.push(std::move(o));
    }
    j.set("problems", std::move(problems));
    if (v.compared) {
        Json a = comparison_json(*v.compared);
        a.set("images", v.against ? image_difference_json(*v.against) : Json());
        j.set("against", std::move(a));
    }
    return j;
}

// The original of --against: opened once, compared with each FILE frame by
// frame; frame 0 and the transfer function are loaded when a rendering is asked
// for or the check is `values`.
struct Against {
    std::string path;
    std::optional<OpenedVolume> opened;
    std::optional<Range> data_range;  // over all frames and channels, when a FILE needs it
    std::optional<Volume> frame0;
    TransferFunction tf;
    bool images = false;  // --images: render whatever the check
    double min_psnr_db = 40;
};

Result<std::optional<Against>> against_from(const Args& args, const ReadOptions& ro) {
    if (!args.has("--against")) {
        for (const char* o : {"--min-psnr", "--images"})
            if (args.has(o)) return usage_error(cat(o, " needs --against ORIGINAL"));
        return std::optional<Against>{};
    }
    Against a;
    a.path = args.arg("--against");
    a.images = args.has("--images");
    if (args.has("--min-psnr")) {
        auto t = parse_finite("--min-psnr", args.arg("--min-psnr"));
        if (!t) return t.take_error();
        a.min_psnr_db = *t;
    }
    auto ov = open_input(a.path, ro);
    if (!ov) return ov.take_error();
    a.opened.emplace(std::move(*ov));
    return std::optional<Against>{std::move(a)};
}

// The original's data range over every frame and channel: what `convert --type`
// maps onto an integer type's full range by default.
Result<Range> original_range(Against& a) {
    if (a.data_range) return *a.data_range;
    OpenedVolume& o = *a.opened;
    std::optional<Range> all;
    for (std::uint64_t f = 0; f < o.spec.frames; ++f) {
        auto fr = o.read_frames(f, 1);
        if (!fr) return fr.take_error();
        for (std::uint32_t c = 0; c < fr->spec.channel_count(); ++c)
            if (auto r = data_range(*fr, c))
                all = all ? Range{std::min(all->min, r->min), std::max(all->max, r->max)} : *r;
    }
    a.data_range = all.value_or(Range{0.0, 0.0});
    return *a.data_range;
}

void fail_with(Verdict& v, const Error& e) {
    v.error = e;
    v.problems.push_back({errc_name(e.code), true, e.offset, e.message});
    v.status = exit_code(e.code);
}

void fail_check(Verdict& v, std::string code, std::string message) {
    v.problems.push_back({std::move(code), true, std::nullopt, message});
    v.error = make_error(Errc::validation_failed, "", std::nullopt, std::move(message));
    v.status = exit_code(Errc::validation_failed);
}

// FILE against the original: every header field the FILE's format holds and
// every voxel (exact, or within a step after a type change); then, for a type
// change or on --images, renderings from the fixed views.
void check_against(Verdict& v, Against& a, const ReadOptions& ro, const Args& args) {
    auto converted = open_input(v.path, ro);
    if (!converted) return fail_with(v, converted.error());
    CompareOptions co = compare_options_for(*converted, a.opened->spec);
    const Spec &os = a.opened->spec, &cs = converted->spec;
    if (!(co.held & keeps_ranges) && os.type != cs.type && !is_float(cs.type)) {
        auto r = original_range(a);
        if (!r) return fail_with(v, r.error());
        co.implied_stored_range = *r;
    }
    auto cmp = compare_volumes(*a.opened, *converted, co);
    if (!cmp) return fail_with(v, cmp.error());
    v.compared = std::move(*cmp);
    const VolumeComparison& c = *v.compared;
    if (!c.passed()) {
        std::string m = cat("against ", a.path, " (", compare_check_name(c.check), "): ", c.problems.front());
        if (c.problems.size() > 1) m += cat(" (and ", std::to_string(c.problems.size() - 1), " more)");
        return fail_check(v, c.check == CompareCheck::exact ? "against-exact" : "against-values",
                          m + first_difference_text(c));
    }
    if (c.check == CompareCheck::exact && !a.images) return;

    if (!a.frame0) {
        auto f = a.opened->read_frames(0, 1);
        if (!f) return fail_with(v, f.error());
        a.frame0.emplace(std::move(*f));
        auto tf = choose_tf(args, *a.frame0, 0, ro.limits);
        if (!tf) return fail_with(v, tf.error());
        print_tf_note("validate", a.path, *tf);
        a.tf = std::move(tf->tf);
    }
    auto frame = converted->read_frames(0, 1);
    if (!frame) return fail_with(v, frame.error());
    // Rendered as the comparison read it: in the original's physical units, and
    // with the original's geometry where FILE's format cannot hold it.
    Spec& fs = frame->spec;
    if (co.implied_stored_range)
        for (std::uint32_t ch = 0; ch < fs.channel_count(); ++ch)
            fs.channels[ch].mapped = requantised_mapping(os, ch, *co.implied_stored_range);
    if (!(co.held & keeps_spacing)) fs.spacing = os.spacing;
    if (!(co.held & keeps_position)) fs.position = os.position;
    if (!(co.held & keeps_orientation)) fs.orientation = os.orientation;
    auto d = image_difference(*a.frame0, *frame, a.tf, 0, render::Mode::shearwarp);
    if (!d) return fail_with(v, d.error());
    if (!d->reference_shows)
        fail_check(v, "render-empty", cat("rendered against ", a.path, ": ", nothing_shown_text(*d)));
    else if (d->min_psnr_db < a.min_psnr_db)
        fail_check(v, "render-psnr", cat("rendered against ", a.path, ": PSNR ", fixed2(d->min_psnr_db),
                                         " dB is below ", shortest(a.min_psnr_db), " dB"));
    v.against = std::move(*d);
}

int run(const Command& cmd, const Args& args) {
    auto read = read_options_from(args);
    if (!read) return report(cmd.name, read.error());
    const ReadOptions& ro = *read;
    const bool json = args.has("--json"), strict = args.has("--strict");
    auto against = against_from(args, ro);
    if (!against) return report(cmd.name, against.error());

    int status = 0;
    std::vector<Json> results;
    for (const Input& in : inputs_from(args.positional, ro)) {
        for (Verdict& v : check(in, ro, strict)) {
            // A part is compared as its select options open it alone.
            ReadOptions part_ro = ro;
            if (v.lead) part_ro.options.insert(part_ro.options.end(), v.lead->part.select.begin(),
                                               v.lead->part.select.end());
            if (*against && !v.error) check_against(v, **against, part_ro, args);
            keep_first_failure(status, v.status);
            if (json) results.push_back(json_report(v, strict));
            else out(text_report(v, strict));
        }
    }
    if (json) out(json_document(std::move(results)) + "\n");
    return status;
}

}  // namespace

const Command& validate_command() {
    static const Command c{
        .name = "validate",
        .synopsis = "FILE... [--json] [--strict] [--against ORIGINAL [--images] [--min-psnr DB]]\n"
                    "                      [--format F] [--max-memory SIZE]",
        .summary = "check each FILE completely: header, every frame's voxel data, notes",
        .description =
            "Opens each FILE, decodes every frame (one frame in memory at a time) and\n"
            "collects the reader's notes (trailing bytes, odd values ...); float data is\n"
            "also checked for NaN and infinite samples (notes nan-samples, inf-samples).\n"
            "Prints \"FILE: ok (format, WxHxD, N frames)\" or \"FILE: FAILED: reason\" and\n"
            "one line per note on stdout. Exit status: 0 when every FILE is ok, else that\n"
            "of the first failing FILE: the error's code (3 cannot open, 4 unknown format,\n"
            "5 corrupt, 6 limit exceeded ...), or 1 when --strict fails a file for notes.\n"
            "With --against ORIGINAL, each FILE (a conversion of ORIGINAL) is compared with\n"
            "ORIGINAL (spec/compare.md): dims, time steps, channels, and the spacing,\n"
            "position, orientation, time step and rescale that FILE's format holds (those\n"
            "it cannot hold are named, never failed), then every voxel of every frame. When\n"
            "the sample type and value mapping are kept the check is \"exact\": every sample\n"
            "must be bit-equal. After a type change (convert --type) it is \"values\": each\n"
            "sample, in physical units, within one quantisation step of the coarser side; a\n"
            "format that stores no mapping (RVF, Nrrd, TIFF, raw, PNM, PNG) is read as\n"
            "convert --type wrote it, ORIGINAL's data range onto the type's full range. A\n"
            "failure names the first problem and the first differing voxel (against-exact,\n"
            "against-values; exit 1). A \"values\" check, or --images, also renders both\n"
            "(frame 0, shear-warp, 128x128, views 0,0 30,0 44,0 30,30, one transfer\n"
            "function chosen from ORIGINAL as thumb does, in physical units): below\n"
            "--min-psnr (default 40 dB) is render-psnr, and ORIGINAL's renderings showing\n"
            "nothing (no view with 1 % of its pixels 4/255 brighter than its darkest) is\n"
            "render-empty.\n"
            "Several DICOM files, or @LIST (one path a line), are one input (USAGE.md\n"
            "\"Inputs\"). An input of several volumes (DICOM files, a folder or a DICOMDIR\n"
            "of several series) is checked volume by volume, each with its own line\n"
            "\"INPUT [series #K of M, number N]: ...\" (and JSON object), as if it were an\n"
            "input of its own; --series picks one instead. FILE \"-\" is stdin, read whole\n"
            "into memory (at most --max-memory), the format told by the content; a file\n"
            "named \"-\" is ./-.",
        .options = with_reader_options(
            {
                {"--json", "", "one JSON object per volume (an array when several),\n"
                               "schema \"volio-validate/1\" (spec/cli-json.md)"},
                {"--strict", "", "treat every note as an error (exit 1)"},
                {"--against", "ORIGINAL", "also compare each FILE with ORIGINAL, header and every\n"
                                          "voxel (spec/compare.md)"},
                {"--images", "", "--against: also compare renderings when the check is exact"},
                {"--min-psnr", "DB", "--against: renderings below DB fail (default 40)"},
                {"--tf", "FILE", "--against: the transfer function of FILE (a .vtf file\n"
                                 "or a volume file's first one)"},
                {"--preset", "NAME", "--against: use transfer function preset NAME"},
                {"--format", "F", "read with format F instead of detecting it"},
                {"--max-memory", "SIZE", "refuse volumes larger than SIZE bytes (suffix K, M, G,\n"
                                         "T: base 1024; default min(32G, half the RAM))"},
            }),
        .min_positional = 1,
        .max_positional = SIZE_MAX,
        .positional_name = "FILE",
        .run = run,
    };
    return c;
}

}  // namespace volio::cli
