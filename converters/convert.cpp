// volio convert: read IN (or several inputs as the time steps of one volume,
// --as-frames), select frames and a channel, convert the sample type, replace
// transfer functions or the icon, write OUT. Everything that can be decided
// from the headers (options in range, the writer accepting the result,
// --no-clobber) is decided before a single voxel is read; what OUT's format
// will not keep is said in one warning line on stderr.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "options.h"
#include "volio/icon.h"
#include "volio/io.h"
#include "volio/ops.h"
#include "volio/tf_io.h"

namespace volio::cli {

namespace {

namespace fs = std::filesystem;

// The most pixels per icon side make_icon() makes (volio/icon.h).
constexpr std::uint64_t kMaxIconSize = 4096;

struct Plan {
    std::vector<std::string> ins;  // one, or several with --as-frames (folders expanded later)
    std::string out;
    std::vector<std::string> files;  // without --as-frames: the files of the one input (a list)
    bool as_frames = false;
    ReadOptions read;
    WriteOptions write;
    std::optional<std::string> flavor;                        // --xvf-flavor
    bool no_compress = false;
    std::optional<std::uint64_t> frame;                       // --frame N
    std::optional<std::uint64_t> frames_first, frames_last;  // --frames A:B (either end open)
    std::optional<std::uint32_t> channel;
    std::optional<SampleType> type;
    std::optional<Range> range;
    std::optional<std::string> tf_file;  // --tf FILE
    bool tf_clear = false;
    std::optional<std::uint32_t> icon;  // --icon N (0: remove)
    bool verbose = false;
    bool quiet = false;
};

Result<Plan> plan_from(const Args& args) {
    Plan p;
    p.as_frames = args.has("--as-frames");
    p.ins.assign(args.positional.begin(), args.positional.end() - 1);
    p.out = args.positional.back();
    auto read = read_options_from(args, "--in-format");
    if (!read) return read.take_error();
    p.read = std::move(*read);
    if (!p.as_frames && (p.ins.size() > 1 || p.ins.front().starts_with('@'))) {
        // Without --as-frames the INs must be one input: files read as one (DICOM) or an @LIST.
        std::vector<Input> inputs = inputs_from(p.ins, p.read);
        for (const Input& in : inputs)
            if (in.error) return *in.error;
        if (inputs.size() > 1) {
            bool listing = false;  // some INs are files read as one: a missing one is then named
            for (const Input& in : inputs) listing |= in.paths.size() > 1;
            for (const std::string& in : p.ins) listing |= !in.starts_with('@') && file_list_format(in, p.read);
            if (!listing) return usage_error("unexpected argument '" + printable(args.positional[2]) + "'");
            for (const std::string& in : p.ins) {
                struct stat st {};
                if (!in.starts_with('@') && ::stat(in.c_str(), &st) != 0)
                    return make_error(Errc::cannot_open, in, std::nullopt, cat("cannot open: ", std::strerror(errno)));
            }
            return usage_error("unexpected argument '" + printable(inputs[1].name) +
                               "' (several inputs are time steps with --as-frames; files read as one input, "
                               "such as the slices of a DICOM series, are given together or as @LIST)");
        }
        p.ins = {inputs.front().name};
        if (inputs.front().paths.size() > 1 || p.ins.front().starts_with('@')) p.files = inputs.front().paths;
    }
    if (args.has("--format")) p.write.format = args.arg("--format");
    p.write.no_clobber = args.has("--no-clobber");
    if (args.has("--xvf-flavor")) {
        const std::string& f = args.arg("--xvf-flavor");
        if (f != "binary" && f != "virvo")
            return usage_error("--xvf-flavor wants binary (VIRVO-XVF, keeps everything) or virvo "
                               "(DeskVOX's text XVF 4.0), got '" + printable(f) + "'");
        p.flavor = f;
        p.write.options.emplace_back("flavor", f);
    }
    for (const auto& o : args.all("--option")) {
        auto eq = o[0].find('=');
        if (eq == std::string::npos || eq == 0)
            return usage_error("--option wants KEY=VALUE, got '" + printable(o[0]) + "'");
        p.write.options.emplace_back(o[0].substr(0, eq), o[0].substr(eq + 1));
    }
    p.no_compress = args.has("--no-compress");
    if (p.no_compress) p.write.options.emplace_back("compression", "none");
    p.verbose = args.has("--verbose");
    p.quiet = args.has("--quiet");

    if (args.has("--frame") && args.has("--frames"))
        return usage_error("--frame and --frames exclude each other");
    if (args.has("--frame")) {
        auto n = parse_uint("--frame", args.arg("--frame"));
        if (!n) return n.take_error();
        p.frame = *n;
    }
    if (args.has("--frames")) {
        const std::string& t = args.arg("--frames");
        auto colon = t.find(':');
        if (colon == std::string::npos)
            return usage_error("--frames wants FIRST:LAST (inclusive, either may be left out), got '" +
                               printable(t) + "'");
        std::string a = t.substr(0, colon), b = t.substr(colon + 1);
        if (!a.empty()) {
            auto n = parse_uint("--frames FIRST", a);
            if (!n) return n.take_error();
            p.frames_first = *n;
        }
        if (!b.empty()) {
            auto n = parse_uint("--frames LAST", b);
            if (!n) return n.take_error();
            p.frames_last = *n;
        }
        if (p.frames_first && p.frames_last && *p.frames_first > *p.frames_last)
            return usage_error("--frames " + printable(t) + ": FIRST is after LAST");
    }
    if (args.has("--channel")) {
        auto n = parse_uint("--channel", args.arg("--channel"));
        if (!n) return n.take_error();
        if (*n > UINT32_MAX) return usage_error("--channel " + std::to_string(*n) + " is too large");
        p.channel = static_cast<std::uint32_t>(*n);
    }
    if (args.has("--type")) {
        auto t = parse_type("--type", args.arg("--type"));
        if (!t) return t.take_error();
        p.type = *t;
    }
    if (args.has("--range")) {
        if (!p.type) return usage_error("--range goes with --type (the range mapped onto the new type)");
        auto lo = parse_finite("--range MIN", args.arg("--range", 0));
        if (!lo) return lo.take_error();
        auto hi = parse_finite("--range MAX", args.arg("--range", 1));
        if (!hi) return hi.take_error();
        if (!(*lo < *hi))
            return usage_error("--range wants MIN < MAX, got " + args.arg("--range", 0) + " " +
                               args.arg("--range", 1));
        p.range = Range{*lo, *hi};
    }
    if (args.has("--tf") && args.has("--tf-clear"))
        return usage_error("--tf and --tf-clear exclude each other");
    if (args.has("--tf")) p.tf_file = args.arg("--tf");
    p.tf_clear = args.has("--tf-clear");
    if (args.has("--icon")) {
        auto n = parse_uint("--icon", args.arg("--icon"));
        if (!n) return n.take_error();
        if (*n > kMaxIconSize)
            return usage_error(cat("--icon ", std::to_string(*n), ": icons are 1 to ",
                                   std::to_string(kMaxIconSize), " pixels wide (0 removes the icon)"));
        p.icon = static_cast<std::uint32_t>(*n);
    }
    return p;
}

// --- inputs ---------------------------------------------------------------------

// Natural order: runs of digits compare as numbers ("slice2" < "slice10"),
// everything else byte by byte; names equal so ("01", "1") by their bytes.
bool natural_less(const std::string& a, const std::string& b) {
    auto digit = [](char c) { return c >= '0' && c <= '9'; };
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (digit(a[i]) && digit(b[j])) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && digit(a[ie])) ++ie;
            while (je < b.size() && digit(b[je])) ++je;
            while (i + 1 < ie && a[i] == '0') ++i;  // leading zeros do not count
            while (j + 1 < je && b[j] == '0') ++j;
            if (ie - i != je - j) return ie - i < je - j;
            if (int c = a.compare(i, ie - i, b, j, je - j); c != 0) return c < 0;
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
            ++i;
            ++j;
        }
    }
    if (i < a.size() || j < b.size()) return i == a.size();
    return a < b;
}

