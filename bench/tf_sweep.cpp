// Accuracy for any transfer function (issue 18): every mode's error against the
// reference integrator (float64, post-classified) and against VolPack's error on
// the same case, over a sweep of transfer functions made from parameters
// relative to each dataset's value range (none tuned to one dataset), on
// Marschner-Lobb 41^3 and 128^3, VolPack's MRI head `brainsmall` and a CT series
// of the DICOM corpus, at the views (0,0) (30,0) (44,0) (30,30), 256^2.
//
// Per case (dataset x TF) and mode: the median time per frame over interleaved
// frames (every config renders the same view in turn, in a shuffled order), the
// RGB RMSE (RMS over the views of each view's RMSE, premultiplied over black, as
// bench/render_bench.cpp measures) and PSNR, and the ratios of RMSE and time to
// VolPack's (classified, max ray opacity 1.0, same TF). A summary per mode
// follows, with the goals: shearwarp RMSE <= VolPack's at <= its time;
// preintegrated >= 40 dB on Marschner-Lobb 41^3 within 3x VolPack's time. Time is
// compared as CPU time (all threads; see cpu_ms()): this machine is shared, and
// wall time there measures the load as much as the renderer.
//
// Beside the time, what each volio mode touched (Options::stats): the samples
// taken of those whose ray crosses the box, the intermediate pixels lit and
// terminated early. Each image's best integer shift against the reference
// other than (0,0) is said on stderr.
//
// Data that are not 8-bit (the CT) reach VolPack quantised to 256 levels over
// their value range (VolPack takes bytes); volio renders them as they are.
// The reference runs at step 1/8 (--ref-step; 1/8 and 1/32 differ by 4e-5 to
// 2e-4 on Marschner-Lobb 41^3) and is cached in --ref-cache.
//
// --sources: float64 models of the standard shear-warp's steps (where its error
// comes from); --preint-sources: pre-integration against quality and table
// size; --probe: a probe of 1/8 of the volume against the full frame.
//
// usage: tf_sweep [--only DATASET] [--tf NAME] [--reps N] [--size N] [--den PATH] [--ct DIR]
//                 [--ref-cache DIR] [--ref-step H] [--refs-only] [--list] [--sources] [--probe]
//                 [--preint-sources]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "render_common.h"
#include "volio/io.h"
#include "volio/render.h"
#include "volio/test_volumes.h"

