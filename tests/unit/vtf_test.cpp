// Virvo widget lines (tf/virvo_widgets.h) and .vtf files (volio/tf_io.h):
// every widget kind onto the model per spec/TF.md §4, both TF_CUSTOM field
// orders, the volio comment lines, exact float round trips.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "test_support.h"
#include "tf/virvo_widgets.h"
#include "tf/vtf.h"
#include "volio/tf_io.h"

namespace {

using namespace volio;
using volio::test::TempDir;

TransferFunction parse_one(const std::string& text) {
    auto r = parse_vtf(text, "t.vtf");
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().to_string());
    if (!r.ok() || r->empty()) return {};
    EXPECT_EQ(r->size(), 1u);
    return r->front();
}

std::string error_of(const std::string& text) {
    auto r = parse_vtf(text, "t.vtf");
    EXPECT_FALSE(r.ok());
    return r.ok() ? "" : r.error().to_string();
}

// Every line that is not a comment (what Virvo sees).
std::string without_comments(const std::string& text) {
    std::string out, line;
    for (char c : text) {
        line += c;
        if (c == '\n') {
            if (line[0] != '#') out += line;
            line.clear();
        }
    }
    return out;
}

// A TF with every widget kind and parameters that are not round decimals.
TransferFunction every_kind(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    TransferFunction tf;
    tf.interpolation = seed % 2 ? ColorSpace::hsv : ColorSpace::rgb;
    tf.discrete_colors = seed % 3;
    for (int i = 0; i < 3; ++i) tf.colors.push_back({u(rng), Rgb{u(rng), u(rng), u(rng)}});
    tf.widgets.push_back({"tissue", Peak{u(rng), u(rng) * 0.1f, u(rng) * 0.5f + 0.1f, u(rng), Rgb{u(rng), u(rng), u(rng)}}});
    tf.widgets.push_back({"", Peak{u(rng), 0.0f, u(rng), u(rng), std::nullopt}});
    tf.widgets.push_back({"up", Ramp{u(rng), u(rng), true, u(rng)}});
    tf.widgets.push_back({"down", Ramp{u(rng), u(rng), false, u(rng)}});
    // A bell whose peak Virvo's opacity field expresses, and one it cannot (narrow, arbitrary).
    const float w = u(rng) * 0.3f + 0.05f;
    tf.widgets.push_back({"bone", Bell{u(rng), w, virvo_bell_peak(u(rng), w), Rgb{u(rng), u(rng), u(rng)}}});
    tf.widgets.push_back({"thin", Bell{u(rng), 0.001f + u(rng) * 0.001f, u(rng) * 3.0f, std::nullopt}});
    tf.widgets.push_back({"gap", Blank{u(rng), u(rng) * 0.1f}});
    Custom c;
    c.pos = u(rng);
    c.width = u(rng) + 0.1f;
    for (int i = 0; i < 5; ++i) c.points.push_back({-c.width / 2 + c.width * static_cast<float>(i) / 4.0f, u(rng)});
    tf.widgets.push_back({"free", c});
    Custom centred;  // at Virvo's fixed 0.5, no hint needed
    centred.width = 0.25f;
    centred.points = {{-0.1f, 0.3f}, {0.05f, 0.9f}};
    tf.widgets.push_back({"", centred});
    return tf;
}

// --- widget lines -----------------------------------------------------------

