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
#include "render_compare.h"
#include "render_setup.h"
#include "volio/io.h"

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
    std::optional<ImageDifference> against;  // --against: the images' differences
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
    if (v.against && v.status == 0)
        s += "  rendered: lowest PSNR " + (std::isinf(v.against->min_psnr_db) ? std::string("inf (identical images)")
                                                                               : shortest(v.against->min_psnr_db) + " dB") + "\n";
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
    if (v.against) j.set("against", image_difference_json(*v.against));
    return j;
}

// The original of --against, rendered once per converted file.
struct Against {
    std::string path;
    Volume volume;
    TransferFunction tf;
    double min_psnr_db = 40;
};

Result<std::optional<Against>> against_from(const Args& args, const ReadOptions& ro) {
    if (!args.has("--against")) {
        if (args.has("--min-psnr")) return usage_error("--min-psnr needs --against ORIGINAL");
        return std::optional<Against>{};
    }
    Against a;
    a.path = args.arg("--against");
    if (args.has("--min-psnr")) {
        auto t = parse_finite("--min-psnr", args.arg("--min-psnr"));
        if (!t) return t.take_error();
        a.min_psnr_db = *t;
    }
    auto v = load_frame(a.path, ro, 0);
    if (!v) return v.take_error();
    a.volume = std::move(*v);
    auto tf = choose_tf(args, a.volume, 0, ro.limits);
    if (!tf) return tf.take_error();
    print_tf_note("validate", a.path, *tf);
    a.tf = std::move(tf->tf);
    return std::optional<Against>{std::move(a)};
}

// Frame 0 of `v.path` and of the original drawn from the fixed views; below the
// threshold the file fails (exit 1).
void check_against(Verdict& v, const Against& a, const ReadOptions& ro) {
    auto converted = load_frame(v.path, ro, 0);
    Result<ImageDifference> d = converted ? image_difference(a.volume, *converted, a.tf, 0, render::Mode::shearwarp)
                                          : Result<ImageDifference>(converted.take_error());
    if (!d) {
        v.error = d.error();
        v.problems.push_back({errc_name(d.error().code), true, d.error().offset, d.error().message});
        v.status = exit_code(d.error().code);
        return;
    }
    if (!d->reference_shows) {
        v.problems.push_back({"render-empty", true, std::nullopt,
                              cat("rendered against ", a.path, ": ", nothing_shown_text(*d))});
        v.error = make_error(Errc::validation_failed, "", std::nullopt, v.problems.back().message);
        v.status = exit_code(Errc::validation_failed);
    } else if (d->min_psnr_db < a.min_psnr_db) {
        v.problems.push_back({"render-psnr", true, std::nullopt,
                              cat("rendered against ", a.path, ": PSNR ", shortest(d->min_psnr_db),
                                  " dB is below ", shortest(a.min_psnr_db), " dB")});
        v.error = make_error(Errc::validation_failed, "", std::nullopt, v.problems.back().message);
        v.status = exit_code(Errc::validation_failed);
    }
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
            if (*against && !v.error) check_against(v, **against, part_ro);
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
        .synopsis = "FILE... [--json] [--strict] [--against ORIGINAL [--min-psnr DB]] [--format F]\n"
                    "                      [--max-memory SIZE]",
        .summary = "check each FILE completely: header, every frame's voxel data, notes",
        .description =
            "Opens each FILE, decodes every frame (one frame in memory at a time) and\n"
            "collects the reader's notes (trailing bytes, odd values ...); float data is\n"
            "also checked for NaN and infinite samples (notes nan-samples, inf-samples).\n"
            "Prints \"FILE: ok (format, WxHxD, N frames)\" or \"FILE: FAILED: reason\" and\n"
            "one line per note on stdout. Exit status: 0 when every FILE is ok, else that\n"
            "of the first failing FILE: the error's code (3 cannot open, 4 unknown format,\n"
            "5 corrupt, 6 limit exceeded ...), or 1 when --strict fails a file for notes.\n"
            "With --against ORIGINAL, each FILE (a conversion of ORIGINAL) and ORIGINAL are\n"
            "also rendered (frame 0, shear-warp, 128x128, views 0,0 30,0 44,0 30,30, the\n"
            "transfer function chosen once from ORIGINAL as thumb does and applied to both\n"
            "in mapped units); a FILE whose lowest PSNR is below --min-psnr (default 40 dB)\n"
            "fails with render-psnr (exit 1), and every FILE fails with render-empty when\n"
            "ORIGINAL's renderings show nothing (no view with 1 % of its pixels 4/255\n"
            "brighter than its darkest: blank images cannot tell volumes apart).\n"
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
                {"--against", "ORIGINAL", "also compare renderings of each FILE with ORIGINAL's"},
                {"--min-psnr", "DB", "--against fails a FILE below DB (default 40)"},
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
