// The mode table (volio/render_modes.h): every mode in it once, found by the
// names the CLI spells, with its exact twin; and the one check of options.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "render_test_util.h"
#include "volio/render.h"
#include "volio/render_modes.h"
#include "volio/test_volumes.h"

namespace volio::render {
namespace {

constexpr Mode kAll[] = {Mode::reference,     Mode::shearwarp,      Mode::preintegrated, Mode::mip,
                         Mode::reference_mip, Mode::texture,        Mode::texture_preint, Mode::texture_mip};

TEST(RenderModes, EveryModeHasOneEntryFoundByItsNames) {
    EXPECT_EQ(modes().size(), std::size(kAll));
    std::set<std::string> names;
    for (Mode m : kAll) {
        const ModeInfo& info = mode_info(m);
        EXPECT_EQ(info.mode, m);
        EXPECT_TRUE(names.insert(std::string(info.name)).second) << info.name;
        ASSERT_NE(find_mode(info.name), nullptr);
        EXPECT_EQ(find_mode(info.name)->mode, m);
        if (!info.alias.empty()) {
            ASSERT_NE(find_mode(info.alias), nullptr) << info.alias;
            EXPECT_EQ(find_mode(info.alias)->mode, m);
        }
    }
    EXPECT_EQ(find_mode("preintegrated")->mode, Mode::preintegrated);
    EXPECT_EQ(find_mode("fast"), nullptr);
    EXPECT_EQ(find_mode(""), nullptr);
    EXPECT_EQ(mode_list(),
              "shearwarp, preint (pre-integrated), mip, reference (exact, slow), reference-mip, "
              "texture (OpenGL slices), texture-preint or texture-mip");
}

TEST(RenderModes, EachApproximationNamesAnExactTwinThatDrawsTheSameProjections) {
    EXPECT_EQ(mode_info(Mode::shearwarp).exact, Mode::reference);
    EXPECT_EQ(mode_info(Mode::preintegrated).exact, Mode::reference);
    EXPECT_EQ(mode_info(Mode::mip).exact, Mode::reference_mip);
    for (const ModeInfo& m : modes()) {
        if (!m.exact) continue;
        const ModeInfo& twin = mode_info(*m.exact);
        EXPECT_FALSE(twin.exact) << twin.name << " is exact";
        EXPECT_TRUE(!m.orthographic || twin.orthographic) << m.name;
        EXPECT_TRUE(!m.perspective || twin.perspective) << m.name;
    }
    // What a mode builds: the shear-warps their stacks, the reference its fine table.
    EXPECT_TRUE(mode_info(Mode::shearwarp).needs.classified_stacks);
    EXPECT_TRUE(mode_info(Mode::preintegrated).needs.preint_table);
    EXPECT_TRUE(mode_info(Mode::mip).needs.scalar_stacks);
    EXPECT_TRUE(mode_info(Mode::reference).needs.fine_table);
    // OpenGL: the texture modes alone (the GL plugin).
    for (const ModeInfo& m : modes())
        EXPECT_EQ(m.needs.gl_context, m.name.starts_with("texture")) << m.name;
}

Spec channels_spec(std::uint32_t n) {
    Spec s;
    s.dims = {4, 4, 4};
    s.set_channels(n);
    return s;
}

TEST(RenderModes, CheckOptionsRefusesWhatNoModeCanDraw) {
    const Spec s = channels_spec(1);
    Options o;
    EXPECT_TRUE(check_options(s, o).ok());
    auto refused = [&](Options bad, const std::string& words) {
        const Status st = check_options(s, bad);
        ASSERT_FALSE(st.ok()) << words;
        EXPECT_EQ(st.error().code, Errc::usage);
        EXPECT_NE(st.error().message.find(words), std::string::npos) << st.error().message;
    };
    Options a = o;
    a.width = 0;
    refused(a, "image size 0x256");
    a = o;
    a.camera.azimuth_deg = std::nan("");
    refused(a, "finite angles");
    a = o;
    a.camera.distance = 10;
    a.camera.fov_deg = 180;
    refused(a, "field of view");
    a = o;
    a.clip = ClipPlane{{0, 0, 0}, 1, false};
    refused(a, "non-zero normal");
    a = o;
    a.probe = Probe{{0, 0, 0}, {1, HUGE_VAL, 1}};
    refused(a, "probe box");
    a = o;
    a.channel = 1;
    refused(a, "channel 1: the volume has 1 channel(s)");
    a = o;
    a.mode = static_cast<Mode>(99);
    refused(a, "unknown render mode");
}

// The data model allows 256 channels: a channel past the fourth is drawn
// (the CLI refused channels above 3 before the check was the renderer's).
TEST(RenderModes, AChannelPastTheFourthIsDrawn) {
    const Spec s = channels_spec(6);
    EXPECT_TRUE(check_channel(s, 5).ok());
    EXPECT_FALSE(check_channel(s, 6).ok());
    Volume v = Volume::allocate(s);
    auto p = v.samples<std::uint8_t>(0);
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = i % 6 == 5 ? 200 : 0;  // only channel 5 holds data
    Renderer r(v);
    Options o = test::view(Mode::shearwarp, 0, 0, 8, marschner_lobb_tf());
    for (unsigned ch : {0u, 5u}) {
        o.channel = ch;
        o.tf = TransferFunction{};
        o.tf.widgets.push_back({"ramp", Ramp{0.7f, 0.2f, true, 1.0f}});  // opaque above 0.8
        auto img = r.render(o);
        ASSERT_TRUE(img.ok()) << img.error().to_string();
        EXPECT_EQ(test::mean_alpha(*img) > 0, ch == 5) << ch;
    }
    o.channel = 6;
    EXPECT_FALSE(r.render(o).ok());
}

}  // namespace
}  // namespace volio::render
