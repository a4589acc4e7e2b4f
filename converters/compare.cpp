// volio compare A B: how far apart two volumes are, voxel by voxel (max abs,
// RMSE) and as images (PSNR of renderings from fixed views). A report, not a
// verdict: the exit status says only whether both could be read, and whether
// the images could tell them apart at all (A's renderings show something).
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

#include "json.h"
#include "options.h"
#include "render_compare.h"
#include "render_setup.h"
#include "volio/io.h"

namespace volio::cli {

namespace {

struct VoxelDifference {
    bool comparable = false;
    std::string reason;   // why not, when not comparable
    std::string units;    // "samples" (same type) or "mapped"
    std::uint64_t frames = 0, samples = 0, differing = 0, nan_mismatches = 0;
    double max_abs = 0, rmse = 0;
};

template <class T>
double load(const std::byte* data, std::size_t i) {
    T x;
    std::memcpy(&x, data + i * sizeof(T), sizeof(T));
    return static_cast<double>(x);
}

// Sample i of a frame as a double: the stored value, or in mapped units.
struct SampleReader {
    double stored(const std::byte* data, std::size_t i) const {
        switch (spec.type) {
            case SampleType::u8: return load<std::uint8_t>(data, i);
            case SampleType::i8: return load<std::int8_t>(data, i);
            case SampleType::u16: return load<std::uint16_t>(data, i);
            case SampleType::i16: return load<std::int16_t>(data, i);
            case SampleType::u32: return load<std::uint32_t>(data, i);
            case SampleType::i32: return load<std::int32_t>(data, i);
            case SampleType::f32: return load<float>(data, i);
            case SampleType::f64: return load<double>(data, i);
        }
        return 0;
    }
    const Spec& spec;
    bool mapped;
    double operator()(const std::byte* data, std::size_t i, std::uint32_t channel) const {
        const double raw = stored(data, i);
        if (!mapped || is_float(spec.type)) return raw;
        const auto [lo, hi] = natural_range(spec.type);
        const Range& m = spec.channels[channel].mapped;
        return m.min + (raw - lo) / (hi - lo) * (m.max - m.min);
    }
};

Result<VoxelDifference> voxel_difference(OpenedVolume& a, OpenedVolume& b) {
    VoxelDifference d;
    const Spec &sa = a.spec, &sb = b.spec;
    if (sa.dims != sb.dims) {
        d.reason = cat("the dimensions differ (", dims_text(sa), " and ", dims_text(sb), ")");
        return d;
    }
    if (sa.channel_count() != sb.channel_count()) {
        d.reason = "the channel counts differ";
        return d;
    }
    d.comparable = true;
    const bool mapped = sa.type != sb.type;
    d.units = mapped ? "mapped" : "samples";
    d.frames = std::min(sa.frames, sb.frames);
    FrameBuffer fa(sa.bytes_per_frame()), fb(sb.bytes_per_frame());
    const SampleReader ra{sa, mapped}, rb{sb, mapped};
    const std::size_t n = sa.voxels_per_frame() * sa.channel_count();
    const std::uint32_t nch = sa.channel_count();
    double sum2 = 0;
    for (std::uint64_t f = 0; f < d.frames; ++f) {
        if (Status st = a.read_frame(f, fa.bytes()); !st) return st.take_error();
        if (Status st = b.read_frame(f, fb.bytes()); !st) return st.take_error();
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint32_t c = static_cast<std::uint32_t>(i % nch);
            const double x = ra(fa.data(), i, c), y = rb(fb.data(), i, c);
            ++d.samples;
            if (std::isnan(x) || std::isnan(y)) {
                if (std::isnan(x) != std::isnan(y)) {
                    ++d.nan_mismatches;
                    ++d.differing;
                }
                continue;
            }
            if (x == y) continue;  // also equal infinities
            ++d.differing;
            const double e = std::fabs(x - y);
            d.max_abs = std::max(d.max_abs, e);
            sum2 += e * e;
        }
    }
    d.rmse = d.samples ? std::sqrt(sum2 / static_cast<double>(d.samples)) : 0.0;
    return d;
}

Json voxel_json(const VoxelDifference& d) {
    Json j = Json::object();
    j.set("comparable", d.comparable);
    j.set("reason", d.comparable ? Json() : Json(d.reason));
    if (d.comparable) {
        j.set("units", d.units);
        j.set("frames", d.frames);
        j.set("samples", d.samples);
        j.set("differing", d.differing);
        j.set("nan_mismatches", d.nan_mismatches);
        j.set("max_abs", d.max_abs);
        j.set("rmse", d.rmse);
    }
    return j;
}

std::string db_text(double psnr) { return std::isinf(psnr) ? "inf (identical)" : shortest(psnr) + " dB"; }

// Exit 1 (validation_failed) when the images were compared but A shows nothing:
// an "identical" verdict on two blank images is no answer.
int images_verdict(const Command& cmd, const std::string& a, const std::optional<ImageDifference>& id) {
    if (!id || id->reference_shows) return 0;
    return report(cmd.name, make_error(Errc::validation_failed, a, std::nullopt, nothing_shown_text(*id)));
}

int run(const Command& cmd, const Args& args) {
    auto read = read_options_from(args);
    if (!read) return report(cmd.name, read.error());
    const std::string &pa = args.positional[0], &pb = args.positional[1];
    auto oa = volio::open(pa, *read);
    if (!oa) return report(cmd.name, oa.error());
    auto ob = volio::open(pb, *read);
    if (!ob) return report(cmd.name, ob.error());
    auto vd = voxel_difference(*oa, *ob);
    if (!vd) return report(cmd.name, vd.error());
    print_notes(cmd.name, *oa);
    print_notes(cmd.name, *ob);

    std::optional<ImageDifference> id;
    std::string tf_source;
    if (!args.has("--no-images")) {
        auto opts = view_from(args, render::Mode::shearwarp, 0, 0);
        if (!opts) return report(cmd.name, opts.error());
        std::uint64_t frame = 0;
        if (args.has("--frame")) {
            auto f = parse_uint("--frame", args.arg("--frame"));
            if (!f) return report(cmd.name, f.error());
            frame = *f;
        }
        auto va = load_frame(pa, *read, frame);
        if (!va) return report(cmd.name, va.error());
        auto vb = load_frame(pb, *read, frame);
        if (!vb) return report(cmd.name, vb.error());
        if (opts->channel >= va->spec.channel_count() || opts->channel >= vb->spec.channel_count())
            return report(cmd.name, usage_error(cat("--channel ", std::to_string(opts->channel),
                                                    ": not a channel of both volumes")));
        // One transfer function for both, chosen from A: the images differ only by the data.
        auto tf = choose_tf(args, *va, opts->channel, read->limits);
        if (!tf) return report(cmd.name, tf.error());
        print_tf_note(cmd.name, pa, *tf);
        tf_source = tf->source;
        auto d = image_difference(*va, *vb, tf->tf, opts->channel, opts->mode);
        if (!d) return report(cmd.name, d.error());
        id = std::move(*d);
    }

    if (args.has("--json")) {
        Json j = Json::object();
        j.set("schema", "volio-compare/1");
        j.set("a", pa);
        j.set("b", pb);
        j.set("voxels", voxel_json(*vd));
        if (id) {
            Json im = image_difference_json(*id);
            im.set("tf", tf_source);
            j.set("images", std::move(im));
        } else {
            j.set("images", Json());
        }
        out(j.dump() + "\n");
        return images_verdict(cmd, pa, id);
    }
    std::string s;
    if (!vd->comparable) {
        s += cat("voxels: not comparable: ", vd->reason, "\n");
    } else {
        s += cat("voxels: ", std::to_string(vd->differing), " of ", std::to_string(vd->samples),
                 " samples differ (", vd->units, " units, ", std::to_string(vd->frames),
                 vd->frames == 1 ? " frame" : " frames", ")\n");
        s += cat("max abs: ", shortest(vd->max_abs), "\nrmse: ", shortest(vd->rmse), "\n");
        if (vd->nan_mismatches) s += cat("nan mismatches: ", std::to_string(vd->nan_mismatches), "\n");
    }
    if (id) {
        s += cat("images (", std::string(mode_name(id->mode)), ", ", std::to_string(id->size), "x",
                 std::to_string(id->size), ", tf ", tf_source, "):\n");
        for (const ViewDifference& v : id->views)
            s += cat("  view ", shortest(v.azimuth), ",", shortest(v.elevation), ": psnr ", db_text(v.psnr_db),
                     ", rmse ", shortest(v.rmse), "\n");
        s += cat("min psnr: ", db_text(id->min_psnr_db), id->reference_shows ? "" : " (does not count: A shows nothing)",
                 "\n");
    }
    out(s);
    return images_verdict(cmd, pa, id);
}

}  // namespace