TEST(VirvoWidget, EveryKindOntoTheModel) {
    const TransferFunction tf = parse_one(
        "TF_COLOR c0 0.25 0.5 0.5 0 0.5 1\n"
        "TF_PYRAMID tissue 0.4 0.5 0.5 0.3 1 1 0.1 1 1 1 0.8 0.6 1 0.5\n"
        "TF_PYRAMID plain 0.6 0.5 0.5 0.2 1 1 0 1 1 1 1 1 0 0.75\n"
        "TF_BELL bone 0.85 0.5 0.5 0.1 1 1 0.2 0.3 0.4 1 0.9\n"
        "TF_SKIP gap 0.3 0.5 0.5 0.05 1 1\n"
        "TF_CUSTOM free 1 1 1 2\n"
        "0 -0.5 0 0\n"
        "0.7 0.1 0 0\n");
    ASSERT_EQ(tf.colors.size(), 1u);
    EXPECT_EQ(tf.colors[0], (ColorPin{0.25f, Rgb{0.0f, 0.5f, 1.0f}}));
    ASSERT_EQ(tf.widgets.size(), 5u);
    EXPECT_EQ(tf.widgets[0], (NamedWidget{"tissue", Peak{0.4f, 0.1f, 0.3f, 0.5f, Rgb{1.0f, 0.8f, 0.6f}}}));
    EXPECT_EQ(tf.widgets[1], (NamedWidget{"plain", Peak{0.6f, 0.0f, 0.2f, 0.75f, std::nullopt}}));
    EXPECT_EQ(tf.widgets[2],
              (NamedWidget{"bone", Bell{0.85f, 0.1f, virvo_bell_peak(0.9f, 0.1f), Rgb{0.2f, 0.3f, 0.4f}}}));
    EXPECT_EQ(tf.widgets[3], (NamedWidget{"gap", Blank{0.3f, 0.05f}}));
    Custom c;
    c.pos = 0.5f;
    c.width = 1.0f;
    c.points = {{-0.5f, 0.0f}, {0.1f, 0.7f}};
    EXPECT_EQ(tf.widgets[4], (NamedWidget{"free", c}));
    EXPECT_EQ(tf.interpolation, ColorSpace::rgb);
    EXPECT_EQ(tf.discrete_colors, 0u);
}

TEST(VirvoWidget, BellPeakIsVirvosNormalisedHeight) {
    // Virvo: 0.1 * opacity * exp(..) / (sqrt(2 pi) sigma), sigma = w / 5.
    const TransferFunction tf = parse_one("TF_BELL b 0.5 0.5 0.5 0.2 1 1 1 1 1 0 1\n");
    const auto& b = std::get<Bell>(tf.widgets.at(0).widget);
    EXPECT_NEAR(b.peak, 0.5 / (std::sqrt(2 * M_PI) * 0.2), 1e-6);
    EXPECT_FALSE(b.color.has_value());
}

TEST(VirvoWidget, UnnamedIsEmptyAndNamesAreKept) {
    const TransferFunction tf = parse_one(
        "TF_SKIP UNNAMED 0.3 0.5 0.5 0.05 1 1\nTF_SKIP Mixed_Case 0.3 0.5 0.5 0.05 1 1\n");
    EXPECT_EQ(tf.widgets.at(0).name, "");
    EXPECT_EQ(tf.widgets.at(1).name, "Mixed_Case");
    TransferFunction w;
    w.widgets.push_back({"", Blank{}});
    w.widgets.push_back({"two words#x", Blank{}});
    const std::string text = format_vtf(w);
    EXPECT_NE(text.find("TF_SKIP UNNAMED "), std::string::npos) << text;
    EXPECT_NE(text.find("TF_SKIP two_words_x "), std::string::npos) << text;
}

TEST(VirvoWidget, CustomInWriterOrder) {
    // Virvo's writer: name w h d n, then n lines "opacity x y z".
    const TransferFunction tf =
        parse_one("TF_CUSTOM free 0.6 1 1 3\n0 -0.3 0 0\n0.5 0 0 0\n0.25 0.3 0 0\nTF_SKIP s 0 0 0 0.1 1 1\n");
    ASSERT_EQ(tf.widgets.size(), 2u);
    const auto& c = std::get<Custom>(tf.widgets[0].widget);
    EXPECT_EQ(c.pos, 0.5f);
    EXPECT_EQ(c.width, 0.6f);
    ASSERT_EQ(c.points.size(), 3u);
    EXPECT_EQ(c.points[1], (Custom::Point{0.0f, 0.5f}));
}

TEST(VirvoWidget, CustomInReaderOrder) {
    // What Virvo's XVF reader expects (name n w h d): input/tf_custom_source.xvf.
    const TransferFunction tf = parse_one(
        "TF_CUSTOM free 4 1 1 1\n0 -0.5 0 0\n0.7 -0.1 0 0\n0.2 0.2 0 0\n1 0.5 0 0\n");
    const auto& c = std::get<Custom>(tf.widgets.at(0).widget);
    EXPECT_EQ(c.width, 1.0f);
    ASSERT_EQ(c.points.size(), 4u);
    EXPECT_EQ(c.points[3], (Custom::Point{0.5f, 1.0f}));
}

