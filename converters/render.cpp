// volio render: one view or a turntable of a volume with every renderer
// option as a flag; PNG, or float32 RGBA TIFF/EXR for measurements. --json
// reports each frame's render time and their median.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "image_out.h"
#include "json.h"
#include "options.h"
#include "render_setup.h"
#include "volio/remote.h"

namespace volio::cli {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

constexpr double kTurntableStepDeg = 2.0;

// The file name of turntable view `i`: the first %d (or %0Nd) of `pattern` replaced.
Result<std::string> frame_path(const std::string& pattern, std::uint64_t i) {
    const auto pct = pattern.find('%');
    if (pct != std::string::npos) {
        std::size_t k = pct + 1, width = 0;
        const bool zero = k < pattern.size() && pattern[k] == '0';
        while (k < pattern.size() && pattern[k] >= '0' && pattern[k] <= '9' && width < 100)
            width = width * 10 + static_cast<std::size_t>(pattern[k++] - '0');
        if (k < pattern.size() && pattern[k] == 'd' && width <= 12) {
            std::string num = std::to_string(i);
            if (num.size() < width) num.insert(0, width - num.size(), zero ? '0' : ' ');
            return cat(pattern.substr(0, pct), num, pattern.substr(k + 1));
        }
    }
    return usage_error(cat("-o ", printable(pattern),
                           ": with --turntable the name needs %d (or %03d ...) for the view number"));
}

// "N" or "WxH".
Result<std::pair<int, int>> parse_size_flag(std::string_view text) {
    const auto x = text.find('x');
    auto w = parse_uint("--size", text.substr(0, x));
    if (!w) return w.take_error();
    std::uint64_t h = *w;
    if (x != std::string_view::npos) {
        auto hh = parse_uint("--size", text.substr(x + 1));
        if (!hh) return hh.take_error();
        h = *hh;
    }
    if (*w < 1 || h < 1 || *w > 16384 || h > 16384)
        return usage_error("--size wants 1 .. 16384 pixels per side");
    return std::pair{static_cast<int>(*w), static_cast<int>(h)};
}

// Every render::Options field that is not a view or TF flag.
Status apply_render_flags(const Args& args, render::Options& o) {
    if (args.has("--size")) {
        auto s = parse_size_flag(args.arg("--size"));
        if (!s) return s.take_error();
        o.width = s->first;
        o.height = s->second;
    }
    if (args.has("--frame")) {
        auto f = parse_uint("--frame", args.arg("--frame"));
        if (!f) return f.take_error();
        o.frame = *f;
    }
    if (args.has("--ert")) {
        auto t = parse_finite("--ert", args.arg("--ert"));
        if (!t) return t.take_error();
        if (*t <= 0 || *t > 1) return usage_error("--ert wants an opacity in (0, 1] (1 = off)");
        o.ert_threshold = *t;
    }
    o.empty_space_skipping = !args.has("--no-skip");
    if (args.has("--clip")) {
        auto c = parse_list("--clip", args.arg("--clip"), 4);
        if (!c) return c.take_error();
        const double len = std::hypot((*c)[0], (*c)[1], (*c)[2]);
        if (len == 0) return usage_error("--clip: the normal must not be zero");
        o.clip = render::ClipPlane{{(*c)[0] / len, (*c)[1] / len, (*c)[2] / len}, (*c)[3] / len,
                                   args.has("--clip-opaque")};
    } else if (args.has("--clip-opaque")) {
        return usage_error("--clip-opaque needs --clip");
    }
    if (args.has("--probe")) {
        auto p = parse_list("--probe", args.arg("--probe"), 6);
        if (!p) return p.take_error();
        render::Probe probe;
        for (int a = 0; a < 3; ++a) {
            probe.min[a] = std::min((*p)[a], (*p)[a + 3]);
            probe.max[a] = std::max((*p)[a], (*p)[a + 3]);
        }
        o.probe = probe;
    }
    if (args.has("--quality")) {
        auto q = parse_finite("--quality", args.arg("--quality"));
        if (!q) return q.take_error();
        if (*q <= 0 || *q > 16) return usage_error("--quality wants a factor in (0, 16]");
        o.quality = *q;
    }
    o.preint_bilinear = !args.has("--preint-nearest");
    if (args.has("--brick")) {
        auto b = parse_uint("--brick", args.arg("--brick"));
        if (!b) return b.take_error();
        if (*b < 2 || *b > 16384) return usage_error("--brick wants 2 .. 16384 voxels a side");
        o.texture_brick = static_cast<int>(*b);
    }
    if (args.has("--warp")) {
        const std::string w = args.arg("--warp");
        if (w != "gl" && w != "cpu") return usage_error(cat("--warp wants gl or cpu, got '", printable(w), "'"));
        o.gl_warp = w == "gl";
    }
    if (args.has("--threads")) {
        auto t = parse_uint("--threads", args.arg("--threads"));
        if (!t) return t.take_error();
        if (*t > 1024) return usage_error("--threads wants 0 (all cores) .. 1024");
        o.threads = static_cast<int>(*t);
    }
    return {};
}

// --remote HOST:PORT [--token-file F] [--remote-timeout S]: connected and authenticated.
Result<std::unique_ptr<render::RemoteRenderer>> connect_remote(const Args& args, std::uint64_t max_memory) {
    render::RemoteOptions ro;
    ro.endpoint = args.arg("--remote");
    ro.max_memory = max_memory;
    if (args.has("--token-file")) {
        auto t = render::read_token_file(args.arg("--token-file"));
        if (!t) return t.take_error();
        ro.token = std::move(*t);
    }
    if (args.has("--remote-timeout")) {
        auto t = parse_finite("--remote-timeout", args.arg("--remote-timeout"));
        if (!t) return t.take_error();
        if (*t <= 0 || *t > 86400) return usage_error("--remote-timeout wants seconds in (0, 86400]");
        ro.timeout_s = *t;
    }
    return render::RemoteRenderer::connect(ro);
}

// A remote frame's stages (spec/cli-json.md "remote").
Json remote_json(const render::RemoteTimes& t) {
    Json j = Json::object();
    j.set("composite_ms", t.composite_ms);
    j.set("gather_ms", t.gather_ms);
    j.set("encode_ms", t.encode_ms);
    j.set("transfer_ms", t.transfer_ms);
    j.set("decode_ms", t.decode_ms);
    j.set("warp_ms", t.warp_ms);
    j.set("frame_ms", t.frame_ms);
    j.set("encoding", t.encoding);
    j.set("encoded_bytes", t.encoded_bytes);
    j.set("raw_bytes", t.raw_bytes);
    j.set("ranks", t.ranks);
    return j;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

std::string ms_text(double ms) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f ms", ms);
    return b;
}

// Without -o and --json: what was rendered and how long each view took.
struct ViewTime {
    double azimuth, elevation, ms;
    std::uint64_t slices;
};
std::string slices_text(std::uint64_t slices);
std::string times_text(const std::string& path, const render::Options& o, const std::string& tf,
                       double load_ms, const std::vector<ViewTime>& views, double median_ms) {
    std::string s = cat(printable(path), ": ", mode_name(o.mode), ", ", std::to_string(o.width), "x",
                        std::to_string(o.height), ", tf ", printable(tf), ", read in ", ms_text(load_ms), "\n");
    for (std::size_t i = 0; i < views.size(); ++i)
        s += cat("view ", std::to_string(i), " (azimuth ", shortest(views[i].azimuth), ", elevation ",
                 shortest(views[i].elevation), "): ", ms_text(views[i].ms), slices_text(views[i].slices), "\n");
    return s + cat("median: ", ms_text(median_ms), "\n");
}

// " (N slices)" for the texture modes' views.
std::string slices_text(std::uint64_t slices) {
    return slices ? cat(" (", std::to_string(slices), " slices)") : std::string();
}

int run(const Command& cmd, const Args& args) {
    auto read = read_options_from(args);
    if (!read) return report(cmd.name, read.error());
    auto opts = view_from(args, render::Mode::shearwarp, 0, 0);
    if (!opts) return report(cmd.name, opts.error());
    if (Status st = apply_render_flags(args, *opts); !st) return report(cmd.name, st.error());

    std::uint64_t views = 1;
    const bool turntable = args.has("--turntable");
    if (turntable) {
        auto n = parse_uint("--turntable", args.arg("--turntable"));
        if (!n) return report(cmd.name, n.error());
        if (*n < 1 || *n > 3600) return report(cmd.name, usage_error("--turntable wants 1 .. 3600 views"));
        views = *n;
    }
    std::optional<std::string> out_path;
    if (args.has("-o")) {
        out_path = args.arg("-o");
        if (auto png = is_png_path(*out_path); !png) return report(cmd.name, png.error());
        if (turntable)
            if (auto p = frame_path(*out_path, 0); !p) return report(cmd.name, p.error());
    }

    const std::string& path = args.positional.front();
    const auto t0 = Clock::now();
    auto vol = load_frame(path, *read, opts->frame, cmd.name);
    if (!vol) return report(cmd.name, vol.error());
    if (Status st = check_channel(path, vol->spec, opts->channel); !st) return report(cmd.name, st.error());
    auto tf = choose_tf(args, *vol, opts->channel, read->limits);
    if (!tf) return report(cmd.name, tf.error());
    print_tf_note(cmd.name, path, *tf);
    opts->tf = std::move(tf->tf);
    const std::uint64_t file_frame = opts->frame;
    opts->frame = 0;  // the loaded volume holds that one frame only
    const double load_ms = ms_since(t0);
    // In a patient frame: from the patient's front (--view turns from there); else
    // the volume's axes, and a 2-D input flat along x or y seen along that axis.
    const auto patient = patient_angles(args, vol->spec, 0, 0);
    if (!patient && !args.has("--view")) {
        const render::Camera v = render::facing_view(vol->spec.dims);
        opts->camera.azimuth_deg = v.azimuth_deg;
        opts->camera.elevation_deg = v.elevation_deg;
    }

    // --max-memory bounds the volume and the slice stacks kept between views together.
    const std::uint64_t volume_bytes = vol->spec.bytes_per_frame();
    const std::uint64_t max_total = read->limits.max_total_bytes;
    opts->memory_budget = max_total > volume_bytes ? max_total - volume_bytes : 1;
    render::Renderer renderer(*vol);
    // --remote: a volio-render-server composites, this process warps (spec/remote.md).
    std::unique_ptr<render::RemoteRenderer> remote;
    if (args.has("--remote")) {
        auto r = connect_remote(args, max_total);
        if (!r) return report(cmd.name, r.error());
        remote = std::move(*r);
        if (Status st = remote->upload(*vol); !st) return report(cmd.name, st.error());
    } else if (args.has("--token-file") || args.has("--pipeline") || args.has("--remote-timeout")) {
        return report(cmd.name, usage_error("--token-file, --remote-timeout and --pipeline need --remote"));
    }
    const bool pipeline = remote && args.has("--pipeline");
    const double az0 = patient ? patient->azimuth_deg : opts->camera.azimuth_deg;
    // Turntable view i turns about the patient's superior axis, or the volume's y.
    auto view_angles = [&](std::uint64_t i) {
        const double az = az0 + kTurntableStepDeg * static_cast<double>(i);
        return patient ? PatientAngles{az, patient->elevation_deg, patient->roll_deg}
                       : PatientAngles{az, opts->camera.elevation_deg, opts->camera.roll_deg};
    };
    auto view_options = [&](std::uint64_t i) {
        render::Options o = *opts;
        const PatientAngles a = view_angles(i);
        if (patient) aim_at_patient(o.camera, vol->spec, a);
        else o.camera.azimuth_deg = a.azimuth_deg;
        return o;
    };
    if (pipeline)
        if (Status st = remote->send(view_options(0)); !st) return report(cmd.name, st.error());
    Json frames = Json::array();
    std::vector<double> times;
    std::vector<ViewTime> view_times;
    // --frame-budget: the seed's adaptive frame rate. After each view the
    // quality (the texture modes' slice count) is scaled by budget / time
    // (at most halved or doubled per view, within 1/16 .. 16).
    std::optional<double> frame_budget;
    if (args.has("--frame-budget")) {
        auto b = parse_finite("--frame-budget", args.arg("--frame-budget"));
        if (!b) return report(cmd.name, b.error());
        if (*b <= 0) return report(cmd.name, usage_error("--frame-budget wants milliseconds > 0"));
        frame_budget = *b;
        if (opts->quality == 0) opts->quality = 1;
    }
    render::RenderStats stats;
    opts->stats = &stats;
    for (std::uint64_t i = 0; i < views; ++i) {
        const PatientAngles shown = view_angles(i);
        *opts = view_options(i);
        const auto t1 = Clock::now();
        render::RemoteTimes rt;
        Result<render::Image> img = make_error(Errc::internal, "", std::nullopt, "no frame");
        if (pipeline) {  // the next view goes out before this one's image arrives
            if (i + 1 < views)
                if (Status st = remote->send(view_options(i + 1)); !st) return report(cmd.name, st.error());
            img = remote->receive(&rt);
        } else {
            img = remote ? remote->render(*opts, &rt) : renderer.render(*opts);
        }
        const double ms = ms_since(t1);
        if (!img) return report(cmd.name, img.error());
        const double quality_used = opts->quality;
        if (frame_budget && ms > 0)
            opts->quality = std::clamp(opts->quality * std::clamp(*frame_budget / ms, 0.5, 2.0), 1.0 / 16, 16.0);
        times.push_back(ms);
        view_times.push_back({shown.azimuth_deg, shown.elevation_deg, ms, stats.slices});
        Json f = Json::object();
        f.set("index", i);
        f.set("azimuth", shown.azimuth_deg);
        f.set("elevation", shown.elevation_deg);
        f.set("roll", shown.roll_deg);
        f.set("ms", ms);
        if (remote) f.set("remote", remote_json(rt));
        if (stats.slices) f.set("slices", stats.slices);
        if (frame_budget) f.set("quality", quality_used);
        if (out_path) {
            std::string p = *out_path;
            if (turntable) p = *frame_path(*out_path, i);
            if (Status st = write_image(*img, p, args.has("--no-clobber")); !st)
                return report(cmd.name, st.error());
            f.set("output", p);
        }
        frames.push(std::move(f));
    }
    if (args.has("--json")) {
        Json j = Json::object();
        j.set("schema", "volio-render/1");
        j.set("path", path);
        j.set("frame", file_frame);
        j.set("mode", std::string(mode_name(opts->mode)));
        j.set("view_frame", patient ? "patient" : "volume");
        j.set("width", opts->width);
        j.set("height", opts->height);
        j.set("tf", tf->source);
        j.set("load_ms", load_ms);
        j.set("frames", std::move(frames));
        j.set("median_ms", median(times));
        out(j.dump() + "\n");
    } else if (!out_path) {
        out(times_text(path, *opts, tf->source, load_ms, view_times, median(times)));
    }
    return 0;
}

}  // namespace