namespace {

using namespace volio;
using namespace volio::bench;

// --- datasets -------------------------------------------------------------------

struct Dataset {
    std::string name;
    Volume volume;
    double lo = 0, hi = 1;          // the data's smallest and largest value, mapped units
    double dom_lo = 0, dom_hi = 1;  // the channel's mapped range
    std::vector<std::uint8_t> bytes;  // what VolPack classifies (the data, or quantised to 8 bits)
};

Dataset dataset(std::string name, Volume v) {
    Dataset ds;
    ds.name = std::move(name);
    ds.volume = std::move(v);
    return ds;
}

// Stored sample -> mapped units (integers: the type's range onto `mapped`; floats: as is).
double mapped_of(const Spec& s, double v) {
    if (is_float(s.type)) return v;
    const auto [a, b] = natural_range(s.type);
    const Range& m = s.channels[0].mapped;
    return m.min + (v - a) / (b - a) * (m.max - m.min);
}

template <class T>
void scan(const Volume& v, Dataset& ds) {
    const T* p = reinterpret_cast<const T*>(v.frames[0].data());
    const std::size_t n = v.spec.voxels_per_frame();
    const std::size_t nc = v.spec.channel_count();
    double mn = INFINITY, mx = -INFINITY;
    for (std::size_t i = 0; i < n; ++i) {
        const double x = static_cast<double>(p[i * nc]);
        mn = std::min(mn, x);
        mx = std::max(mx, x);
    }
    ds.bytes.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        ds.bytes[i] = sizeof(T) == 1 && !is_float(v.spec.type)
                          ? static_cast<std::uint8_t>(p[i * nc])
                          : static_cast<std::uint8_t>(std::lround(255 * (double(p[i * nc]) - mn) / (mx > mn ? mx - mn : 1)));
    if (sizeof(T) == 1 && !is_float(v.spec.type)) {
        // 8-bit data: the renderer's t spans the type; VolPack's bytes are the data.
        ds.dom_lo = mapped_of(v.spec, 0);
        ds.dom_hi = mapped_of(v.spec, 255);
    } else if (is_float(v.spec.type)) {
        ds.dom_lo = v.spec.channels[0].range.min;
        ds.dom_hi = v.spec.channels[0].range.max;
    } else {
        const auto [a, b] = natural_range(v.spec.type);
        ds.dom_lo = mapped_of(v.spec, a);
        ds.dom_hi = mapped_of(v.spec, b);
    }
    ds.lo = mapped_of(v.spec, mn);
    ds.hi = mapped_of(v.spec, mx);
}

bool finish(Dataset& ds) {
    const Spec& s = ds.volume.spec;
    switch (s.type) {
        case SampleType::u8: scan<std::uint8_t>(ds.volume, ds); break;
        case SampleType::i16: scan<std::int16_t>(ds.volume, ds); break;
        case SampleType::u16: scan<std::uint16_t>(ds.volume, ds); break;
        default: std::fprintf(stderr, "%s: sample type %s not swept\n", ds.name.c_str(), sample_type_name(s.type)); return false;
    }
    return true;
}

// VolPack's byte b stands for x = lo + b/255 (hi - lo): for 8-bit data the type's range.
double vp_lo(const Dataset& ds) { return ds.volume.spec.type == SampleType::u8 ? ds.dom_lo : ds.lo; }
double vp_hi(const Dataset& ds) { return ds.volume.spec.type == SampleType::u8 ? ds.dom_hi : ds.hi; }

// --- transfer functions ---------------------------------------------------------

// Parameters in t in [0, 1] over the data's value range, placed in mapped units.
struct Place {
    double lo, hi;
    float x(double t) const { return static_cast<float>(lo + t * (hi - lo)); }
    float w(double t) const { return static_cast<float>(t * (hi - lo)); }
};

NamedWidget peak(const Place& p, double pos, double bottom, double opacity, double top = 0,
                 std::optional<Rgb> color = std::nullopt) {
    return {"peak", Peak{p.x(pos), p.w(top), p.w(bottom), static_cast<float>(opacity), color}};
}
NamedWidget ramp(const Place& p, double pos, double width, double opacity) {
    return {"ramp", Ramp{p.x(pos), p.w(width), true, static_cast<float>(opacity)}};
}

std::vector<ColorPin> five_pins(const Place& p) {  // dark blue, cyan, green, yellow, red
    return {{p.x(0), {0.1f, 0.1f, 0.6f}}, {p.x(0.25), {0.1f, 0.8f, 0.9f}}, {p.x(0.5), {0.3f, 0.9f, 0.2f}},
            {p.x(0.75), {1.0f, 0.9f, 0.1f}}, {p.x(1), {0.9f, 0.1f, 0.1f}}};
}
std::vector<ColorPin> two_pins(const Place& p) {
    return {{p.x(0), {0.1f, 0.2f, 1.0f}}, {p.x(1), {1.0f, 0.9f, 0.2f}}};
}

std::vector<TransferFunction> sweep_tfs(double lo, double hi) {
    const Place p{lo, hi};
    std::vector<TransferFunction> v;
    auto add = [&](const char* name, std::vector<NamedWidget> w, std::vector<ColorPin> colors = {}) {
        TransferFunction tf;
        tf.name = name;
        tf.widgets = std::move(w);
        tf.colors = std::move(colors);
        v.push_back(std::move(tf));
        return &v.back();
    };
    // One narrow tent, a quarter of the range wide, under a five-pin ramp (the case).
    add("tent_narrow", {peak(p, 0.5, 0.25, 0.35)}, five_pins(p));
    add("tent_wide", {peak(p, 0.5, 0.9, 0.08)});  // grey
    add("tent_steep", {peak(p, 0.5, 0.04, 0.9)}, five_pins(p));
    add("step", {ramp(p, 0.55, 0.01, 0.25)}, two_pins(p));
    add("ramp", {ramp(p, 0.5, 1.0, 0.15)}, five_pins(p));
    // Two features, grey: faint soft tissue and a denser bright structure.
    add("two_features", {peak(p, 0.3, 0.2, 0.03), peak(p, 0.7, 0.2, 0.4)});
    add("four_peaks", {peak(p, 0.2, 0.06, 0.5, 0, Rgb{1, 0.2f, 0.2f}), peak(p, 0.4, 0.06, 0.5, 0, Rgb{0.2f, 1, 0.2f}),
                       peak(p, 0.6, 0.06, 0.5, 0, Rgb{0.2f, 0.3f, 1}), peak(p, 0.8, 0.06, 0.5, 0, Rgb{1, 1, 0.2f})});
    add("iso_opaque", {ramp(p, 0.5, 0.02, 0.98)}, five_pins(p));
    add("fog", {peak(p, 0.5, 1.0, 0.006, 1.0)});  // near transparent everywhere, grey
    add("bands", {peak(p, 0.5, 0.8, 0.12, 0.6)}, five_pins(p))->discrete_colors = 5;
    // A plateau whose colour flips from blue to orange in its middle.
    add("colour_flip", {peak(p, 0.5, 0.5, 0.2, 0.3)},
        {{p.x(0.49), {0.1f, 0.3f, 1.0f}}, {p.x(0.51), {1.0f, 0.5f, 0.1f}}});
    // A plateau with a hole: the blank's edges are opacity steps down to 0.
    TransferFunction* t = add("plateau_hole", {peak(p, 0.5, 0.7, 0.3, 0.6)});
    t->widgets.push_back({"blank", Blank{p.x(0.5), p.w(0.1)}});
    return v;
}

// A fingerprint of what a TF does over [lo, hi] (the reference cache's key).
std::uint64_t tf_hash(const TransferFunction& tf, const Dataset& ds) {
    std::uint64_t h = 1469598103934665603ull;
    for (int i = 0; i <= 4096; ++i) {
        const Rgba c = evaluate(tf, ds.lo + i / 4096.0 * (ds.hi - ds.lo), ds.dom_lo, ds.dom_hi);
        for (float f : {c.r, c.g, c.b, c.a}) {
            std::uint32_t u;
            std::memcpy(&u, &f, 4);
            h = (h ^ u) * 1099511628211ull;
        }
    }
    return h;
}

// --- one case -------------------------------------------------------------------

// What a mode touched over the error views (volio's orthographic shear-warps).
struct Touched {
    bool on = false;  // count this frame (the error pass, not the timed frames)
    render::RenderStats sum;
    void add(const render::RenderStats& s) {
        sum.samples += s.samples;
        sum.samples_in_box += s.samples_in_box;
        sum.pixels += s.pixels;
        sum.pixels_lit += s.pixels_lit;
        sum.pixels_opaque += s.pixels_opaque;
    }
};

// CPU time of the whole process (every thread, spinning workers included), ms:
// on a loaded machine a frame that outlasts a time slice waits for the CPU, so
// wall time swells with the load while CPU time stays the work done.
double cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

struct ModeResult {
    std::string mode;
    double ms = 0, cpu = 0, rmse = 0;
    int frames = 0;
    render::RenderStats touched;  // samples_in_box 0: not counted (VolPack)
};

std::string percent(std::uint64_t part, std::uint64_t whole) {
    if (whole == 0) return "-";
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", 100.0 * double(part) / double(whole));
    return b;
}

const std::vector<std::pair<double, double>> kViews = {{0, 0}, {30, 0}, {44, 0}, {30, 30}};

struct Sweep {
    std::string cache;
    int size = 256;
    int reps = 5;
    double ref_step = 0.125;
    bool refs_only = false;
    bool sources = false;
    bool probe = false;
    bool preint_sources = false;
};

std::vector<render::Image> references(const Sweep& sw, const Dataset& ds, const TransferFunction& tf) {
    render::Renderer ref(ds.volume);
    std::vector<render::Image> refs;
    for (auto [az, el] : kViews) {
        render::Options o;
        o.mode = render::Mode::reference;
        o.tf = tf;
        o.width = o.height = sw.size;
        o.ert_threshold = 1.0;
        o.reference_step = sw.ref_step;
        o.camera.azimuth_deg = az;
        o.camera.elevation_deg = el;
        char key[256];
        std::snprintf(key, sizeof key, "/sweep_%s_%s_%016llx_%d_az%g_el%g_step%g.vref", ds.name.c_str(),
                      tf.name.c_str(), static_cast<unsigned long long>(tf_hash(tf, ds)), sw.size, az, el,
                      o.reference_step);
        render::Image img;
        if (!sw.cache.empty() && load_ref(sw.cache + key, img) && img.width == sw.size && img.height == sw.size) {
            refs.push_back(std::move(img));
            continue;
        }
        auto r = ref.render(o);
        if (!r) {
            std::fprintf(stderr, "reference: %s\n", r.error().to_string().c_str());
            std::exit(1);
        }
        if (!sw.cache.empty()) save_ref(sw.cache + key, *r);
        refs.push_back(std::move(*r));
    }
    return refs;
}

struct Runner {
    std::string mode;
    std::function<bool(double, double)> render;  // one frame (what is timed)
    std::function<void(render::Image&)> image;   // that frame as float RGBA
    std::vector<double> ms, cpu;
    std::shared_ptr<Touched> touched;
};

std::vector<ModeResult> run_case(const Sweep& sw, const Dataset& ds, const TransferFunction& tf,
                             const std::vector<render::Image>& refs) {
    struct Config {
        const char* name;
        render::Mode mode;
        int threads;
    };
    const Config configs[] = {{"shearwarp", render::Mode::shearwarp, 0},
                              {"shearwarp_1t", render::Mode::shearwarp, 1},
                              {"preint", render::Mode::preintegrated, 0},
                              {"preint_1t", render::Mode::preintegrated, 1}};
    std::vector<Runner> runners;
    std::vector<std::unique_ptr<render::Renderer>> renderers;
    for (const Config& c : configs) {
        renderers.push_back(std::make_unique<render::Renderer>(ds.volume));
        render::Renderer* r = renderers.back().get();
        render::Options o;
        o.mode = c.mode;
        o.tf = tf;
        o.width = o.height = sw.size;
        o.threads = c.threads;
        auto own = std::make_shared<render::Image>();
        auto touched = std::make_shared<Touched>();
        runners.push_back({c.name,
                           [r, o, own, touched, name = c.name](double az, double el) mutable {
                               o.camera.azimuth_deg = az;
                               o.camera.elevation_deg = el;
                               render::RenderStats st;
                               o.stats = touched->on ? &st : nullptr;
                               if (Status s = r->render(o, *own); !s) {
                                   std::fprintf(stderr, "%s: %s\n", name, s.error().to_string().c_str());
                                   return false;
                               }
                               if (touched->on) touched->add(st);
                               return true;
                           },
                           [own](render::Image& out) { out = *own; },
                           {},
                           {},
                           touched});
    }
    std::vector<std::unique_ptr<VolPack>> volpacks;
    for (double op : {1.0, 0.95}) {
        volpacks.push_back(std::make_unique<VolPack>(ds.bytes.data(), ds.volume.spec.dims, ds.volume.spec.spacing, tf,
                                                     op, vp_lo(ds), vp_hi(ds), ds.dom_lo, ds.dom_hi));
        VolPack* vp = volpacks.back().get();
        if (!vp->classify()) std::exit(1);
        const int W = sw.size;
        runners.push_back({op == 1.0 ? "volpack" : "volpack_op0.95", [vp, W](double az, double el) { return vp->render(az, el, W); },
                           [vp, W](render::Image& out) { vp->image(W, out); }, {}, {}, nullptr});
    }
    // Errors first (this also builds every cache), then the timed frames.
    std::vector<ModeResult> out;
    render::Image img;
    for (Runner& run : runners) {
        double s = 0;
        if (run.touched) run.touched->on = true;
        for (std::size_t v = 0; v < kViews.size(); ++v) {
            if (!run.render(kViews[v].first, kViews[v].second)) std::exit(1);
            run.image(img);
            const double e = rgb_rmse(img, refs[v]);
            s += e * e;
            if (auto [dx, dy] = best_shift(img, refs[v]); dx || dy)
                std::fprintf(stderr, "%s %s %s view (%g,%g): best shift (%d,%d), RMSE %.5f there, %.5f unshifted\n",
                             ds.name.c_str(), tf.name.c_str(), run.mode.c_str(), kViews[v].first, kViews[v].second, dx,
                             dy, shifted_rmse(img, refs[v], dx, dy), shifted_rmse(img, refs[v], 0, 0));
        }
        out.push_back({run.mode, 0, 0, std::sqrt(s / double(kViews.size())), 0, {}});
        if (run.touched) {
            run.touched->on = false;
            out.back().touched = run.touched->sum;
        }
    }
    std::mt19937 rng(12345);
    std::vector<std::size_t> order(runners.size());
    for (std::size_t n = 0; n < order.size(); ++n) order[n] = n;
    for (int rep = 0; rep < sw.reps; ++rep)
        for (auto [az, el] : kViews) {
            std::shuffle(order.begin(), order.end(), rng);
            for (std::size_t n : order) {
                const double c0 = cpu_ms();
                const auto t0 = Clock::now();
                if (!runners[n].render(az, el)) std::exit(1);
                runners[n].ms.push_back(ms_since(t0));
                runners[n].cpu.push_back(cpu_ms() - c0);
            }
        }
    for (std::size_t n = 0; n < runners.size(); ++n) {
        out[n].ms = median(runners[n].ms);
        out[n].cpu = median(runners[n].cpu);
        out[n].frames = int(runners[n].ms.size());
    }
    return out;
}


// --- where the error comes from (--sources) ------------------------------------
//
// Float64 models of the standard shear-warp's steps, each evaluated on the exact
// ray of every output pixel (spec/render.md §1), so that the differences between
// them isolate one source each:
//   pre   the TF applied at the voxels (premultiplied RGBA, opacity per d0),
//         interpolated trilinearly and integrated in fine steps (d0/8): the cost
//         of pre-classification alone;
//   slice the same classified voxels sampled once per slice (bilinear in the
//         slice, opacity corrected for the slice's segment as spec/render.md 2.2
//         step 4 says): adds the slice sampling and its opacity correction;
//   the shear-warp itself (quality 1, 2, 4) then adds the intermediate image
//   (rays at its pixels instead of the output's) and the warp's interpolation.

struct Classified {
    std::array<int, 3> n{};
    std::array<double, 3> s{};
    double d0 = 1;
    std::vector<float> rgba;  // premultiplied, per voxel
    const float* at(int i, int j, int k) const {
        return rgba.data() + ((static_cast<std::size_t>(k) * n[1] + j) * n[0] + i) * 4;
    }
};

template <class T>
void classify_into(const Dataset& ds, const TransferFunction& tf, Classified& c) {
    const T* p = reinterpret_cast<const T*>(ds.volume.frames[0].data());
    const std::size_t n = ds.volume.spec.voxels_per_frame(), nc = ds.volume.spec.channel_count();
    c.rgba.resize(n * 4);
    for (std::size_t i = 0; i < n; ++i) {
        const double x = std::clamp(mapped_of(ds.volume.spec, double(p[i * nc])), std::min(ds.lo, ds.hi), ds.hi);
        const Rgba e = evaluate(tf, x, ds.dom_lo, ds.dom_hi);
        const float a = std::clamp(e.a, 0.0f, 1.0f);
        c.rgba[i * 4] = e.r * a;
        c.rgba[i * 4 + 1] = e.g * a;
        c.rgba[i * 4 + 2] = e.b * a;
        c.rgba[i * 4 + 3] = a;
    }
}

Classified classify(const Dataset& ds, const TransferFunction& tf) {
    Classified c;
    const Spec& s = ds.volume.spec;
    for (int a = 0; a < 3; ++a) {
        c.n[a] = int(s.dims[a]);
        c.s[a] = s.spacing[a];
    }
    c.d0 = std::min({c.s[0], c.s[1], c.s[2]});
    if (s.type == SampleType::u8) classify_into<std::uint8_t>(ds, tf, c);
    else if (s.type == SampleType::i16) classify_into<std::int16_t>(ds, tf, c);
    else classify_into<std::uint16_t>(ds, tf, c);
    return c;
}

using D3 = std::array<double, 3>;

// Trilinear (or, with `fixed` >= 0, bilinear within slice `fixed` of axis `ax`)
// premultiplied RGBA at voxel coordinates q, clamped to the box.
void sample(const Classified& c, const D3& q, double out[4], int ax = -1, int fixed = -1) {
    int i0[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        if (a == ax) {
            i0[a] = fixed;
            f[a] = 0;
            continue;
        }
        const double v = std::clamp(q[a], 0.0, double(c.n[a] - 1));
        i0[a] = c.n[a] > 1 ? std::min(int(v), c.n[a] - 2) : 0;
        f[a] = v - i0[a];
    }
    for (int e = 0; e < 4; ++e) out[e] = 0;
    for (int corner = 0; corner < 8; ++corner) {
        double w = 1;
        int idx[3];
        for (int a = 0; a < 3; ++a) {
            const int bit = corner >> a & 1;
            if (bit && (c.n[a] < 2 || a == ax)) { w = 0; break; }
            idx[a] = i0[a] + bit;
            w *= bit ? f[a] : 1 - f[a];
        }
        if (w == 0) continue;
        const float* v = c.at(idx[0], idx[1], idx[2]);
        for (int e = 0; e < 4; ++e) out[e] += w * v[e];
    }
}

// C += T a' c, T *= 1 - a' for a premultiplied sample over a segment of `len` d0.
void under(double px[4], const double v[4], double len) {
    const double a = std::min(v[3], 1.0);
    if (!(a > 0) || !(len > 0)) return;
    const double a2 = a >= 1 ? 1 : -std::expm1(len * std::log1p(-a));
    const double k = (1 - px[3]) * a2 / a;
    for (int e = 0; e < 3; ++e) px[e] += k * v[e];
    px[3] += (1 - px[3]) * a2;
}

struct Ray {
    D3 o{}, dir{};  // voxel coordinates: point o + lambda dir (lambda in mm)
    double l0 = 0, l1 = -1;
};

// The ray of output pixel (col, row) in voxel coordinates, cut to the box of voxel centres.
Ray pixel_ray(const Classified& c, const render::CameraAxes& ax, double S, int W, int col, int row) {
    const double x = ((col + 0.5) / W * 2 - 1) * S, y = (1 - (row + 0.5) / W * 2) * S;
    Ray r;
    r.l0 = -INFINITY;
    r.l1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
        const double p = x * ax.right[a] + y * ax.up[a];
        r.o[a] = p / c.s[a] + (c.n[a] - 1) * 0.5;
        r.dir[a] = -ax.d[a] / c.s[a];
        const double hi = c.n[a] - 1;
        if (r.dir[a] == 0) {
            if (r.o[a] < 0 || r.o[a] > hi) r.l1 = r.l0 - 1;
            continue;
        }
        double ta = (0 - r.o[a]) / r.dir[a], tb = (hi - r.o[a]) / r.dir[a];
        if (ta > tb) std::swap(ta, tb);
        r.l0 = std::max(r.l0, ta);
        r.l1 = std::min(r.l1, tb);
    }
    return r;
}