TEST(VirvoWidget, CustomAsVirvoWroteSphere8TfCustom) {
    // "free 1 1 1 4": Virvo's own reader takes it as 1 point of sizes 1 1 4 and
    // skips three point lines; what Virvo wrote is width 1 with 4 points.
    const TransferFunction tf = parse_one(
        "TF_CUSTOM free 1 1 1 4\n0 -0.5 0 0\n0.7 -0.1 0 0\n0.2 0.2 0 0\n1 0.5 0 0\n");
    ASSERT_EQ(tf.widgets.size(), 1u);
    const auto& c = std::get<Custom>(tf.widgets[0].widget);
    EXPECT_EQ(c.width, 1.0f);
    EXPECT_EQ(c.points.size(), 4u);
}

TEST(VirvoWidget, CustomTieGoesToWriterOrder) {
    // "2 0.5 0.5 2": both orders ask for 2 point lines; the writer's wins (width 2).
    const TransferFunction tf = parse_one("TF_CUSTOM c 2 0.5 0.5 2\n0 -1 0 0\n0 1 0 0\n");
    EXPECT_EQ(std::get<Custom>(tf.widgets.at(0).widget).width, 2.0f);
}

TEST(VirvoWidget, CustomWithTooFewPointsIsAnError) {
    const std::string e = error_of("TF_CUSTOM c 0.5 1 1 3\n0 -0.1 0 0\n");
    EXPECT_NE(e.find("point lines"), std::string::npos) << e;
    EXPECT_NE(e.find("line 1"), std::string::npos) << e;
}

TEST(VirvoWidget, CustomPointsAreSortedWithANote) {
    TransferFunction tf;
    vtf::TextLines lines;
    const std::string text = "TF_CUSTOM c 1 1 1 2\n0.5 0.2 0 0\n0.25 -0.2 0 0\n";
    ASSERT_FALSE(lines.split(text).has_value());
    virvo_tf::WidgetParser p;
    std::vector<virvo_tf::ParseNote> notes;
    std::string error;
    EXPECT_EQ(p.parse(lines, tf, notes, error), 3u) << error;
    const auto& c = std::get<Custom>(tf.widgets.at(0).widget);
    EXPECT_EQ(c.points[0].x, -0.2f);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_EQ(notes[0].code, "unsorted-points");
}

TEST(VirvoWidget, MalformedLinesAreErrors) {
    EXPECT_NE(error_of("TF_PYRAMID p 0.5 0.5 0.5 1 1 1\n").find("needs a name and 14 numbers"), std::string::npos);
    EXPECT_NE(error_of("TF_BELL b 0.5 0.5 0.5 0.2 1 1 1 1 1 2 1\n").find("must be 0 or 1"), std::string::npos);
    EXPECT_NE(error_of("TF_COLOR c 0.5 x 0.5 1 1 1\n").find("not a finite number"), std::string::npos);
    EXPECT_NE(error_of("TF_COLOR c nan 0.5 0.5 1 1 1\n").find("not a finite number"), std::string::npos);
    EXPECT_NE(error_of("TF_MAP m 1 2 3\n").find("2-D"), std::string::npos);
    EXPECT_NE(error_of("HELLO world\n").find("not a Virvo widget line"), std::string::npos);
}

TEST(VirvoWidget, FloatsAreShortestRoundTrip) {
    EXPECT_EQ(virvo_tf::format_float(0.1f), "0.1");
    EXPECT_EQ(virvo_tf::format_float(1.0f), "1");
    EXPECT_EQ(virvo_tf::format_float(0.123456789f), "0.12345679");  // %g would say 0.123457
    EXPECT_EQ(virvo_tf::format_float(1e-7f), "1e-07");
    EXPECT_EQ(virvo_tf::format_double(0.1), "0.1");
    std::mt19937 rng(5);
    for (int i = 0; i < 10000; ++i) {
        const float f = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
        if (!std::isfinite(f)) continue;
        EXPECT_EQ(virvo_tf::parse_f32(virvo_tf::format_float(f)), f);
    }
}

