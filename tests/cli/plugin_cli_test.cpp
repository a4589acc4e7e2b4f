// The format plugins (libvolio/src/io/plugin.h): where the CLI finds them, and
// what it says when one is missing.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "cli_util.h"

namespace fs = std::filesystem;
using volio::test::cli::contains;
using volio::test::run_cli;
using volio::test::run_program;
using volio::test::TempDir;

namespace {

// A copy of the CLI in DIR/bin, with nothing beside it.
std::string lone_cli(const TempDir& dir) {
    fs::create_directories(dir / "bin");
    const fs::path exe = dir / "bin" / "volio";
    fs::copy_file(VOLIO_CLI, exe);
    return exe.string();
}

bool installed_plugins() { return fs::exists(fs::path(VOLIO_PLUGIN_INSTALL_DIR) / "libvolio-tiff.so"); }

}  // namespace

TEST(PluginCli, MissingPluginIsAClearErrorAndOtherFormatsStillWork) {
    if (installed_plugins()) GTEST_SKIP() << "plugins installed in " << VOLIO_PLUGIN_INSTALL_DIR;
    TempDir tmp;
    const std::string rvf = std::string(VOLIO_SAMPLES_DIR) + "/sphere40x32x24.rvf";
    const std::string tif = (tmp / "sphere.tif").string();
    ASSERT_EQ(run_cli({"convert", rvf, tif}).exit_code, 0);
    fs::create_directories(tmp / "empty");
    const std::string exe = lone_cli(tmp);
    const std::vector<std::string> env{"VOLIO_PLUGIN_DIR=" + (tmp / "empty").string()};

    auto core = run_program(exe, {"info", rvf}, env);
    EXPECT_EQ(core.exit_code, 0) << core.err;
    EXPECT_TRUE(contains(core.out, "dims:               40x32x24")) << core.out;

    auto r = run_program(exe, {"info", tif}, env);
    EXPECT_EQ(r.exit_code, 7) << r.err;  // unsupported
    EXPECT_TRUE(contains(r.err, tif)) << r.err;
    EXPECT_TRUE(contains(r.err, "the tiff format is unavailable: the plugin libvolio-tiff.so is not installed"))
        << r.err;

    auto w = run_program(exe, {"convert", rvf, (tmp / "out.tif").string()}, env);
    EXPECT_EQ(w.exit_code, 7) << w.err;
    EXPECT_TRUE(contains(w.err, "libvolio-tiff.so is not installed")) << w.err;
    EXPECT_FALSE(fs::exists(tmp / "out.tif"));

    auto d = run_program(exe, {"info", "--format", "dicom", rvf}, env);
    EXPECT_EQ(d.exit_code, 7) << d.err;
    EXPECT_TRUE(contains(d.err, "libvolio-dicom.so is not installed")) << d.err;
    // A folder and a list of files reach the DICOM reader by other paths.
    fs::create_directories(tmp / "series");
    std::string dicm(132, '\0');
    dicm.replace(128, 4, "DICM");
    for (const char* name : {"a.dcm", "b.dcm"}) {
        std::FILE* f = std::fopen((tmp / "series" / name).c_str(), "wb");
        ASSERT_NE(f, nullptr);
        std::fwrite(dicm.data(), 1, dicm.size(), f);
        std::fclose(f);
    }
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"info", (tmp / "series").string()},
          std::vector<std::string>{"info", (tmp / "series" / "a.dcm").string(), (tmp / "series" / "b.dcm").string()}}) {
        auto s = run_program(exe, args, env);
        EXPECT_EQ(s.exit_code, 7) << args[1] << ": " << s.err;
        EXPECT_TRUE(contains(s.err, "libvolio-dicom.so is not installed")) << s.err;
    }
}

TEST(PluginCli, FoundInLibdirBesideTheProgram) {
    TempDir tmp;
    const std::string rvf = std::string(VOLIO_SAMPLES_DIR) + "/sphere40x32x24.rvf";
    const std::string tif = (tmp / "sphere.tif").string();
    ASSERT_EQ(run_cli({"convert", rvf, tif}).exit_code, 0);
    const std::string exe = lone_cli(tmp);
    const fs::path plugins = tmp / VOLIO_PLUGIN_LIBDIR / "volio";
    fs::create_directories(plugins);
    fs::copy_file(fs::path(VOLIO_PLUGIN_BUILD_DIR) / "libvolio-tiff.so", plugins / "libvolio-tiff.so");
    // An empty VOLIO_PLUGIN_DIR is not a folder to look in.
    auto r = run_program(exe, {"info", tif}, {"VOLIO_PLUGIN_DIR="});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "dims:               40x32x24")) << r.out;
}