const Command& render_command() {
    static std::vector<OptionSpec> options = [] {
        std::vector<OptionSpec> o = {
            {"-o", "OUT", "the image: .png (8-bit RGB over black), .tif or .exr\n"
                          "(premultiplied float32 RGBA, row 0 at the top); with\n"
                          "--turntable a name with %d (or %03d) for the view number"},
            {"--size", "N|WxH", "image size in pixels (default 256x256)"},
            {"--turntable", "N", "N views 2 degrees apart about the vertical axis,\n"
                                 "starting at --view"},
            {"--frame-budget", "MS", "turntables: after each view scale --quality (the texture\n"
                                     "modes' slice count) by MS / its time, to hold MS per view"},
            {"--json", "", "print each frame's render time and their median,\n"
                           "schema \"volio-render/1\" (spec/cli-json.md)"},
            {"--ert", "T", "early ray termination at opacity T (default 0.99; 1 = off)"},
            {"--no-skip", "", "no empty-space skipping"},
            {"--clip", "NX,NY,NZ,D", "clipping plane n.x = D (world mm): the side n points to\n"
                                     "is cut away"},
            {"--clip-opaque", "", "draw the cut face opaque instead of removing it"},
            {"--probe", "X0,Y0,Z0,X1,Y1,Z1", "draw only this axis-aligned box (world mm)"},
            {"--quality", "Q", "intermediate-image and slice-count factor (default 1.5 for preint,\n"
                               "else 1); texture modes: slices d0 / Q apart (d0 the smallest spacing)"},
            {"--preint-nearest", "", "pre-integration table lookup: nearest (default bilinear)"},
            {"--brick", "N", "texture modes: bricks of at most N voxels a side (default\n"
                             "GL_MAX_3D_TEXTURE_SIZE; more bricks past the 1 GiB texture budget)"},
            {"--warp", "gl|cpu", "shearwarp, preint, mip: the 2-D warp by OpenGL\n"
                                 "(one textured quad) or on the CPU (default)"},
            {"--threads", "N", "threads (default 0: all cores)"},
            {"--no-clobber", "", "refuse to replace an existing output (exit 9)"},
            {"--format", "F", "read with format F instead of detecting it"},
            {"--remote", "HOST:PORT", "composite on a volio-render-server (spec/remote.md) and\n"
                                      "warp here: the same image, bit for bit (shearwarp,\n"
                                      "preint, mip; not --clip-opaque); --json adds each\n"
                                      "frame's stages"},
            {"--token-file", "F", "with --remote: the server's token (HMAC over its nonce)"},
            {"--remote-timeout", "S", "with --remote: give up after S seconds without a reply\n"
                                      "(default 60)"},
            {"--pipeline", "", "with --remote and --turntable: send the next view before\n"
                               "the last image arrives"},
            {"--max-memory", "SIZE", "refuse volumes larger than SIZE bytes (suffix K, M, G,\n"
                                     "T: base 1024; default min(32G, half the RAM)); the slice\n"
                                     "stacks kept between views fit in SIZE less the volume"},
        };
        for (auto& v : view_options()) o.push_back(v);
        for (auto& t : tf_options()) o.push_back(t);
        return with_reader_options(std::move(o));
    }();
    static const Command c{
        .name = "render",
        .synopsis = "IN [-o OUT] [--size N|WxH] [--mode M] [--view AZ,EL] [--persp D,F]\n"
                    "                    [--turntable N] [--json] [--tf FILE | --preset NAME] ...",
        .summary = "render a volume (one view or a turntable) to PNG, TIFF or EXR",
        .description =
            "Reads one time step of IN (--frame), classifies it with a transfer function\n"
            "(--tf, --preset, the file's own, else one from the histogram; as thumb) and\n"
            "renders it with the conventions of spec/render.md. The default view is\n"
            "azimuth 0, elevation 0 (looking down -z, +x right, +y up), orthographic; a\n"
            "2-D input flat along x or y is seen along that axis (--view 90,0 or 0,90).\n"
            "A 2-D input (one axis of one voxel) is drawn as the image it is in every\n"
            "mode: its colour the transfer function's at the opacity relative to the\n"
            "most opaque value.\n"
            "The texture modes and --warp gl draw through OpenGL (the GL plugin\n"
            "libvolio-gl.so, OSMesa's llvmpipe on the CPU, no display needed); where\n"
            "it cannot be used they fail with exit 7 (volio formats says why).\n"
            "Times are of the render call alone (the first frame builds what the mode\n"
            "caches: slice stacks, tables). Without -o nothing is written: render prints\n"
            "what it drew and the time of each view and their median (with --json, as\n"
            "JSON), to time the renderer.",
        .options = options,
        .min_positional = 1,
        .max_positional = 1,
        .positional_name = "IN",
        .run = run,
    };
    return c;
}

}  // namespace volio::cli
