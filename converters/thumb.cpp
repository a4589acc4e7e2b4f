// volio thumb: a PNG preview of one volume, a contact sheet of many, or one
// PNG per input into a folder (-o DIR/). Reads one time step only, chooses a
// transfer function (the file's, --tf, a preset or one from the histogram) and
// renders with the fast shear-warp by default.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bitmap_font.h"
#include "image_out.h"
#include "json.h"
#include "options.h"
#include "render_setup.h"

namespace volio::cli {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

constexpr int kLabelHeight = 12;  // the strip under each contact-sheet cell
// The default view of a volume: turned about the image's vertical and tilted
// towards its top, so that three faces show.
constexpr double kTurnDeg = 30, kTiltDeg = 20;

// The samples a thumbnail reads: frame `frame` only and, for a volume of more
// voxels than pixels, every step-th voxel along each axis
// (OpenedVolume::read_strided). Not for perspective views (their pixel size
// varies) nor the reference modes (exact by intent), nor with --full-res.
struct ThumbRead {
    Volume volume;
    Spec full;                              // the spec of the whole frame
    std::array<std::uint64_t, 3> step{1, 1, 1};
    bool strided() const { return step != std::array<std::uint64_t, 3>{1, 1, 1}; }
};

double valid_spacing(double s) { return std::isfinite(s) && s > 0 ? s : 1.0; }  // as the renderer takes it

// Half the diagonal of the voxel-centre box: the renderer's default scale.
double half_diagonal(const Spec& s) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) d2 += std::pow(static_cast<double>(s.dims[a] - 1) * valid_spacing(s.spacing[a]), 2);
    return d2 > 0 ? 0.5 * std::sqrt(d2) : 1.0;
}

// Step a along axis a: the whole voxels one pixel spans (2 S / height mm),
// when that is 2 or more, at most a quarter of the axis; else 1.
std::array<std::uint64_t, 3> read_steps(const Spec& s, const render::Options& o) {
    double scale = o.camera.scale > 0 && std::isfinite(o.camera.scale) ? o.camera.scale : 0;
    if (scale == 0) scale = render::image_view(s, 0, 0, o.width, o.height).scale;  // a 2-D input's fit
    if (!(scale > 0)) scale = half_diagonal(s);
    const double pixel = 2 * scale / o.height;
    std::array<std::uint64_t, 3> step{1, 1, 1};
    for (int a = 0; a < 3; ++a) {
        const double k = std::floor(pixel / valid_spacing(s.spacing[a]));
        if (k >= 2) step[a] = std::max<std::uint64_t>(1, std::min<std::uint64_t>(static_cast<std::uint64_t>(std::min(k, 1e9)), s.dims[a] / 4));
    }
    return step;
}

Result<ThumbRead> read_for_thumb(const std::string& path, const ReadOptions& ro, const render::Options& o,
                                 bool full_res) {
    auto ov = open_input(path, ro);
    if (!ov) return ov.take_error();
    if (o.frame >= ov->spec.frames)
        return usage_error(cat("--frame ", std::to_string(o.frame), ": ", printable(path), " has ",
                               std::to_string(ov->spec.frames), ov->spec.frames == 1 ? " frame" : " frames"));
    ThumbRead r;
    r.full = ov->spec;
    r.full.frames = 1;
    const bool may_stride = !full_res && !o.camera.distance && o.mode != render::Mode::reference &&
                            o.mode != render::Mode::reference_mip;
    if (may_stride) r.step = read_steps(r.full, o);
    auto v = ov->read_strided(o.frame, r.step);
    if (!v) return v.take_error();
    print_notes("thumb", *ov);
    r.volume = std::move(*v);
    return r;
}

struct Thumb {
    std::string path;
    std::string output;  // -o DIR/: the PNG written for this input
    std::optional<Error> error;
    std::string tf_source;
    std::array<std::uint64_t, 3> step{1, 1, 1};
    double load_ms = 0, render_ms = 0;
    Rgb8 image;
};