// The regular files of `dir` whose names hold a number, in natural order
// (hidden files skipped); any other regular file is an error naming it.
Result<std::vector<std::string>> numbered_files(const std::string& dir) {
    std::error_code ec;
    fs::directory_iterator it(dir, ec), end;
    if (ec) return make_error(Errc::cannot_open, dir, std::nullopt, "cannot list the folder: " + ec.message());
    std::vector<std::string> names, unnumbered;
    for (; it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.starts_with('.')) continue;
        std::error_code tec;
        if (!it->is_regular_file(tec)) continue;
        if (name.find_first_of("0123456789") == std::string::npos) unnumbered.push_back(name);
        else names.push_back(name);
    }
    if (ec) return make_error(Errc::cannot_open, dir, std::nullopt, "cannot list the folder: " + ec.message());
    if (!unnumbered.empty()) {
        std::sort(unnumbered.begin(), unnumbered.end());
        std::string list;
        for (const auto& n : unnumbered) list += cat(list.empty() ? "" : ", ", printable(n));
        return make_error(Errc::usage, dir, std::nullopt,
                          cat("--as-frames orders a folder's files by the number in their names; ",
                              unnumbered.size() == 1 ? "this one has none: " : "these have none: ", list));
    }
    if (names.empty())
        return make_error(Errc::usage, dir, std::nullopt, "--as-frames: the folder holds no files");
    std::sort(names.begin(), names.end(), natural_less);
    std::vector<std::string> paths;
    for (const auto& n : names) paths.push_back((fs::path(dir) / n).string());
    return paths;
}

