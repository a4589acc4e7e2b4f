// volio formats: the registry, as a table or JSON.
#include <algorithm>
#include <string>

#include "json.h"
#include "options.h"
#include "volio/format.h"
#include "volio/render_modes.h"

namespace volio::cli {

namespace {

std::string extensions_text(const FormatInfo& f) {
    std::string s;
    for (auto e : f.extensions) {
        if (!s.empty()) s += ' ';
        s += '.';
        s += e;
    }
    return s.empty() ? "-" : s;
}

std::string pad(std::string s, std::size_t w) {
    if (s.size() < w) s.resize(w, ' ');
    return s;
}

Json options_json(const std::vector<OptionInfo>& list) {
    Json a = Json::array();
    for (const OptionInfo& o : list) {
        Json j = Json::object();
        j.set("key", o.key);
        j.set("values", o.values);
        j.set("description", o.description);
        a.push(std::move(j));
    }
    return a;
}

// "      --option KEY=VALUES  description", one line per option.
std::string options_text(std::string_view flag, const std::vector<OptionInfo>& list, std::size_t indent) {
    std::string s;
    for (const OptionInfo& o : list)
        s += cat(pad("", indent), flag, " ", o.key, "=", o.values, "  ", o.description, "\n");
    return s;
}

int run(const Command&, const Args& args) {
    if (args.has("--json")) {
        Json j = Json::object();
        j.set("schema", "volio-formats/1");
        Json list = Json::array();
        for (const FormatInfo* f : formats()) {
            Json o = Json::object();
            o.set("name", f->name);
            o.set("description", f->description);
            Json ext = Json::array();
            for (auto e : f->extensions) ext.push(e);
            o.set("extensions", std::move(ext));
            o.set("read", f->make_reader != nullptr);
            o.set("write", f->make_writer != nullptr);
            o.set("holds", f->holds);
            o.set("write_options", options_json(f->write_options));
            o.set("read_options", options_json(f->read_options));
            list.push(std::move(o));
        }
        j.set("formats", std::move(list));
        const render::GlAvailability gl = render::gl_availability();
        Json g = Json::object();
        g.set("available", gl.available);
        g.set("description", gl.description);
        j.set("gl_rendering", std::move(g));
        out(j.dump() + "\n");
        return 0;
    }
    std::size_t wname = 6, wext = 12;
    for (const FormatInfo* f : formats()) {
        wname = std::max(wname, f->name.size() + 2);
        wext = std::max(wext, extensions_text(*f).size() + 2);
    }
    std::string s = pad("NAME", wname) + "READ  WRITE  " + pad("EXTENSIONS", wext) + "HOLDS\n";
    for (const FormatInfo* f : formats()) {
        s += pad(std::string(f->name), wname) + pad(f->make_reader ? "yes" : "no", 6) +
             pad(f->make_writer ? "yes" : "no", 7) + pad(extensions_text(*f), wext) +
             std::string(f->holds) + "\n";
        s += pad("", wname) + std::string(f->description) + "\n";
        s += options_text("--option", f->write_options, wname);
        s += options_text("--read-option", f->read_options, wname);
    }
    out(s);
    return 0;
}

}  // namespace

const Command& formats_command() {
    static const Command c{
        .name = "formats",
        .synopsis = "[--json]",
        .summary = "list the formats volio reads and writes, and what each can hold",
        .description =
            "One entry per registered format: its name (for --format), the file extensions\n"
            "it is chosen by, whether it can be read and written, what it can hold, and a\n"
            "description, then the options its writer takes (volio convert --option KEY=VALUE)\n"
            "and its reader takes (--read-option KEY=VALUE, in every command that reads;\n"
            "the flag in parentheses sets the same). VALUES lists the values taken, a|b,\n"
            "or the form of one. Reading picks a format by content first, then by extension.\n"
            "With --json, \"gl_rendering\" says whether OpenGL rendering (render's texture\n"
            "modes and --warp gl: the GL plugin libvolio-gl.so, OSMesa) can be used here\n"
            "(\"available\", and the renderer or why not in \"description\"), as --version does.",
        .options =
            {
                {"--json", "", "print {\"schema\": \"volio-formats/1\", \"formats\": [...], \"gl_rendering\": {...}}"},
            },
        .min_positional = 0,
        .max_positional = 0,
        .positional_name = "",
        .run = run,
    };
    return c;
}

}  // namespace volio::cli
