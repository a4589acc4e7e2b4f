// volio convert: read IN, select frames and a channel, convert the sample
// type, write OUT. Everything that can be decided from the header (options
// in range, the writer accepting the result, --no-clobber) is decided before
// a single voxel is read.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "options.h"
#include "volio/io.h"
#include "volio/ops.h"

namespace volio::cli {

namespace {

struct Plan {
    std::string in, out;
    ReadOptions read;
    WriteOptions write;
    std::optional<std::uint64_t> frame;                       // --frame N
    std::optional<std::uint64_t> frames_first, frames_last;  // --frames A:B (either end open)
    std::optional<std::uint32_t> channel;
    std::optional<SampleType> type;
    std::optional<Range> range;
    bool verbose = false;
};

Result<Plan> plan_from(const Args& args) {
    Plan p;
    p.in = args.positional[0];
    p.out = args.positional[1];
    auto limits = limits_from(args);
    if (!limits) return limits.take_error();
    p.read.limits = *limits;
    auto in_format = read_format_from(args, "--in-format");
    if (!in_format) return in_format.take_error();
    p.read.format = *in_format;
    if (args.has("--format")) p.write.format = args.arg("--format");
    p.write.no_clobber = args.has("--no-clobber");
    for (const auto& o : args.all("--option")) {
        auto eq = o[0].find('=');
        if (eq == std::string::npos || eq == 0)
            return usage_error("--option wants KEY=VALUE, got '" + printable(o[0]) + "'");
        p.write.options.emplace_back(o[0].substr(0, eq), o[0].substr(eq + 1));
    }
    p.verbose = args.has("--verbose");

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
    return p;
}

// The spec the output will have, from the input's header alone.
Result<Spec> planned_spec(const Plan& p, const OpenedVolume& ov, std::uint64_t& first,
                          std::uint64_t& count) {
    const Spec& in = ov.spec;
    const std::uint64_t last_frame = in.frames - 1;
    auto frames_text = [&] {
        return ov.source->name() + " has " + std::to_string(in.frames) + " time step" +
               (in.frames == 1 ? "" : "s") + " (0.." + std::to_string(last_frame) + ")";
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
        if (*p.channel >= in.channel_count())
            return usage_error("--channel " + std::to_string(*p.channel) + ": " +
                               ov.source->name() + " has " + std::to_string(in.channel_count()) +
                               " channel" + (in.channel_count() == 1 ? "" : "s") + " (0.." +
                               std::to_string(in.channel_count() - 1) + ")");
        s.channels = {in.channels[*p.channel]};
    }
    if (p.type && (*p.type != s.type || p.range)) {
        s.type = *p.type;
        s.reset_ranges();
    }
    return s;
}

Status convert(const Plan& p) {
    auto fmt = writer_for(p.out, p.write);
    if (!fmt) return fmt.take_error();

    auto ov = volio::open(p.in, p.read);
    if (!ov) return ov.take_error();
    std::uint64_t first = 0, count = 0;
    auto spec = planned_spec(p, *ov, first, count);
    if (!spec) return spec.take_error();
    // The same checks volio::write() makes, before the voxels are read.
    auto writer = (*fmt)->make_writer();
    Status st = writer->configure(p.write.options);
    if (st) st = writer->accepts(*spec);
    if (!st) {
        Error e = st.take_error();
        e.file = p.out;
        return e;
    }
    // The library checks again when it creates the file; this is only to fail
    // before the (possibly long) read.
    std::error_code ec;
    if (p.write.no_clobber && std::filesystem::exists(p.out, ec))
        return make_error(Errc::output_exists, p.out, std::nullopt,
                          "exists and --no-clobber was given");

    const bool progress = ::isatty(2) != 0;
    auto show = [&](std::uint64_t done) {
        std::fprintf(stderr, "\rreading frame %llu/%llu", static_cast<unsigned long long>(done),
                     static_cast<unsigned long long>(count));
        std::fflush(stderr);
    };
    auto vol = ov->read_frames(first, count, progress ? std::function<void(std::uint64_t)>(show)
                                                      : std::function<void(std::uint64_t)>());
    if (progress) std::fputc('\n', stderr);
    if (!vol) return vol.take_error();
    ov->reader.reset();  // the voxels are in memory now
    ov->source.reset();  // and the input is closed before OUT replaces it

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
    VOLIO_TRY(volio::write(v, p.out, p.write));
    if (p.verbose) {
        std::error_code size_ec;
        auto bytes = std::filesystem::file_size(p.out, size_ec);
        out("wrote " + printable(p.out) + " (" + std::string((*fmt)->name) + ", " + dims_text(v.spec) +
            ", " + std::to_string(v.spec.frames) + (v.spec.frames == 1 ? " frame, " : " frames, ") +
            sample_type_name(v.spec.type) + ", " +
            (size_ec ? std::string("?") : std::to_string(bytes)) + " bytes)\n");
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

const Command& convert_command() {
    static const Command c{
        .name = "convert",
        .synopsis = "IN OUT [--format F] [--type T [--range MIN MAX]] [--frame N | --frames A:B]\n"
                    "                     [--channel N] [--option KEY=VALUE]... [--no-clobber]\n"
                    "                     [--in-format F] [--max-memory SIZE] [--verbose]",
        .summary = "convert IN to OUT (format from OUT's extension or --format)",
        .description =
            "Reads IN, then in this order keeps the selected time steps (--frame, --frames),\n"
            "keeps one channel (--channel), converts the sample type (--type, --range), and\n"
            "writes OUT atomically (a temporary file in OUT's folder, renamed at the end;\n"
            "OUT may be IN). Whether OUT's format can hold the result is checked from the\n"
            "header before any voxel is read; the error names the option that fixes it.\n"
            "Only the selected time steps are read. Progress goes to stderr when it is a\n"
            "terminal; nothing is printed on success unless --verbose.",
        .options =
            {
                {"--format", "F", "write format F (default: from OUT's extension)"},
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
                {"--option", "KEY=VALUE", "a writer option of OUT's format (spec/ documents those\n"
                                                "a format takes; most take none)", true},
                {"--no-clobber", "", "fail (exit 9) instead of replacing an existing OUT"},
                {"--max-memory", "SIZE", "refuse inputs larger than SIZE bytes (suffix K, M, G,\n"
                                         "T: base 1024; default min(32G, half the RAM))"},
                {"--verbose", "", "print \"wrote OUT (format, dims, frames, type, bytes)\""},
            },
        .min_positional = 2,
        .max_positional = 2,
        .positional_name = "IN and OUT",
        .run = run,
    };
    return c;
}

}  // namespace volio::cli
