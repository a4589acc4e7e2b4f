// volio render --mode texture / texture-preint / texture-mip and --warp gl
// through the GL plugin; --version and formats --json say whether GL
// rendering is available; a context that cannot be made is exit 7 with the reason.
#include <string>

#include "cli_util.h"

namespace volio::test::cli {
namespace {

const std::string kSphere = std::string(VOLIO_SAMPLES_DIR) + "/sphere40x32x24.rvf";

TEST(GlCli, TextureModesRenderAndVersionSaysGl) {
#ifndef VOLIO_HAVE_GL_PLUGIN
    GTEST_SKIP() << "the GL plugin (libvolio-gl.so, OSMesa) is not built";
#else
    const auto v = run_cli({"--version"});
    ASSERT_EQ(v.exit_code, 0);
    EXPECT_NE(v.out.find("\nGL rendering: available ("), std::string::npos) << v.out;
    EXPECT_NE(v.out.find("OpenGL "), std::string::npos) << v.out;
    const auto f = run_cli({"formats", "--json"});
    VOLIO_PARSE_JSON(doc, f.out);
    EXPECT_TRUE(doc["gl_rendering"]["available"].b) << f.out;
    EXPECT_NE(doc["gl_rendering"]["description"].str.find("OpenGL "), std::string::npos) << f.out;
    for (const char* m : {"texture", "texture-preint", "texture-mip"}) {
        const auto r = run_cli({"render", kSphere, "--size", "32", "--mode", m, "--json"});
        EXPECT_EQ(r.exit_code, 0) << m << ": " << r.err;
    }
    const auto w = run_cli({"render", kSphere, "--size", "32", "--warp", "gl", "--json"});
    EXPECT_EQ(w.exit_code, 0) << w.err;
    const auto b = run_cli({"render", kSphere, "--size", "32", "--mode", "texture", "--brick", "9"});
    EXPECT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(run_cli({"render", kSphere, "--brick", "1"}).exit_code, 2);
    EXPECT_EQ(run_cli({"render", kSphere, "--warp", "gpu"}).exit_code, 2);
#endif
}

// Mesa refuses a 3.3 core context when told its GL is 2.1: the renderer says
// so (exit 7, unsupported), and so do --version and formats; nothing crashes.
TEST(GlCli, AContextThatCannotBeMadeIsExit7WithTheReason) {
#ifndef VOLIO_HAVE_GL_PLUGIN
    GTEST_SKIP() << "the GL plugin (libvolio-gl.so, OSMesa) is not built";
#else
    for (const char* env : {"MESA_GL_VERSION_OVERRIDE=2.1", "GALLIUM_DRIVER=nosuchdriver"}) {
        const auto r = run_program(VOLIO_CLI, {"render", kSphere, "--size", "16", "--mode", "texture"}, {env});
        EXPECT_EQ(r.exit_code, 7) << env << ": " << r.err;
        EXPECT_NE(r.err.find("volio render: GL rendering is unavailable: "), std::string::npos) << r.err;
        const auto w = run_program(VOLIO_CLI, {"render", kSphere, "--size", "16", "--warp", "gl"}, {env});
        EXPECT_EQ(w.exit_code, 7) << env << ": " << w.err;
        const auto v = run_program(VOLIO_CLI, {"--version"}, {env});
        EXPECT_EQ(v.exit_code, 0);
        EXPECT_NE(v.out.find("\nGL rendering: unavailable ("), std::string::npos) << v.out;
        const auto f = run_program(VOLIO_CLI, {"formats", "--json"}, {env});
        VOLIO_PARSE_JSON(doc, f.out);
        EXPECT_FALSE(doc["gl_rendering"]["available"].b) << f.out;
        EXPECT_FALSE(doc["gl_rendering"]["description"].str.empty());
        // The CPU modes do not need it.
        EXPECT_EQ(run_program(VOLIO_CLI, {"render", kSphere, "--size", "16"}, {env}).exit_code, 0);
    }
#endif
}

}  // namespace
}  // namespace volio::test::cli
