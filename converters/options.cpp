#include "options.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <limits>

#include "json.h"
#include "volio/format.h"

namespace volio::cli {

std::size_t OptionSpec::arg_count() const {
    std::size_t n = 0;
    bool in_word = false;
    for (char c : args) {
        if (c != ' ' && !in_word) ++n;
        in_word = c != ' ';
    }
    return n;
}

const std::string& Args::arg(std::string_view option, std::size_t i) const {
    return options_.find(option)->second.back().at(i);
}

std::vector<std::vector<std::string>> Args::all(std::string_view option) const {
    auto it = options_.find(option);
    return it == options_.end() ? std::vector<std::vector<std::string>>{} : it->second;
}

void Args::add(std::string_view option, std::vector<std::string> values) {
    options_[std::string(option)].push_back(std::move(values));
}

// --- the error policy ---------------------------------------------------------

Error usage_error(std::string message) {
    return make_error(Errc::usage, "", std::nullopt, std::move(message));
}

int report(std::string_view command, const Error& e) {
    std::fflush(stdout);  // keep the order when both go to one terminal
    std::string who = command.empty() ? "volio" : "volio " + std::string(command);
    std::string text = who + ": " + printable(e.to_string()) + "\n";
    if (e.code == Errc::usage) text += "run '" + who + " --help' for usage\n";
    std::fwrite(text.data(), 1, text.size(), stderr);
    std::fflush(stderr);
    return exit_code(e.code);
}

void out(std::string_view text) { std::fwrite(text.data(), 1, text.size(), stdout); }

// --- parsing ------------------------------------------------------------------

namespace {

const OptionSpec kHelp{"--help", "", "print this help and exit"};

std::string plural(std::size_t n, std::string_view word) {
    return std::to_string(n) + " " + std::string(word) + (n == 1 ? "" : "s");
}

Result<Args> parse(const Command& cmd, int argc, char** argv, bool& help) {
    Args args;
    bool options_done = false;
    for (int i = 1; i < argc; ++i) {
        std::string_view a = argv[i];
        if (options_done || a.size() < 2 || a[0] != '-') {
            args.positional.emplace_back(a);
            continue;
        }
        if (a == "--") {
            options_done = true;
            continue;
        }
        if (a == "-h" || a == "--help") {
            help = true;
            return args;
        }
        std::string_view name = a;
        std::optional<std::string_view> attached;
        if (auto eq = a.find('='); a.starts_with("--") && eq != std::string_view::npos) {
            name = a.substr(0, eq);
            attached = a.substr(eq + 1);
        }
        const OptionSpec* spec = nullptr;
        for (const OptionSpec& o : cmd.options)
            if (o.name == name) spec = &o;
        if (!spec) return usage_error("unknown option '" + std::string(name) + "'");
        const std::size_t n = spec->arg_count();
        std::vector<std::string> values;
        if (attached) {
            if (n != 1)
                return usage_error("option " + std::string(name) +
                                   (n == 0 ? " takes no value" : " takes " + plural(n, "value") +
                                                                     ", given as separate arguments"));
            values.emplace_back(*attached);
        } else {
            if (static_cast<std::size_t>(argc - 1 - i) < n)
                return usage_error("option " + std::string(name) + " needs " +
                                   (n == 1 ? "an argument " : plural(n, "argument") + " ") +
                                   std::string(spec->args));
            for (std::size_t k = 0; k < n; ++k) values.emplace_back(argv[++i]);
        }
        args.add(name, std::move(values));
    }
    return args;
}

void append_wrapped(std::string& out, std::string_view text, std::size_t indent) {
    // Continuation lines of an option's help are indented under its first line.
    for (char c : text) {
        out += c;
        if (c == '\n') out.append(indent, ' ');
    }
}

}  // namespace

std::string help_text(const Command& cmd) {
    std::string s = "usage: volio " + std::string(cmd.name) + " " + std::string(cmd.synopsis) +
                    "\n\n" + std::string(cmd.summary) + "\n";
    if (!cmd.description.empty()) s += cat("\n", cmd.description, "\n");
    s += "\noptions:\n";
    constexpr std::size_t kColumn = 26;
    auto line = [&](std::string head, std::string_view help) {
        head = cat("  ", head);
        if (head.size() + 1 < kColumn) {
            head.resize(kColumn, ' ');
        } else {
            head += '\n';
            head.append(kColumn, ' ');
        }
        s += head;
        append_wrapped(s, help, kColumn);
        s += "\n";
    };
    for (const OptionSpec& o : cmd.options)
        line(cat(o.name, o.args.empty() ? "" : " ", o.args, o.repeatable ? " (repeatable)" : ""),
             o.help);
    line(cat("-h, ", kHelp.name), kHelp.help);
    s += "\nexit status: 0 ok, 1 validation failed, 2 usage, 3 cannot open, 4 unknown format,\n"
         "5 corrupt, 6 limit exceeded, 7 unsupported, 8 output failed, 9 output exists,\n"
         "70 internal error (see `volio --help`)\n";
    return s;
}

int run_command(const Command& cmd, int argc, char** argv) {
    bool help = false;
    auto args = parse(cmd, argc, argv, help);
    if (help) {
        out(help_text(cmd));
        return 0;
    }
    if (!args) return report(cmd.name, args.error());
    const std::size_t n = args->positional.size();
    if (n < cmd.min_positional) {
        return report(cmd.name, usage_error(n == 0 ? "missing " + std::string(cmd.positional_name)
                                                   : "needs " + std::string(cmd.positional_name) +
                                                         ", got " + plural(n, "argument")));
    }
    if (n > cmd.max_positional)
        return report(cmd.name, usage_error("unexpected argument '" +
                                            args->positional[cmd.max_positional] + "'"));
    return cmd.run(cmd, *args);
}

// --- argument values ------------------------------------------------------------

namespace {

std::string quoted(std::string_view s) { return cat("'", printable(s), "'"); }

}  // namespace

Result<std::uint64_t> parse_uint(std::string_view option, std::string_view text) {
    std::uint64_t v = 0;
    auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
        return usage_error(std::string(option) + " wants a whole number >= 0, got " + quoted(text));
    return v;
}

Result<double> parse_finite(std::string_view option, std::string_view text) {
    std::string_view t = text;
    if (t.starts_with('+')) t.remove_prefix(1);
    double v = 0;
    auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v))
        return usage_error(std::string(option) + " wants a finite number, got " + quoted(text));
    return v;
}

