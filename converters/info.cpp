// volio info: what the header says. Uses volio::open() only, which parses the
// header and runs the gate; no voxel is read.
#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "json.h"
#include "options.h"
#include "volio/io.h"

namespace volio::cli {

namespace {

std::string numbers(const double* v, std::size_t n) {
    std::string s;
    for (std::size_t i = 0; i < n; ++i) {
        if (i) s += ' ';
        s += shortest(v[i]);
    }
    return s;
}

std::string range_text(const Range& r) { return shortest(r.min) + " .. " + shortest(r.max); }

std::string offset_text(const std::optional<std::uint64_t>& off) {
    return off ? " (offset " + std::to_string(*off) + ")" : "";
}

constexpr std::size_t kColumn = 20;

void field(std::string& s, std::string_view key, std::string_view value) {
    std::string head = std::string(key) + ":";
    head.resize(std::max(kColumn, head.size() + 1), ' ');
    s += head;
    s += value;
    s += '\n';
}

// Further lines of a multi-line field, aligned under the value.
void more(std::string& s, std::string_view value) {
    s.append(kColumn, ' ');
    s += value;
    s += '\n';
}

// --- transfer functions in full (--tf) ---------------------------------------

const char* widget_kind(const Widget& w) {
    return std::visit(
        [](const auto& x) -> const char* {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, Peak>) return "peak";
            else if constexpr (std::is_same_v<T, Ramp>) return "ramp";
            else if constexpr (std::is_same_v<T, Bell>) return "bell";
            else if constexpr (std::is_same_v<T, Blank>) return "blank";
            else return "custom";
        },
        w);
}

std::string rgb_text(const Rgb& c) {
    return cat(shortest(c.r), " ", shortest(c.g), " ", shortest(c.b));
}

// "pos 0.5 top 0 bottom 0.2 opacity 1 color 1 0 0": the parameters by their tf.h names.
std::string widget_text(const Widget& w) {
    auto kv = [](std::string_view k, float v) { return cat(" ", k, " ", shortest(v)); };
    return std::visit(
        [&](const auto& x) -> std::string {
            using T = std::decay_t<decltype(x)>;
            std::string s;
            if constexpr (std::is_same_v<T, Peak>) {
                s = cat(kv("pos", x.pos), kv("top", x.top), kv("bottom", x.bottom), kv("opacity", x.opacity));
                if (x.color) s += cat(" color ", rgb_text(*x.color));
            } else if constexpr (std::is_same_v<T, Ramp>) {
                s = cat(kv("pos", x.pos), kv("width", x.width), " ascending ",
                        x.ascending ? "true" : "false", kv("opacity", x.opacity));
            } else if constexpr (std::is_same_v<T, Bell>) {
                s = cat(kv("pos", x.pos), kv("width", x.width), kv("peak", x.peak));
                if (x.color) s += cat(" color ", rgb_text(*x.color));
            } else if constexpr (std::is_same_v<T, Blank>) {
                s = cat(kv("pos", x.pos), kv("width", x.width));
            } else {
                s = cat(kv("pos", x.pos), kv("width", x.width), " points");
                if (x.points.empty()) s += " none";
                for (const auto& p : x.points) s += cat(" (", shortest(p.x), ", ", shortest(p.opacity), ")");
            }
            return s.substr(1);
        },
        w);
}

const char* interpolation_name(ColorSpace c) { return c == ColorSpace::hsv ? "hsv" : "rgb"; }

void tf_text(std::string& s, std::size_t index, const TransferFunction& tf) {
    std::string head = cat("\"", printable(tf.name), "\", ");
    if (tf.is_table()) {
        head += cat("lookup table of ", std::to_string(tf.table_entries()), " entries (RGBA, hex)");
    } else {
        head += cat(std::to_string(tf.colors.size()), tf.colors.size() == 1 ? " colour pin, " : " colour pins, ",
                    std::to_string(tf.widgets.size()), tf.widgets.size() == 1 ? " widget, " : " widgets, ",
                    interpolation_name(tf.interpolation), " interpolation");
        if (tf.discrete_colors) head += cat(", ", std::to_string(tf.discrete_colors), " discrete colours");
    }
    field(s, cat("transfer function ", std::to_string(index)), head);
    if (tf.is_table()) {
        // RGBA as 8 hex digits, 8 entries a line, each line led by its first index.
        static const char* hex = "0123456789abcdef";
        const std::size_t n = tf.table_entries();
        const std::size_t width = std::to_string(n - 1).size();
        for (std::size_t i = 0; i < n; i += 8) {
            std::string at = std::to_string(i);
            std::string line = cat("  ", std::string(width - at.size(), ' '), at, ":");
            for (std::size_t k = i; k < std::min(n, i + 8); ++k) {
                line += ' ';
                for (std::size_t c = 0; c < 4; ++c) {
                    line += hex[tf.table[4 * k + c] >> 4];
                    line += hex[tf.table[4 * k + c] & 15];
                }
            }
            more(s, line);
        }
        return;
    }
    for (const ColorPin& p : tf.colors) more(s, cat("  colour pin pos ", shortest(p.pos), " rgb ", rgb_text(p.color)));
    for (const NamedWidget& w : tf.widgets)
        more(s, cat("  ", widget_kind(w.widget), w.name.empty() ? "" : cat(" \"", printable(w.name), "\""), ": ",
                    widget_text(w.widget)));
}

Json rgb_json(const Rgb& c) {
    Json a = Json::array();
    a.push(c.r);
    a.push(c.g);
    a.push(c.b);
    return a;
}

Json widget_json(const NamedWidget& nw) {
    Json o = Json::object();
    o.set("name", nw.name);
    o.set("kind", widget_kind(nw.widget));
    std::visit(
        [&](const auto& x) {
            using T = std::decay_t<decltype(x)>;
            o.set("pos", x.pos);
            if constexpr (std::is_same_v<T, Peak>) {
                o.set("top", x.top);
                o.set("bottom", x.bottom);
                o.set("opacity", x.opacity);
                if (x.color) o.set("color", rgb_json(*x.color));
            } else if constexpr (std::is_same_v<T, Ramp>) {
                o.set("width", x.width);
                o.set("ascending", x.ascending);
                o.set("opacity", x.opacity);
            } else if constexpr (std::is_same_v<T, Bell>) {
                o.set("width", x.width);
                o.set("peak", x.peak);
                if (x.color) o.set("color", rgb_json(*x.color));
            } else if constexpr (std::is_same_v<T, Blank>) {
                o.set("width", x.width);
            } else {
                o.set("width", x.width);
                Json pts = Json::array();
                for (const auto& p : x.points) {
                    Json q = Json::object();
                    q.set("x", p.x);
                    q.set("opacity", p.opacity);
                    pts.push(std::move(q));
                }
                o.set("points", std::move(pts));
            }
        },
        nw.widget);
    return o;
}

Json tf_json(const TransferFunction& tf) {
    Json o = Json::object();
    o.set("name", tf.name);
    o.set("kind", tf.is_table() ? "table" : "widgets");
    o.set("interpolation", interpolation_name(tf.interpolation));
    o.set("discrete_colors", tf.discrete_colors);
    Json pins = Json::array();
    for (const ColorPin& p : tf.colors) {
        Json q = Json::object();
        q.set("pos", p.pos);
        q.set("rgb", rgb_json(p.color));
        pins.push(std::move(q));
    }
    o.set("colors", std::move(pins));
    Json widgets = Json::array();
    for (const NamedWidget& w : tf.widgets) widgets.push(widget_json(w));
    o.set("widgets", std::move(widgets));
    o.set("table_entries", tf.table_entries());
    Json table = Json::array();
    for (std::size_t i = 0; i < tf.table_entries(); ++i) {
        Json e = Json::array();
        for (std::size_t k = 0; k < 4; ++k) e.push(static_cast<unsigned>(tf.table[4 * i + k]));
        table.push(std::move(e));
    }
    o.set("table", std::move(table));
    return o;
}

// What reading the volume in full would be refused for (validate, convert ...);
// info itself reads no voxel, so the memory limit does not stop it.
std::optional<Error> over_memory(const OpenedVolume& ov, const Limits& limits) {
    Status st = check_memory(ov.spec, limits, "");
    if (st) return std::nullopt;
    return st.take_error();
}

// The bytes of what was read: the file, or the files of a folder, pattern or list.
std::uint64_t input_bytes(const OpenedVolume& ov) {
    const std::vector<std::string> files = ov.reader->input_files();
    if (files.empty()) return ov.source->size();
    std::uint64_t sum = 0;
    for (const std::string& f : files) {
        struct stat st {};
        if (::stat(f.c_str(), &st) == 0) sum += static_cast<std::uint64_t>(st.st_size);
    }
    return sum;
}

std::string text_block(const std::string& path, const OpenedVolume& ov, bool tfs, const Limits& limits) {
    const Spec& sp = ov.spec;
    std::string s;
    field(s, "path", printable(path));
    field(s, "format", std::string(ov.format->name));
    field(s, "dims", dims_text(sp));
    field(s, "frames", std::to_string(sp.frames));
    field(s, "channels", std::to_string(sp.channel_count()));
    field(s, "type", sample_type_name(sp.type));
    field(s, "spacing", numbers(sp.spacing.data(), 3));
    field(s, "position", numbers(sp.position.data(), 3));
    field(s, "orientation", numbers(sp.orientation.data(), 9));
    if (sp.frame != Frame::none) field(s, "frame", frame_name(sp.frame));  // what position and orientation are in
    field(s, "frame duration", shortest(sp.frame_duration) + " s");
    for (std::uint32_t c = 0; c < sp.channel_count(); ++c) {
        const Channel& ch = sp.channels[c];
        std::string key = "channel " + std::to_string(c);
        std::string value = "range " + range_text(ch.range) + ", mapped " + range_text(ch.mapped);
        if (!ch.name.empty()) value += ", name \"" + printable(ch.name) + "\"";
        field(s, key, value);
    }
    if (sp.rescale)
        field(s, "rescale", "slope " + shortest(sp.rescale->slope) + ", intercept " +
                                shortest(sp.rescale->intercept));
    if (sp.window)
        field(s, "window", "center " + shortest(sp.window->center) + ", width " +
                               shortest(sp.window->width));
    field(s, "compression", printable(sp.compression));
    field(s, "transfer functions", std::to_string(sp.transfer_functions.size()));
    if (tfs)
        for (std::size_t i = 0; i < sp.transfer_functions.size(); ++i) tf_text(s, i, sp.transfer_functions[i]);
    field(s, "icon", sp.icon.size ? std::to_string(sp.icon.size) + "x" + std::to_string(sp.icon.size)
                                  : std::string("none"));
    field(s, "file bytes", std::to_string(input_bytes(ov)));
    field(s, "bytes per frame", std::to_string(sp.bytes_per_frame()));
    if (auto over = over_memory(ov, limits))
        field(s, "memory", printable(over->message) + "; validate and convert refuse it");
    if (sp.metadata.empty()) {
        field(s, "metadata", "none");
    } else {
        for (std::size_t i = 0; i < sp.metadata.size(); ++i) {
            std::string kv = printable(sp.metadata[i].first) + " = " + printable(sp.metadata[i].second);
            if (i == 0) field(s, "metadata", kv);
            else more(s, kv);
        }
    }
    const auto& notes = ov.reader->notes();
    for (std::size_t i = 0; i < notes.size(); ++i) {
        std::string n = printable(notes[i].code) + offset_text(notes[i].offset) + ": " +
                        printable(notes[i].message);
        if (i == 0) field(s, "notes", n);
        else more(s, n);
    }
    return s;
}

Json pair_json(const Range& r) {
    Json a = Json::array();
    a.push(r.min);
    a.push(r.max);
    return a;
}

Json offset_json(const std::optional<std::uint64_t>& off) { return off ? Json(*off) : Json(); }

Json metadata_json(const Spec& sp) {
    // Keys are unique in JSON; a key repeated in the file gets its values
    // joined with newlines, in file order (spec/cli-json.md).
    std::vector<std::string> keys, values;
    for (const auto& [k, v] : sp.metadata) {
        std::size_t i = 0;
        while (i < keys.size() && keys[i] != k) ++i;
        if (i == keys.size()) {
            keys.push_back(k);
            values.push_back(v);
        } else {
            values[i] += "\n" + v;
        }
    }
    Json m = Json::object();
    for (std::size_t i = 0; i < keys.size(); ++i) m.set(keys[i], values[i]);
    return m;
}

// A part of a multi-part input: its number (as its select option takes it), id and select options.
struct PartLead {
    std::size_t index;
    const Part* part;
};

void lead_json(Json& j, const PartLead* lead) {
    if (!lead) return;
    j.set("index", lead->index);
    j.set("number", lead->part->number.empty() ? Json() : Json(lead->part->number));
    j.set("id", lead->part->id);
    Json sel = Json::object();
    for (const auto& [k, v] : lead->part->select) sel.set(k, v);
    j.set("select", std::move(sel));
}

Json json_object(const std::string& path, const OpenedVolume& ov, bool tfs, const Limits& limits,
                 const PartLead* lead = nullptr) {
    const Spec& sp = ov.spec;
    Json j = Json::object();
    j.set("schema", "volio-info/1");
    j.set("path", path);
    lead_json(j, lead);
    j.set("format", ov.format->name);
    j.set("dims", Json::array_of(sp.dims));
    j.set("frames", sp.frames);
    j.set("channels", sp.channel_count());
    j.set("type", sample_type_name(sp.type));
    j.set("spacing", Json::array_of(sp.spacing));
    j.set("position", Json::array_of(sp.position));
    j.set("orientation", Json::array_of(sp.orientation));
    j.set("frame", frame_name(sp.frame));
    j.set("frame_duration", sp.frame_duration);
    j.set("range", pair_json(sp.channels.at(0).range));
    Json ranges = Json::array(), mapped = Json::array(), names = Json::array();
    for (const Channel& ch : sp.channels) {
        ranges.push(pair_json(ch.range));
        mapped.push(pair_json(ch.mapped));
        names.push(ch.name);
    }
    j.set("ranges", std::move(ranges));
    j.set("mapped", std::move(mapped));
    j.set("channel_names", std::move(names));
    if (sp.rescale) {
        Json r = Json::object();
        r.set("slope", sp.rescale->slope);
        r.set("intercept", sp.rescale->intercept);
        j.set("rescale", std::move(r));
    } else {
        j.set("rescale", Json());
    }
    if (sp.window) {
        Json w = Json::object();
        w.set("center", sp.window->center);
        w.set("width", sp.window->width);
        j.set("window", std::move(w));
    } else {
        j.set("window", Json());
    }
    j.set("compression", sp.compression);
    j.set("transfer_functions", sp.transfer_functions.size());
    Json tf_names = Json::array();
    for (const auto& tf : sp.transfer_functions) tf_names.push(tf.name);
    j.set("transfer_function_names", std::move(tf_names));
    if (tfs) {
        Json list = Json::array();
        for (const auto& tf : sp.transfer_functions) list.push(tf_json(tf));
        j.set("transfer_function_details", std::move(list));
    }
    j.set("icon", sp.icon.size);
    j.set("file_bytes", input_bytes(ov));
    j.set("bytes_per_frame", sp.bytes_per_frame());
    j.set("over_memory_limit", over_memory(ov, limits).has_value());
    j.set("metadata", metadata_json(sp));
    Json notes = Json::array();
    for (const Note& n : ov.reader->notes()) {
        Json o = Json::object();
        o.set("code", n.code);
        o.set("offset", offset_json(n.offset));
        o.set("message", n.message);
        notes.push(std::move(o));
    }
    j.set("notes", std::move(notes));
    return j;
}

Json json_error(const std::string& path, const Error& e, const PartLead* lead = nullptr) {
    Json j = Json::object();
    j.set("schema", "volio-info/1");
    j.set("path", path);
    lead_json(j, lead);
    Json err = Json::object();
    err.set("code", errc_name(e.code));
    err.set("exit_code", exit_code(e.code));
    err.set("offset", offset_json(e.offset));
    err.set("message", e.message);
    j.set("error", std::move(err));
    return j;
}

int run(const Command& cmd, const Args& args) {
    auto read = read_options_from(args);
    if (!read) return report(cmd.name, read.error());
    // No voxel is read: a volume over the memory limit is shown (and said to be
    // over it), not refused.
    ReadOptions ro = *read;
    ro.limits.header_only = true;
    const Limits& limits = read->limits;
    const bool json = args.has("--json");
    const bool tfs = args.has("--tf");

    int status = 0;
    std::vector<Json> results;
    bool first_block = true;
    auto emit = [&](const std::string& text) {
        // Blocks go out as they are made, so a slow file does not hold back the others.
        out(cat(first_block ? "" : "\n", text));
        first_block = false;
    };
    for (const Input& in : inputs_from(args.positional, ro)) {
        if (in.error) {
            keep_first_failure(status, report(cmd.name, *in.error));
            if (json) results.push_back(json_error(in.name, *in.error));
            continue;
        }
        auto opened = open_input_parts(in.paths, ro);
        if (!opened) {
            keep_first_failure(status, report(cmd.name, opened.error()));
            if (json) results.push_back(json_error(in.name, opened.error()));
            continue;
        }
        if (opened->parts.empty()) {
            const OpenedVolume& ov = *opened->volumes.front();
            if (json) results.push_back(json_object(in.name, ov, tfs, limits));
            else emit(text_block(in.name, ov, tfs, limits));
            continue;
        }
        // Several volumes in one input (DICOM series): one block per part, each
        // what `info --series N` would print, led by how to pick it.
        const std::vector<Part>& parts = opened->parts;
        const std::string kind = parts.front().kind;
        Json list = Json::array();
        for (std::size_t i = 0; i < parts.size(); ++i) {
            auto& r = opened->volumes[i];
            const std::string index = cat("#", std::to_string(i + 1), " of ", std::to_string(parts.size()));
            if (!r) keep_first_failure(status, report(cmd.name, r.error()));
            if (json) {
                PartLead lead{i + 1, &parts[i]};
                list.push(r ? json_object(in.name, *r, tfs, limits, &lead) : json_error(in.name, r.error(), &lead));
            } else {
                std::string head;
                field(head, kind, cat(index, " (", select_text(parts[i].select), ")"));
                field(head, cat(kind, " number"), parts[i].number.empty() ? "none" : printable(parts[i].number));
                field(head, "id", printable(parts[i].id));
                if (r) {
                    emit(head + text_block(in.name, *r, tfs, limits));
                } else {
                    field(head, "path", printable(in.name));
                    field(head, "error", printable(r.error().to_string()));
                    emit(head);
                }
            }
        }
        if (json) {
            Json j = Json::object();
            j.set("schema", "volio-info/1");
            j.set("path", in.name);
            j.set("format", opened->format->name);
            j.set("parts", parts.size());
            j.set(kind, std::move(list));
            results.push_back(std::move(j));
        }
    }
    if (json) out(json_document(std::move(results)) + "\n");
    return status;
}

}  // namespace