render::Image model_image(const Classified& c, double az, double el, int W, bool per_slice) {
    render::Camera cam;
    cam.azimuth_deg = az;
    cam.elevation_deg = el;
    const render::CameraAxes ax = render::camera_axes(cam);
    double diag2 = 0;
    for (int a = 0; a < 3; ++a) diag2 += std::pow((c.n[a] - 1) * c.s[a], 2);
    const double S = 0.5 * std::sqrt(diag2);
    // principal axis as the shear-warp chooses it
    D3 vd;
    for (int a = 0; a < 3; ++a) vd[a] = ax.d[a] / c.s[a];
    int pc = 2;
    if (std::abs(vd[0]) > std::abs(vd[pc])) pc = 0;
    if (std::abs(vd[1]) > std::abs(vd[pc])) pc = 1;
    render::Image img;
    img.width = img.height = W;
    img.rgba.assign(std::size_t(W) * W * 4, 0.0f);
    for (int row = 0; row < W; ++row)
        for (int col = 0; col < W; ++col) {
            const Ray r = pixel_ray(c, ax, S, W, col, row);
            double px[4] = {0, 0, 0, 0}, v[4];
            if (r.l1 > r.l0) {
                if (!per_slice) {
                    const double h = c.d0 / 8;
                    const int n = std::max(1, int(std::ceil((r.l1 - r.l0) / h)));
                    const double len = (r.l1 - r.l0) / n;
                    for (int i = 0; i < n && px[3] < 1 - 1e-12; ++i) {
                        const double l = r.l0 + (i + 0.5) * len;
                        sample(c, {r.o[0] + l * r.dir[0], r.o[1] + l * r.dir[1], r.o[2] + l * r.dir[2]}, v);
                        under(px, v, len / c.d0);
                    }
                } else {
                    // slices in the order the ray meets them; segment [k - 1/2, k + 1/2] in c, cut to the box
                    const int nc = c.n[pc];
                    const double dc = r.dir[pc];  // c per mm
                    for (int m = 0; m < nc; ++m) {
                        const int k = dc > 0 ? m : nc - 1 - m;
                        double la = (k - 0.5 - r.o[pc]) / dc, lb = (k + 0.5 - r.o[pc]) / dc;
                        if (la > lb) std::swap(la, lb);
                        la = std::max(la, r.l0);
                        lb = std::min(lb, r.l1);
                        if (!(lb > la)) continue;
                        const double l = (k - r.o[pc]) / dc;  // the sample sits on the slice
                        sample(c, {r.o[0] + l * r.dir[0], r.o[1] + l * r.dir[1], r.o[2] + l * r.dir[2]}, v, pc, k);
                        under(px, v, (lb - la) / c.d0);
                    }
                }
            }
            float* o = img.pixel(col, row);
            for (int e = 0; e < 4; ++e) o[e] = float(px[e]);
        }
    return img;
}