Result<std::uint64_t> parse_size(std::string_view option, std::string_view text) {
    auto bad = [&] {
        return usage_error(std::string(option) + " wants a size in bytes, optionally with K, M, G" +
                           " or T (base 1024), e.g. 64G; got " + quoted(text));
    };
    std::size_t end = 0;
    while (end < text.size() && ((text[end] >= '0' && text[end] <= '9') || text[end] == '.')) ++end;
    std::string_view number = text.substr(0, end), unit = text.substr(end);
    if (number.empty()) return bad();
    int shift = 0;
    if (!unit.empty()) {
        switch (unit[0]) {
            case 'k': case 'K': shift = 10; break;
            case 'm': case 'M': shift = 20; break;
            case 'g': case 'G': shift = 30; break;
            case 't': case 'T': shift = 40; break;
            case 'b': case 'B': shift = 0; break;
            default: return bad();
        }
        std::string_view rest = unit.substr(1);
        bool ok = rest.empty() || ((rest == "B" || rest == "b" || rest == "iB" || rest == "ib") &&
                                   unit[0] != 'b' && unit[0] != 'B');
        if (!ok) return bad();
    }
    std::uint64_t bytes = 0;
    if (number.find('.') == std::string_view::npos) {
        std::uint64_t v = 0;
        auto r = std::from_chars(number.data(), number.data() + number.size(), v);
        if (r.ec != std::errc() || r.ptr != number.data() + number.size()) return bad();
        if (v > (std::numeric_limits<std::uint64_t>::max() >> shift))
            return usage_error(std::string(option) + " " + quoted(text) + " is too large");
        bytes = v << shift;
    } else {
        double v = 0;
        auto r = std::from_chars(number.data(), number.data() + number.size(), v);
        if (r.ec != std::errc() || r.ptr != number.data() + number.size()) return bad();
        double b = std::ldexp(v, shift);
        if (!(b < 18446744073709551616.0))
            return usage_error(std::string(option) + " " + quoted(text) + " is too large");
        bytes = static_cast<std::uint64_t>(b);
    }
    if (bytes == 0) return usage_error(std::string(option) + " must be more than 0 bytes");
    return bytes;
}

