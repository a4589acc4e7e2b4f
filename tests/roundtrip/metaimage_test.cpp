// MetaImage: files ITK wrote (Debian's insighttoolkit5-examples: .mha, .mhd +
// .raw/.zraw, one with a Nrrd twin) read with their voxels and geometry; round
// trips of every type, .mha/.mhd, raw and zlib, channels and time steps;
// headers written by hand for LIST, %d templates, HeaderSize (-1 too), MSB,
// the key aliases; and hostile headers refused with the right code.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "codecs/zlib_codec.h"
#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::Errc;
using volio::SampleType;
using volio::test::pattern_volume;
using volio::test::same_voxels;
using volio::test::TempDir;

const fs::path kItk = "/usr/share/doc/insighttoolkit5-examples/examples/Data";

void write_text(const fs::path& p, const std::string& s) {
    std::vector<std::byte> b(s.size());
    std::memcpy(b.data(), s.data(), s.size());
    volio::test::write_file_bytes(p, b);
}

std::vector<std::byte> frame_bytes(const volio::Volume& v) {
    std::vector<std::byte> all;
    for (const auto& f : v.frames) all.insert(all.end(), f.data(), f.data() + f.size());
    return all;
}

TEST(MetaImageItk, ExamplesReadWithTheirVoxelsAndGeometry) {
    if (!fs::is_directory(kItk)) GTEST_SKIP() << kItk << " not found (apt-get install insighttoolkit5-examples); skipping";
    int n = 0;
    for (const auto& e : fs::directory_iterator(kItk)) {
        const auto ext = e.path().extension();
        if (ext != ".mha" && ext != ".mhd") continue;
        auto v = volio::read(e.path().string());
        EXPECT_TRUE(v) << e.path() << ": " << v.error().message;
        ++n;
    }
    EXPECT_GE(n, 20);
    // An uncompressed .mha with a data file: the voxels are that file's bytes.
    auto lung = volio::read((kItk / "RatLungSlice1.mha").string());
    ASSERT_TRUE(lung);
    EXPECT_EQ(lung->spec.dims, (std::array<std::uint64_t, 3>{128, 128, 1}));
    EXPECT_EQ(frame_bytes(*lung), volio::test::read_file_bytes(kItk / "RatLungSlice1.raw"));
    // zlib data (.zraw) decode to the .raw beside them; the geometry matches ITK's Nrrd twin.
    const std::string stem = "BrainProtonDensitySliceShifted13x17yDirectionPlus30";
    auto z = volio::read((kItk / (stem + ".mhd")).string());
    ASSERT_TRUE(z) << z.error().message;
    EXPECT_EQ(z->spec.compression, "zlib");
    EXPECT_EQ(frame_bytes(*z), volio::test::read_file_bytes(kItk / (stem + ".raw")));
    auto nrrd = volio::read((kItk / (stem + ".nhdr")).string());
    ASSERT_TRUE(nrrd);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(z->spec.orientation[i], nrrd->spec.orientation[i], 1e-6) << i;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(z->spec.position[i], nrrd->spec.position[i], 1e-4) << i;
    // Axis 0 along (cos 30, sin 30): TransformMatrix row i is axis i.
    EXPECT_NEAR(z->spec.orientation[0], 0.8660254, 1e-7);
    EXPECT_NEAR(z->spec.orientation[1], 0.5, 1e-7);
    EXPECT_NEAR(z->spec.orientation[3], -0.5, 1e-7);
}

volio::Volume geometry_volume(std::uint64_t frames, std::uint32_t channels, SampleType t) {
    volio::Volume v = pattern_volume(7, 5, 3, frames, channels, t, 5);
    v.spec.spacing = {0.5, 1.25, 3.0};
    v.spec.position = {-12.5, 4.0, 100.25};
    const double c = 0.8660254037844386, s = 0.5;
    v.spec.orientation = {c, 0, s, 0, 1, 0, -s, 0, c};
    if (frames > 1) v.spec.frame_duration = 0.25;
    v.spec.frame = volio::Frame::lps;  // written as AnatomicalOrientation RAI (rows closest to x, y, z)
    return v;
}