// --as-frames: the inputs, folders replaced by their numbered files.
Result<std::vector<std::string>> expand_inputs(const Plan& p) {
    if (!p.as_frames) return p.ins;
    std::vector<std::string> all;
    for (const std::string& in : p.ins) {
        std::error_code ec;
        if (!is_std_stream(in) && fs::is_directory(in, ec)) {
            auto files = numbered_files(in);
            if (!files) return files.take_error();
            all.insert(all.end(), files->begin(), files->end());
        } else {
            all.push_back(in);
        }
    }
    return all;
}

// What differs between the first input (`a`) and another, or "".
std::string mismatch(const Spec& a, const Spec& b) {
    if (a.dims != b.dims) return cat("dims ", dims_text(b), " differ from the first input's ", dims_text(a));
    if (a.channel_count() != b.channel_count())
        return cat(std::to_string(b.channel_count()), " channels differ from the first input's ",
                   std::to_string(a.channel_count()));
    if (a.type != b.type)
        return cat("sample type ", sample_type_name(b.type), " differs from the first input's ",
                   sample_type_name(a.type));
    return "";
}

// --- the header pass --------------------------------------------------------------

struct Inputs {
    std::vector<std::string> paths;
    std::vector<std::uint64_t> frames;  // per input
    std::uint64_t total = 0;
    Spec spec;                           // the first input's, frames = total
    std::optional<OpenedVolume> only;    // a single input stays open for the read
};

Result<Inputs> scan_inputs(const Plan& p) {
    Inputs in;
    auto paths = expand_inputs(p);
    if (!paths) return paths.take_error();
    in.paths = std::move(*paths);
    for (std::size_t i = 0; i < in.paths.size(); ++i) {
        // One input open at a time: only its header is parsed here.
        auto ov = p.files.size() > 1 ? volio::open_files(p.files, p.read)
                                     : open_input(p.files.empty() ? in.paths[i] : p.files.front(), p.read);
        if (!ov) return ov.take_error();
        if (i == 0) {
            in.spec = ov->spec;
        } else if (std::string what = mismatch(in.spec, ov->spec); !what.empty()) {
            return make_error(Errc::usage, in.paths[i], std::nullopt,
                              cat(what, " (", in.paths[0], "); --as-frames needs the same dims, "
                                  "channels and sample type in every input"));
        }
        in.frames.push_back(ov->spec.frames);
        in.total += ov->spec.frames;
        if (in.paths.size() == 1) in.only = std::move(*ov);
    }
    in.spec.frames = in.total;
    if (in.paths.size() > 1) {
        // Each input passed the gate alone; together they must too.
        const Limits& l = p.read.limits;
        std::uint64_t bytes = 0;
        if (in.total > l.max_frames)
            return make_error(Errc::limit_exceeded, "", std::nullopt,
                              cat("the ", std::to_string(in.paths.size()), " inputs have ",
                                  std::to_string(in.total), " time steps together, more than the ",
                                  std::to_string(l.max_frames), " allowed"));
        if (!checked_mul(in.spec.bytes_per_frame(), in.total, bytes) || bytes > l.max_total_bytes)
            return make_error(Errc::limit_exceeded, "", std::nullopt,
                              cat("the ", std::to_string(in.paths.size()),
                                  " inputs need more memory together than the limit of ",
                                  std::to_string(l.max_total_bytes),
                                  " bytes (raise it with --max-memory)"));
    }
    return in;
}

