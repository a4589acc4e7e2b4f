// Every text XVF of the Virvo corpus (corpus/virvo/MANIFEST.md, parsed at run
// time) reports Virvo's header facts and decodes to Virvo's bytes; the files
// Virvo wrote but cannot read back (MANIFEST note 1) decode to what the notes
// say they hold; writing what was read gives Virvo's bytes back.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "codecs/endian.h"
#include "formats/xvf/xvf.h"
#include "test_support.h"
#include "volio/source.h"

namespace {

namespace fs = std::filesystem;
using namespace volio;
using volio::test::corpus_dir;
using volio::test::read_file_bytes;
using volio::test::sha256_hex;
using volio::test::volume_sha256;

// Every row of MANIFEST.md, as column name -> cell.
std::vector<volio::test::ManifestRow> manifest(std::string& problem) {
    return volio::test::read_manifest_table(
        corpus_dir() / "virvo" / "MANIFEST.md",
        {"file", "vox", "frames", "bpc", "ch", "dist", "pos", "dt", "mapped", "stored range", "icon",
         "TFs (widgets)", "decoded SHA-256", "file SHA-256"},
        problem);
}

bool is_text_xvf(const fs::path& p) {
    if (p.extension() != ".xvf" || !fs::exists(p)) return false;
    std::ifstream in(p, std::ios::binary);
    char m[3] = {};
    in.read(m, 3);
    return in.gcount() == 3 && std::memcmp(m, "XVF", 3) == 0;
}

std::string sha_cell(const std::string& cell) { return volio::test::manifest_sha(cell); }

// vconv -info prints values with 3 significant digits.
std::string g3(double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

struct Read {
    Spec spec;
    Volume volume;
    std::vector<Note> notes;
};

::testing::AssertionResult read_file(const fs::path& p, Read& out) {
    auto src = open_file(p.string());
    if (!src.ok()) return ::testing::AssertionFailure() << src.error().to_string();
    auto r = xvf::make_text_reader();
    auto s = r->open(**src, Limits{});
    if (!s.ok()) return ::testing::AssertionFailure() << s.error().to_string();
    out.spec = *s;
    out.volume = Volume::allocate(*s);
    for (std::uint64_t f = 0; f < s->frames; ++f) {
        Status st = r->read_frame(f, out.volume.frames[f].bytes());
        if (!st.ok()) return ::testing::AssertionFailure() << st.error().to_string();
    }
    out.notes = r->notes();
    return ::testing::AssertionSuccess();
}

// The Virvo widget kinds a TF holds.
std::set<std::string> kinds(const TransferFunction& tf) {
    std::set<std::string> k;
    if (!tf.colors.empty()) k.insert("TF_COLOR");
    for (const auto& w : tf.widgets) {
        if (std::holds_alternative<Peak>(w.widget) || std::holds_alternative<Ramp>(w.widget)) k.insert("TF_PYRAMID");
        if (std::holds_alternative<Bell>(w.widget)) k.insert("TF_BELL");
        if (std::holds_alternative<Blank>(w.widget)) k.insert("TF_SKIP");
        if (std::holds_alternative<Custom>(w.widget)) k.insert("TF_CUSTOM");
    }
    return k;
}

// Virvo's RANGE (mapped units) from the model's range (sample units).
Range stored_range(const Spec& s) {
    const Channel& c = s.channels[0];
    if (is_float(s.type)) return c.range;
    const double k = (c.mapped.max - c.mapped.min) / natural_range(s.type).second;
    return Range{c.mapped.min + c.range.min * k, c.mapped.min + c.range.max * k};
}

TEST(VirvoXvfText, HeaderFactsAndVoxelsMatchTheManifest) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto rows = manifest(problem);
    ASSERT_TRUE(problem.empty()) << problem;
    std::size_t checked = 0, decoded = 0;
    for (auto& r : rows) {
        const fs::path p = corpus_dir() / "virvo" / r["file"];
        if (!is_text_xvf(p) || r["vox"].empty()) continue;  // not text XVF, or no -info from Virvo
        SCOPED_TRACE(r["file"]);
        Read got;
        ASSERT_TRUE(read_file(p, got));
        const Spec& s = got.spec;
        EXPECT_EQ(std::to_string(s.dims[0]) + " x " + std::to_string(s.dims[1]) + " x " + std::to_string(s.dims[2]),
                  r["vox"]);
        EXPECT_EQ(std::to_string(s.frames), r["frames"]);
        EXPECT_EQ(std::to_string(sample_size(s.type)), r["bpc"]);
        EXPECT_EQ(std::to_string(s.channels.size()), r["ch"]);
        EXPECT_EQ(g3(s.spacing[0]) + " x " + g3(s.spacing[1]) + " x " + g3(s.spacing[2]), r["dist"]);
        EXPECT_EQ(g3(s.position[0]) + ", " + g3(s.position[1]) + ", " + g3(s.position[2]), r["pos"]);
        EXPECT_EQ(g3(s.frame_duration), r["dt"]);
        EXPECT_EQ(g3(s.channels[0].mapped.min) + " to " + g3(s.channels[0].mapped.max), r["mapped"]);
        const Range sr = stored_range(s);
        EXPECT_EQ(g3(sr.min) + " to " + g3(sr.max), r["stored range"]);
        EXPECT_EQ(s.icon.size > 0 ? "yes" : "no", r["icon"]);
        // "2 (5,1) TF_BELL TF_COLOR TF_PYRAMID": TFs, widgets (colour pins included) each, kinds.
        std::string tfs = std::to_string(s.transfer_functions.size()) + " (";
        std::set<std::string> all;
        for (std::size_t i = 0; i < s.transfer_functions.size(); ++i) {
            const auto& tf = s.transfer_functions[i];
            if (i) tfs += ',';
            tfs += std::to_string(tf.colors.size() + tf.widgets.size());
            auto k = kinds(tf);
            all.insert(k.begin(), k.end());
        }
        tfs += ")";
        for (const auto& k : all) {
            tfs += ' ';
            tfs += k;
        }
        // "load failed": Virvo's -info read the header, but it could not load the file.
        const bool loaded = r["TFs (widgets)"].rfind("load failed", 0) != 0;
        if (loaded) {
            EXPECT_EQ(tfs, r["TFs (widgets)"]);
        }
        // Channel names as the file says (Virvo upper-cases them): UNNAMED -> empty.
        for (const auto& c : s.channels) EXPECT_TRUE(c.name.empty() || c.name == "density") << c.name;
        const std::string sha = sha_cell(r["decoded SHA-256"]);
        if (!sha.empty()) {
            EXPECT_EQ(volume_sha256(got.volume), sha);
            ++decoded;
        } else {
            EXPECT_FALSE(loaded) << "a file Virvo loaded without a decoded checksum";
        }
        ++checked;
    }
    EXPECT_GE(checked, 50u);
    EXPECT_GE(decoded, 49u);
}

std::map<std::string, std::map<std::string, std::string>> by_file(std::string& problem) {
    std::map<std::string, std::map<std::string, std::string>> m;
    for (auto& r : manifest(problem)) m[r["file"]] = r;
    return m;
}


std::string frame_sha(const Volume& v, std::size_t f) { return sha256_hex(v.frames[f].data(), v.frames[f].size()); }

TEST(VirvoXvfText, FilesVirvoCannotReadHoldWhatVirvoWrote) {
    VOLIO_REQUIRE_CORPUS();
    std::string problem;
    auto m = by_file(problem);
    ASSERT_TRUE(problem.empty()) << problem;
    const fs::path dir = corpus_dir() / "virvo";
    for (const char* f : {"mk1_32.xvf", "mk2_rgba_32.xvf", "animflat4_rle.xvf", "anim4_frame2.xvf",
                          "softpyramid_v4.xvf", "rt_ramp16_from_avf.xvf"}) {
        SCOPED_TRACE(f);
        ASSERT_TRUE(m.count(f)) << "not in the MANIFEST";
        EXPECT_EQ(sha_cell(m[f]["decoded SHA-256"]), "") << "the MANIFEST now says Virvo reads it";
        EXPECT_EQ(sha256_hex(read_file_bytes(dir / f).data(), fs::file_size(dir / f)), m[f]["file SHA-256"]);
        Read got;
        ASSERT_TRUE(read_file(dir / f, got));
        EXPECT_TRUE(got.notes.empty());
        EXPECT_GT(got.spec.icon.size, 0u);
    }
    Read r;
    // softpyramid_v4.xvf: the voxels of softpyramid.rvf.
    ASSERT_TRUE(read_file(dir / "softpyramid_v4.xvf", r));
    EXPECT_EQ(volume_sha256(r.volume), sha_cell(m["softpyramid.rvf"]["decoded SHA-256"]));
    // anim4_frame2.xvf: frame 2 of anim4_rle.xvf (= input/anim002.bin).
    ASSERT_TRUE(read_file(dir / "anim4_frame2.xvf", r));
    Read anim;
    ASSERT_TRUE(read_file(dir / "anim4_rle.xvf", anim));
    ASSERT_EQ(r.spec.frames, 1u);
    EXPECT_EQ(r.spec.dims, anim.spec.dims);
    EXPECT_EQ(frame_sha(r.volume, 0), frame_sha(anim.volume, 2));
    EXPECT_EQ(frame_sha(r.volume, 0), m["input/anim002.bin"]["file SHA-256"]);
    // animflat4_rle.xvf: the four raw inputs as time steps, as animflat4.avf holds them.
    ASSERT_TRUE(read_file(dir / "animflat4_rle.xvf", r));
    ASSERT_EQ(r.spec.frames, 4u);
    EXPECT_EQ(r.spec.dims, (std::array<std::uint64_t, 3>{32, 32, 16}));
    EXPECT_EQ(r.spec.frame_duration, 0.5);
    EXPECT_EQ(volume_sha256(r.volume), sha_cell(m["animflat4.avf"]["decoded SHA-256"]));
    for (std::size_t f = 0; f < 4; ++f)
        EXPECT_EQ(frame_sha(r.volume, f), m["input/animflat00" + std::to_string(f) + ".bin"]["file SHA-256"]);
    // rt_ramp16_from_avf.xvf: what Virvo read from its broken 16-bit ramp16.avf.
    ASSERT_TRUE(read_file(dir / "rt_ramp16_from_avf.xvf", r));
    EXPECT_EQ(r.spec.type, SampleType::u16);
    EXPECT_EQ(volume_sha256(r.volume), sha_cell(m["ramp16.avf"]["decoded SHA-256"]));
    // mk1_32 / mk2_rgba_32 (-makevolume 1 and 2): 32^3, 1 and 4 channels of 8 bit.
    ASSERT_TRUE(read_file(dir / "mk1_32.xvf", r));
    EXPECT_EQ(r.spec.dims, (std::array<std::uint64_t, 3>{32, 32, 32}));
    EXPECT_EQ(r.spec.channels.size(), 1u);
    EXPECT_EQ(r.spec.frame_duration, 0.1);
    ASSERT_TRUE(read_file(dir / "mk2_rgba_32.xvf", r));
    EXPECT_EQ(r.spec.channels.size(), 4u);
    EXPECT_EQ(r.spec.type, SampleType::u8);
}

TEST(VirvoXvfText, TransferFunctionsAsVirvoWroteThem) {
    VOLIO_REQUIRE_CORPUS();
    const fs::path dir = corpus_dir() / "virvo";
    Read r;
    ASSERT_TRUE(read_file(dir / "sphere8_tf.xvf", r));
    ASSERT_EQ(r.spec.transfer_functions.size(), 2u);
    const TransferFunction& a = r.spec.transfer_functions[0];
    ASSERT_EQ(a.colors.size(), 3u);
    EXPECT_EQ(a.colors[1], (ColorPin{0.5f, Rgb{0, 1, 0}}));
    ASSERT_EQ(a.widgets.size(), 2u);
    EXPECT_EQ(a.widgets[0], (NamedWidget{"tissue", Peak{0.4f, 0.1f, 0.3f, 0.5f, Rgb{1.0f, 0.8f, 0.6f}}}));
    EXPECT_EQ(a.widgets[1], (NamedWidget{"bone", Bell{0.85f, 0.1f, virvo_bell_peak(0.9f, 0.1f), std::nullopt}}));
    EXPECT_EQ(r.spec.transfer_functions[1].widgets.at(0),
              (NamedWidget{"ramp", Peak{0.5f, 0.0f, 1.0f, 1.0f, std::nullopt}}));

    // The custom widget: what Virvo wrote (writer order, 4 points), and the
    // hand-written source in the reader's order: the same widget.
    Custom want;
    want.pos = 0.5f;
    want.width = 1.0f;
    want.points = {{-0.5f, 0.0f}, {-0.1f, 0.7f}, {0.2f, 0.2f}, {0.5f, 1.0f}};
    for (const char* f : {"sphere8_tfcustom.xvf", "input/tf_custom_source.xvf"}) {
        SCOPED_TRACE(f);
        ASSERT_TRUE(read_file(dir / f, r));
        ASSERT_EQ(r.spec.transfer_functions.size(), 1u);
        const auto& w = r.spec.transfer_functions[0].widgets;
        ASSERT_EQ(w.size(), 3u);
        EXPECT_EQ(w[2], (NamedWidget{"free", want}));
    }
    EXPECT_EQ(r.notes.size(), 1u);  // the reader-order note for the hand-written file
    ASSERT_TRUE(read_file(dir / "sphere8_tfcustom.xvf", r));
    EXPECT_TRUE(r.notes.empty());
}

// TF_COLOR pins have no name in the model: Virvo's "c0" comes back as UNNAMED.
std::vector<std::byte> unname_color_pins(std::vector<std::byte> b) {
    std::string s(reinterpret_cast<const char*>(b.data()), b.size());
    const std::size_t end = std::min(s.find("\nICON "), s.find("\nVOXELDATA\n"));
    std::string head = s.substr(0, end), out;
    std::size_t p = 0;
    while (p < head.size()) {
        std::size_t q = head.find('\n', p);
        std::string line = head.substr(p, q == std::string::npos ? std::string::npos : q - p + 1);
        if (line.rfind("TF_COLOR ", 0) == 0) {
            const std::size_t a = 9, e = line.find(' ', a);
            line = std::string("TF_COLOR UNNAMED").append(line, e, std::string::npos);
        }
        out += line;
        if (q == std::string::npos) break;
        p = q + 1;
    }
    s = out + s.substr(end);
    std::vector<std::byte> r(s.size());
    std::memcpy(r.data(), s.data(), s.size());
    return r;
}

TEST(VirvoXvfText, RewritingGivesVirvosBytes) {
    VOLIO_REQUIRE_CORPUS();
    if (!endian::host_is_little) GTEST_SKIP() << "the corpus was written on a little-endian machine";
    const fs::path dir = corpus_dir() / "virvo";
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (!is_text_xvf(e.path())) continue;
        SCOPED_TRACE(e.path().filename().string());
        Read r;
        ASSERT_TRUE(read_file(e.path(), r));
        auto w = xvf::make_text_writer();
        ASSERT_TRUE(w->configure({{"compression", r.spec.compression == "rle" ? "rle" : "none"}}).ok());
        MemorySink sink;
        ASSERT_TRUE(w->write(r.volume, sink).ok());
        const auto want = unname_color_pins(read_file_bytes(e.path()));
        EXPECT_TRUE(sink.data() == want) << "volio's text XVF differs from Virvo's";
        ++n;
    }
    EXPECT_GE(n, 50u);
}

}  // namespace