void sources(const Sweep& sw, const Dataset& ds, const TransferFunction& tf, const std::vector<render::Image>& refs,
             const std::string& dname) {
    const Classified c = classify(ds, tf);
    // RMS over the views of an image list's RMSE against another's.
    auto rms = [](const std::vector<render::Image>& a, const std::vector<render::Image>& b) {
        double s = 0;
        for (std::size_t i = 0; i < a.size(); ++i) s += std::pow(rgb_rmse(a[i], b[i]), 2);
        return std::sqrt(s / double(a.size()));
    };
    std::vector<render::Image> pre, slice, vp_img;
    std::vector<std::vector<render::Image>> swq(3);
    const double qs[3] = {1, 2, 4};
    render::Renderer rr(ds.volume);
    VolPack vp(ds.bytes.data(), ds.volume.spec.dims, ds.volume.spec.spacing, tf, 1.0, vp_lo(ds), vp_hi(ds), ds.dom_lo,
               ds.dom_hi);
    if (!vp.classify()) std::exit(1);
    for (auto [az, el] : kViews) {
        pre.push_back(model_image(c, az, el, sw.size, false));
        slice.push_back(model_image(c, az, el, sw.size, true));
        for (int q = 0; q < 3; ++q) {
            render::Options o;
            o.tf = tf;
            o.width = o.height = sw.size;
            o.camera.azimuth_deg = az;
            o.camera.elevation_deg = el;
            o.quality = qs[q];
            o.ert_threshold = 1.0;
            auto img = rr.render(o);
            if (!img) std::exit(1);
            swq[q].push_back(std::move(*img));
        }
        if (!vp.render(az, el, sw.size)) std::exit(1);
        render::Image v;
        vp.image(sw.size, v);
        vp_img.push_back(std::move(v));
    }
    // The mean RGB of each image set (stderr): the sign of each one's bias.
    auto mean = [](const std::vector<render::Image>& a) {
        double s = 0;
        std::size_t n = 0;
        for (const render::Image& i : a)
            for (std::size_t k = 0; k < i.rgba.size(); ++k)
                if (k % 4 != 3) s += i.rgba[k], ++n;
        return s / double(n);
    };
    std::fprintf(stderr, "%s %s mean RGB: reference %.5f pre %.5f slice %.5f q1 %.5f q4 %.5f VolPack %.5f\n",
                 dname.c_str(), tf.name.c_str(), mean(refs), mean(pre), mean(slice), mean(swq[0]), mean(swq[2]),
                 mean(vp_img));
    std::printf("| %s | %s | %.5f | %.5f | %.5f | %.5f | %.5f | %.5f | %.5f | %.5f | %.5f | %.5f | %.5f |\n",
                dname.c_str(), tf.name.c_str(), rms(pre, refs), rms(slice, refs), rms(swq[0], refs), rms(swq[1], refs),
                rms(swq[2], refs), rms(vp_img, refs), rms(slice, pre), rms(swq[0], slice), rms(swq[2], slice),
                rms(vp_img, slice), rms(vp_img, swq[0]));
    std::fflush(stdout);
}


