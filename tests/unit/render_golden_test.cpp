// The renderer's images, bit for bit: a hash of every image of a grid of
// modes x projections x views x volumes (sample types, channel counts, a 2-D
// volume, anisotropic spacing) with the clip plane, the probe and the options
// that change a mode's path, compared with tests/unit/render_golden_hashes.txt.
// A restructuring of render/ must keep every line; a deliberate change of the
// numerics rewrites the file: VOLIO_RENDER_GOLDEN=write ./volio_tests
// --gtest_filter='RenderGolden.*' (and says why in its commit).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "render_test_util.h"
#include "volio/render.h"
#include "volio/test_volumes.h"

namespace volio::render {
namespace {

const char* golden_path() { return VOLIO_SAMPLES_DIR "/../tests/unit/render_golden_hashes.txt"; }

// FNV-1a.
void mix(std::uint64_t& h, const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
}
constexpr std::uint64_t kFnvBasis = 1469598103934665603ull;
// The image's size and float bits.
std::uint64_t image_hash(const Image& img) {
    std::uint64_t h = kFnvBasis;
    mix(h, &img.width, sizeof img.width);
    mix(h, &img.height, sizeof img.height);
    mix(h, img.rgba.data(), img.rgba.size() * sizeof(float));
    return h;
}

// `channels` channels of type `type` (u8, u16 or f32): channel i is the
// Marschner-Lobb signal with its values shifted by i / 8 (wrapped), so the
// channels differ and a 3- or 4-channel volume has a data colour.
Volume multi_channel(std::uint32_t n, std::uint32_t channels, SampleType type) {
    const Volume ml = marschner_lobb(n, 6, 0.25, SampleType::f32);
    Spec s = ml.spec;
    s.type = type;
    s.set_channels(channels);
    s.reset_ranges();
    if (is_float(type))
        for (auto& c : s.channels) c.range = {0.0, 1.0};
    Volume v = Volume::allocate(s);
    const auto src = ml.samples<float>(0);
    const double top = type == SampleType::u8 ? 255 : 65535;
    for (std::size_t i = 0; i < src.size(); ++i)
        for (std::uint32_t c = 0; c < channels; ++c) {
            double x = src[i] + c / 8.0;
            if (x > 1) x -= 1;
            const std::size_t at = i * channels + c;
            if (type == SampleType::u8)
                v.samples<std::uint8_t>(0)[at] = static_cast<std::uint8_t>(std::lround(x * top));
            else if (type == SampleType::u16)
                v.samples<std::uint16_t>(0)[at] = static_cast<std::uint16_t>(std::lround(x * top));
            else
                v.samples<float>(0)[at] = static_cast<float>(x);
        }
    return v;
}

struct Case {
    std::string name;
    Volume volume;
    TransferFunction tf;
};

std::vector<Case> cases() {
    std::vector<Case> c;
    c.push_back({"ml20-u8", marschner_lobb(20), marschner_lobb_tf()});
    c.push_back({"ml18-u16", marschner_lobb(18, 6, 0.25, SampleType::u16), steep_tf()});
    c.push_back({"blob16-f32", gaussian_blob(16, SampleType::f32), blob_tf()});
    {
        Volume v = marschner_lobb(16, 6, 0.25, SampleType::i16);
        v.spec.spacing = {1.0, 0.6, 1.7};  // anisotropic: the principal axis is not the largest component
        c.push_back({"ml16-i16-aniso", std::move(v), marschner_lobb_tf()});
    }
    c.push_back({"ml14-2ch-u8", multi_channel(14, 2, SampleType::u8), marschner_lobb_tf()});
    c.push_back({"ml14-3ch-u16", multi_channel(14, 3, SampleType::u16), marschner_lobb_tf()});
    c.push_back({"ml14-4ch-f32", multi_channel(14, 4, SampleType::f32), marschner_lobb_tf()});
    {
        Volume ml = marschner_lobb(20);  // a 2-D volume: the sheet path
        Spec s = ml.spec;
        s.dims = {20, 20, 1};
        Volume v = Volume::allocate(s);
        std::memcpy(v.frames[0].data(), ml.frames[0].data() + 10 * 20 * 20, 20 * 20);
        c.push_back({"ml20-sheet", std::move(v), marschner_lobb_tf()});
    }
    return c;
}

struct ModeName {
    Mode mode;
    const char* name;
};
constexpr ModeName kModes[] = {{Mode::shearwarp, "shearwarp"},
                               {Mode::preintegrated, "preint"},
                               {Mode::mip, "mip"},
                               {Mode::reference, "reference"},
                               {Mode::reference_mip, "reference-mip"}};

struct ViewCase {
    const char* name;
    double az, el, roll;
};
constexpr ViewCase kViews[] = {{"0,0", 0, 0, 0},     {"30,20", 30, 20, 0},     {"44,0", 44, 0, 0},
                               {"46,0", 46, 0, 0},   {"135,-40,15", 135, -40, 15}, {"200,70", 200, 70, 0}};

// What a variant changes of the options; each a path of its own in some mode.
struct Variant {
    const char* name;
    void (*apply)(Options&);
};
const Variant kVariants[] = {
    {"plain", [](Options&) {}},
    {"clip", [](Options& o) { o.clip = ClipPlane{{0.3, -0.2, 1.0}, 0.5, false}; }},
    {"clip-opaque", [](Options& o) { o.clip = ClipPlane{{-1.0, 0.4, 0.2}, -1.0, true}; }},
    {"probe", [](Options& o) { o.probe = Probe{{-4, -3, -5}, {3, 5, 2}}; }},
    {"q2-noert-noskip", [](Options& o) {
         o.quality = 2;
         o.ert_threshold = 1;
         o.empty_space_skipping = false;
     }},
    {"q0.5-nearest", [](Options& o) {
         o.quality = 0.5;
         o.preint_bilinear = false;
     }},
};

struct Projection {
    const char* name;
    std::optional<double> distance;
    double fov;
};
const Projection kProjections[] = {{"ortho", std::nullopt, 30}, {"persp", 40.0, 35}, {"persp-inside", 4.0, 70}};

// key -> hash of every image of the grid. Views beyond the first two run with
// the plain options only, and the reference modes with the first two views at
// a coarse step: the grid stays a few seconds.
std::map<std::string, std::string> render_grid() {
    std::map<std::string, std::string> out;
    for (const Case& c : cases()) {
        Renderer r(c.volume);
        for (const ModeName& m : kModes)
            for (const Projection& p : kProjections)
                for (std::size_t vi = 0; vi < std::size(kViews); ++vi)
                    for (std::size_t xi = 0; xi < std::size(kVariants); ++xi) {
                        const bool reference = m.mode == Mode::reference || m.mode == Mode::reference_mip;
                        if (reference && vi >= 2) continue;
                        if (vi >= 2 && xi > 0) continue;
                        // MIP under a ramp: the peak TFs hide the maxima (Marschner-Lobb's is 1).
                        const bool mip = m.mode == Mode::mip || m.mode == Mode::reference_mip;
                        Options o = test::view(m.mode, kViews[vi].az, kViews[vi].el, 0, mip ? blob_tf() : c.tf);
                        o.reference_step = 0.25;  // the same path as 1/32, 8 times fewer samples
                        o.width = 40;
                        o.height = 32;
                        o.camera.roll_deg = kViews[vi].roll;
                        o.camera.distance = p.distance;
                        o.camera.fov_deg = p.fov;
                        o.threads = 2;
                        if (c.volume.spec.channels.size() > 1) o.channel = 1;
                        kVariants[xi].apply(o);
                        const std::string key = c.name + " " + m.name + " " + p.name + " " + kViews[vi].name + " " +
                                                kVariants[xi].name;
                        auto img = r.render(o);
                        std::ostringstream h;
                        if (!img) {
                            std::uint64_t e = kFnvBasis;
                            mix(e, img.error().message.data(), img.error().message.size());
                            h << "error-" << std::hex << e;
                        } else {
                            h << std::hex << image_hash(*img);
                        }
                        out[key] = h.str();
                    }
    }
    return out;
}

std::map<std::string, std::string> read_golden(const char* path) {
    std::map<std::string, std::string> g;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        const auto tab = line.rfind(' ');
        g[line.substr(0, tab)] = line.substr(tab + 1);
    }
    return g;
}

TEST(RenderGolden, EveryImageOfTheGridIsBitIdenticalToTheRecordedOne) {
#if !defined(__x86_64__)
    GTEST_SKIP() << "the hashes are of x86-64's SSE2 arithmetic";
#endif
    const auto now = render_grid();
    if (const char* w = std::getenv("VOLIO_RENDER_GOLDEN"); w && std::string(w) == "write") {
        std::ofstream f(golden_path());
        f << "# tests/unit/render_golden_test.cpp: FNV-1a of each image's float bits (x86-64).\n"
             "# volume mode projection view variant hash\n";
        for (const auto& [k, v] : now) f << k << " " << v << "\n";
        GTEST_SKIP() << "wrote " << now.size() << " hashes to " << golden_path();
    }
    const auto golden = read_golden(golden_path());
    ASSERT_FALSE(golden.empty()) << golden_path() << " is missing or empty";
    EXPECT_EQ(golden.size(), now.size());
    int differ = 0;
    for (const auto& [k, v] : now) {
        const auto it = golden.find(k);
        if (it == golden.end()) {
            ADD_FAILURE() << "not in the golden file: " << k;
        } else if (it->second != v) {
            if (++differ <= 20) ADD_FAILURE() << k << ": " << v << ", recorded " << it->second;
        }
    }
    EXPECT_EQ(differ, 0) << "images differ from the recorded ones";
}

}  // namespace
}  // namespace volio::render
