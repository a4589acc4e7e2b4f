// The one option parser and the one error policy of the `volio` command line.
//
// Every command describes itself with a Command (synopsis, options, how many
// positional arguments) and run_command() does the rest the same way for all:
// options before or after positional arguments, `--` ends options,
// `--name=value` for one-argument options, --help/-h on stdout with exit 0,
// and every failure printed as "volio COMMAND: ERROR-TEXT" on stderr with the
// exit status exit_code(err.code) (see volio/error.h and USAGE.md).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "volio/error.h"
#include "volio/io.h"
#include "volio/limits.h"
#include "volio/volume.h"

namespace volio::cli {

struct OptionSpec {
    std::string_view name;  // "--max-memory"
    std::string_view args;  // argument names, space-separated: "", "N", "MIN MAX"
    std::string_view help;  // one line (may wrap; continuation lines are indented)
    bool repeatable = false;  // may be given several times (else the last one counts)

    std::size_t arg_count() const;
};

// What the parser found, per option the arguments of each occurrence.
class Args {
public:
    std::vector<std::string> positional;

    bool has(std::string_view option) const { return options_.count(option) != 0; }
    // The i-th argument of the last occurrence of `option`, which must be present.
    const std::string& arg(std::string_view option, std::size_t i = 0) const;
    // Every occurrence (repeatable options), in command-line order.
    std::vector<std::vector<std::string>> all(std::string_view option) const;
    void add(std::string_view option, std::vector<std::string> values);

private:
    std::map<std::string, std::vector<std::vector<std::string>>, std::less<>> options_;
};

struct Command {
    std::string_view name;         // "info"
    std::string_view synopsis;     // "FILE... [--json] ..." (after "volio info ")
    std::string_view summary;      // one line for `volio --help`
    std::string_view description;  // paragraphs for `volio info --help`
    std::vector<OptionSpec> options;  // --help is added by the parser
    std::size_t min_positional = 0;
    std::size_t max_positional = 0;  // SIZE_MAX: any number
    std::string_view positional_name;  // "FILE" (for "missing FILE")
    int (*run)(const Command&, const Args&) = nullptr;
};

// The commands, in `volio --help` order (defined in info.cpp, convert.cpp ...).
const Command& info_command();
const Command& convert_command();
const Command& validate_command();
const Command& formats_command();
const Command& thumb_command();
const Command& render_command();
const Command& compare_command();

// Parses argv (argv[0] is the command name), handles --help, checks the
// positional count, runs the command and returns its exit status.
int run_command(const Command& cmd, int argc, char** argv);

// The full `volio COMMAND --help` text.
std::string help_text(const Command& cmd);

// --- the error policy ---------------------------------------------------------

// A usage error (exit 2) with `message` (no file, no offset).
Error usage_error(std::string message);
// Prints "volio COMMAND: ERROR-TEXT" on stderr (plus a pointer to --help for
// usage errors) and returns the exit status for `e`.
int report(std::string_view command, const Error& e);
// Several files: the first failure decides the exit status.
inline void keep_first_failure(int& status, int code) {
    if (status == 0) status = code;
}

// --- argument values ------------------------------------------------------------

// Bytes, or a number with K, M, G or T (KiB ... TiB, base 1024; "KiB" and "KB"
// are read the same). The option name is only used in messages.
Result<std::uint64_t> parse_size(std::string_view option, std::string_view text);
Result<std::uint64_t> parse_uint(std::string_view option, std::string_view text);
Result<double> parse_finite(std::string_view option, std::string_view text);
Result<SampleType> parse_type(std::string_view option, std::string_view text);

// Limits with --max-memory applied when given.
Result<Limits> limits_from(const Args& args);
// --format F naming a format that can be read (checked once, before any file).
Result<std::string> read_format_from(const Args& args, std::string_view option = "--format");

// --- reader options ---------------------------------------------------------------

// The option keys of every format that has some, for --help: `lead`, then one
// line "  NAME: key=a|b, key=..." per format (FormatInfo::write_options or read_options).
std::string format_options_help(std::string_view lead, bool write);
// The options every reading command takes for particular input formats (--series,
// --raw, --allow-external-data ...), appended to `own`. `info` also gets --show-phi.
std::vector<OptionSpec> with_reader_options(std::vector<OptionSpec> own, bool show_phi = false);
// Limits, the forced format (`format_option`, or "raw" when --raw is given) and the
// reader options, as ReadOptions.
Result<ReadOptions> read_options_from(const Args& args, std::string_view format_option = "--format");

// --- inputs ------------------------------------------------------------------------

// One input of a reading command: one path, or several files read as one
// (USAGE.md "Inputs"). `error` is set when the input cannot even be formed
// (an unreadable @LIST, a file it lists that is missing).
struct Input {
    std::string name;                 // for messages and `path` in the output
    std::vector<std::string> paths;   // one (open()) or several (open_files())
    std::optional<Error> error;
};
// The positional arguments as inputs: "@LIST" is the files LIST names, one a
// line, as one input; two or more arguments that are regular files of a format
// that reads file lists (DICOM) are one input, in the place of the first of
// them; every other argument is an input of its own.
std::vector<Input> inputs_from(const std::vector<std::string>& args, const ReadOptions& ro);
// The paths of a list file: one a line, relative ones relative to the list's
// folder, blank lines and lines starting with '#' skipped. Errors name the list
// (and the line of a listed file that does not exist).
Result<std::vector<std::string>> read_list_file(const std::string& list);
// The command-line form of reader options that select something ("--series '#2'",
// values quoted for a shell where they need it).
std::string select_text(const FormatOptions& select);

// --- the standard streams ----------------------------------------------------------

// "-" as a file argument is the standard input (an input) or output (convert's
// OUT), as unu and coreutils read it, also after `--`; a file named "-" is
// given as ./- (USAGE.md "Inputs").
inline bool is_std_stream(std::string_view arg) { return arg == "-"; }
// Opens one input path: "-" is the standard input, read whole into memory
// (at most ro.limits.max_total_bytes, else limit_exceeded; a terminal is a
// usage error) the first time and the same bytes every time after; the format
// is told by content (or ro.format). Anything else: volio::open().
Result<OpenedVolume> open_input(const std::string& path, const ReadOptions& ro);
// volio::open_parts(), with "-" as open_input() reads it (one volume, no parts).
Result<OpenedParts> open_input_parts(const std::vector<std::string>& paths, const ReadOptions& ro);

// --- output helpers ---------------------------------------------------------------

// `s` made safe for one line of terminal text: control characters and bytes
// that are not valid UTF-8 are written as \n, \t, \xNN ... (file names and
// metadata come from untrusted files).
std::string printable(std::string_view s);
// The reader's notes (raw layout guesses, series read from a member, trailing
// bytes ...) on stderr, one line each: "volio COMMAND: FILE: note: CODE
// (offset N): MESSAGE". Every command that reads voxels calls it once per input,
// after the read (some notes are made while decoding).
void print_notes(std::string_view command, const std::string& file, const std::vector<Note>& notes);
void print_notes(std::string_view command, const OpenedVolume& ov);
// Writes `text` to stdout as is (no formatting surprises with '%').
void out(std::string_view text);

// Concatenation. (GCC 12 at -O3 warns, falsely, on "literal" + std::string
// temporaries: -Wrestrict, PR 105329; this builds the string left to right.)
template <class... T>
std::string cat(const T&... parts) {
    std::string s;
    (s += ... += parts);
    return s;
}

// The dims as "WxHxD".
std::string dims_text(const Spec& spec);

}  // namespace volio::cli