// --- the probe (--probe) ----------------------------------------------------------
//
// A detail probe of 1/8 of the volume (the central box of half the extent per
// axis) against the full frame: CPU time (medians of interleaved frames, one thread)
// and the samples taken, per mode; a probe should cost about 1/8 of the frame.
void probe_case(const Sweep& sw, const Dataset& ds, const TransferFunction& tf, const std::string& dname) {
    struct Cfg {
        const char* name;
        render::Mode mode;
        bool probe;
    };
    // The last two: the same frames with a TF of no opacity anywhere, what a frame costs
    // besides compositing (clearing the intermediate image, the warp of every output pixel).
    const Cfg cfgs[] = {{"shearwarp", render::Mode::shearwarp, false}, {"shearwarp", render::Mode::shearwarp, true},
                        {"preint", render::Mode::preintegrated, false}, {"preint", render::Mode::preintegrated, true},
                        {"shearwarp", render::Mode::shearwarp, false}, {"preint", render::Mode::preintegrated, false}};
    constexpr std::size_t n_cfg = std::size(cfgs);
    render::Probe pr;
    for (int a = 0; a < 3; ++a) {
        const double half = 0.5 * (double(ds.volume.spec.dims[a]) - 1) * ds.volume.spec.spacing[a];
        pr.min[a] = -half / 2;
        pr.max[a] = half / 2;
    }
    std::vector<std::unique_ptr<render::Renderer>> rs;
    std::vector<render::Options> opts;
    std::vector<render::Image> imgs(n_cfg);
    std::vector<std::vector<double>> ms(n_cfg);
    std::vector<render::RenderStats> st(n_cfg);
    TransferFunction none;
    none.widgets.push_back({"zero", Peak{0.5f, 1.0f, 1.0f, 0.0f, std::nullopt}});
    for (const Cfg& c : cfgs) {
        rs.push_back(std::make_unique<render::Renderer>(ds.volume));
        render::Options o;
        o.mode = c.mode;
        o.tf = opts.size() < 4 ? tf : none;
        o.width = o.height = sw.size;
        o.threads = 1;
        if (c.probe) o.probe = pr;
        opts.push_back(o);
    }
    for (std::size_t i = 0; i < n_cfg; ++i)  // caches, and what each touched over the views
        for (auto [az, el] : kViews) {
            render::Options o = opts[i];
            o.camera.azimuth_deg = az;
            o.camera.elevation_deg = el;
            render::RenderStats s;
            o.stats = &s;
            if (!rs[i]->render(o, imgs[i])) std::exit(1);
            st[i].samples += s.samples;
            st[i].samples_in_box += s.samples_in_box;
        }
    std::mt19937 rng(7);
    std::vector<std::size_t> order(n_cfg);
    for (std::size_t i = 0; i < n_cfg; ++i) order[i] = i;
    for (int rep = 0; rep < sw.reps; ++rep)
        for (auto [az, el] : kViews) {
            std::shuffle(order.begin(), order.end(), rng);
            for (std::size_t i : order) {
                render::Options o = opts[i];
                o.camera.azimuth_deg = az;
                o.camera.elevation_deg = el;
                const double c0 = cpu_ms();
                if (!rs[i]->render(o, imgs[i])) std::exit(1);
                ms[i].push_back(cpu_ms() - c0);
            }
        }
    for (std::size_t i = 0; i < 4; i += 2) {
        const double full = median(ms[i]), part = median(ms[i + 1]);
        std::printf("| %s | %s | %s | %.3f | %.3f | %.3f | %s | %s | %.3f |\n", dname.c_str(), tf.name.c_str(),
                    cfgs[i].name, full, part, part / full, percent(st[i].samples, st[i].samples_in_box).c_str(),
                    percent(st[i + 1].samples, st[i + 1].samples_in_box).c_str(), median(ms[4 + i / 2]));
    }
    std::fflush(stdout);
}