// Transfer functions for --tf: a .vtf file, or those of a volume file.
Result<std::vector<TransferFunction>> load_tfs(const std::string& path, const Limits& limits) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".vtf") return read_vtf(path);
    auto ov = volio::open(path, ReadOptions{limits, "", {}});
    if (!ov) {
        // Not a volume: perhaps a .vtf file by another name.
        if (ov.error().code == Errc::unknown_format)
            if (auto tfs = read_vtf(path)) return tfs;
        return ov.take_error();
    }
    if (ov->spec.transfer_functions.empty())
        return make_error(Errc::usage, path, std::nullopt,
                          "has no transfer functions (--tf takes a .vtf file or a volume file that has some)");
    return std::move(ov->spec.transfer_functions);
}

// The spec the output will have (before --tf/--icon), from the headers alone,
// and which of the combined time steps it keeps.
Result<Spec> planned_spec(const Plan& p, const Inputs& inputs, std::uint64_t& first,
                          std::uint64_t& count) {
    const Spec& in = inputs.spec;
    const std::uint64_t last_frame = in.frames - 1;
    auto frames_text = [&] {
        std::string who = inputs.paths.size() == 1
                              ? inputs.only->source->name() + " has "
                              : cat("the ", std::to_string(inputs.paths.size()), " inputs have ");
        return who + std::to_string(in.frames) + " time step" + (in.frames == 1 ? "" : "s") + " (0.." +
               std::to_string(last_frame) + ")";
    };
    first = 0;
    count = in.frames;
    if (p.frame) {
        if (*p.frame > last_frame)
            return usage_error("--frame " + std::to_string(*p.frame) + ": " + frames_text());
        first = *p.frame;
        count = 1;
    } else if (p.frames_first || p.frames_last) {
        std::uint64_t a = p.frames_first.value_or(0), b = p.frames_last.value_or(last_frame);
        if (a > last_frame || b > last_frame || a > b)
            return usage_error("--frames " + std::to_string(a) + ":" + std::to_string(b) + ": " +
                               frames_text());
        first = a;
        count = b - a + 1;
    }
    Spec s = in;
    s.frames = count;
    if (p.channel) {
        const std::string who =
            inputs.paths.size() == 1 ? inputs.only->source->name() : std::string("the inputs");
        if (*p.channel >= in.channel_count())
            return usage_error("--channel " + std::to_string(*p.channel) + ": " + who + " ha" +
                               (inputs.paths.size() == 1 ? "s " : "ve ") +
                               std::to_string(in.channel_count()) + " channel" +
                               (in.channel_count() == 1 ? "" : "s") + " (0.." +
                               std::to_string(in.channel_count() - 1) + ")");
        s.channels = {in.channels[*p.channel]};
    }
    if (p.type && (*p.type != s.type || p.range)) {
        s.type = *p.type;
        s.reset_ranges();
    }
    return s;
}

// Reads time steps [first, first + count) of the inputs taken together, one
// input open at a time.
Result<Volume> read_inputs(const Plan& p, Inputs& inputs, std::uint64_t first, std::uint64_t count) {
    const bool progress = ::isatty(2) != 0;
    std::uint64_t done = 0;
    auto show = [&](std::uint64_t n) {
        std::fprintf(stderr, "\rreading frame %llu/%llu", static_cast<unsigned long long>(done + n),
                     static_cast<unsigned long long>(count));
        std::fflush(stderr);
    };
    auto callback = progress ? std::function<void(std::uint64_t)>(show) : std::function<void(std::uint64_t)>();
    if (inputs.only) {
        auto vol = inputs.only->read_frames(first, count, callback);
        if (progress) std::fputc('\n', stderr);
        if (vol) print_notes("convert", *inputs.only);
        inputs.only.reset();  // the voxels are in memory now, and the input is closed before OUT replaces it
        return vol;
    }
    Volume v;
    v.spec = inputs.spec;
    v.spec.frames = count;
    v.frames.reserve(count);
    std::uint64_t at = 0;  // the combined index of this input's frame 0
    for (std::size_t i = 0; i < inputs.paths.size() && done < count; at += inputs.frames[i], ++i) {
        const std::uint64_t end = at + inputs.frames[i];
        if (end <= first) continue;
        const std::uint64_t a = std::max(first, at) - at;
        const std::uint64_t n = std::min(end, first + count) - at - a;
        auto ov = open_input(inputs.paths[i], p.read);
        if (!ov) return ov.take_error();
        if (std::string what = mismatch(inputs.spec, ov->spec); !what.empty() || ov->spec.frames != inputs.frames[i])
            return make_error(Errc::cannot_open, inputs.paths[i], std::nullopt,
                              "changed while it was being read");
        auto part = ov->read_frames(a, n, callback);
        if (!part) {
            if (progress) std::fputc('\n', stderr);
            return part.take_error();
        }
        for (auto& f : part->frames) v.frames.push_back(std::move(f));
        done += n;
        print_notes("convert", *ov);
    }
    if (progress) std::fputc('\n', stderr);
    return v;
}