const Command& info_command() {
    static const Command c{
        .name = "info",
        .synopsis = "FILE... [--json] [--tf] [--format F] [--max-memory SIZE]",
        .summary = "print what the header of each FILE says (reads no voxel data)",
        .description =
            "For each FILE: format, dims, frames, channels, sample type, spacing, position,\n"
            "orientation, the frame they are in (LPS, RAS, LAS or scanner where the file\n"
            "states one; --json says \"none\" otherwise), frame duration, range and\n"
            "mapping per channel, compression, transfer functions, icon, file size,\n"
            "metadata and the reader's notes.\n"
            "Only the header is parsed (and checked against the limits); voxel data is\n"
            "never read, so this is fast on any file size. The memory limit does not\n"
            "apply: a volume over it is shown, with a line \"memory:\" saying that validate\n"
            "and convert refuse it. A failing FILE is reported on stderr and the others\n"
            "are still shown; the exit status is that of the first failure. An input of\n"
            "several volumes (a folder or DICOMDIR of several DICOM series, or DICOM files\n"
            "of several series) prints one block per volume, each led by its place in the\n"
            "list and the option that picks it (--series '#K'), its number (DICOM:\n"
            "SeriesNumber, which --series N picks) and its id. Several DICOM files, or\n"
            "@LIST (one path a line), are one input, as a folder holding them would be\n"
            "(USAGE.md \"Inputs\"). FILE \"-\" is stdin, read whole into memory (at most\n"
            "--max-memory), the format told by the content; a file named \"-\" is ./-.",
        .options = with_reader_options(
            {
                {"--json", "", "one JSON object per input (an array when several),\n"
                               "schema \"volio-info/1\" (spec/cli-json.md)"},
                {"--tf", "", "list every transfer function in full: colour pins,\n"
                             "widgets and their parameters, lookup tables"},
                {"--format", "F", "read with format F instead of detecting it\n"
                                  "(`volio formats` lists the names)"},
                {"--max-memory", "SIZE", "the memory limit to report volumes against (suffix K, M,\n"
                                         "G, T: base 1024; default min(32G, half the RAM)); it\n"
                                         "still bounds what reading a header allocates (icons)"},
            }, /*show_phi=*/true),
        .min_positional = 1,
        .max_positional = SIZE_MAX,
        .positional_name = "FILE",
        .run = run,
    };
    return c;
}

}  // namespace volio::cli