Result<SampleType> parse_type(std::string_view option, std::string_view text) {
    if (auto t = parse_sample_type(text)) return *t;
    std::string names;
    for (SampleType t : all_sample_types) {
        if (!names.empty()) names += ", ";
        names += sample_type_name(t);
    }
    return usage_error(std::string(option) + ": unknown sample type " + quoted(text) + " (types: " +
                       names + ")");
}

Result<Limits> limits_from(const Args& args) {
    Limits l;
    if (args.has("--max-memory")) {
        auto b = parse_size("--max-memory", args.arg("--max-memory"));
        if (!b) return b.take_error();
        l.max_total_bytes = *b;
    }
    return l;
}

Result<std::string> read_format_from(const Args& args, std::string_view option) {
    if (!args.has(option)) return std::string();
    const std::string& name = args.arg(option);
    const FormatInfo* f = find_format(name);
    if (!f)
        return usage_error(std::string(option) + ": no format named " + quoted(name) +
                           " (`volio formats` lists them)");
    if (!f->make_reader)
        return make_error(Errc::unsupported, "", std::nullopt,
                          std::string(option) + ": format '" + std::string(f->name) +
                              "' can be written but not read");
    return std::string(f->name);
}

// --- reader options ---------------------------------------------------------------

std::string format_options_help(std::string_view lead, bool write) {
    // One paragraph per format, "NAME: key=values, key=values", wrapped under the help column.
    constexpr std::size_t kWidth = 54;
    std::string s(lead);
    for (const FormatInfo* f : formats()) {
        const auto& list = write ? f->write_options : f->read_options;
        if (list.empty()) continue;
        const std::string head = cat("  ", f->name, ": ");
        std::string line = head;
        for (std::size_t i = 0; i < list.size(); ++i) {
            const std::string item = cat(list[i].key, "=", list[i].values, i + 1 < list.size() ? "," : "");
            if (line.size() > head.size() && line.size() + 1 + item.size() > kWidth) {
                s += cat("\n", line);
                line = std::string(head.size(), ' ');
            } else if (line.size() > head.size()) {
                line += ' ';
            }
            line += item;
        }
        s += cat("\n", line);
    }
    return s;
}

