// The perspective shear-warp on Marschner-Lobb 128^3 (issue 4): ms per frame
// and RMSE against the reference of the same view, eye outside (D = 2x the box
// diagonal) and inside, field of view 30 degrees, 256^2 and 512^2.
//
//   persp_bench [--views N] [--reps R] [--rmse] [--size S] [--mode sw|pre|mip] [--inside|--outside]
//               [--threads T]
//
// Times are the median and minimum over N azimuths (0, 180/N, ...; elevation
// 20) x R repetitions of the render call (the slice stacks are built before
// timing), and the median CPU time of the process per frame (all threads). --rmse also renders the reference at (30, 20) (slow: minutes) and
// compares the timed settings' image (early ray termination at 0.99) with it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "volio/render.h"
#include "volio/test_volumes.h"

using namespace volio;
using namespace volio::render;

namespace {

double now_ms() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU time of the whole process (all threads): less sensitive than wall time
// to other work on a shared machine.
double cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
    int views = 9, reps = 3, only_size = 0, threads = 0;
    bool want_rmse = false, inside = true, outside = true;
    std::vector<Mode> modes{Mode::shearwarp, Mode::preintegrated};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--views" && i + 1 < argc) views = std::max(1, std::atoi(argv[++i]));
        else if (a == "--reps" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--size" && i + 1 < argc) only_size = std::atoi(argv[++i]);
        else if (a == "--rmse") want_rmse = true;
        else if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
        else if (a == "--inside") outside = false;
        else if (a == "--outside") inside = false;
        else if (a == "--mode" && i + 1 < argc) {
            const std::string m = argv[++i];
            modes = {m == "pre" ? Mode::preintegrated : m == "mip" ? Mode::mip : Mode::shearwarp};
        } else {
            std::fprintf(stderr, "usage: persp_bench [--views N] [--reps R] [--rmse] [--size S] [--mode sw|pre|mip] "
                                 "[--inside|--outside] [--threads T]\n");
            return 2;
        }
    }
    const Volume ml = marschner_lobb(128);
    const double diagonal = 127.0 * std::sqrt(3.0);
    Renderer r(ml);
    std::printf("| mode | eye | image | median ms | min ms | CPU ms | RMSE (30,20) |\n|---|---|---|---|---|---|---|\n");
    for (Mode mode : modes)
        for (int place = 0; place < 2; ++place) {
            if ((place == 0 && !outside) || (place == 1 && !inside)) continue;
            // Inside: 20 voxels from the centre, looking at it.
            const double distance = place == 0 ? 2 * diagonal : 20.0;
            for (int size : {256, 512}) {
                if (only_size && size != only_size) continue;
                Options o;
                o.mode = mode;
                o.width = o.height = size;
                o.tf = mode == Mode::mip ? blob_tf() : marschner_lobb_tf();
                o.camera.distance = distance;
                o.camera.fov_deg = 30;
                o.camera.elevation_deg = 20;
                o.threads = threads;
                std::vector<double> ms, cpu;
                for (int v = 0; v < views; ++v) {
                    o.camera.azimuth_deg = 180.0 * v / views;
                    if (!r.render(o).ok()) return 1;  // builds what the view needs
                    for (int k = 0; k < reps; ++k) {
                        const double t0 = now_ms(), c0 = cpu_ms();
                        auto img = r.render(o);
                        ms.push_back(now_ms() - t0);
                        cpu.push_back(cpu_ms() - c0);
                        if (!img.ok()) return 1;
                    }
                }
                std::sort(ms.begin(), ms.end());
                std::sort(cpu.begin(), cpu.end());
                std::string err = "";
                if (want_rmse) {
                    o.camera.azimuth_deg = 30;
                    auto img = r.render(o);
                    Options ro = o;
                    ro.mode = mode == Mode::mip ? Mode::reference_mip : Mode::reference;
                    ro.reference_step = 1.0 / 8;
                    auto ref = r.render(ro);
                    if (!img.ok() || !ref.ok()) return 1;
                    char buf[32];
                    std::snprintf(buf, sizeof buf, "%.4f", rmse(*img, *ref));
                    err = buf;
                }
                std::printf("| %s | %s | %d^2 | %.2f | %.2f | %.2f | %s |\n",
                            mode == Mode::shearwarp ? "shearwarp" : mode == Mode::preintegrated ? "preintegrated" : "mip",
                            place == 0 ? "D = 2 diag" : "inside, D = 20", size, ms[ms.size() / 2], ms.front(),
                            cpu[cpu.size() / 2], err.c_str());
                std::fflush(stdout);
            }
        }
    return 0;
}