Thumb make_thumb(const std::string& path, const Args& args, const ReadOptions& ro, render::Options opts) {
    Thumb t;
    t.path = path;
    const auto t0 = Clock::now();
    auto read = read_for_thumb(path, ro, opts, args.has("--full-res"));
    if (!read) {
        t.error = read.take_error();
        return t;
    }
    t.step = read->step;
    const Volume* vol = &read->volume;
    if (Status st = check_channel(path, vol->spec, opts.channel); !st) {
        t.error = st.error();
        return t;
    }
    auto tf = choose_tf(args, *vol, opts.channel, ro.limits);
    if (!tf) {
        t.error = tf.take_error();
        return t;
    }
    print_tf_note("thumb", path, *tf);
    t.tf_source = tf->source;
    opts.tf = std::move(tf->tf);
    if (const auto patient = patient_angles(args, vol->spec, kTurnDeg, kTiltDeg)) {
        // In a patient frame: turned and tilted a little from the patient's front.
        aim_at_patient(opts.camera, vol->spec, *patient);
    } else if (!args.has("--view")) {
        // As an image viewer shows the data: a volume turned and tilted a little,
        // a 2-D input face-on and filling the thumbnail (spec/render.md "Default views").
        const bool flat = render::flat_axis(vol->spec.dims).has_value();
        const render::Camera v = render::image_view(read->full, flat ? 0 : kTurnDeg, flat ? 0 : kTiltDeg,
                                                    opts.width, opts.height);
        opts.camera.azimuth_deg = v.azimuth_deg;
        opts.camera.elevation_deg = v.elevation_deg;
        opts.camera.roll_deg = v.roll_deg;
        if (!args.has("--scale")) opts.camera.scale = v.scale;
    }
    if (read->strided()) {
        // Framed as the whole volume. As opaque: a transfer function of a file
        // (--tf, the input's own) gives opacity per the whole volume's d0; a
        // preset's or the histogram's is made for the volume it classifies
        // (auto_opacity: per its own d0), the subsampled one.
        if (!(opts.camera.scale > 0)) opts.camera.scale = half_diagonal(read->full);
        if (t.tf_source == "tf-file" || t.tf_source == "file") {
            double d0 = valid_spacing(read->full.spacing[0]);
            for (int a = 1; a < 3; ++a) d0 = std::min(d0, valid_spacing(read->full.spacing[a]));
            opts.opacity_unit = d0;
        }
    }
    opts.frame = 0;  // the loaded volume holds that one frame only
    t.load_ms = ms_since(t0);
    const auto t1 = Clock::now();
    render::Renderer renderer(*vol);
    auto img = renderer.render(opts);
    if (!img) {
        t.error = img.take_error();
        return t;
    }
    t.render_ms = ms_since(t1);
    t.image = to_rgb8(*img);
    return t;
}

// The name under a cell, shortened with ".." to fit `width` pixels.
std::string label_for(const std::string& path, int width) {
    std::string name = std::filesystem::path(path).filename().string();
    const int max_chars = std::max(1, (width - 2 + (kGlyphAdvance - kGlyphWidth)) / kGlyphAdvance);
    if (static_cast<int>(name.size()) > max_chars)
        name = max_chars > 2 ? name.substr(0, static_cast<std::size_t>(max_chars - 2)) + ".." : name.substr(0, 1);
    return name;
}

Rgb8 contact_sheet(const std::vector<Thumb>& thumbs, int size) {
    const int n = static_cast<int>(thumbs.size());
    const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
    const int rows = (n + cols - 1) / cols;
    Rgb8 sheet;
    sheet.width = cols * size;
    sheet.height = rows * (size + kLabelHeight);
    sheet.rgb.assign(static_cast<std::size_t>(sheet.width) * sheet.height * 3, 0);
    for (int i = 0; i < n; ++i) {
        const Thumb& t = thumbs[static_cast<std::size_t>(i)];
        const int x0 = i % cols * size, y0 = i / cols * (size + kLabelHeight);
        if (!t.error) {
            for (int r = 0; r < size; ++r)
                std::copy_n(t.image.rgb.data() + static_cast<std::size_t>(r) * size * 3, size * 3,
                            sheet.rgb.data() + (static_cast<std::size_t>(y0 + r) * sheet.width + x0) * 3);
        } else {
            draw_text(sheet, x0 + (size - text_width("ERROR")) / 2, y0 + (size - kGlyphHeight) / 2, "ERROR", 160);
        }
        const std::string label = label_for(t.path, size);
        draw_text(sheet, x0 + (size - text_width(label)) / 2, y0 + size + (kLabelHeight - kGlyphHeight) / 2, label);
    }
    return sheet;
}

Json thumb_json(const Thumb& t) {
    Json j = Json::object();
    j.set("path", t.path);
    j.set("ok", !t.error);
    j.set("error", t.error ? Json(t.error->to_string()) : Json());
    j.set("tf", t.error ? Json() : Json(t.tf_source));
    j.set("load_ms", t.load_ms);
    j.set("render_ms", t.render_ms);
    Json step = Json::array();
    for (std::uint64_t s : t.step) step.push(Json(s));
    j.set("read_step", t.error ? Json() : std::move(step));
    if (!t.output.empty()) j.set("output", t.error ? Json() : Json(t.output));
    return j;
}

// -o DIR/ (or an existing folder): one PNG per input, named after it.
bool is_folder_target(const std::string& out) {
    std::error_code ec;
    return !out.empty() && (out.back() == '/' || std::filesystem::is_directory(out, ec));
}

