// Render benchmark: every mode's time per frame over a 90-view turntable
// (az 0, 2, ..., 178, el 0) against its error to the reference integrator on
// the views (0,0) (30,0) (44,0) (30,30), next to VolPack (Lacroute's
// shear-warp, aligned to our conventions as shared/reference/render-anchors.md
// describes) and the floor (one streaming pass over the voxels plus one RGBA
// composite of the image). Prints a markdown table; --plot FILE.png draws
// time against PSNR per mode.
//
// Perspective rows (volio only: VolPack 1.0b3 has no perspective) put the eye at
// twice the box diagonal with a 30 degree field of view. The first-image column
// is a fresh Renderer's first render() (field, classification, tables, render)
// against VolPack's vpClassifyVolume plus its first render.
//
// Reference images are cached in --ref-cache DIR (default: render_refs next to
// this program), one file per dataset, view, camera, size and step, so that a
// rerun only pays for the modes.
//
// usage: render_bench [--quick] [--plot FILE.png] [--den PATH] [--only NAME] [--ref-step H]
//                     [--ref-cache DIR] [--refs-only] [--time-only] [--config PREFIX] [--preint-quality Q]
//        render_bench --plot FILE.png --from TABLE.md   (the plot of rows printed before)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <volpack.h>

#include "bitmap_font.h"
#include "render_common.h"
#include "volio/render.h"
#include "volio/test_volumes.h"

namespace {

using namespace volio;
using namespace volio::bench;

struct Dataset {
    std::string name;
    Volume volume;
    TransferFunction tf;
    int size = 256;
    std::vector<std::pair<double, double>> error_views;
    std::vector<std::pair<double, double>> persp_views;  // error views of the perspective rows
    double ref_step = 0;                                 // 0: the reference's default
};

// The perspective camera of the perspective rows: eye at twice the diagonal of the
// voxel-centre box (mm), 30 degree field of view.
render::Camera persp_camera(const Volume& v) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
        const double e = (double(v.spec.dims[a]) - 1) * v.spec.spacing[a];
        d2 += e * e;
    }
    render::Camera c;
    c.distance = 2 * std::sqrt(d2);
    c.fov_deg = 30;
    return c;
}

TransferFunction brain_tf() {  // grey, soft tissue faint, bright structures denser
    TransferFunction tf;
    tf.name = "brain";
    tf.widgets.push_back({"ramp", Ramp{.pos = 0.35f, .width = 0.5f, .ascending = true, .opacity = 0.08f}});
    return tf;
}

// --- the floor ------------------------------------------------------------------

double floor_ms(const Volume& v, int W) {
    const auto* p = reinterpret_cast<const std::uint64_t*>(v.frames[0].data());
    const std::size_t n = v.frames[0].size() / 8;
    std::vector<float> dst(std::size_t(W) * W * 4, 0.25f), src(dst.size(), 0.5f);
    std::vector<double> t;
    volatile std::uint64_t sink = 0;
    for (int rep = 0; rep < 15; ++rep) {
        const auto t0 = Clock::now();
        std::uint64_t acc = 0;
        for (std::size_t i = 0; i < n; ++i) acc += p[i];
        for (std::size_t i = 0; i < dst.size(); i += 4) {
            const float k = 1 - dst[i + 3];
            for (int c = 0; c < 4; ++c) dst[i + c] += k * src[i + c];
        }
        sink = sink + acc + static_cast<std::uint64_t>(dst[0]);
        t.push_back(ms_since(t0));
    }
    return median(t);
}

// --- measurement ---------------------------------------------------------------

struct Row {
    std::string dataset, config;
    int size = 0;
    double ms = 0;     // median per frame
    int frames = 0;
    double preproc_ms = 0;
    double rmse = 0, psnr = 0, max_abs = 0;
    bool has_error = false;
    double first_ms = -1;  // the first image from scratch (volio: first render(); VolPack: classify + render)
};

double max_abs_rgb(const render::Image& a, const render::Image& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i)
        if (i % 4 != 3) m = std::max(m, std::fabs(double(a.rgba[i]) - b.rgba[i]));
    return m;
}

