// Nrrd round trips: every sample type, every encoding, attached and detached,
// both byte orders, channels and time steps come back bit-exact with their
// geometry; and teem's own `unu` reads what volio wrote to the same data.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::SampleType;
using volio::test::pattern_volume;
using volio::test::same_voxels;
using volio::test::TempDir;

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

volio::Volume geometry_volume(std::uint64_t frames, std::uint32_t channels, SampleType t) {
    volio::Volume v = pattern_volume(7, 5, 3, frames, channels, t, 11);
    v.spec.spacing = {0.5, 1.25, 3.0};
    v.spec.position = {-12.5, 4.0, 100.25};
    // A rotation about z by 30 degrees.
    const double c = 0.8660254037844386, s = 0.5;
    v.spec.orientation = {c, s, 0, -s, c, 0, 0, 0, 1};
    v.spec.metadata = {{"nrrd:comment", "made by the round-trip test"}, {"patient", "none\\really"}, {"note", "two\nlines"}};
    return v;
}

void expect_same_geometry(const volio::Spec& a, const volio::Spec& b) {
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(a.spacing[i], b.spacing[i], 1e-12);
        EXPECT_NEAR(a.position[i], b.position[i], 1e-12);
    }
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(a.orientation[i], b.orientation[i], 1e-12);
}

struct Case {
    const char* ext;
    const char* encoding;
    const char* endian;
};

TEST(NrrdRoundTrip, EveryTypeEncodingLayoutAndByteOrder) {
    TempDir tmp;
    const Case cases[] = {{"nrrd", "raw", "little"},   {"nrrd", "raw", "big"},     {"nrrd", "gzip", "big"},
                          {"nrrd", "bzip2", "little"}, {"nrrd", "ascii", "little"}, {"nrrd", "hex", "big"},
                          {"nhdr", "raw", "big"},      {"nhdr", "gzip", "little"}};
    for (SampleType t : volio::all_sample_types)
        for (const Case& c : cases)
            for (auto [frames, channels] : {std::pair<std::uint64_t, std::uint32_t>{1, 1}, {3, 4}}) {
                SCOPED_TRACE(std::string(volio::sample_type_name(t)) + " " + c.ext + " " + c.encoding + " " + c.endian +
                             " frames " + std::to_string(frames) + " channels " + std::to_string(channels));
                const volio::Volume v = geometry_volume(frames, channels, t);
                const fs::path out = tmp / (std::string("v.") + c.ext);
                volio::WriteOptions wo;
                wo.options = {{"encoding", c.encoding}, {"endian", c.endian}};
                ASSERT_TRUE(volio::write(v, out.string(), wo).ok());
                auto back = volio::read(out.string());
                ASSERT_TRUE(back.ok()) << back.error().to_string();
                EXPECT_TRUE(same_voxels(v, *back));
                expect_same_geometry(v.spec, back->spec);
                const std::string header = slurp(out);
                EXPECT_NE(header.find(std::string("encoding: ") + c.encoding), std::string::npos);
                if (volio::sample_size(t) > 1 && std::string(c.encoding) != "ascii") {
                    EXPECT_NE(header.find(std::string("endian: ") + c.endian), std::string::npos);
                }
                // Comments and key/value pairs (with \ and newline) come back.
                std::vector<std::pair<std::string, std::string>> kept;
                for (const auto& kv : back->spec.metadata)
                    if (kv.first == "patient" || kv.first == "note" ||
                        (kv.first == "nrrd:comment" && kv.second.rfind("made", 0) == 0))
                        kept.push_back(kv);
                EXPECT_EQ(kept, (std::vector<std::pair<std::string, std::string>>{
                                    {"nrrd:comment", "made by the round-trip test"},
                                    {"patient", "none\\really"},
                                    {"note", "two\nlines"}}));
            }
}