const Command& compare_command() {
    static std::vector<OptionSpec> options = [] {
        std::vector<OptionSpec> o = {
            {"--json", "", "one JSON object, schema \"volio-compare/1\" (spec/cli-json.md)"},
            {"--no-images", "", "voxel differences only (no rendering)"},
            {"--mode", "M", "the renderer for the images: shearwarp (default), preint,\n"
                            "mip or reference"},
            {"--format", "F", "read both with format F instead of detecting it"},
            {"--max-memory", "SIZE", "refuse volumes larger than SIZE bytes (suffix K, M, G,\n"
                                     "T: base 1024; default min(32G, half the RAM))"},
        };
        for (auto& t : tf_options()) o.push_back(t);
        return with_reader_options(std::move(o));
    }();
    static const Command c{
        .name = "compare",
        .synopsis = "A B [--json] [--no-images] [--mode M] [--tf FILE | --preset NAME] [--frame N]",
        .summary = "how far apart two volumes are: voxel max abs and RMSE, image PSNR",
        .description =
            "Voxels: every sample of every common time step, A against B: how many differ,\n"
            "the largest absolute difference and the RMSE over all samples, in sample\n"
            "values when both have the same sample type, else in mapped units (spec/TF.md).\n"
            "Only volumes with the same dimensions and channel count are compared so.\n"
            "Images: time step --frame of both, rendered 128x128 from the views (az,el)\n"
            "0,0  30,0  44,0  30,30 with one transfer function chosen from A (as thumb);\n"
            "PSNR over RGBA with peak 1 per view and the lowest of them (inf: identical).\n"
            "A TF of A's own that has no opacity anywhere is passed over for the histogram's\n"
            "(a note on stderr, tf \"auto-file-empty\"). The images count only when A's show\n"
            "something: at least 1 % of a view's pixels 4/255 brighter (luminance) than its\n"
            "darkest pixel.\n"
            "Exit status 0 when both were read and rendered, whatever the differences;\n"
            "1 when A's renderings show nothing (the images cannot tell A from B).",
        .options = options,
        .min_positional = 2,
        .max_positional = 2,
        .positional_name = "A and B",
        .run = run,
    };
    return c;
}

}  // namespace volio::cli