namespace {
std::string_view read_option_help() {
    static const std::string text = format_options_help(
        "a reader option by name (`volio formats` says what each does;\n"
        "a flag above sets the same):", false);
    return text;
}

// Flag -> reader option key. Flags without an argument become "KEY=1".
struct ReaderFlag {
    OptionSpec spec;
    std::string_view key;
};
const std::vector<ReaderFlag>& reader_flags() {
    static const std::vector<ReaderFlag> flags{
        {{"--series", "ID", "DICOM: read series ID: its SeriesNumber N, its\n"
                            "SeriesInstanceUID, or '#K' (quoted: the K-th as\n"
                            "`volio info` lists them)"}, "series"},
        {{"--allow-irregular", "", "DICOM: keep a series with gaps, uneven spacing or\n"
                                   "duplicates (the real positions go into the metadata)"}, "allow-irregular"},
        {{"--rescale", "", "DICOM, NIfTI: apply the rescale (RescaleSlope/Intercept,\n"
                           "scl_slope/scl_inter): int16 when the result is integral\n"
                           "and fits, float32 otherwise"}, "rescale"},
        {{"--invert-monochrome1", "", "DICOM: invert MONOCHROME1 images so that higher is brighter"},
         "invert-monochrome1"},
        {{"--expand-palette", "", "TIFF: palette images as RGB instead of indices plus a\n"
                                  "lookup-table transfer function"}, "expand-palette"},
        {{"--allow-external-data", "", "Nrrd, MetaImage: allow data files outside the header's\n"
                                       "folder (absolute paths, .., links out, devices)"}, "allow-external-data"},
        {{"--series-of", "", "PNM, image stacks, TIFF: a flag; each named slice file brings the\n"
                             "numbered series it belongs to (slice007.pgm: every slice###.pgm\n"
                             "beside it); without it a named file is read alone"}, "series-of"},
        {{"--raw", "SPEC", "read a headerless file as WxHxD[xT]:TYPE[:cN][:big|little][:skipN]\n"
                           "(e.g. 128x128x84:uint8:skip62); implies --format raw"}, "raw"},
        {{"--read-option", "KEY=VALUE", read_option_help(), true}, ""},
    };
    return flags;
}

// Every key some format's reader takes (FormatInfo::read_options).
bool read_option_known(std::string_view key) {
    for (const FormatInfo* f : formats())
        for (const OptionInfo& o : f->read_options)
            if (o.key == key) return true;
    return false;
}
const ReaderFlag kShowPhi{{"--show-phi", "", "DICOM: print patient-identifying fields (hidden by default:\n"
                                             "CI logs are public)"}, "show-phi"};
}  // namespace

std::vector<OptionSpec> with_reader_options(std::vector<OptionSpec> own, bool show_phi) {
    for (const ReaderFlag& f : reader_flags()) own.push_back(f.spec);
    if (show_phi) own.push_back(kShowPhi.spec);
    return own;
}

Result<ReadOptions> read_options_from(const Args& args, std::string_view format_option) {
    ReadOptions ro;
    auto limits = limits_from(args);
    if (!limits) return limits.take_error();
    ro.limits = *limits;
    auto format = read_format_from(args, format_option);
    if (!format) return format.take_error();
    ro.format = *format;
    auto add = [&](const ReaderFlag& f) {
        if (f.key.empty() || !args.has(f.spec.name)) return;
        ro.options.emplace_back(std::string(f.key),
                                f.spec.arg_count() ? args.arg(f.spec.name) : std::string("1"));
    };
    for (const ReaderFlag& f : reader_flags()) add(f);
    add(kShowPhi);
    for (const auto& o : args.all("--read-option")) {
        auto eq = o[0].find('=');
        if (eq == std::string::npos || eq == 0)
            return usage_error("--read-option wants KEY=VALUE, got '" + printable(o[0]) + "'");
        ro.options.emplace_back(o[0].substr(0, eq), o[0].substr(eq + 1));
    }
    for (const auto& [k, v] : ro.options)
        if (!read_option_known(k))
            return usage_error(cat("--read-option ", printable(k),
                                   ": no format takes this option (`volio formats` lists each format's)"));
    if (args.has("--raw")) {
        if (ro.format.empty()) ro.format = "raw";
        else if (ro.format != "raw")
            return usage_error("--raw describes a headerless file; it cannot be read as " + ro.format);
    }
    return ro;
}

// --- inputs ------------------------------------------------------------------------