TEST(VirvoWidget, RampIsAPyramidWhosePlateauPassesTheRange) {
    TransferFunction tf;
    tf.widgets.push_back({"up", Ramp{0.4f, 0.2f, true, 0.8f}});
    tf.widgets.push_back({"down", Ramp{0.7f, 0.3f, false, 0.6f}});
    const std::string text = format_vtf(tf);
    EXPECT_NE(text.find("# volio: ramp pos 0.4 width 0.2 ascending 1 opacity 0.8\n"), std::string::npos) << text;
    // What Virvo reads: two pyramids that evaluate as the ramps over [0, 1].
    const TransferFunction virvo = parse_one(without_comments(text));
    ASSERT_EQ(virvo.widgets.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
        const auto& p = std::get<Peak>(virvo.widgets[k].widget);
        EXPECT_FALSE(p.color.has_value());
        // The plateau reaches past the range: beyond 1 (ascending), below 0 (descending).
        if (k == 0) EXPECT_GE(p.pos + p.top / 2, 1.0f);
        else EXPECT_LE(p.pos - p.top / 2, 0.0f);
        TransferFunction one, ramp;
        one.widgets = {virvo.widgets[k]};
        ramp.widgets = {tf.widgets[k]};
        for (int i = 0; i <= 100; ++i) {
            const double x = i / 100.0;
            EXPECT_NEAR(evaluate(one, x).a, evaluate(ramp, x).a, 1e-5) << "widget " << k << " x " << x;
        }
    }
    // volio reads the ramps back exactly.
    EXPECT_EQ(parse_one(text), tf);
}

TEST(VirvoWidget, StaleHintIsIgnored) {
    // The pyramid after the hint was edited: it is read as the pyramid it is.
    const TransferFunction tf = parse_one(
        "# volio: ramp pos 0.4 width 0.2 ascending 1 opacity 0.8\n"
        "TF_PYRAMID up 0.5 0.5 0.5 0.2 1 1 0 1 1 1 1 1 0 0.8\n");
    EXPECT_TRUE(std::holds_alternative<Peak>(tf.widgets.at(0).widget));
}

TEST(VirvoWidget, BellHintOnlyWhereVirvoCannotSayIt) {
    TransferFunction tf;
    tf.widgets.push_back({"wide", Bell{0.5f, 0.2f, virvo_bell_peak(0.9f, 0.2f), std::nullopt}});
    EXPECT_EQ(format_vtf(tf).find('#'), std::string::npos) << format_vtf(tf);
    EXPECT_NE(format_vtf(tf).find(" 0.9\n"), std::string::npos) << format_vtf(tf);
    // Peaks between the values Virvo's float opacity can give (where the
    // float grids of opacity and peak do not line up) need the hint.
    std::size_t hinted = 0;
    for (float w : {1e-4f, 3e-4f, 0.0013f, 0.07f, 0.3f}) {
        float peak = 0.123456f;
        for (int i = 0; i < 64; ++i, peak = std::nextafter(peak, 1.0f)) {
            TransferFunction one;
            one.widgets.push_back({"thin", Bell{0.5f, w, peak, std::nullopt}});
            const std::string text = format_vtf(one);
            if (text.find("# volio: bell peak ") != std::string::npos) ++hinted;
            EXPECT_EQ(parse_one(text), one) << text;
        }
    }
    EXPECT_GT(hinted, 0u);
}

TEST(VirvoWidget, SettingsComment) {
    TransferFunction tf;
    tf.interpolation = ColorSpace::hsv;
    tf.discrete_colors = 7;
    tf.colors.push_back({0.0f, Rgb{1, 0, 0}});
    const std::string text = format_vtf(tf);
    EXPECT_EQ(text.rfind("# volio: interpolation hsv discrete 7\n", 0), 0u) << text;
    EXPECT_EQ(parse_one(text), tf);
    // Defaults: no comment line.
    TransferFunction plain;
    plain.colors = tf.colors;
    EXPECT_EQ(format_vtf(plain).find('#'), std::string::npos);
}