// DIR/NAME.png for each input: NAME is its file (or folder) name without the
// last extension. Two inputs of one name are a usage error, before any work.
Result<std::vector<std::string>> folder_outputs(const std::string& dir, const std::vector<std::string>& inputs) {
    std::vector<std::string> outs;
    std::map<std::string, std::string> taken;
    for (const std::string& in : inputs) {
        std::filesystem::path p(in);
        if (!p.has_filename()) p = p.parent_path();  // "scans/ct/" -> ct
        std::string name = p.stem().string();
        if (name.empty() || name == "." || name == "..") name = "volume";
        const std::string out = (std::filesystem::path(dir) / (name + ".png")).string();
        if (auto [it, fresh] = taken.emplace(out, in); !fresh)
            return usage_error(cat(printable(it->second), " and ", printable(in), " would both write ",
                                   printable(out), ": give them separate -o folders"));
        outs.push_back(out);
    }
    return outs;
}

int run(const Command& cmd, const Args& args) {
    auto read = read_options_from(args);
    if (!read) return report(cmd.name, read.error());
    if (!args.has("-o")) return report(cmd.name, usage_error("missing -o OUT.png"));
    const std::string out_path = args.arg("-o");
    const bool sheet = args.has("--sheet");
    const bool to_folder = is_folder_target(out_path);
    std::vector<std::string> outputs;
    if (to_folder) {
        if (sheet) return report(cmd.name, usage_error("--sheet writes one PNG: -o OUT.png, not a folder"));
        auto outs = folder_outputs(out_path, args.positional);
        if (!outs) return report(cmd.name, outs.error());
        outputs = std::move(*outs);
        std::error_code ec;
        std::filesystem::create_directories(out_path, ec);
        if (ec)
            return report(cmd.name, make_error(Errc::output_failed, out_path, std::nullopt,
                                               cat("cannot make the output folder: ", ec.message())));
    } else {
        // PNG only; the shared check would offer .tif and .exr, which are render's.
        auto png = is_png_path(out_path);
        if (!png || !*png)
            return report(cmd.name, usage_error(cat("-o ", printable(out_path),
                                                    ": thumb writes PNG (-o OUT.png, or -o DIR/ for one each); "
                                                    "`volio render -o OUT.tif|OUT.exr` writes float32 images")));
        if (args.positional.size() > 1 && !sheet)
            return report(cmd.name, usage_error("several inputs make one contact sheet (add --sheet) or one PNG "
                                                "each into a folder (-o DIR/)"));
    }

    auto opts = view_from(args, render::Mode::shearwarp, 0, 0);  // without --view: make_thumb's view
    if (!opts) return report(cmd.name, opts.error());
    std::uint64_t size = 256;
    if (args.has("--size")) {
        auto s = parse_uint("--size", args.arg("--size"));
        if (!s) return report(cmd.name, s.error());
        if (*s < 8 || *s > 4096) return report(cmd.name, usage_error("--size wants 8 .. 4096 pixels"));
        size = *s;
    }
    opts->width = opts->height = static_cast<int>(size);
    if (args.has("--frame")) {
        auto f = parse_uint("--frame", args.arg("--frame"));
        if (!f) return report(cmd.name, f.error());
        opts->frame = *f;
    }

    const auto t0 = Clock::now();
    int status = 0;
    std::vector<Thumb> thumbs;
    const std::size_t n = args.positional.size();
    const bool progress = to_folder && n > 1 && ::isatty(2) != 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (progress) std::fprintf(stderr, "\rthumb %zu/%zu", i + 1, n);
        Thumb t = make_thumb(args.positional[i], args, *read, *opts);
        if (to_folder) {
            t.output = outputs[i];
            if (!t.error)
                if (Status st = write_png(t.image, t.output, args.has("--no-clobber"), Durability::cache); !st) t.error = st.take_error();
            t.image = Rgb8{};  // a folder of thumbnails holds one image at a time
        }
        if (t.error) {
            if (progress) std::fputc('\n', stderr);
            keep_first_failure(status, report(cmd.name, *t.error));
        }
        thumbs.push_back(std::move(t));
    }
    if (progress) std::fputc('\n', stderr);
    int width = static_cast<int>(size), height = static_cast<int>(size);
    if (!to_folder) {
        // One input: nothing to write when it failed. A sheet shows the failures as cells.
        if (!sheet && status != 0) return status;
        const Rgb8 image = sheet ? contact_sheet(thumbs, static_cast<int>(size)) : thumbs.front().image;
        if (Status st = write_png(image, out_path, args.has("--no-clobber"), Durability::cache); !st)
            return report(cmd.name, st.error());
        width = image.width;
        height = image.height;
    }
    if (args.has("--json")) {
        Json j = Json::object();
        j.set("schema", "volio-thumb/1");
        j.set("output", out_path);
        j.set("width", width);
        j.set("height", height);
        j.set("mode", std::string(mode_name(opts->mode)));
        j.set("sheet", sheet);
        j.set("folder", to_folder);
        Json inputs = Json::array();
        for (const Thumb& t : thumbs) inputs.push(thumb_json(t));
        j.set("inputs", std::move(inputs));
        j.set("total_ms", ms_since(t0));
        j.set("exit_code", status);
        out(j.dump() + "\n");
    }
    return status;
}

}  // namespace

