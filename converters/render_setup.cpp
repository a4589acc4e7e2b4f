#include "render_setup.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>

#include "json.h"
#include "volio/render_modes.h"
#include "volio/io.h"
#include "volio/tf_auto.h"
#include "volio/tf_io.h"

namespace volio::cli {

Result<Volume> load_frame(const std::string& path, const ReadOptions& ro, std::uint64_t frame,
                          std::string_view notes_for) {
    auto ov = open_input(path, ro);
    if (!ov) return ov.take_error();
    if (frame >= ov->spec.frames)
        return usage_error(cat("--frame ", std::to_string(frame), ": ", printable(path), " has ",
                               std::to_string(ov->spec.frames),
                               ov->spec.frames == 1 ? " frame" : " frames"));
    auto v = ov->read_frames(frame, 1);
    if (v && !notes_for.empty()) print_notes(notes_for, *ov);
    return v;
}

Result<std::vector<double>> parse_list(std::string_view option, std::string_view text, std::size_t n) {
    std::vector<double> v;
    std::string_view rest = text;
    for (;;) {
        const auto comma = rest.find(',');
        auto x = parse_finite(option, rest.substr(0, comma));
        if (!x) return x.take_error();
        v.push_back(*x);
        if (comma == std::string_view::npos) break;
        rest.remove_prefix(comma + 1);
    }
    if (v.size() != n)
        return usage_error(cat(std::string(option), " wants ", std::to_string(n),
                               " comma-separated numbers, got '", printable(text), "'"));
    return v;
}

Result<std::pair<double, double>> parse_pair(std::string_view option, std::string_view text) {
    auto v = parse_list(option, text, 2);
    if (!v) return v.take_error();
    return std::pair{(*v)[0], (*v)[1]};
}

Result<render::Mode> parse_mode(std::string_view text) {
    if (const render::ModeInfo* m = render::find_mode(text)) return m->mode;
    std::string names;
    const auto modes = render::modes();
    for (std::size_t i = 0; i < modes.size(); ++i)
        names += cat(i == 0 ? "" : i + 1 == modes.size() ? " or " : ", ", std::string(modes[i].name));
    return usage_error(cat("--mode wants ", names, ", got '", printable(text), "'"));
}

std::string_view mode_name(render::Mode m) { return render::mode_info(m).name; }

Status check_channel(const std::string& path, const Spec& spec, std::uint32_t channel) {
    Status s = render::check_channel(spec, channel);
    if (!s) return make_error(Errc::usage, path, std::nullopt, cat("--", s.error().message));  // the flag's name
    return s;
}

namespace {

// `text` in lines of at most `width` characters, broken at spaces.
std::string wrapped(std::string_view text, std::size_t width) {
    std::string out, line;
    std::size_t at = 0;
    while (at < text.size()) {
        const std::size_t space = text.find(' ', at);
        const std::string_view word =
            text.substr(at, space == std::string_view::npos ? std::string_view::npos : space - at);
        if (!line.empty() && line.size() + 1 + word.size() > width) {
            out += line + "\n";
            line.clear();
        }
        line += cat(line.empty() ? "" : " ", std::string(word));
        if (space == std::string_view::npos) break;
        at = space + 1;
    }
    return out + line;
}

}  // namespace

std::string preset_list() {
    std::string s;
    for (std::string_view n : tf_preset_names()) s += cat(s.empty() ? "" : ", ", std::string(n));
    return s;
}

std::vector<OptionSpec> tf_options() {
    static const std::string presets =
        cat("use preset NAME: ", preset_list(), "\nover the data's range (spec/TF.md \xc2\xa7" "5)");
    return {
        {"--tf", "FILE", "the transfer function of FILE: a .vtf file, or a volume\n"
                         "file's first one (default: the input's own unless it\n"
                         "has no opacity anywhere, else one made from the data's\n"
                         "histogram)"},
        {"--preset", "NAME", presets},
        {"--channel", "N", "the channel the transfer function classifies (default 0)"},
        {"--frame", "N", "the time step to draw (default 0; only it is read)"},
    };
}

std::vector<OptionSpec> view_options() {
    static const std::string mode_help = wrapped(render::mode_list(), 58);  // the mode table's list
    return {
        {"--view", "AZ,EL[,ROLL]", "azimuth about +y and elevation towards +y, degrees\n"
                                   "(in a patient frame: about and towards superior, from\n"
                                   "the front); ROLL turns the picture clockwise (spec/render.md)"},
        {"--persp", "D,F", "perspective: eye at distance D (mm) from the centre,\n"
                           "vertical field of view F degrees (default orthographic)"},
        {"--scale", "S", "orthographic half-height in mm (default half the diagonal)"},
        {"--view-frame", "F", "patient (default): where the volume lies in a patient\n"
                              "frame (DICOM, NIfTI, Nrrd ...), the view looks at the\n"
                              "patient from the front, superior up, and --view turns\n"
                              "from there; volume: the volume's own axes (spec/render.md)"},
        {"--mode", "M", mode_help},
    };
}

namespace {

Result<std::vector<TransferFunction>> tfs_of_file(const std::string& path, const Limits& limits) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".vtf") return read_vtf(path);
    auto ov = volio::open(path, ReadOptions{limits, "", {}});
    if (!ov) {
        if (ov.error().code == Errc::unknown_format)
            if (auto tfs = read_vtf(path)) return tfs;  // a .vtf file by another name
        return ov.take_error();
    }
    if (ov->spec.transfer_functions.empty())
        return make_error(Errc::usage, path, std::nullopt,
                          "has no transfer functions (--tf takes a .vtf file or a volume file that has some)");
    return std::move(ov->spec.transfer_functions);
}

}  // namespace