TEST(MetaImageRoundTrip, EveryTypeMhaMhdRawAndZlib) {
    TempDir dir;
    for (SampleType t : volio::all_sample_types)
        for (const char* name : {"a.mha", "b.mhd"})
            for (bool compress : {false, true}) {
                SCOPED_TRACE(std::string(volio::sample_type_name(t)) + " " + name + (compress ? " zlib" : ""));
                volio::Volume v = geometry_volume(compress ? 2 : 1, t == SampleType::u8 ? 3 : 1, t);
                volio::WriteOptions wo;
                if (compress) wo.options = {{"compress", "1"}};
                const fs::path p = dir / name;
                ASSERT_TRUE(volio::write(v, p.string(), wo));
                auto back = volio::read(p.string());
                ASSERT_TRUE(back) << back.error().message;
                EXPECT_TRUE(same_voxels(v, *back));
                EXPECT_EQ(back->spec.compression, compress ? "zlib" : "none");
                for (int i = 0; i < 3; ++i) {
                    EXPECT_DOUBLE_EQ(back->spec.spacing[i], v.spec.spacing[i]);
                    EXPECT_NEAR(back->spec.position[i], v.spec.position[i], 1e-12);
                }
                for (int i = 0; i < 9; ++i) EXPECT_NEAR(back->spec.orientation[i], v.spec.orientation[i], 1e-15);
                EXPECT_EQ(back->spec.frames, v.spec.frames);
                if (v.spec.frames > 1) {
                    EXPECT_DOUBLE_EQ(back->spec.frame_duration, 0.25);
                }
                EXPECT_EQ(back->spec.frame, volio::Frame::lps);
                const auto head = volio::test::read_file_bytes(p);
                const std::string text(reinterpret_cast<const char*>(head.data()), std::min<std::size_t>(head.size(), 600));
                const char* code = v.spec.frames > 1 ? "\nAnatomicalOrientation = RAI?\n" : "\nAnatomicalOrientation = RAI\n";
                EXPECT_NE(text.find(code), std::string::npos) << text;
            }
    // A compressed .mhd names its .zraw with the right CompressedDataSize.
    volio::WriteOptions wo;
    wo.options = {{"compress", "1"}};
    ASSERT_TRUE(volio::write(geometry_volume(1, 1, SampleType::i16), (dir / "z.mhd").string(), wo));
    const auto text = volio::test::read_file_bytes(dir / "z.mhd");
    const std::string h(reinterpret_cast<const char*>(text.data()), text.size());
    std::string size_line = "CompressedDataSize = ";
    size_line += std::to_string(fs::file_size(dir / "z.zraw"));
    EXPECT_NE(h.find(size_line), std::string::npos) << h;
    EXPECT_NE(h.find("ElementDataFile = z.zraw\n"), std::string::npos) << h;
}

TEST(MetaImageRead, ListTemplateHeaderSizeAndMsbWrittenByHand) {
    TempDir dir;
    // Two 2x2 int16 slices, big-endian, each file with a 3-byte prefix.
    std::vector<std::vector<std::byte>> slices(2);
    for (int z = 0; z < 2; ++z) {
        slices[z] = {std::byte{'x'}, std::byte{'y'}, std::byte{'z'}};
        for (int i = 0; i < 4; ++i) {
            const int v = (z * 4 + i) * 300 - 1000;
            slices[z].push_back(std::byte(static_cast<unsigned>(v) >> 8 & 0xff));
            slices[z].push_back(std::byte(static_cast<unsigned>(v) & 0xff));
        }
        std::string name = "s";
        name += std::to_string(z + 1);
        name += ".raw";
        volio::test::write_file_bytes(dir / name, slices[z]);
    }
    const std::string common =
        "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_SHORT\n"
        "ElementByteOrderMSB = True\nHeaderSize = 3\nElementSize = 2 3 4\nPosition = 1 2 3\n"
        "Orientation = 0 1 0 1 0 0 0 0 -1\n";
    write_text(dir / "list.mhd", common + "ElementDataFile = LIST 2D\ns1.raw\ns2.raw\n");
    write_text(dir / "tmpl.mhd", common + "ElementDataFile = s%d.raw 1 2 1 2\n");
    for (const char* name : {"list.mhd", "tmpl.mhd"}) {
        SCOPED_TRACE(name);
        auto v = volio::read((dir / name).string());
        ASSERT_TRUE(v) << v.error().message;
        auto s = v->samples<std::int16_t>(0);
        for (int i = 0; i < 8; ++i) EXPECT_EQ(s[i], i * 300 - 1000);
        EXPECT_EQ(v->spec.spacing, (std::array<double, 3>{2, 3, 4}));
        EXPECT_EQ(v->spec.orientation, (std::array<double, 9>{0, 1, 0, 1, 0, 0, 0, 0, -1}));
        // Centre = first + axis0 * 2 * 0.5 + axis1 * 3 * 0.5 + axis2 * 4 * 0.5.
        EXPECT_EQ(v->spec.position, (std::array<double, 3>{1 + 1.5, 2 + 1, 3 - 2}));
    }
    // HeaderSize -1: the data are the last bytes of the file.
    write_text(dir / "end.mhd", "NDims = 3\nDimSize = 2 2 1\nElementType = MET_SHORT\nElementByteOrderMSB = True\n"
                                "HeaderSize = -1\nElementDataFile = s2.raw\n");
    auto e = volio::read((dir / "end.mhd").string());
    ASSERT_TRUE(e) << e.error().message;
    EXPECT_EQ(e->samples<std::int16_t>(0)[0], 4 * 300 - 1000);
}

