// The CLI with Nrrd: convert to attached and detached Nrrd and back, and
// --allow-external-data for data files outside the header's folder.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::test::run_cli;
using volio::test::TempDir;

TEST(NrrdCli, ConvertToNrrdAndNhdrAndBack) {
    TempDir tmp;
    const auto v = volio::test::pattern_volume(6, 5, 4, 2, 3, volio::SampleType::u16, 5);
    ASSERT_TRUE(volio::write(v, (tmp / "in.xvf").string()).ok());
    auto a = run_cli({"convert", (tmp / "in.xvf").string(), (tmp / "out.nrrd").string()});
    ASSERT_EQ(a.exit_code, 0) << a.err;
    auto d = run_cli({"convert", (tmp / "out.nrrd").string(), (tmp / "out.nhdr").string()});
    ASSERT_EQ(d.exit_code, 0) << d.err;
    EXPECT_TRUE(fs::exists(tmp / "out.raw"));
    auto back = run_cli({"convert", (tmp / "out.nhdr").string(), (tmp / "back.xvf").string()});
    ASSERT_EQ(back.exit_code, 0) << back.err;
    auto r = volio::read((tmp / "back.xvf").string());
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(v, *r));
    auto info = run_cli({"info", (tmp / "out.nhdr").string()});
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_NE(info.out.find("6x5x4"), std::string::npos) << info.out;
}

TEST(NrrdCli, ExternalDataNeedsTheFlag) {
    TempDir tmp;
    fs::create_directories(tmp / "h");
    volio::test::write_file_bytes(tmp / "data.raw", std::vector<std::byte>(8, std::byte{42}));
    std::ofstream(tmp / "h" / "x.nhdr") << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                                           "data file: ../data.raw\n";
    auto no = run_cli({"info", (tmp / "h" / "x.nhdr").string()});
    EXPECT_EQ(no.exit_code, 7) << no.err;
    EXPECT_NE(no.err.find("--allow-external-data"), std::string::npos) << no.err;
    auto yes = run_cli({"validate", "--allow-external-data", (tmp / "h" / "x.nhdr").string()});
    EXPECT_EQ(yes.exit_code, 0) << yes.out << yes.err;
}

}  // namespace
