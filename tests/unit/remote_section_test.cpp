// Sections composited apart are the intermediate image composited whole, and
// its warp is the local renderer's image, bit for bit (spec/remote.md §4):
// every remote mode, orthographic and perspective, with a clip plane and a
// probe, over the split of 1, 2 and 4 ranks.
#include <gtest/gtest.h>

#include <cstring>

#include "remote/section.h"
#include "volio/test_volumes.h"

namespace volio::render::remote {
namespace {

struct Case {
    const char* name;
    Mode mode;
    bool persp;
    bool clip;
};

Options options_for(const Case& c) {
    Options o;
    o.mode = c.mode;
    o.width = 40;
    o.height = 32;
    o.tf = c.mode == Mode::preintegrated ? steep_tf() : marschner_lobb_tf();
    o.camera.azimuth_deg = 27;
    o.camera.elevation_deg = -14;
    o.threads = 2;
    if (c.persp) o.camera.distance = 60;
    if (c.clip) o.clip = ClipPlane{{0.3, 0.4, 0.866}, 0.1, false};
    return o;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(RemoteSections, SectionsAssembleToTheLocalImageBitForBit) {
    const Volume v = marschner_lobb(20);
    const Case cases[] = {{"shearwarp", Mode::shearwarp, false, false}, {"preint", Mode::preintegrated, false, false},
                          {"mip", Mode::mip, false, false},             {"shearwarp clip", Mode::shearwarp, false, true},
                          {"persp shearwarp", Mode::shearwarp, true, false}, {"persp preint", Mode::preintegrated, true, false},
                          {"persp mip", Mode::mip, true, true}};
    Renderer local(v);
    SectionRenderer whole(v), part(v);
    for (const Case& c : cases) {
        const Options o = options_for(c);
        auto want = local.render(o);
        ASSERT_TRUE(want) << c.name << ": " << want.error().to_string();
        auto s = whole.composite(o, {});
        ASSERT_TRUE(s) << c.name;
        ASSERT_FALSE(s->blank) << c.name;
        const Intermediate full = whole.intermediate();
        ASSERT_GT(full.h, 8) << c.name;
        Image img;
        img.width = o.width;
        img.height = o.height;
        warp_frame(full, *s, o.threads, img);
        EXPECT_TRUE(same_bits(img.rgba, want->rgba)) << c.name << ": the remote warp differs from the local image";
        EXPECT_GT(image_content(img).lit_fraction, 0.02) << c.name;  // not blank
        for (int ranks : {2, 4}) {
            Intermediate assembled;
            assembled.w = full.w;
            assembled.h = full.h;
            assembled.rgba.assign(full.rgba.size(), -1.0f);
            for (int r = 0; r < ranks; ++r) {
                auto p = part.composite(o, [&](int h) { return section_of(h, r, ranks, 0.5); });
                ASSERT_TRUE(p) << c.name;
                const Intermediate& im = part.intermediate();
                ASSERT_EQ(im.w, full.w);
                ASSERT_EQ(im.h, full.h);
                EXPECT_EQ(p->rows.first, section_of(full.h, r, ranks, 0.5).first);
                const std::size_t row = static_cast<std::size_t>(im.w) * 4;
                std::copy(im.rgba.begin() + static_cast<std::ptrdiff_t>(p->rows.first * row),
                          im.rgba.begin() + static_cast<std::ptrdiff_t>(p->rows.end * row),
                          assembled.rgba.begin() + static_cast<std::ptrdiff_t>(p->rows.first * row));
                // Rows outside the section stay zero.
                for (int y = 0; y < im.h; ++y) {
                    if (y >= p->rows.first && y < p->rows.end) continue;
                    for (std::size_t i = 0; i < row; ++i) {
                        ASSERT_EQ(im.rgba[y * row + i], 0.0f) << c.name << " row " << y;
                    }
                }
            }
            EXPECT_TRUE(same_bits(assembled.rgba, full.rgba)) << c.name << ", " << ranks << " sections";
        }
    }
}

TEST(RemoteSections, WhatIsNotDrawnRemotelyIsAUsageError) {
    const Volume v = marschner_lobb(8);
    Options o;
    o.tf = marschner_lobb_tf();
    o.mode = Mode::reference;
    auto r = check_remote_options(v.spec, o);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::usage);
    EXPECT_NE(r.error().message.find("not drawn remotely"), std::string::npos);
    o.mode = Mode::shearwarp;
    o.clip = ClipPlane{{0, 0, 1}, 0, true};
    auto c = check_remote_options(v.spec, o);
    ASSERT_FALSE(c);
    EXPECT_NE(c.error().message.find("--clip-opaque"), std::string::npos);
    o.clip.reset();
    EXPECT_TRUE(check_remote_options(v.spec, o));
}

}  // namespace
}  // namespace volio::render::remote
