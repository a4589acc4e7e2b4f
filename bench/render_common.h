// What the render benchmarks share: timing, the RGB error measures, the
// reference-image cache, VolPack's .den reader and the VolPack driver (aligned
// to our conventions as shared/reference/render-anchors.md describes).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <volpack.h>

#include "volio/render.h"

namespace volio::bench {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

inline double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

// RGB only, all pixels, as the anchors measure (premultiplied over black).
inline double rgb_rmse(const render::Image& a, const render::Image& b) {
    double s = 0;
    const std::size_t n = a.rgba.size() / 4;
    for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
            const double e = static_cast<double>(a.rgba[i * 4 + c]) - b.rgba[i * 4 + c];
            s += e * e;
        }
    return std::sqrt(s / static_cast<double>(n * 3));
}

inline double psnr_of(double rmse) { return rmse > 0 ? 20 * std::log10(1 / rmse) : INFINITY; }

// RGB RMSE of `a` shifted by (dx, dy) pixels against `b`, over the pixels both cover.
inline double shifted_rmse(const render::Image& a, const render::Image& b, int dx, int dy) {
    double s = 0;
    std::size_t n = 0;
    for (int r = 1; r < a.height - 1; ++r)
        for (int c = 1; c < a.width - 1; ++c)
            for (int k = 0; k < 3; ++k) {
                const double e = double(a.pixel(c + dx, r + dy)[k]) - b.pixel(c, r)[k];
                s += e * e;
                ++n;
            }
    return std::sqrt(s / double(n));
}

// The integer shift (within +-1 pixel) of `a` that best matches `b`: anything
// but (0, 0) means the mapping is off (a shift must gain 1% to count).
inline std::pair<int, int> best_shift(const render::Image& a, const render::Image& b) {
    int bx = 0, by = 0;
    double best = shifted_rmse(a, b, 0, 0);
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            if (double e = shifted_rmse(a, b, dx, dy); e < best * 0.99) {
                best = e;
                bx = dx;
                by = dy;
            }
    return {bx, by};
}

// --- reference cache: "VREF" magic, width, height, then width * height * 4 floats ---

inline bool load_ref(const std::string& path, render::Image& img) {
    std::ifstream f(path, std::ios::binary);
    char magic[4];
    std::int32_t wh[2];
    if (!f.read(magic, 4) || std::memcmp(magic, "VREF", 4) != 0 || !f.read(reinterpret_cast<char*>(wh), 8)) return false;
    if (wh[0] < 1 || wh[1] < 1 || wh[0] > 16384 || wh[1] > 16384) return false;
    img.width = wh[0];
    img.height = wh[1];
    img.rgba.resize(std::size_t(wh[0]) * wh[1] * 4);
    return static_cast<bool>(
        f.read(reinterpret_cast<char*>(img.rgba.data()), std::streamsize(img.rgba.size() * sizeof(float))));
}

inline void save_ref(const std::string& path, const render::Image& img) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary);
        const std::int32_t wh[2] = {img.width, img.height};
        f.write("VREF", 4);
        f.write(reinterpret_cast<const char*>(wh), 8);
        f.write(reinterpret_cast<const char*>(img.rgba.data()), std::streamsize(img.rgba.size() * sizeof(float)));
        if (!f) {
            std::fprintf(stderr, "cannot write %s\n", tmp.c_str());
            return;
        }
    }
    std::rename(tmp.c_str(), path.c_str());
}

// VolPack's .den: 62-byte header (a version short, 27 shorts of extents, the
// warp count, an int voxel count; byte-swapped when the version reads 0x0100).
inline bool read_den(const std::string& path, Volume& out) {
    std::ifstream f(path, std::ios::binary);
    unsigned char h[62];
    if (!f.read(reinterpret_cast<char*>(h), sizeof h)) return false;
    const bool swap = h[0] == 0 && h[1] == 1;
    auto s16 = [&](int i) { return swap ? (h[2 * i] << 8 | h[2 * i + 1]) : (h[2 * i + 1] << 8 | h[2 * i]); };
    if (s16(0) != 1) return false;
    const int nx = s16(25), ny = s16(26), nz = s16(27);  // map_len
    if (nx <= 0 || ny <= 0 || nz <= 0 || nx > 4096 || ny > 4096 || nz > 4096) return false;
    Spec s;
    s.dims = {std::uint64_t(nx), std::uint64_t(ny), std::uint64_t(nz)};
    out = Volume::allocate(s);
    return static_cast<bool>(f.read(reinterpret_cast<char*>(out.frames[0].data()),
                                    static_cast<std::streamsize>(out.frames[0].size())));
}

// --- VolPack ------------------------------------------------------------------

struct VpVoxel {
    std::uint16_t index;  // colour lookup field: VolPack wants 2 bytes
    std::uint8_t scalar;
    std::uint8_t pad;
};

