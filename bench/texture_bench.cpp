// The texture modes (issue 19) against the reference, beside the shear-warp:
// time against error for 64 ... 1024 view-aligned slices, with and without
// pre-integration, on Marschner-Lobb 41^3 (marschner_lobb_tf) at 256^2,
// orthographic, the four views of shared/reference/render-anchors.md.
//
//   texture_bench [--size S] [--n N] [--reps R]
//
// Per configuration: the median wall time of R frames per view after one
// warm-up frame (the textures are uploaded before timing; the time includes
// the read-back), the slice count, and RMSE / PSNR over the four views'
// pixels against the reference (default step 1/32, early termination off).
// llvmpipe's threads: LP_NUM_THREADS (default: the cores).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "volio/render.h"
#include "volio/render_modes.h"
#include "volio/test_volumes.h"

using namespace volio;
using namespace volio::render;

namespace {

double now_ms() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct ViewAngles {
    double az, el;
};
constexpr ViewAngles kViews[] = {{0, 0}, {30, 0}, {44, 0}, {30, 30}};

Options options(Mode m, ViewAngles v, int size) {
    Options o;
    o.mode = m;
    o.camera.azimuth_deg = v.az;
    o.camera.elevation_deg = v.el;
    o.width = o.height = size;
    o.tf = marschner_lobb_tf();
    return o;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    int size = 256, n = 41, reps = 5;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--size")) size = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--n")) n = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--reps")) reps = std::atoi(argv[i + 1]);
    }
    const GlAvailability gl = gl_availability();
    if (!gl.available) {
        std::fprintf(stderr, "texture_bench: GL rendering is unavailable: %s\n", gl.description.c_str());
        return 1;
    }
    const char* lp = std::getenv("LP_NUM_THREADS");
    std::printf("# %s; LP_NUM_THREADS=%s; ML %d^3 at %d^2, views (0,0) (30,0) (44,0) (30,30)\n",
                gl.description.c_str(), lp ? lp : "(unset)", n, size);
    const Volume v = marschner_lobb(static_cast<std::uint32_t>(n));
    Renderer r(v);
    std::vector<Image> refs;
    for (const ViewAngles& va : kViews) {
        Options o = options(Mode::reference, va, size);
        auto img = r.render(o);
        if (!img) {
            std::fprintf(stderr, "%s\n", img.error().to_string().c_str());
            return 1;
        }
        refs.push_back(std::move(*img));
    }
    struct Config {
        Mode mode;
        int slices;      // texture modes: the slice count aimed at (the quality follows)
        double quality;  // shear-warp modes
    };
    std::vector<Config> configs;
    for (Mode m : {Mode::texture, Mode::texture_preint})
        for (int s : {32, 48, 64, 128, 256, 512, 1024}) configs.push_back({m, s, 0});
    for (Mode m : {Mode::shearwarp, Mode::preintegrated})
        for (double q : {1.0, 2.0}) configs.push_back({m, 0, q});
    std::printf("| mode | quality | slices | ms/frame (median) | RMSE | PSNR dB |\n|---|---|---|---|---|---|\n");
    for (const Config& c : configs) {
        double se = 0, count = 0, slices = 0;
        std::vector<double> times;
        double quality = c.quality;
        if (c.slices) {
            // Slices at quality 1 over the (30, 0) view, scaled to the count aimed at.
            RenderStats st;
            Options o = options(c.mode, kViews[1], 16);
            o.stats = &st;
            if (!r.render(o)) return 1;
            quality = c.slices / static_cast<double>(st.slices);
        }
        for (std::size_t k = 0; k < std::size(kViews); ++k) {
            Options o = options(c.mode, kViews[k], size);
            o.quality = quality;
            RenderStats st;
            o.stats = &st;
            Image img;
            if (Status s = r.render(o, img); !s) {
                std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
                return 1;
            }
            for (int i = 0; i < reps; ++i) {
                const double t0 = now_ms();
                if (!r.render(o, img)) return 1;
                times.push_back(now_ms() - t0);
            }
            slices += static_cast<double>(st.slices) / std::size(kViews);
            for (std::size_t i = 0; i < img.rgba.size(); ++i) {
                const double d = img.rgba[i] - refs[k].rgba[i];
                se += d * d;
            }
            count += static_cast<double>(img.rgba.size());
        }
        const double e = std::sqrt(se / count);
        std::printf("| %s | %.3g | %.0f | %.1f | %.4f | %.2f |\n", std::string(mode_info(c.mode).name).c_str(), quality,
                    slices, median(times), e, -20 * std::log10(e));
        std::fflush(stdout);
    }
    return 0;
}
