// Writes the CT-like 8-bit volume of bench/xvf_bench.cpp at any size n^3 as RVF
// (the body scaled with n): the input of bench/big_render.sh, which times the
// `volio` CLI rendering it at 64^3 .. 1024^3.
//
//   ./build/bench/ct_volume N PATH.rvf
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "volio/io.h"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: ct_volume N PATH.rvf\n");
        return 2;
    }
    const long n = std::atol(argv[1]);
    if (n < 2 || n > 4096) {
        std::fprintf(stderr, "ct_volume: N in 2..4096\n");
        return 2;
    }
    const auto un = static_cast<std::uint64_t>(n);
    volio::Spec s;
    s.dims = {un, un, un};
    volio::Volume v = volio::Volume::allocate(s);
    auto* p = reinterpret_cast<std::uint8_t*>(v.frames[0].data());
    // Body: an ellipsoid of soft tissue falling off towards the skin, a bright
    // "bone" shell, a gentle slow variation; air (0) around it.
    const double f = static_cast<double>(n) / 256;
    const double cx = 128 * f, cy = 120 * f, cz = 128 * f, rx = 110 * f, ry = 90 * f, rz = 120 * f;
    for (long z = 0; z < n; ++z)
        for (long y = 0; y < n; ++y)
            for (long x = 0; x < n; ++x) {
                const double dx = (x - cx) / rx, dy = (y - cy) / ry, dz = (z - cz) / rz;
                const double r2 = dx * dx + dy * dy + dz * dz;
                double val = 0;
                if (r2 < 1.0) {
                    val = 70 + 50 * (1 - r2) + 6 * std::sin(x / f * 0.05) * std::sin(y / f * 0.07 + z / f * 0.03);
                    if (r2 > 0.85) val = 200;
                }
                *p++ = static_cast<std::uint8_t>(val);
            }
    if (auto st = volio::write(v, argv[2]); !st) {
        std::fprintf(stderr, "%s\n", st.error().to_string().c_str());
        return 1;
    }
    return 0;
}