// Pre-integration's error against its knobs: quality (intermediate pixels per
// voxel and sub-slabs per slab) and the table's resolution (--preint-sources).
void preint_sources(const Sweep& sw, const Dataset& ds, const TransferFunction& tf,
                    const std::vector<render::Image>& refs, const std::string& dname) {
    struct Knob {
        double q;
        int table;
    };
    const Knob knobs[] = {{1, 128}, {1.5, 128}, {1.5, 512}, {1.5, 1024}, {3, 128}, {3, 512}, {3, 1024}, {4, 1024}};
    std::printf("| %s | %s |", dname.c_str(), tf.name.c_str());
    render::Renderer rr(ds.volume);
    for (const Knob& k : knobs) {
        double s = 0;
        for (std::size_t v = 0; v < kViews.size(); ++v) {
            render::Options o;
            o.mode = render::Mode::preintegrated;
            o.tf = tf;
            o.width = o.height = sw.size;
            o.camera.azimuth_deg = kViews[v].first;
            o.camera.elevation_deg = kViews[v].second;
            o.quality = k.q;
            o.preint_table_size = k.table;
            o.ert_threshold = 1.0;
            auto img = rr.render(o);
            if (!img) std::exit(1);
            s += std::pow(rgb_rmse(*img, refs[v]), 2);
        }
        std::printf(" %.5f |", std::sqrt(s / double(kViews.size())));
    }
    std::printf("\n");
    std::fflush(stdout);
}