void print_row(const Row& r) {
    std::printf("| %s | %s | %d^2 | %.2f (%d) | %.1f |", r.config.c_str(), r.dataset.c_str(), r.size, r.ms,
                r.frames, r.preproc_ms);
    if (r.has_error) std::printf(" %.4f | %.2f | %.3f |", r.rmse, r.psnr, r.max_abs);
    else std::printf(" - | - | - |");
    if (r.first_ms >= 0) std::printf(" %.1f |\n", r.first_ms);
    else std::printf(" - |\n");
    std::fflush(stdout);
}

// Error over the views: RMS of the per-view RMSE values (the anchors' "RMS over the saved views").
// A best integer shift other than (0,0) means the mapping is off: said on stderr.
void add_error(Row& row, const std::vector<render::Image>& imgs, const std::vector<render::Image>& refs) {
    double s = 0, mx = 0;
    for (std::size_t i = 0; i < imgs.size(); ++i) {
        int bx = 0, by = 0;
        double best = shifted_rmse(imgs[i], refs[i], 0, 0);
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (double e = shifted_rmse(imgs[i], refs[i], dx, dy); e < best * 0.99) {
                    best = e;
                    bx = dx;
                    by = dy;
                }
        if (bx || by)
            std::fprintf(stderr, "%s %s view %zu: best shift (%d,%d)\n", row.config.c_str(), row.dataset.c_str(), i,
                         bx, by);
        const double e = rgb_rmse(imgs[i], refs[i]);
        s += e * e;
        mx = std::max(mx, max_abs_rgb(imgs[i], refs[i]));
    }
    row.rmse = std::sqrt(s / double(imgs.size()));
    row.psnr = psnr_of(row.rmse);
    row.max_abs = mx;
    row.has_error = true;
}

void draw_plot(const std::vector<Row>& rows, const std::string& path);

