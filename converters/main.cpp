// `volio`: dispatch to one command per file (info.cpp, convert.cpp, ...).
#include <cstdio>
#include <exception>
#include <new>
#include <span>
#include <string>
#include <string_view>

#include "io/atomic_file.h"
#include "options.h"
#include "volio/render_modes.h"

#ifndef VOLIO_VERSION
#define VOLIO_VERSION "unknown"
#endif

namespace {

using namespace volio::cli;

// Made on first use, not during static initialisation: the commands' help lists
// the formats' options, which are initialised in other translation units.
std::span<const Command* const> commands() {
    static const Command* const list[] = {&info_command(),   &convert_command(), &validate_command(),
                                          &formats_command(), &thumb_command(),   &render_command(),
                                          &compare_command()};
    return list;
}

const Command* find_command(std::string_view name) {
    for (const Command* c : commands())
        if (c->name == name) return c;
    return nullptr;
}

std::string main_help() {
    std::string s =
        "usage: volio COMMAND [ARGS...]\n"
        "       volio COMMAND --help\n"
        "       volio --help | --version\n"
        "\n"
        "Reads, checks and converts volumetric data files.\n"
        "\n"
        "commands:\n";
    for (const Command* c : commands()) {
        std::string head = "  " + std::string(c->name);
        head.resize(14, ' ');
        s += head + std::string(c->summary) + "\n";
    }
    s += "  help CMD    the same as `volio CMD --help`\n"
         "\n"
         "exit status:\n"
         "   0  ok\n"
         "   1  validation failed (validate found problems, or notes under --strict)\n"
         "   2  usage: bad command line\n"
         "   3  cannot open: input missing, unreadable, a directory\n"
         "   4  unknown format: no reader recognises the content or the extension\n"
         "   5  corrupt: malformed or truncated input\n"
         "   6  limit exceeded: the file asks for more than the limits allow (--max-memory)\n"
         "   7  unsupported: valid, but the format or option cannot hold or do it\n"
         "   8  output failed: not writable, disk full, rename failed\n"
         "   9  output exists: --no-clobber and the destination exists\n"
         "  70  internal error: a bug in volio\n"
         " 128+N  ended by signal N (SIGINT 130, SIGHUP 129, SIGTERM 143): the output\n"
         "        is the old file or the complete new one, and no temporary is left\n";
    return s;
}

int dispatch(int argc, char** argv) {
    if (argc < 2) {
        std::fputs(main_help().c_str(), stderr);
        return volio::exit_code(volio::Errc::usage);
    }
    std::string_view first = argv[1];
    if (first == "--help" || first == "-h") {
        out(main_help());
        return 0;
    }
    if (first == "--version" || first == "-V") {
        // The GL plugin is opened to say whether the texture modes can draw here.
        const volio::render::GlAvailability gl = volio::render::gl_availability();
        out(std::string("volio " VOLIO_VERSION "\n") + "GL rendering: " + (gl.available ? "available (" : "unavailable (") +
            gl.description + ")\n");
        return 0;
    }
    if (first == "help") {
        if (argc < 3) {
            out(main_help());
            return 0;
        }
        if (const Command* c = find_command(argv[2])) {
            out(help_text(*c));
            return 0;
        }
        return report("", usage_error("no command named '" + printable(argv[2]) + "'"));
    }
    const Command* c = find_command(first);
    if (!c) {
        if (first.starts_with("-"))
            return report("", usage_error("unknown option '" + printable(first) +
                                          "' (a COMMAND comes first)"));
        return report("", usage_error("no command named '" + printable(first) +
                                      "' (commands: info, convert, validate, formats, thumb, render, compare)"));
    }
    return run_command(*c, argc - 1, argv + 1);
}

}  // namespace

int main(int argc, char** argv) {
    // Ctrl-C, a CI job's SIGTERM, a closed terminal's SIGHUP: the temporary
    // files of the run are removed before the process ends by that signal.
    volio::remove_temporaries_on_signals();
    // The library reports errors as values; what can still escape is running
    // out of memory (a volume the gate allowed but the machine cannot hold).
    std::string_view cmd = argc > 1 && find_command(argv[1]) ? argv[1] : "";
    try {
        int status = dispatch(argc, argv);
        if (std::fflush(stdout) != 0 || std::ferror(stdout))
            return report(cmd, volio::make_error(volio::Errc::output_failed, "<stdout>",
                                                 std::nullopt, "cannot write the output"));
        return status;
    } catch (const std::bad_alloc&) {
        return report(cmd, volio::make_error(volio::Errc::limit_exceeded, "", std::nullopt,
                                             "out of memory (lower --max-memory to have volio "
                                             "refuse such inputs up front)"));
    } catch (const std::exception& e) {
        return report(cmd, volio::make_error(volio::Errc::internal, "", std::nullopt,
                                             std::string("internal error: ") + e.what()));
    }
}