// --- summary --------------------------------------------------------------------

struct Tally {
    int cases = 0, better = 0, faster = 0, both = 0, db40 = 0, ml41 = 0, ml41_goal = 0;
    double worst_ratio = 0, worst_db = INFINITY;
    std::vector<double> db;
};

}  // namespace

int main(int argc, char** argv) {
    Sweep sw;
    std::string only, only_tf, den = "/usr/share/doc/libvolpack1-dev/examples/brainsmall.den",
                               ct = "../shared/corpus/real/dicom/ct_5slices_16x16";
    bool list = false;
    sw.cache = std::string(argv[0]);
    sw.cache = (sw.cache.find('/') == std::string::npos ? std::string(".") : sw.cache.substr(0, sw.cache.rfind('/'))) +
               "/render_refs";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--only" && i + 1 < argc) only = argv[++i];
        else if (a == "--tf" && i + 1 < argc) only_tf = argv[++i];
        else if (a == "--reps" && i + 1 < argc) sw.reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--size" && i + 1 < argc) sw.size = std::clamp(std::atoi(argv[++i]), 8, 4096);
        else if (a == "--den" && i + 1 < argc) den = argv[++i];
        else if (a == "--ct" && i + 1 < argc) ct = argv[++i];
        else if (a == "--ref-cache" && i + 1 < argc) sw.cache = argv[++i];
        else if (a == "--refs-only") sw.refs_only = true;
        else if (a == "--ref-step" && i + 1 < argc) sw.ref_step = std::clamp(std::atof(argv[++i]), 1.0 / 256, 1.0);
        else if (a == "--list") list = true;
        else if (a == "--sources") sw.sources = true;
        else if (a == "--probe") sw.probe = true;
        else if (a == "--preint-sources") sw.preint_sources = true;
        else {
            std::fprintf(stderr, "usage: tf_sweep [--only DATASET] [--tf NAME] [--reps N] [--size N] [--den PATH] "
                                 "[--ct DIR] [--ref-cache DIR] [--ref-step H] [--refs-only] [--list] [--sources] [--probe] "
                                 "[--preint-sources]\n");
            return 2;
        }
    }
    if (!sw.cache.empty()) std::system(("mkdir -p '" + sw.cache + "'").c_str());

    std::vector<Dataset> sets;
    auto wanted = [&](const char* name) { return only.empty() || only == name; };
    if (wanted("ml41")) sets.push_back(dataset("ml41", render::marschner_lobb(41)));
    if (wanted("ml128")) sets.push_back(dataset("ml128", render::marschner_lobb(128)));
    if (wanted("brain")) {
        Volume brain;
        if (read_den(den, brain)) sets.push_back(dataset("brain", std::move(brain)));
        else std::fprintf(stderr, "no %s: brain skipped\n", den.c_str());
    }
    if (wanted("ct")) {
        if (auto v = read(ct)) sets.push_back(dataset("ct", std::move(*v)));
        else std::fprintf(stderr, "no CT (%s): ct skipped\n", v.error().to_string().c_str());
    }
    for (auto it = sets.begin(); it != sets.end();)
        it = finish(*it) ? it + 1 : sets.erase(it);
    if (list) {
        for (const Dataset& ds : sets) {
            std::printf("%s: values %g .. %g (mapped units)\n", ds.name.c_str(), ds.lo, ds.hi);
            for (const TransferFunction& tf : sweep_tfs(ds.lo, ds.hi)) std::printf("  %s\n", tf.name.c_str());
        }
        return 0;
    }

    if (sw.probe)
        std::printf("| dataset | TF | mode (1 thread) | full frame CPU ms | probe 1/8 CPU ms | probe / full | full: samples %% of box | "
                    "probe: samples %% of box | full frame, empty TF CPU ms |\n|---|---|---|---|---|---|---|---|---|\n");
    else if (sw.preint_sources)
        std::printf("| dataset | TF | q 1, table 128 | q 1.5, 128 (default) | 1.5, 512 | 1.5, 1024 | 3, 128 | 3, 512 | 3, 1024 | "
                    "4, 1024 |\n|---|---|---|---|---|---|---|---|---|---|\n");
    else if (sw.sources)
        std::printf("| dataset | TF | pre vs ref | slice vs ref | shearwarp q1 vs ref | q2 | q4 | VolPack vs ref | "
                    "slice vs pre | q1 vs slice | q4 vs slice | VolPack vs slice | VolPack vs q1 |\n"
                    "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    else
        std::printf("| dataset | TF | mode | ms/frame median (n) | CPU ms median | RMSE | PSNR dB | RMSE / VolPack's | CPU / VolPack's "
                    "| samples %% of box | int. pixels lit %% | int. pixels terminated %% |\n"
                    "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::map<std::string, Tally> tally;
    std::vector<std::string> order;
    for (const Dataset& ds : sets) {
        const auto& d = ds.volume.spec.dims;
        const std::string dname = ds.name + " " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" +
                                  std::to_string(d[2]);
        for (const TransferFunction& tf : sweep_tfs(ds.lo, ds.hi)) {
            if (!only_tf.empty() && tf.name != only_tf) continue;
            if (sw.probe) {  // times only: no reference
                probe_case(sw, ds, tf, dname);
                continue;
            }
            const auto refs = references(sw, ds, tf);
            if (sw.refs_only) {
                std::fprintf(stderr, "%s %s: references ready\n", dname.c_str(), tf.name.c_str());
                continue;
            }
            if (sw.sources) {
                sources(sw, ds, tf, refs, dname);
                continue;
            }
            if (sw.preint_sources) {
                preint_sources(sw, ds, tf, refs, dname);
                continue;
            }
            const auto results = run_case(sw, ds, tf, refs);
            const ModeResult* vp = nullptr;
            for (const ModeResult& r : results)
                if (r.mode == "volpack") vp = &r;
            for (const ModeResult& r : results) {
                const render::RenderStats& u = r.touched;
                std::printf("| %s | %s | %s | %.3f (%d) | %.3f | %.5f | %.2f | %.3f | %.2f | %s | %s | %s |\n",
                            dname.c_str(), tf.name.c_str(), r.mode.c_str(), r.ms, r.frames, r.cpu, r.rmse, psnr_of(r.rmse), r.rmse / vp->rmse,
                            r.cpu / vp->cpu, percent(u.samples, u.samples_in_box).c_str(),
                            percent(u.pixels_lit, u.pixels).c_str(), percent(u.pixels_opaque, u.pixels).c_str());
                if (!tally.count(r.mode)) order.push_back(r.mode);
                Tally& t = tally[r.mode];
                const double ratio = r.rmse / vp->rmse, db = psnr_of(r.rmse);
                ++t.cases;
                t.better += ratio <= 1;
                t.faster += r.cpu <= vp->cpu;
                t.both += ratio <= 1 && r.cpu <= vp->cpu;
                t.db40 += db >= 40;
                t.worst_ratio = std::max(t.worst_ratio, ratio);
                t.worst_db = std::min(t.worst_db, db);
                t.db.push_back(db);
                if (ds.name == "ml41") {
                    ++t.ml41;
                    t.ml41_goal += db >= 40 && r.cpu <= 3 * vp->cpu;
                }
            }
            std::fflush(stdout);
        }
    }
    if (sw.refs_only || sw.sources || sw.probe || sw.preint_sources) return 0;
    std::printf("\n| mode | cases | RMSE <= VolPack's | CPU <= VolPack's | both | worst RMSE ratio | median PSNR | "
                "worst PSNR | >= 40 dB | ml41: >= 40 dB within 3x VolPack's CPU |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (const std::string& m : order) {
        const Tally& t = tally[m];
        std::printf("| %s | %d | %d | %d | %d | %.3f | %.2f | %.2f | %d | %d of %d |\n", m.c_str(), t.cases, t.better,
                    t.faster, t.both, t.worst_ratio, median(t.db), t.worst_db, t.db40, t.ml41_goal, t.ml41);
    }
    return 0;
}