Result<std::vector<std::string>> read_list_file(const std::string& list) {
    std::FILE* f = std::fopen(list.c_str(), "rb");
    if (!f)
        return make_error(Errc::cannot_open, list, std::nullopt,
                          cat("cannot open the list of files: ", std::strerror(errno)));
    std::string text;
    char buf[65536];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) {
        text.append(buf, n);
        // A list is names, not data: a few MB hold 100000 paths.
        if (text.size() > (std::size_t{64} << 20)) {
            std::fclose(f);
            return make_error(Errc::limit_exceeded, list, std::nullopt, "list of files larger than 64 MiB");
        }
    }
    const bool failed = std::ferror(f);
    std::fclose(f);
    if (failed) return make_error(Errc::cannot_open, list, std::nullopt, "cannot read the list of files");
    // Relative paths are relative to the list's folder (no <filesystem>: its std::quoted
    // would collide with quoted() here).
    const std::size_t slash = list.rfind('/');
    const std::string base = slash == std::string::npos ? std::string() : list.substr(0, slash + 1);
    std::vector<std::string> paths;
    std::size_t line = 0;
    for (std::size_t at = 0; at < text.size();) {
        std::size_t end = text.find('\n', at);
        if (end == std::string::npos) end = text.size();
        std::string p = text.substr(at, end - at);
        at = end + 1;
        ++line;
        if (!p.empty() && p.back() == '\r') p.pop_back();  // lists written on Windows
        if (p.empty() || p[0] == '#') continue;
        if (p.find('\0') != std::string::npos)
            return make_error(Errc::corrupt, list, std::nullopt, cat("line ", std::to_string(line), " holds a NUL byte"));
        const std::string fp = p[0] == '/' ? p : base + p;
        struct stat st {};
        if (::stat(fp.c_str(), &st) != 0)
            return make_error(Errc::cannot_open, fp, std::nullopt,
                              cat("listed in ", list, " line ", std::to_string(line), ": ", std::strerror(errno)));
        paths.push_back(fp);
    }
    if (paths.empty()) return make_error(Errc::usage, list, std::nullopt, "the list of files names no file");
    return paths;
}

std::vector<Input> inputs_from(const std::vector<std::string>& args, const ReadOptions& ro) {
    std::vector<Input> inputs;
    std::optional<std::size_t> joined;  // the input the file-list files gather into
    std::vector<std::size_t> list_files;
    for (std::size_t j = 0; j < args.size(); ++j)
        if (!args[j].starts_with('@') && !is_std_stream(args[j]) && file_list_format(args[j], ro))
            list_files.push_back(j);
    const bool join = list_files.size() >= 2;
    std::size_t i = 0;
    for (const std::string& a : args) {
        if (a.starts_with('@') && a.size() > 1) {
            Input in;
            in.name = a;
            auto paths = read_list_file(a.substr(1));
            if (paths) in.paths = std::move(*paths);
            else in.error = paths.take_error();
            inputs.push_back(std::move(in));
        } else if (join && std::find(list_files.begin(), list_files.end(), i) != list_files.end()) {
            if (!joined) {
                joined = inputs.size();
                inputs.push_back({a, {}, std::nullopt});
            }
            inputs[*joined].paths.push_back(a);
        } else {
            inputs.push_back({a, {a}, std::nullopt});
        }
        ++i;
    }
    if (joined) {
        Input& in = inputs[*joined];
        in.name = cat(in.paths.front(), " (and ", std::to_string(in.paths.size() - 1), " more files)");
    }
    return inputs;
}

namespace {

// `word` as a shell reads it back: single-quoted unless it is plain ('#2' is
// a comment unquoted).
std::string shell_word(const std::string& word) {
    const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
               std::string_view("._-+,:/=@%").find(c) != std::string_view::npos;
    });
    if (plain) return word;
    std::string q = "'";
    for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

}  // namespace

