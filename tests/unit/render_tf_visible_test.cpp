// Every preset and the histogram TF give a visible image on every volume of the
// shared corpus (spec/TF.md §5): thumbnail-sized renders of one time step, in
// the compositing shear-warp and in MIP. Visible: at least 1 % of the pixels lit
// (render::shows_something) and a brightest pixel of luminance >= 0.1. Volumes
// with content only: at least 1 % of the samples differ from the most common value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"
#include "volio/ops.h"
#include "volio/render.h"
#include "volio/tf_auto.h"

namespace {

namespace fs = std::filesystem;
using namespace volio;

constexpr double kMinBrightest = 0.1;
constexpr int kSize = 32;

// Files and folders (DICOM series) of the corpus that open as a volume with
// three sides of more than one voxel (2-D images are another matter: issue 12 item 5).
struct Candidate {
    fs::path path;
    Volume volume;
};

// Frame 0's channel `c` holds at least 1 % of samples other than its most
// common value: there is something to show (Virvo's rt_ramp16_from_avf.xvf is
// one voxel of 108 in 30,720 zeros).
bool has_content(const Volume& v, std::uint32_t c = 0) {
    auto d = convert_type(v, SampleType::f64);
    if (!d) return false;
    const auto s = d->samples<double>(0);
    const std::size_t nch = v.spec.channels.size();
    std::map<double, std::size_t> count;
    for (std::size_t i = c; i < s.size(); i += nch) ++count[s[i]];
    std::size_t most = 0;
    for (const auto& [value, n] : count) most = std::max(most, n);
    return (s.size() / nch - most) * 100 >= s.size() / nch;
}

std::vector<Candidate> corpus_volumes(std::vector<std::string>& skipped) {
    std::vector<Candidate> out;
    std::set<fs::path> seen;
    std::vector<fs::path> paths;
    for (const auto& e : fs::recursive_directory_iterator(volio::test::corpus_dir())) paths.push_back(e.path());
    std::sort(paths.begin(), paths.end());
    for (const fs::path& p : paths) {
        const std::string ext = p.extension().string();
        if (ext == ".md") continue;
        auto ov = volio::open(p.string());
        if (!ov) {
            if (fs::is_regular_file(p)) skipped.push_back(p.string() + ": " + ov.error().to_string());
            continue;
        }
        if (ov->spec.dims[0] < 2 || ov->spec.dims[1] < 2 || ov->spec.dims[2] < 2) continue;  // 2-D
        auto v = ov->read_frames(0, 1);
        if (!v) {
            skipped.push_back(p.string() + ": " + v.error().to_string());
            continue;
        }
        if (!has_content(*v)) {
            skipped.push_back(p.string() + ": under 1 % of its samples differ from the most common value");
            continue;
        }
        out.push_back({p, std::move(*v)});
    }
    return out;
}

std::string describe(const render::ImageContent& c) {
    return "lit " + std::to_string(100 * c.lit_fraction) + " %, brightest " + std::to_string(c.max_luminance);
}

TEST(TfVisible, EveryPresetAndAutoOnTheCorpus) {
    VOLIO_REQUIRE_CORPUS();
    std::vector<std::string> skipped;
    const std::vector<Candidate> volumes = corpus_volumes(skipped);
    ASSERT_GE(volumes.size(), 40u) << "the corpus has more volumes than that";
    for (const std::string& s : skipped) std::cout << "[ skipped  ] " << s << "\n";
    int checked = 0;
    for (const Candidate& c : volumes) {
        const Volume& v = c.volume;
        std::vector<TransferFunction> tfs{default_transfer_function(v)};
        for (std::string_view name : tf_preset_names()) tfs.push_back(*tf_preset(name, preset_range(v), auto_opacity(v.spec)));
        render::Renderer r(v);
        for (const TransferFunction& tf : tfs)
            for (render::Mode mode : {render::Mode::shearwarp, render::Mode::mip}) {
                render::Options o;
                o.mode = mode;
                o.width = o.height = kSize;
                o.camera.azimuth_deg = 30;
                o.camera.elevation_deg = 20;
                o.tf = tf;
                auto img = r.render(o);
                ASSERT_TRUE(img.ok()) << c.path << ": " << img.error().to_string();
                const render::ImageContent content = render::image_content(*img);
                EXPECT_TRUE(render::shows_something(content) && content.max_luminance >= kMinBrightest)
                    << c.path << ", tf " << tf.name << (mode == render::Mode::mip ? ", mip" : ", shearwarp")
                    << ": " << describe(content);
                ++checked;
            }
    }
    EXPECT_EQ(checked, static_cast<int>(volumes.size()) * 10);
}

// MIP shows the TF's most opaque value at full intensity (spec/render.md 2.4):
// the grey preset's opacity of 0.1 per d0 no longer dims every pixel to a tenth.
TEST(TfVisible, MipAtFullBrightness) {
    Spec s;
    s.dims = {9, 9, 9};
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint8_t>(0);
    std::fill(p.begin(), p.end(), 0);
    for (std::size_t z = 3; z < 6; ++z)
        for (std::size_t y = 3; y < 6; ++y)
            for (std::size_t x = 3; x < 6; ++x) p[(z * 9 + y) * 9 + x] = 255;
    const TransferFunction grey = *tf_preset("grey", Range{0, 1});
    render::Renderer r(v);
    for (render::Mode mode : {render::Mode::mip, render::Mode::reference_mip}) {
        render::Options o;
        o.mode = mode;
        o.width = o.height = 33;
        o.tf = grey;
        auto img = r.render(o);
        ASSERT_TRUE(img.ok()) << img.error().to_string();
        const float* centre = img->pixel(16, 16);
        for (int c = 0; c < 4; ++c) EXPECT_NEAR(centre[c], 1.0f, 1e-4f) << "component " << c;
        // A ray that meets only zeros shows nothing (the ramp is 0 there).
        const float* corner = img->pixel(1, 1);
        EXPECT_EQ(corner[3], 0.0f);
    }
    // Half the maximum value: half the brightness (the ramp's shape sets it).
    std::replace(p.begin(), p.end(), std::uint8_t{255}, std::uint8_t{51});
    render::Renderer half(v);
    render::Options o;
    o.mode = render::Mode::mip;
    o.width = o.height = 33;
    o.tf = grey;
    auto img = half.render(o);
    ASSERT_TRUE(img.ok());
    EXPECT_NEAR(img->pixel(16, 16)[0], 0.2f, 1e-3f);
}

// Integers wider than 8 bits are classified over their data: a dose grid that
// fills 10^-4 of uint32's range renders as its 8-bit quantisation does.
TEST(TfVisible, WideIntegersRenderOverTheirData) {
    Spec s;
    s.dims = {10, 10, 15};
    s.type = SampleType::u32;
    s.spacing = {10, 10, 5};
    s.reset_ranges();
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint32_t>(0);
    for (std::size_t z = 0; z < 15; ++z)
        for (std::size_t y = 0; y < 10; ++y)
            for (std::size_t x = 0; x < 10; ++x) {
                const double r2 = (x - 4.5) * (x - 4.5) + (y - 4.5) * (y - 4.5) + (z - 7.0) * (z - 7.0);
                p[(z * 10 + y) * 10 + x] = static_cast<std::uint32_t>(795000 + 459000 * std::exp(-r2 / 20));
            }
    auto q = convert_type(v, SampleType::u8);
    ASSERT_TRUE(q.ok());
    const TransferFunction tf = default_transfer_function(v);
    render::Renderer rv(v), rq(*q);
    render::Options o;
    o.width = o.height = 64;
    o.camera.azimuth_deg = 30;
    o.camera.elevation_deg = 20;
    o.tf = tf;
    for (render::Mode mode : {render::Mode::shearwarp, render::Mode::mip}) {
        o.mode = mode;
        auto a = rv.render(o);
        auto b = rq.render(o);
        ASSERT_TRUE(a.ok() && b.ok());
        const render::ImageContent c = render::image_content(*a);
        EXPECT_TRUE(render::shows_something(c)) << describe(c);
        EXPECT_GE(c.max_luminance, kMinBrightest) << describe(c);
        EXPECT_GE(render::psnr(*a, *b), 40.0);
    }
}

// A lookup-table TF stays over the channel's whole mapped range when t spans
// a wide integer's data: uint16 samples 1000..3000 are all at the table's
// transparent start, and render nothing.
TEST(TfVisible, TableTfStaysOverTheMappedRange) {
    Spec s;
    s.dims = {8, 8, 8};
    s.type = SampleType::u16;
    s.reset_ranges();
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint16_t>(0);
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint16_t>(1000 + (i * 37) % 2001);
    TransferFunction table;
    table.table.assign(4 * 256, 255);
    for (std::size_t i = 0; i < 128; ++i) table.table[4 * i + 3] = 0;  // transparent below 0.5
    render::Renderer r(v);
    for (render::Mode mode : {render::Mode::shearwarp, render::Mode::preintegrated, render::Mode::mip,
                              render::Mode::reference}) {
        render::Options o;
        o.mode = mode;
        o.width = o.height = 16;
        o.tf = table;
        auto img = r.render(o);
        ASSERT_TRUE(img.ok());
        EXPECT_EQ(render::image_content(*img).max_luminance, 0.0) << static_cast<int>(mode);
    }
}

}  // namespace