class VolPack {
public:
    // An 8-bit volume (x fastest) of dims `d` and spacing `s` (mm), classified
    // through `tf` at the 256 byte values b, i.e. at x = lo + b/255 (hi - lo);
    // [dom_lo, dom_hi] is the channel's mapped range (lookup tables, colour bands).
    VolPack(const std::uint8_t* bytes, const std::array<std::uint64_t, 3>& d, const std::array<double, 3>& s,
            const TransferFunction& tf, double max_ray_opacity, double lo = 0, double hi = 1, double dom_lo = 0,
            double dom_hi = 1)
        : spacing_(s) {
        nx_ = int(d[0]);
        ny_ = int(d[1]);
        nz_ = int(d[2]);
        L_ = std::max({nx_, ny_, nz_});
        vox_.resize(d[0] * d[1] * d[2]);
        for (std::size_t i = 0; i < vox_.size(); ++i) vox_[i] = {bytes[i], bytes[i], 0};
        for (int i = 0; i < 256; ++i) {  // the TF at the 256 stored values, colours on 0..255
            const Rgba c = evaluate(tf, lo + i / 255.0 * (hi - lo), dom_lo, dom_hi);
            opacity_[i] = c.a;
            colors_[3 * i] = 255 * c.r;
            colors_[3 * i + 1] = 255 * c.g;
            colors_[3 * i + 2] = 255 * c.b;
        }
        vpc_ = vpCreateContext();
        vpSetVolumeSize(vpc_, nx_, ny_, nz_);
        vpSetVoxelSize(vpc_, sizeof(VpVoxel), 2, 1, 1);
        vpSetVoxelField(vpc_, 0, 2, offsetof(VpVoxel, index), 255);
        vpSetVoxelField(vpc_, 1, 1, offsetof(VpVoxel, scalar), 255);
        vpSetRawVoxels(vpc_, vox_.data(), int(vox_.size() * sizeof(VpVoxel)), sizeof(VpVoxel),
                       nx_ * int(sizeof(VpVoxel)), nx_ * ny_ * int(sizeof(VpVoxel)));
        vpSetClassifierTable(vpc_, 0, 1, opacity_, sizeof opacity_);
        vpSetLookupShader(vpc_, 3, 1, 0, colors_, sizeof colors_, 0, nullptr, 0);
        vpSetd(vpc_, VP_MAX_RAY_OPACITY, max_ray_opacity);
    }
    // An 8-bit one-channel volume as it is (the TF over the mapped range [0, 1]).
    VolPack(const Volume& v, const TransferFunction& tf, double max_ray_opacity)
        : VolPack(reinterpret_cast<const std::uint8_t*>(v.frames[0].data()), v.spec.dims, v.spec.spacing, tf,
                  max_ray_opacity) {}
    ~VolPack() { vpDestroyContext(vpc_); }
    VolPack(const VolPack&) = delete;
    VolPack& operator=(const VolPack&) = delete;

    // Classification (run-length encoded, three axis copies): VolPack's preprocessing.
    bool classify() { return check(vpClassifyVolume(vpc_)); }

    bool render(double az_deg, double el_deg, int W) {
        const double az = az_deg * M_PI / 180, el = el_deg * M_PI / 180;
        const double d[3] = {std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el)};
        const double r[3] = {std::cos(az), 0, -std::sin(az)};
        const double u[3] = {-std::sin(el) * std::sin(az), std::cos(el), -std::sin(el) * std::cos(az)};
        // Model: voxel i at (i - (n-1)/2)/L (VolPack puts it at (i - n/2)/L), each
        // axis scaled by its spacing over the smallest (1 unit = L smallest spacings).
        const double s0 = std::min({spacing_[0], spacing_[1], spacing_[2]});
        vpCurrentMatrix(vpc_, VP_MODEL);
        vpIdentityMatrix(vpc_);
        if (spacing_[0] != s0 || spacing_[1] != s0 || spacing_[2] != s0)
            vpScale(vpc_, spacing_[0] / s0, spacing_[1] / s0, spacing_[2] / s0);
        vpTranslate(vpc_, 0.5 / L_, 0.5 / L_, 0.5 / L_);
        // View: rows (r, -u, -d), VolPack's identity view looks from -z with y down.
        vpMatrix4 m = {{r[0], r[1], r[2], 0}, {-u[0], -u[1], -u[2], 0}, {-d[0], -d[1], -d[2], 0}, {0, 0, 0, 1}};
        vpCurrentMatrix(vpc_, VP_VIEW);
        vpSetMatrix(vpc_, m);
        // Window: S = half the voxel-centre box diagonal, shifted by half a pixel.
        double S2 = 0;
        for (int a = 0; a < 3; ++a) {
            const double e = (double(a == 0 ? nx_ : a == 1 ? ny_ : nz_) - 1) * spacing_[a] / s0;
            S2 += e * e;
        }
        const double w = 0.5 * std::sqrt(S2) / L_, h = w / W;
        vpCurrentMatrix(vpc_, VP_PROJECT);
        vpIdentityMatrix(vpc_);
        vpWindow(vpc_, VP_PARALLEL, -w + h, w + h, -w + h, w + h, -2, 2);
        img_.resize(std::size_t(W) * W * 4);
        vpSetImage(vpc_, img_.data(), W, W, W * 4, VP_RGBA);
        return check(vpRenderClassifiedVolume(vpc_));
    }

    // The last image as premultiplied float RGBA (outside the timed render:
    // VolPack's own output is 8-bit).
    void image(int W, render::Image& out) const {
        out.width = out.height = W;
        out.rgba.resize(img_.size());
        for (std::size_t i = 0; i < img_.size(); ++i) out.rgba[i] = img_[i] / 255.0f;
    }

private:
    bool check(vpResult r) {
        if (r == VP_OK) return true;
        std::fprintf(stderr, "VolPack: %s\n", vpGetErrorString(vpGetError(vpc_)));
        return false;
    }
    vpContext* vpc_ = nullptr;
    int nx_ = 0, ny_ = 0, nz_ = 0, L_ = 1;
    std::array<double, 3> spacing_{1, 1, 1};
    std::vector<VpVoxel> vox_;
    float opacity_[256];
    float colors_[256 * 3];
    std::vector<unsigned char> img_;
};

}  // namespace volio::bench