std::string select_text(const FormatOptions& select) {
    std::string s;
    for (const auto& [k, v] : select) {
        if (!s.empty()) s += ' ';
        const ReaderFlag* flag = nullptr;
        for (const ReaderFlag& f : reader_flags())
            if (f.key == k) flag = &f;
        s += flag ? cat(flag->spec.name, " ", shell_word(v)) : cat("--read-option ", shell_word(cat(k, "=", v)));
    }
    return s;
}

// --- the standard streams ----------------------------------------------------------

namespace {

// The standard input's bytes, read once: a command may open "-" more than once
// (validate --against, convert --as-frames read the header, then the voxels).
const Result<std::vector<std::byte>>& stdin_bytes(const Limits& limits) {
    static std::optional<Result<std::vector<std::byte>>> bytes;
    if (!bytes) {
        if (::isatty(0))
            bytes.emplace(usage_error("- (the standard input) is a terminal; pipe or redirect a volume "
                                      "into it (`volio info - < FILE`)"));
        else
            bytes.emplace(read_stream(0, "-", limits.max_total_bytes));
    }
    return *bytes;
}

}  // namespace

Result<OpenedVolume> open_input(const std::string& path, const ReadOptions& ro) {
    if (!is_std_stream(path)) return volio::open(path, ro);
    const auto& bytes = stdin_bytes(ro.limits);
    if (!bytes) return bytes.error();
    return volio::open(memory_source(*bytes, "-"), ro);
}

Result<OpenedParts> open_input_parts(const std::vector<std::string>& paths, const ReadOptions& ro) {
    if (paths.size() != 1 || !is_std_stream(paths.front())) return volio::open_parts(paths, ro);
    auto ov = open_input(paths.front(), ro);
    if (!ov) return ov.take_error();
    OpenedParts out;
    out.format = ov->format;
    out.volumes.emplace_back(std::move(*ov));
    return out;
}

// --- output helpers ---------------------------------------------------------------

void print_notes(std::string_view command, const std::string& file, const std::vector<Note>& notes) {
    if (notes.empty()) return;
    std::string text;
    for (const Note& n : notes)
        text += cat("volio ", command, ": ", printable(file), ": note: ", printable(n.code),
                    n.offset ? cat(" (offset ", std::to_string(*n.offset), ")") : std::string(), ": ",
                    printable(n.message), "\n");
    std::fflush(stdout);  // keep the order when both go to one terminal
    std::fwrite(text.data(), 1, text.size(), stderr);
    std::fflush(stderr);
}

void print_notes(std::string_view command, const OpenedVolume& ov) {
    print_notes(command, ov.source ? ov.source->name() : std::string(), ov.reader ? ov.reader->notes() : std::vector<Note>{});
}

std::string printable(std::string_view s) {
    static const char* hex = "0123456789abcdef";
    std::string out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        const std::size_t n = utf8_length(s, i);
        if (n == 1 && c >= 0x20 && c != 0x7F) {
            out += static_cast<char>(c);
        } else if (n == 1) {
            switch (c) {
                case '\n': out += "\\n"; break;
                case '\r': out += "\\r"; break;
                case '\t': out += "\\t"; break;
                default:
                    out += "\\x";
                    out += hex[c >> 4];
                    out += hex[c & 15];
            }
        } else if (n == 2 && c == 0xC2 && static_cast<unsigned char>(s[i + 1]) < 0xA0) {
            // C1 controls (U+0080..U+009F) steer terminals too (CSI is U+009B).
            const unsigned char d = static_cast<unsigned char>(s[i + 1]);
            out += "\\u00";
            out += hex[d >> 4];
            out += hex[d & 15];
        } else if (n == 0) {
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
            i += 1;
            continue;
        } else {
            out.append(s.substr(i, n));
        }
        i += n;
    }
    return out;
}

std::string dims_text(const Spec& spec) {
    return std::to_string(spec.dims[0]) + "x" + std::to_string(spec.dims[1]) + "x" +
           std::to_string(spec.dims[2]);
}

}  // namespace volio::cli