TEST(VirvoWidget, CustomPositionHint) {
    TransferFunction tf;
    Custom c;
    c.pos = 0.3f;
    c.width = 0.4f;
    c.points = {{-0.1f, 0.5f}};
    tf.widgets.push_back({"c", c});
    const std::string text = format_vtf(tf);
    EXPECT_NE(text.find("# volio: custom pos 0.3\nTF_CUSTOM c 0.4 1 1 1\n0.5 -0.1 0 0\n"), std::string::npos) << text;
    EXPECT_EQ(parse_one(text), tf);
    // Virvo (no comments) puts it at 0.5.
    EXPECT_EQ(std::get<Custom>(parse_one(without_comments(text)).widgets.at(0).widget).pos, 0.5f);
}

// --- .vtf files ---------------------------------------------------------------

TEST(Vtf, EveryKindRoundTripsExactly) {
    for (std::uint32_t seed = 1; seed <= 50; ++seed) {
        const TransferFunction tf = every_kind(seed);
        const std::string text = format_vtf(tf);
        EXPECT_EQ(parse_one(text), tf) << "seed " << seed << "\n" << text;
    }
}

TEST(Vtf, FilesRoundTripExactly) {
    TempDir tmp;
    const TransferFunction tf = every_kind(77);
    const std::string path = (tmp / "a.vtf").string();
    ASSERT_TRUE(write_vtf(tf, path).ok());
    auto back = read_vtf(path);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    ASSERT_EQ(back->size(), 1u);
    EXPECT_EQ(back->front(), tf);
    // Nothing but the file itself is left in the folder (atomic write).
    std::size_t n = 0;
    for (auto& e : std::filesystem::directory_iterator(tmp.path())) (void)e, ++n;
    EXPECT_EQ(n, 1u);
}

TEST(Vtf, VirvoWrittenFileReads) {
    // vvTransFunc::save: toString() of each widget, %g numbers.
    const TransferFunction tf = parse_one(
        "TF_COLOR UNNAMED 0 -1 -1 0 0 1\n"
        "TF_COLOR UNNAMED 1 -1 -1 1 0 0\n"
        "TF_PYRAMID UNNAMED 1 0.5 0.5 2 1 1 0 1 1 1 1 1 0 1\n");
    EXPECT_EQ(tf.colors.size(), 2u);
    EXPECT_EQ(tf.widgets.size(), 1u);
}

TEST(Vtf, SeveralTransferFunctions) {
    auto r = parse_vtf("TF 0\nTF_SKIP a 0.5 0.5 0.5 0.1 1 1\nTF 1\nTF_SKIP b 0.5 0.5 0.5 0.1 1 1\n", "x.vtf");
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    ASSERT_EQ(r->size(), 2u);
    EXPECT_EQ((*r)[1].widgets.at(0).name, "b");
    auto bad = parse_vtf("TF 0\nTF 2\n", "x.vtf");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("numbered"), std::string::npos);
}

TEST(Vtf, EmptyTextIsOneEmptyTransferFunction) {
    auto r = parse_vtf("", "x.vtf");
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r->size(), 1u);
    EXPECT_EQ(r->front(), TransferFunction{});
    EXPECT_TRUE(parse_vtf("\n# comment\n\r\n", "x.vtf").ok());
}

TEST(Vtf, LookupTableIsRefused) {
    TransferFunction tf;
    tf.table.assign(256 * 4, 7);
    EXPECT_EQ(format_vtf(tf), "");
    TempDir tmp;
    Status st = write_vtf(tf, (tmp / "t.vtf").string());
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, Errc::unsupported);
    EXPECT_FALSE(std::filesystem::exists(tmp / "t.vtf"));
}

TEST(Vtf, HugeLineIsRejectedFast) {
    std::string text = "TF_COLOR ";
    text.append(std::size_t{64} << 20, 'x');
    const auto t0 = std::chrono::steady_clock::now();
    auto r = parse_vtf(text, "big.vtf");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::corrupt);
    EXPECT_NE(r.error().message.find("longer than"), std::string::npos);
    EXPECT_LT(s, 0.5);
}

TEST(Vtf, MissingFileIsCannotOpen) {
    auto r = read_vtf("/nonexistent/volio/x.vtf");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::cannot_open);
}

}  // namespace