Status convert(const Plan& p) {
    // OUT "-": the file goes to stdout, which then carries nothing else.
    const bool to_stdout = is_std_stream(p.out);
    if (to_stdout && p.write.format.empty())
        return usage_error("OUT - (stdout) needs --format F: there is no extension to tell the format by");
    if (to_stdout && ::isatty(1))
        return usage_error("stdout is a terminal: volume data is not text; redirect it (> FILE, | PROGRAM) "
                           "or name OUT");
    auto fmt = writer_for(p.out, p.write);
    if (!fmt) return fmt.take_error();
    if (p.flavor && (*fmt)->name != "xvf")
        return usage_error(cat("--xvf-flavor goes with an XVF output; ", printable(p.out), " is written as ",
                               (*fmt)->name));
    auto writer = (*fmt)->make_writer();
    Status configured = writer->configure(p.write.options);
    if (!configured && p.no_compress) {
        // Is it --no-compress that the writer refuses?
        FormatOptions without(p.write.options.begin(), p.write.options.end() - 1);
        if ((*fmt)->make_writer()->configure(without))
            return usage_error(cat("--no-compress: ", (*fmt)->name,
                                   " takes no compression option (its voxels are never compressed)"));
    }
    if (!configured) {
        Error e = configured.take_error();
        e.file = p.out;
        return e;
    }

    auto inputs = scan_inputs(p);
    if (!inputs) return inputs.take_error();
    std::uint64_t first = 0, count = 0;
    auto spec = planned_spec(p, *inputs, first, count);
    if (!spec) return spec.take_error();
    std::optional<std::vector<TransferFunction>> tfs;
    if (p.tf_file) {
        auto t = load_tfs(*p.tf_file, p.read.limits);
        if (!t) return t.take_error();
        tfs = std::move(*t);
        spec->transfer_functions = *tfs;
    }
    if (p.tf_clear) spec->transfer_functions.clear();
    if (p.icon) {
        // A stand-in of the icon's size, for the writer's check.
        spec->icon.size = *p.icon;
        spec->icon.rgba.assign(std::size_t{*p.icon} * *p.icon * 4, 0);
    }
    // The same checks volio::write() makes, before the voxels are read (the
    // library checks the destination again when it creates the file).
    OutputKind kind = OutputKind::stream;
    if (!to_stdout) {
        auto k = output_kind(p.out, p.write.no_clobber);
        if (!k) return k.take_error();
        kind = *k;
    }
    for (Status st : {writer->accepts(*spec), to_stdout ? Status::success() : writer->accepts_path(p.out),
                      kind == OutputKind::stream ? writer->accepts_stream(*spec, p.out) : Status::success()})
        if (!st) {
            Error e = st.take_error();
            e.file = p.out;
            return e;
        }
    if (p.icon) spec->icon = Icon{};

    auto vol = read_inputs(p, *inputs, first, count);
    if (!vol) return vol.take_error();
    Volume v = std::move(*vol);
    if (p.channel) {
        auto c = select_channel(v, *p.channel);
        if (!c) return c.take_error();
        v = std::move(*c);
    }
    // Same type without --range keeps the samples as they are (convert_type
    // would stretch them to the data's range).
    if (p.type && (*p.type != v.spec.type || p.range)) {
        auto c = convert_type(v, *p.type, p.range);
        if (!c) return c.take_error();
        v = std::move(*c);
    }
    if (tfs) v.spec.transfer_functions = std::move(*tfs);
    if (p.tf_clear) v.spec.transfer_functions.clear();
    if (p.icon) {
        if (*p.icon == 0) {
            v.spec.icon = Icon{};
        } else {
            auto icon = make_icon(v, *p.icon);
            if (!icon) return icon.take_error();
            v.spec.icon = std::move(*icon);
        }
    }
    if (!p.quiet) {
        const auto dropped = writer->drops(v.spec);
        if (!dropped.empty()) {
            std::string list;
            for (const auto& d : dropped) list += cat(list.empty() ? "" : ", ", d);
            std::string line = cat("volio convert: warning: ", printable(p.out), ": ", (*fmt)->name,
                                   " does not keep: ", printable(list), "\n");
            std::fflush(stdout);
            std::fwrite(line.data(), 1, line.size(), stderr);
            std::fflush(stderr);
        }
    }
    if (to_stdout) {
        std::fflush(stdout);
        VOLIO_TRY(volio::write_stream(v, 1, p.out, p.write));
    } else {
        VOLIO_TRY(volio::write(v, p.out, p.write));
    }
    if (p.verbose) {
        // A stream (stdout, a FIFO, a device) has no size to show.
        std::error_code size_ec;
        auto bytes = kind == OutputKind::file ? std::filesystem::file_size(p.out, size_ec) : 0;
        std::string line = "wrote " + printable(p.out) + " (" + std::string((*fmt)->name) + ", " +
                           dims_text(v.spec) + ", " + std::to_string(v.spec.frames) +
                           (v.spec.frames == 1 ? " frame, " : " frames, ") + sample_type_name(v.spec.type) +
                           (kind == OutputKind::stream ? std::string()
                            : size_ec                  ? std::string(", ? bytes")
                                                       : ", " + std::to_string(bytes) + " bytes") +
                           ")\n";
        if (to_stdout) std::fwrite(line.data(), 1, line.size(), stderr);
        else out(line);
    }
    return Status::success();
}