// The rows of tables this program printed ("| config | dataset | N^2 | ms (n) | pre | rmse | psnr | max |").
std::vector<Row> read_rows(const std::string& path) {
    std::vector<Row> rows;
    std::ifstream f(path);
    std::string line;
    while (std::getline(f, line)) {
        if (line.rfind("| ", 0) != 0 || line.rfind("| config", 0) == 0) continue;
        std::vector<std::string> cells;
        std::size_t a = 1;
        for (std::size_t b; (b = line.find('|', a)) != std::string::npos; a = b + 1) {
            std::string c = line.substr(a, b - a);
            c.erase(0, c.find_first_not_of(' '));
            c.erase(c.find_last_not_of(' ') + 1);
            cells.push_back(c);
        }
        if (cells.size() < 8) continue;
        Row r;
        r.config = cells[0];
        r.dataset = cells[1];
        r.size = std::atoi(cells[2].c_str());
        r.ms = std::atof(cells[3].c_str());
        r.has_error = cells[5] != "-";
        if (r.has_error) {
            r.rmse = std::atof(cells[5].c_str());
            r.psnr = std::atof(cells[6].c_str());
            r.max_abs = std::atof(cells[7].c_str());
        }
        if (cells.size() > 8 && cells[8] != "-") r.first_ms = std::atof(cells[8].c_str());
        rows.push_back(r);
    }
    return rows;
}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false, refs_only = false, time_only = false;
    double preint_quality = 0;  // the default-quality preint rows at this quality instead
    double ref_step = 0;  // 0: the dataset's default
    std::string plot, den = "/usr/share/doc/libvolpack1-dev/examples/brainsmall.den", only, from, config_prefix;
    std::string cache = std::string(argv[0]);
    cache = (cache.find('/') == std::string::npos ? std::string(".") : cache.substr(0, cache.rfind('/'))) + "/render_refs";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") quick = true;
        else if (a == "--plot" && i + 1 < argc) plot = argv[++i];
        else if (a == "--den" && i + 1 < argc) den = argv[++i];
        else if (a == "--only" && i + 1 < argc) only = argv[++i];
        else if (a == "--ref-step" && i + 1 < argc) ref_step = std::atof(argv[++i]);
        else if (a == "--from" && i + 1 < argc) from = argv[++i];
        else if (a == "--ref-cache" && i + 1 < argc) cache = argv[++i];
        else if (a == "--refs-only") refs_only = true;
        else if (a == "--time-only") time_only = true;
        else if (a == "--config" && i + 1 < argc) config_prefix = argv[++i];
        else if (a == "--preint-quality" && i + 1 < argc) preint_quality = std::atof(argv[++i]);
        else {
            std::fprintf(stderr, "usage: render_bench [--quick] [--plot FILE.png] [--den PATH] [--only NAME] "
                                 "[--ref-step H] [--ref-cache DIR] [--refs-only] [--time-only] [--config PREFIX] [--preint-quality Q] "
                                 "[--from TABLE.md]\n");
            return 2;
        }
    }
    if (!from.empty()) {
        if (plot.empty()) return 2;
        draw_plot(read_rows(from), plot);
        return 0;
    }
    if (!cache.empty()) std::system(("mkdir -p '" + cache + "'").c_str());
    const std::vector<std::pair<double, double>> views4 = {{0, 0}, {30, 0}, {44, 0}, {30, 30}};
    const std::vector<std::pair<double, double>> views2 = {{30, 0}, {30, 30}}, views1 = {{30, 0}};
    std::vector<Dataset> sets;
    auto wanted = [&](const char* name) { return only.empty() || only == name; };  // no volume made for nothing
    if (wanted("brain128")) {
        Volume brain;
        if (read_den(den, brain)) sets.push_back({"brain128", std::move(brain), brain_tf(), 256, views4, views2});
        else std::fprintf(stderr, "no %s: brain skipped\n", den.c_str());
    }
    if (wanted("ml41"))
        sets.push_back({"ml41", render::marschner_lobb(41), render::marschner_lobb_tf(), 256, views4, views2});
    if (wanted("ml128")) {
        sets.push_back({"ml128", render::marschner_lobb(128), render::marschner_lobb_tf(), 256, views4, views2});
        sets.push_back({"ml128", render::marschner_lobb(128), render::marschner_lobb_tf(), 512, views1, views1});
    }
    // ml256: reference step 1/8 (render-anchors.md: 1/8 vs 1/16 differ by RMSE <= 1.2e-5 there)
    if (wanted("ml256"))
        sets.push_back(
            {"ml256", render::marschner_lobb(256), render::marschner_lobb_tf(), 512, views2, views1, 0.125});
    const int turntable = quick ? 10 : 90;

    std::printf("| config | dataset | image | ms/frame median (n) | preproc ms | RMSE | PSNR dB | max abs | first image ms |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    std::vector<Row> all;
    for (Dataset& ds : sets) {
        if (!only.empty() && ds.name != only) continue;
        const auto& d = ds.volume.spec.dims;
        const std::string dname = ds.name + " " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" +
                                  std::to_string(d[2]);
        render::Options ro;
        ro.mode = render::Mode::reference;
        ro.tf = ds.tf;
        ro.width = ro.height = ds.size;
        ro.ert_threshold = 1.0;
        const double step = ref_step > 0 ? ref_step : ds.ref_step;
        if (step > 0) ro.reference_step = step;
        // The yardstick: the reference integrator at the error views (cached on disk).
        render::Renderer ref_renderer(ds.volume);
        std::vector<double> ref_ms;
        auto references = [&](const std::vector<std::pair<double, double>>& views, bool persp) {
            std::vector<render::Image> refs;
            for (auto [az, el] : views) {
                render::Options o = ro;
                o.camera.azimuth_deg = az;
                o.camera.elevation_deg = el;
                if (persp) o.camera = persp_camera(ds.volume), o.camera.azimuth_deg = az, o.camera.elevation_deg = el;
                char key[256];
                std::snprintf(key, sizeof key, "/%s_%d_az%g_el%g_%s_step%g.vref", ds.name.c_str(), ds.size, az, el,
                              persp ? "p2diag30" : "ortho", o.reference_step);
                render::Image img;
                if (!cache.empty() && load_ref(cache + key, img) && img.width == ds.size && img.height == ds.size) {
                    refs.push_back(std::move(img));
                    continue;
                }
                const auto t0 = Clock::now();
                auto r = ref_renderer.render(o);
                ref_ms.push_back(ms_since(t0));
                if (!r) {
                    std::fprintf(stderr, "reference: %s\n", r.error().to_string().c_str());
                    std::exit(1);
                }
                if (!cache.empty()) save_ref(cache + key, *r);
                refs.push_back(std::move(*r));
            }
            return refs;
        };
        std::vector<render::Image> refs, prefs;
        if (!time_only) {
            refs = references(ds.error_views, false);
            prefs = references(ds.persp_views, true);
            if (!ref_ms.empty()) {  // only when something was rendered
                Row rr{dname, "volio_reference", ds.size, median(ref_ms), int(ref_ms.size())};
                print_row(rr);
                all.push_back(rr);
            }
        }
        if (refs_only) continue;

        struct Config {
            std::string name;
            render::Mode mode;
            double ert;
            bool persp = false;
            double quality = 0;  // 0: the Options default
            int threads = 0;     // 0: all cores
        };
        const std::vector<Config> configs = {
            {"volio_shearwarp_ert0.99", render::Mode::shearwarp, 0.99},
            {"volio_shearwarp_ert1", render::Mode::shearwarp, 1.0},
            // one thread, like VolPack: the comparison a loaded machine does not skew
            {"volio_shearwarp_1t_ert0.99", render::Mode::shearwarp, 0.99, false, 0, 1},
            {"volio_preint_ert0.99", render::Mode::preintegrated, 0.99, false, preint_quality},
            {"volio_preint_1t_ert0.99", render::Mode::preintegrated, 0.99, false, preint_quality, 1},
            {"volio_preint_q1_ert0.99", render::Mode::preintegrated, 0.99, false, 1.0},
            {"volio_persp_shearwarp_ert0.99", render::Mode::shearwarp, 0.99, true},
            {"volio_persp_preint_ert0.99", render::Mode::preintegrated, 0.99, true, preint_quality},
        };
        // Every config renders the same view in turn (frames interleaved), so that a
        // change of the machine's load hits all of them alike.
        struct Runner {
            Row row;
            std::function<bool(double, double)> render;     // one frame (what is timed)
            std::function<void(render::Image&)> image;     // that frame as float RGBA
            std::function<bool()> prepare;  // VolPack: classification (timed into the first image)
            bool persp = false;
            std::vector<double> ms;
        };
        std::vector<Runner> runners;
        std::vector<std::unique_ptr<render::Renderer>> renderers;
        std::vector<std::unique_ptr<VolPack>> volpacks;
        for (const Config& c : configs) {
            if (!config_prefix.empty() && c.name.rfind(config_prefix, 0) != 0) continue;
            renderers.push_back(std::make_unique<render::Renderer>(ds.volume));  // a fresh cache
            render::Options o = ro;
            o.mode = c.mode;
            o.ert_threshold = c.ert;
            if (c.quality > 0) o.quality = c.quality;
            o.threads = c.threads;
            if (c.persp) o.camera = persp_camera(ds.volume);
            render::Renderer* r = renderers.back().get();
            // Each config renders into its own image, reusing it from frame to frame.
            auto own = std::make_shared<render::Image>();
            Runner run{Row{dname, c.name, ds.size},
                       [r, o, own, name = c.name](double az, double el) mutable {
                           o.camera.azimuth_deg = az;
                           o.camera.elevation_deg = el;
                           if (Status st = r->render(o, *own); !st) {
                               std::fprintf(stderr, "%s: %s\n", name.c_str(), st.error().to_string().c_str());
                               return false;
                           }
                           return true;
                       },
                       [own](render::Image& out) { out = *own; }, {}, c.persp, {}};
            runners.push_back(std::move(run));
        }
        if (ds.volume.spec.type == SampleType::u8)
            for (double op : {1.0, 0.95}) {
                const std::string name = op == 1.0 ? "volpack_classified_op1.0" : "volpack_classified_op0.95";
                if (!config_prefix.empty() && name.rfind(config_prefix, 0) != 0) continue;
                volpacks.push_back(std::make_unique<VolPack>(ds.volume, ds.tf, op));
                VolPack* vp = volpacks.back().get();
                const int W = ds.size;
                Runner run{Row{dname, name, ds.size},
                           [vp, W](double az, double el) { return vp->render(az, el, W); },
                           [vp, W](render::Image& out) { vp->image(W, out); }, [vp] { return vp->classify(); }, false,
                           {}};
                runners.push_back(std::move(run));
            }
        render::Image img;
        for (Runner& run : runners) {  // the first image from scratch
            const auto t0 = Clock::now();
            if (run.prepare && !run.prepare()) return 1;
            run.row.preproc_ms = ms_since(t0);
            if (!run.render(0, 0)) return 1;
            run.row.first_ms = ms_since(t0);
            if (!run.prepare) run.row.preproc_ms = run.row.first_ms;  // volio: the first frame builds the caches
        }
        // A config whose first image took over 300 ms renders every third view of
        // the turntable (30 of 90: ml256's pre-integration would take minutes).
        // A config that renders right after a single-threaded one (VolPack) pays
        // for waking the second core of the virtual machines measured (up to 2x
        // on the brain), so the order is shuffled anew for every view (fixed seed).
        std::mt19937 shuffle_rng(12345);
        std::vector<std::size_t> order(runners.size());
        for (std::size_t n = 0; n < order.size(); ++n) order[n] = n;
        for (int i = 0; i < turntable; ++i) {
            std::shuffle(order.begin(), order.end(), shuffle_rng);
            for (std::size_t n : order) {
                Runner& run = runners[n];
                if (run.row.first_ms > 300 && i % 3 != 0) continue;
                const auto t0 = Clock::now();
                if (!run.render(2.0 * i, 0)) return 1;
                run.ms.push_back(ms_since(t0));
            }
        }
        for (Runner& run : runners) {
            run.row.ms = median(run.ms);
            run.row.frames = int(run.ms.size());
            if (!time_only) {
                std::vector<render::Image> imgs;
                for (auto [az, el] : run.persp ? ds.persp_views : ds.error_views) {
                    if (!run.render(az, el)) return 1;
                    run.image(img);
                    imgs.push_back(img);
                }
                add_error(run.row, imgs, run.persp ? prefs : refs);
            }
            print_row(run.row);
            all.push_back(run.row);
        }
        if (config_prefix.empty() || config_prefix == "floor") {
            Row fl{dname, "floor", ds.size, floor_ms(ds.volume, ds.size), 15};
            print_row(fl);
            all.push_back(fl);
        }
    }
    if (!plot.empty()) draw_plot(all, plot);
    return 0;
}