TEST(NrrdRoundTrip, DetachedNamesItsDataRelativeToTheHeader) {
    TempDir tmp;
    const volio::Volume v = pattern_volume(4, 3, 2, 1, 1, SampleType::u16, 3);
    fs::create_directories(tmp / "sub");
    volio::WriteOptions gz;
    gz.options = {{"encoding", "gzip"}};
    ASSERT_TRUE(volio::write(v, (tmp / "sub" / "scan.nhdr").string(), gz).ok());
    EXPECT_TRUE(fs::exists(tmp / "sub" / "scan.raw.gz"));
    const std::string h = slurp(tmp / "sub" / "scan.nhdr");
    EXPECT_NE(h.find("\ndata file: scan.raw.gz\n"), std::string::npos) << h;
    // No temporary files are left behind.
    int files = 0;
    for (const auto& e : fs::directory_iterator(tmp / "sub")) files += e.is_regular_file();
    EXPECT_EQ(files, 2);
    // The pair moves as a whole: the header still finds its data elsewhere.
    fs::rename(tmp / "sub", tmp / "moved");
    auto back = volio::read((tmp / "moved" / "scan.nhdr").string());
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(same_voxels(v, *back));
    // detached=1 on a .nrrd name gives .nrrd + .raw.
    volio::WriteOptions det;
    det.options = {{"detached", "1"}};
    ASSERT_TRUE(volio::write(v, (tmp / "d.nrrd").string(), det).ok());
    EXPECT_EQ(fs::file_size(tmp / "d.raw"), v.spec.bytes_per_frame());
    // Detached output needs a file.
    volio::MemorySink sink;
    auto w = volio::find_format("nrrd")->make_writer();
    ASSERT_TRUE(w->configure({{"detached", "1"}}).ok());
    auto st = w->write(v, sink);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().code, volio::Errc::unsupported);
    EXPECT_FALSE(w->configure({{"encoding", "zrl"}}).ok());
}

// --no-clobber covers both files of a detached Nrrd, and a refusal leaves
// nothing behind: neither file is touched or created.
TEST(NrrdRoundTrip, DetachedNoClobberGuardsHeaderAndData) {
    TempDir tmp;
    const volio::Volume v = pattern_volume(4, 3, 2, 1, 1, SampleType::u8, 5);
    volio::WriteOptions keep;
    keep.no_clobber = true;
    std::ofstream(tmp / "a.raw") << "precious";
    auto st = volio::write(v, (tmp / "a.nhdr").string(), keep);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().file.find("a.raw"), std::string::npos) << st.error().to_string();
    EXPECT_EQ(slurp(tmp / "a.raw"), "precious");
    EXPECT_FALSE(fs::exists(tmp / "a.nhdr"));
    std::ofstream(tmp / "b.nhdr") << "NRRD0004\n";
    ASSERT_FALSE(volio::write(v, (tmp / "b.nhdr").string(), keep).ok());
    EXPECT_EQ(slurp(tmp / "b.nhdr"), "NRRD0004\n");
    EXPECT_FALSE(fs::exists(tmp / "b.raw"));
    int files = 0;
    for (const auto& e : fs::directory_iterator(tmp.path())) files += e.is_regular_file();
    EXPECT_EQ(files, 2);  // a.raw, b.nhdr: no temporaries
    // Without --no-clobber both are replaced, and the pair reads back.
    ASSERT_TRUE(volio::write(v, (tmp / "a.nhdr").string()).ok());
    auto back = volio::read((tmp / "a.nhdr").string());
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(same_voxels(v, *back));
}

TEST(NrrdRoundTrip, TeemUnuReadsWhatVolioWrote) {
    if (std::system("teem-unu about > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "teem-unu not installed (Debian package teem-apps); skipping";
    TempDir tmp;
    const Case cases[] = {{"nrrd", "raw", "big"}, {"nrrd", "gzip", "little"}, {"nrrd", "bzip2", "big"},
                          {"nrrd", "ascii", "little"}, {"nhdr", "raw", "little"}, {"nhdr", "gzip", "big"}};
    for (SampleType t : {SampleType::u8, SampleType::i16, SampleType::f64})
        for (const Case& c : cases) {
            SCOPED_TRACE(std::string(volio::sample_type_name(t)) + " " + c.ext + " " + c.encoding + " " + c.endian);
            const volio::Volume v = geometry_volume(2, 3, t);
            const fs::path out = tmp / (std::string("v.") + c.ext);
            volio::WriteOptions wo;
            wo.options = {{"encoding", c.encoding}, {"endian", c.endian}};
            ASSERT_TRUE(volio::write(v, out.string(), wo).ok());
            // unu re-encodes the data as raw little-endian; its bytes must be ours.
            const fs::path raw = tmp / "unu.raw";
            const std::string cmd = "teem-unu save -i '" + out.string() + "' -f nrrd -e raw -en little -o '" +
                                    (tmp / "unu.nhdr").string() + "' > '" + (tmp / "unu.log").string() + "' 2>&1";
            ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(tmp / "unu.log");
            const std::string unu_data = slurp(raw);
            std::string ours;
            for (const auto& f : v.frames) ours.append(reinterpret_cast<const char*>(f.data()), f.size());
            EXPECT_TRUE(unu_data == ours) << "unu decoded " << unu_data.size() << " bytes, volio wrote " << ours.size();
            // And unu's header keeps the shape: 4 axes (channels, x, y, z, time) -> sizes 3 7 5 3 2.
            EXPECT_NE(slurp(tmp / "unu.nhdr").find("sizes: 3 7 5 3 2"), std::string::npos) << slurp(tmp / "unu.nhdr");
        }
}

}  // namespace