int run(const Command& cmd, const Args& args) {
    auto plan = plan_from(args);
    if (!plan) return report(cmd.name, plan.error());
    Status st = convert(*plan);
    if (!st) return report(cmd.name, st.error());
    return 0;
}

}  // namespace

namespace {
std::string_view writer_option_help() {
    static const std::string text = format_options_help(
        "a writer option of OUT's format (the others take none;\n"
        "`volio formats` says what each does):", true);
    return text;
}
}  // namespace

const Command& convert_command() {
    static const Command c{
        .name = "convert",
        .synopsis = "IN OUT [--format F] [--type T [--range MIN MAX]] [--frame N | --frames A:B]\n"
                    "                     [--channel N] [--tf FILE | --tf-clear] [--icon N]\n"
                    "                     [--xvf-flavor binary|virvo] [--no-compress] [--option KEY=VALUE]...\n"
                    "                     [--no-clobber] [--in-format F] [--max-memory SIZE] [--verbose] [--quiet]\n"
                    "       volio convert FILE... OUT | @LIST OUT [options as above]\n"
                    "       volio convert IN... OUT --as-frames [options as above]\n"
                    "       volio convert DIR OUT --as-frames [options as above]",
        .summary = "convert IN to OUT (format from OUT's extension or --format)",
        .description =
            "Reads IN, then in this order keeps the selected time steps (--frame, --frames),\n"
            "keeps one channel (--channel), converts the sample type (--type, --range),\n"
            "replaces or removes the transfer functions (--tf, --tf-clear), makes an icon\n"
            "(--icon), and writes OUT atomically (an unnamed or hidden temporary file in\n"
            "OUT's folder, named OUT at the end; OUT may be IN; Ctrl-C, SIGTERM or SIGHUP\n"
            "leave no temporary). Whether OUT's format can hold the result is checked\n"
            "from the header before any voxel is read; the error names the option that fixes\n"
            "it. Only the selected time steps are read. Everything else (transfer functions,\n"
            "icon, spacing, metadata ...) is kept where OUT's format can hold it; what it\n"
            "cannot is named in one line \"volio convert: warning: OUT: FORMAT does not keep:\n"
            "...\" on stderr (exit status 0; --quiet drops it). With --as-frames every\n"
            "argument but the last is an input (a folder: its numbered files), read one\n"
            "after the other as the time steps of OUT; --frame and --frames count over all\n"
            "of them. Without --as-frames, several FILEs of a format that reads file lists\n"
            "(DICOM: the slices of a series) are one input, in any order, as is @LIST (a\n"
            "text file naming one path a line, relative to its folder); it must hold one\n"
            "series, or --series picks one (validate and info check each). The reader's\n"
            "notes (a guessed raw layout, trailing bytes ...) go to stderr, one line each:\n"
            "\"volio convert: IN: note: CODE: ...\". Progress goes to stderr when it is a\n"
            "terminal; nothing else is printed on success unless --verbose.\n"
            "\n"
            "Destinations: through a symbolic link OUT's target is replaced (beside it,\n"
            "atomically; the link stays a link). A FIFO or a character device (/dev/null) is\n"
            "written directly, as one stream. A folder, socket, block device or dangling link\n"
            "is refused (exit 8). OUT \"-\" writes the file to stdout: it needs --format, is\n"
            "refused when stdout is a terminal (exit 2), and a format of several files (a\n"
            "detached .nhdr, a PNG stack) cannot go to a stream (exit 7); stdout then carries\n"
            "nothing else (--verbose goes to stderr). IN \"-\" reads stdin whole into memory\n"
            "(at most --max-memory, else exit 6), the format told by the content. \"-\" is\n"
            "always a stream, also after --; a file named \"-\" is ./-.",
        .options = with_reader_options(
            {
                {"--format", "F", "write format F (default: from OUT's extension; OUT - needs it)"},
                {"--in-format", "F", "read IN as format F instead of detecting it"},
                {"--type", "T", "convert samples to T: uint8 int8 uint16 int16 uint32 int32\n"
                                "float32 float64. To an integer type the data's range (or\n"
                                "--range) maps linearly onto the type's full range, rounded\n"
                                "and clamped; to a float type values are kept. T equal to the\n"
                                "input type without --range changes nothing"},
                {"--range", "MIN MAX", "with --type: the input values mapped onto the new\n"
                                       "type's range (integer T) or clamped to (float T)"},
                {"--frame", "N", "keep time step N only (0-based)"},
                {"--frames", "A:B", "keep time steps A to B, inclusive (A: or :B leave an end open)"},
                {"--channel", "N", "keep channel N only (0-based)"},
                {"--tf", "FILE", "replace the transfer functions with those of FILE: a .vtf\n"
                                 "file, or a volume file that has some (e.g. an .xvf)"},
                {"--tf-clear", "", "remove the transfer functions"},
                {"--icon", "N", "attach an N x N icon: the maximum-intensity projection\n"
                                "along z of time step 0, channel 0 (1..4096; 0 removes the icon)"},
                {"--as-frames", "", "the inputs (IN... or the files of DIR whose names hold a\n"
                                    "number, in natural order: 2 before 10) become OUT's time\n"
                                    "steps, in order. They must agree in dims, channels and\n"
                                    "sample type; the rest of the header comes from the first"},
                {"--xvf-flavor", "F", "XVF output: binary (default: VIRVO-XVF, keeps everything)\n"
                                      "or virvo (DeskVOX's text XVF 4.0)"},
                {"--no-compress", "", "store the voxels uncompressed (XVF: no RLE)"},
                {"--option", "KEY=VALUE", writer_option_help(), true},
                {"--no-clobber", "", "fail (exit 9) instead of replacing an existing OUT (a FIFO,\n"
                                     "a device or stdout replaces nothing and is written)"},
                {"--max-memory", "SIZE", "refuse inputs larger than SIZE bytes (suffix K, M, G,\n"
                                         "T: base 1024; default min(32G, half the RAM))"},
                {"--verbose", "", "print \"wrote OUT (format, dims, frames, type, bytes)\""},
                {"--quiet", "", "no warning about what OUT's format does not keep"},
            }),
        .min_positional = 2,
        .max_positional = SIZE_MAX,  // more than 2 only with --as-frames
        .positional_name = "IN and OUT",
        .run = run,
    };
    return c;
}

}  // namespace volio::cli