namespace {

std::string panel_key(const Row& r) {
    return r.dataset.substr(0, r.dataset.find(' ')) + " AT " + std::to_string(r.size) + "PX";
}

// Time (log scale) against PSNR, one panel per dataset and image size; a colour per config.
void draw_plot(const std::vector<Row>& rows, const std::string& path) {
    struct Style {
        const char* prefix;
        std::uint8_t r, g, b;
    };
    const Style styles[] = {{"volio_shearwarp_ert0.99", 60, 160, 255}, {"volio_shearwarp_ert1", 0, 90, 200},
                            {"volio_shearwarp_1t", 150, 200, 255},
                            {"volio_preint_q1", 40, 130, 40},         {"volio_preint_1t", 170, 240, 120},        {"volio_preint", 80, 220, 80},
                            {"volio_persp_shearwarp", 200, 110, 255}, {"volio_persp_preint", 80, 230, 220},          {"volpack_classified_op1.0", 255, 80, 60},
                            {"volpack_classified_op0.95", 255, 170, 40}};
    std::vector<std::string> panels;
    for (const Row& r : rows)
        if (r.has_error) {
            const std::string key = panel_key(r);
            if (std::find(panels.begin(), panels.end(), key) == panels.end()) panels.push_back(key);
        }
    const int pw = 300, ph = 220, margin = 34;
    volio::cli::Rgb8 img;
    img.width = pw * std::max<int>(1, int(panels.size())) ;
    img.height = ph + 30 + 12 * int(std::size(styles)) + 8;
    img.rgb.assign(std::size_t(img.width) * img.height * 3, 16);
    auto dot = [&](int x, int y, const Style& s) {
        for (int dy = -3; dy <= 3; ++dy)
            for (int dx = -3; dx <= 3; ++dx) {
                const int px = x + dx, py = y + dy;
                if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
                std::uint8_t* p = img.rgb.data() + (std::size_t(py) * img.width + px) * 3;
                p[0] = s.r;
                p[1] = s.g;
                p[2] = s.b;
            }
    };
    auto line = [&](int x0, int y0, int x1, int y1, std::uint8_t g) {
        for (int y = std::min(y0, y1); y <= std::max(y0, y1); ++y)
            for (int x = std::min(x0, x1); x <= std::max(x0, x1); ++x)
                if (x >= 0 && y >= 0 && x < img.width && y < img.height) {
                    std::uint8_t* p = img.rgb.data() + (std::size_t(y) * img.width + x) * 3;
                    p[0] = p[1] = p[2] = g;
                }
    };
    // Axes: log10(ms) from -1 (0.1 ms) to 3 (1 s); PSNR 15 .. 65 dB.
    for (std::size_t k = 0; k < panels.size(); ++k) {
        const int x0 = int(k) * pw + margin, x1 = int(k + 1) * pw - 8, y0 = 12, y1 = ph - 10;
        volio::cli::draw_text(img, x0, 2, panels[k], 230);
        line(x0, y1, x1, y1, 120);
        line(x0, y0, x0, y1, 120);
        for (int e = -1; e <= 3; ++e) {
            const int x = x0 + (x1 - x0) * (e + 1) / 4;
            line(x, y1, x, y1 + 3, 160);
            const std::string t = e < 0 ? "0.1" : e == 0 ? "1" : e == 1 ? "10" : e == 2 ? "100" : "1000";
            volio::cli::draw_text(img, x - volio::cli::text_width(t) / 2, y1 + 5, t, 180);
        }
        for (int db = 20; db <= 60; db += 10) {
            const int y = y1 - (y1 - y0) * (db - 15) / 50;
            line(x0 - 3, y, x0, y, 160);
            volio::cli::draw_text(img, x0 - 16, y - 3, std::to_string(db), 180);
        }
        for (const Row& r : rows) {
            if (!r.has_error || panel_key(r) != panels[k]) continue;
            for (const Style& s : styles)
                if (r.config.rfind(s.prefix, 0) == 0) {
                    const double lx = std::clamp(std::log10(std::max(r.ms, 1e-3)), -1.0, 3.0);
                    const double db = std::clamp(r.psnr, 15.0, 65.0);
                    dot(x0 + int((x1 - x0) * (lx + 1) / 4), y1 - int((y1 - y0) * (db - 15) / 50), s);
                    break;
                }
        }
    }
    volio::cli::draw_text(img, margin, ph + 12, "X: MS/FRAME (LOG)  Y: PSNR DB", 230);
    int ly = ph + 30;
    for (const Style& s : styles) {
        dot(margin + 3, ly + 3, s);
        volio::cli::draw_text(img, margin + 10, ly, s.prefix, 230);
        ly += 12;
    }
    auto out = OIIO::ImageOutput::create(path);
    if (!out || !out->open(path, OIIO::ImageSpec(img.width, img.height, 3, OIIO::TypeDesc::UINT8)) ||
        !out->write_image(OIIO::TypeDesc::UINT8, img.rgb.data()) || !out->close())
        std::fprintf(stderr, "cannot write %s\n", path.c_str());
}

}  // namespace