volio::Error read_error(const fs::path& p) {
    auto v = volio::read(p.string());
    if (v) {
        volio::Error ok;
        ok.code = Errc::ok;
        return ok;
    }
    return v.error();
}

TEST(MetaImageHostile, RefusedWithTheRightCode) {
    TempDir dir;
    fs::create_directories(dir / "sub");
    volio::test::write_file_bytes(dir / "outside.raw", std::vector<std::byte>(8));
    const std::string head = "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n";
    struct Case {
        std::string text;
        Errc code;
        std::string says;
    };
    const Case cases[] = {
        {head + "ElementDataFile = ../outside.raw\n", Errc::unsupported, "outside the header's folder"},
        {head + "ElementDataFile = /etc/passwd\n", Errc::unsupported, "absolute path"},
        {head + "ElementDataFile = fifo.raw\n", Errc::unsupported, "FIFO"},
        {head, Errc::corrupt, "no ElementDataFile"},
        {"NDims = 3\nDimSize = 1048577 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", Errc::limit_exceeded, ""},
        {"NDims = 3\nDimSize = 4294967296 4294967296 4294967296\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", Errc::limit_exceeded, ""},
        {"NDims = 3\nDimSize = 2 -2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", Errc::corrupt, "DimSize"},
        {"NDims = 5\nDimSize = 2 2 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", Errc::unsupported, "NDims"},
        {"NDims = 3\nDimSize = 2 2 2\nElementType = MET_LONG_LONG\nElementDataFile = LOCAL\n", Errc::unsupported, "--type"},
        {head + "CompressedData = True\nCompressedDataSize = 99999\nElementDataFile = LOCAL\nxx", Errc::corrupt, "CompressedDataSize"},
        {head + "ElementDataFile = LOCAL\nabc", Errc::corrupt, ""},  // 3 of 8 bytes
        {head + "ElementDataFile = LIST\nsub/a.raw\n", Errc::cannot_open, ""},
        {head + "ElementDataFile = s%n.raw 1 2 1\n", Errc::corrupt, "%d"},
        {head + "ElementDataFile = s%d.raw 1 100000000 1\n", Errc::limit_exceeded, "more than"},
        {head + "HeaderSize = -2\nElementDataFile = LOCAL\n", Errc::corrupt, "HeaderSize"},
    };
    ASSERT_EQ(::mkfifo((dir / "fifo.raw").c_str(), 0600), 0);
    int i = 0;
    for (const Case& c : cases) {
        std::string name = "h";
        name += std::to_string(i++);
        name += ".mha";
        const fs::path p = dir / name;
        write_text(p, c.text);
        auto e = read_error(p);
        EXPECT_EQ(e.code, c.code) << c.text << "\n-> " << e.message;
        EXPECT_NE(e.message.find(c.says), std::string::npos) << e.message;
    }
    // A zlib bomb declared small: the decoder fills only the declared bytes.
    std::vector<std::byte> zeros(1 << 20);
    auto z = volio::zlib_codec::deflate(zeros);
    std::string text = head + "CompressedData = True\nElementDataFile = LOCAL\n";
    std::vector<std::byte> f(text.size());
    std::memcpy(f.data(), text.data(), text.size());
    f.insert(f.end(), z.begin(), z.end());
    volio::test::write_file_bytes(dir / "bomb.mha", f);
    auto v = volio::read((dir / "bomb.mha").string());
    ASSERT_TRUE(v) << v.error().message;
    EXPECT_EQ(v->frames[0].size(), 8u);
}

}  // namespace
