// volio compare A B: how far apart two volumes are, B taken as a conversion of
// A: the header fields and every voxel (volio/compare.h, the check validate
// --against makes) and, with --images, renderings from fixed views. A report,
// not a verdict: the exit status says only whether both could be read, and
// whether the images could tell them apart at all (A's renderings show something).
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

#include "compare_report.h"
#include "json.h"
#include "options.h"
#include "render_compare.h"
#include "render_setup.h"
#include "volio/compare.h"
#include "volio/io.h"

namespace volio::cli {

namespace {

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
    auto oa = open_input(pa, *read);
    if (!oa) return report(cmd.name, oa.error());
    auto ob = open_input(pb, *read);
    if (!ob) return report(cmd.name, ob.error());
    print_notes(cmd.name, *oa);
    print_notes(cmd.name, *ob);
    auto vd = compare_volumes(*oa, *ob, compare_options_for(*ob, oa->spec));
    if (!vd) return report(cmd.name, vd.error());

    std::optional<ImageDifference> id;
    std::string tf_source;
    if (args.has("--images") && !args.has("--no-images")) {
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
        for (const auto& [p, v] : {std::pair{&pa, &*va}, std::pair{&pb, &*vb}})
            if (Status st = check_channel(*p, v->spec, opts->channel); !st) return report(cmd.name, st.error());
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
        j.set("voxels", comparison_json(*vd));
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
    std::string s = comparison_text(*vd);
    for (const std::string& p : vd->problems) s += cat("  differs: ", printable(p), "\n");
    if (!vd->passed() && vd->first_difference) s += cat("  first difference:", first_difference_text(*vd).substr(7), "\n");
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
            {"--images", "", "also compare renderings of both (PSNR per view)"},
            {"--no-images", "", "no renderings: the default (kept for older scripts)"},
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
        .synopsis = "A B [--json] [--images [--mode M] [--tf FILE | --preset NAME] [--frame N]]",
        .summary = "how far apart two volumes are: voxel max abs and RMSE, image PSNR",
        .description =
            "B is compared with A as validate --against compares a conversion with its\n"
            "original (spec/compare.md): the header fields B's format holds, then every\n"
            "sample of every common time step, bit for bit (\"exact\") when the sample type\n"
            "and mapping agree, else in physical units (\"values\"): how many differ, the\n"
            "largest absolute difference, the RMSE and the first differing voxel.\n"
            "With --images: time step --frame of both, rendered 128x128 from the views (az,el)\n"
            "0,0  30,0  44,0  30,30 with one transfer function chosen from A (as thumb);\n"
            "PSNR over RGBA with peak 1 per view and the lowest of them (inf: identical).\n"
            "A TF of A's own that has no opacity anywhere is passed over for the histogram's\n"
            "(a note on stderr, tf \"auto-file-empty\"). The images count only when A's show\n"
            "something: at least 1 % of a view's pixels 4/255 brighter (luminance) than its\n"
            "darkest pixel.\n"
            "Exit status 0 when both were read (and rendered), whatever the differences;\n"
            "1 when A's renderings show nothing (the images cannot tell A from B).\n"
            "validate --against is the verdict: it fails on any difference.",
        .options = options,
        .min_positional = 2,
        .max_positional = 2,
        .positional_name = "A and B",
        .run = run,
    };
    return c;
}

}  // namespace volio::cli
