// Writers say what of a volume they will not store.
#include <gtest/gtest.h>

#include "volio/format.h"

namespace {

using namespace volio;

std::vector<std::string> drops_of(std::string_view format, const Spec& s) {
    return find_format(format)->make_writer()->drops(s);
}

Spec rich() {
    Spec s;
    s.dims = {4, 4, 4};
    s.spacing = {0.5, 1, 1};
    s.position = {1, 2, 3};
    s.frame_duration = 0.25;
    s.channels[0].name = "density";
    s.transfer_functions.resize(2);
    s.icon.size = 8;
    s.rescale = Rescale{2.0, -1024.0};
    s.metadata = {{"a", "b"}};
    return s;
}

TEST(Drops, DefaultsLoseNothing) {
    Spec s;
    s.dims = {4, 4, 4};
    EXPECT_TRUE(drops_of("rvf", s).empty());
    EXPECT_TRUE(drops_of("avf", s).empty());
    EXPECT_TRUE(unkept(s, 0).empty());
}

TEST(Drops, RvfKeepsNoMetadata) {
    EXPECT_EQ(drops_of("rvf", rich()),
              (std::vector<std::string>{"spacing", "position", "time-step duration", "channel names",
                                        "transfer functions (2)", "icon", "rescale slope/intercept",
                                        "metadata (1 entries)"}));
}

TEST(Drops, AvfKeepsGeometryAndTime) {
    EXPECT_EQ(drops_of("avf", rich()),
              (std::vector<std::string>{"channel names", "transfer functions (2)", "icon",
                                        "rescale slope/intercept", "metadata (1 entries)"}));
    Spec two = rich();
    two.set_channels(2);
    two.channels[1].mapped = Range{0, 4};
    auto d = drops_of("avf", two);
    EXPECT_EQ(d.back(), "per-channel ranges (AVF keeps channel 0's for all)");
}

TEST(Drops, UnkeptHonoursEachFlag) {
    Spec s = rich();
    EXPECT_TRUE(unkept(s, keeps_everything).empty());
    auto d = unkept(s, keeps_everything & ~keeps_icon);
    EXPECT_EQ(d, (std::vector<std::string>{"icon"}));
    s.window = Window{40, 400};
    EXPECT_EQ(unkept(s, keeps_everything & ~keeps_window), (std::vector<std::string>{"display window"}));
}

}  // namespace

namespace {

TEST(Drops, XvfFlavours) {
    using namespace volio;
    Spec s = rich();
    s.orientation = {0, 1, 0, 1, 0, 0, 0, 0, 1};
    auto binary = find_format("xvf")->make_writer();
    EXPECT_TRUE(binary->drops(s).empty());
    auto text = find_format("xvf")->make_writer();
    ASSERT_TRUE(text->configure({{"flavor", "virvo"}}).ok());
    EXPECT_EQ(text->drops(s),
              (std::vector<std::string>{"orientation", "rescale slope/intercept", "metadata (1 entries)"}));
}

}  // namespace