Result<ChosenTf> choose_tf(const Args& args, const Volume& v, std::uint32_t channel, const Limits& limits) {
    if (args.has("--tf") && args.has("--preset")) return usage_error("--tf and --preset exclude each other");
    if (args.has("--tf")) {
        auto tfs = tfs_of_file(args.arg("--tf"), limits);
        if (!tfs) return tfs.take_error();
        return ChosenTf{"tf-file", std::move(tfs->front()), {}};
    }
    if (args.has("--preset")) {
        auto tf = tf_preset(args.arg("--preset"), preset_range(v, 0, channel), auto_opacity(v.spec));
        if (!tf)
            return usage_error(cat("--preset: no preset named '", printable(args.arg("--preset")),
                                   "' (presets: ", preset_list(), ")"));
        return ChosenTf{"preset", std::move(*tf), {}};
    }
    const auto& own = v.spec.transfer_functions;
    if (own.empty()) return ChosenTf{"auto", default_transfer_function(v, 0, channel), {}};
    const TransferFunction& tf = own[std::min<std::size_t>(channel, own.size() - 1)];
    const Range dom = tf_domain(v.spec, channel);
    if (!classifies_nothing(tf, dom)) return ChosenTf{"file", tf, {}};
    // Virvo writes a TF without widgets into most files: it would draw nothing.
    return ChosenTf{"auto-file-empty", default_transfer_function(v, 0, channel),
                    cat("the file's transfer function", tf.name.empty() ? "" : cat(" '", printable(tf.name), "'"),
                        " classifies nothing (no opacity on ", shortest(dom.min), "..", shortest(dom.max),
                        "): drawn with the histogram's (auto) instead")};
}

void print_tf_note(std::string_view command, std::string_view path, const ChosenTf& tf) {
    if (tf.note.empty()) return;
    std::fflush(stdout);  // keep the order when both go to one terminal
    const std::string text =
        cat("volio ", std::string(command), ": ", printable(path), ": note: ", tf.note, "\n");
    std::fwrite(text.data(), 1, text.size(), stderr);
    std::fflush(stderr);
}

Result<render::Options> view_from(const Args& args, render::Mode default_mode, double default_az,
                                  double default_el) {
    render::Options o;
    o.mode = default_mode;
    if (args.has("--mode")) {
        auto m = parse_mode(args.arg("--mode"));
        if (!m) return m.take_error();
        o.mode = *m;
    }
    o.camera.azimuth_deg = default_az;
    o.camera.elevation_deg = default_el;
    if (args.has("--view-frame") && args.arg("--view-frame") != "patient" && args.arg("--view-frame") != "volume")
        return usage_error(cat("--view-frame wants patient or volume, got '", printable(args.arg("--view-frame")), "'"));
    if (args.has("--view")) {
        const std::string& text = args.arg("--view");
        const auto commas = static_cast<std::size_t>(std::count(text.begin(), text.end(), ','));
        if (commas < 1 || commas > 2)
            return usage_error(cat("--view wants AZ,EL or AZ,EL,ROLL in degrees, got '", printable(text), "'"));
        auto v = parse_list("--view", text, commas + 1);
        if (!v) return v.take_error();
        o.camera.azimuth_deg = (*v)[0];
        o.camera.elevation_deg = (*v)[1];
        if (v->size() == 3) o.camera.roll_deg = (*v)[2];
    }
    if (args.has("--persp")) {
        auto p = parse_pair("--persp", args.arg("--persp"));
        if (!p) return p.take_error();
        if (p->first <= 0) return usage_error("--persp: the eye distance D must be > 0");
        if (p->second <= 0 || p->second >= 180)
            return usage_error("--persp: the field of view F must be between 0 and 180 degrees");
        o.camera.distance = p->first;
        o.camera.fov_deg = p->second;
    }
    if (args.has("--scale")) {
        auto s = parse_finite("--scale", args.arg("--scale"));
        if (!s) return s.take_error();
        if (*s <= 0) return usage_error("--scale must be > 0");
        o.camera.scale = *s;
    }
    if (args.has("--channel")) {
        auto c = parse_uint("--channel", args.arg("--channel"));
        if (!c) return c.take_error();
        o.channel = static_cast<unsigned>(*c);
    }
    return o;
}

std::optional<PatientAngles> patient_angles(const Args& args, const Spec& spec, double default_az,
                                            double default_el) {
    if (args.has("--view-frame") && args.arg("--view-frame") == "volume") return std::nullopt;
    // A 2-D image is shown face-on as it is stored; a degenerate orientation has no patient view.
    if (render::flat_axis(spec.dims) || !render::patient_view(spec, 0, 0)) return std::nullopt;
    PatientAngles a{default_az, default_el, 0};
    if (args.has("--view")) {  // checked by view_from()
        const std::string& text = args.arg("--view");
        auto v = parse_list("--view", text, static_cast<std::size_t>(std::count(text.begin(), text.end(), ',')) + 1);
        if (v) a = {(*v)[0], (*v)[1], v->size() == 3 ? (*v)[2] : 0.0};
    }
    return a;
}

void aim_at_patient(render::Camera& cam, const Spec& spec, const PatientAngles& a) {
    const auto v = render::patient_view(spec, a.azimuth_deg, a.elevation_deg, a.roll_deg);
    if (!v) return;  // patient_angles() found one
    cam.azimuth_deg = v->azimuth_deg;
    cam.elevation_deg = v->elevation_deg;
    cam.roll_deg = v->roll_deg;
    cam.mirror = v->mirror;
}

}  // namespace volio::cli