const Command& thumb_command() {
    static std::vector<OptionSpec> options = [] {
        std::vector<OptionSpec> o = {
            {"-o", "OUT.png", "the PNG to write (8-bit RGB over black); a folder (DIR/,\n"
                              "made if missing) takes one PNG per input, DIR/NAME.png"},
            {"--size", "N", "N x N pixels per image (default 256): the longest side, as\n"
                            "a file manager's thumbnailer asks (%s)"},
            {"--full-res", "", "read every voxel (default: a volume of more voxels than\n"
                               "pixels is read at a stride, spec/render.md \"Thumbnails\")"},
            {"--sheet", "", "several inputs: one contact sheet, a grid of thumbnails\n"
                            "with the file names under them"},
            {"--json", "", "print what was done and how long it took, schema\n"
                           "\"volio-thumb/1\" (spec/cli-json.md)"},
            {"--no-clobber", "", "refuse to replace an existing OUT.png (exit 9)"},
            {"--format", "F", "read with format F instead of detecting it"},
            {"--max-memory", "SIZE", "refuse volumes larger than SIZE bytes (suffix K, M, G,\n"
                                     "T: base 1024; default min(32G, half the RAM))"},
        };
        for (auto& v : view_options()) o.push_back(v);
        for (auto& t : tf_options()) o.push_back(t);
        return with_reader_options(std::move(o));
    }();
    static const Command c{
        .name = "thumb",
        .synopsis = "IN... -o OUT.png|DIR/ [--size N] [--view AZ,EL] [--persp D,F]\n"
                    "                   [--tf FILE | --preset NAME] [--mode M] [--frame N] [--sheet]",
        .summary = "draw a PNG preview of a volume (a contact sheet of several, or one each)",
        .description =
            "Reads one time step of IN (--frame, default 0), classifies it with a transfer\n"
            "function and renders it (spec/render.md) into an N x N PNG, 8-bit RGB over\n"
            "black. The transfer function is --tf FILE's, a --preset, else the file's own\n"
            "(unless it has no opacity anywhere, as most Virvo files': a note says so), else\n"
            "one made from the data: a mask or label map (2 to 64 distinct integer values)\n"
            "gets an opaque colour per label value, its background (the value the box's\n"
            "faces hold most) transparent; other data a white ramp from the median to the\n"
            "99th percentile of the non-background values, air and padding transparent\n"
            "(spec/TF.md \xc2\xa7" "5). Presets and histogram span the data's range, not\n"
            "the type's. The default view shows the data as an image viewer\n"
            "does (row 0 at the top, column 0 at the left, slice 0 in front), turned 30\n"
            "degrees about the vertical and tilted 20 towards the top (--view 150,-20,180\n"
            "in render's conventions), orthographic, in shear-warp mode; a 2-D input (one\n"
            "axis of one voxel) is drawn face-on as the image it is, filling the thumbnail,\n"
            "its colour the transfer function's at the opacity relative to its most opaque\n"
            "value. With --sheet, every IN becomes\n"
            "one cell of a grid with its file name underneath; an input that cannot be read\n"
            "is reported, shown as ERROR, and decides the exit status. With -o DIR/, each IN\n"
            "becomes DIR/NAME.png (NAME: its file name without the extension), in one\n"
            "process; a failed input is reported, the others are still written, and the\n"
            "first failure decides the exit status. Only what the picture needs is read:\n"
            "the one time step and, where one pixel spans 2 or more voxels along an axis\n"
            "(orthographic shear-warp modes), every k-th voxel along it, rendered as\n"
            "opaque as the whole volume (--full-res reads all). The PNG is written\n"
            "through libpng, atomically: a failed run leaves no file, and an existing OUT\n"
            "is replaced only once the new one is complete (through a symbolic link: its\n"
            "target). `volio thumb %i -o %o --size %s` is the freedesktop thumbnailer\n"
            "entry installed as share/thumbnailers/volio.thumbnailer.",
        .options = options,
        .min_positional = 1,
        .max_positional = SIZE_MAX,
        .positional_name = "IN",
        .run = run,
    };
    return c;
}

}  // namespace volio::cli
