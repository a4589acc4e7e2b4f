// volio formats lists each format's writer and reader options; --read-option
// refuses a key no format takes; convert --help and the readers' --help list them.
#include <string>

#include "cli_util.h"

namespace volio::test::cli {
namespace {

TEST(FormatsCli, JsonListsEveryFormatsOptions) {
    auto r = run_cli({"formats", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string error;
    auto j = parse_json(r.out, &error);
    ASSERT_TRUE(j) << error;
    const JValue& list = (*j)["formats"];
    ASSERT_EQ(list.size(), formats().size());
    std::size_t options = 0;
    for (std::size_t i = 0; i < list.size(); ++i) {
        const FormatInfo* f = formats()[i];
        ASSERT_EQ(list[i]["name"].str, f->name);
        for (const auto& [field, want] : {std::pair{"write_options", &f->write_options},
                                          std::pair{"read_options", &f->read_options}}) {
            const JValue& got = list[i][field];
            ASSERT_EQ(got.size(), want->size()) << f->name << " " << field;
            for (std::size_t k = 0; k < got.size(); ++k) {
                EXPECT_EQ(got[k]["key"].str, (*want)[k].key);
                EXPECT_EQ(got[k]["values"].str, (*want)[k].values);
                EXPECT_EQ(got[k]["description"].str, (*want)[k].description);
                ++options;
            }
        }
    }
    EXPECT_GE(options, 17u);
}

TEST(FormatsCli, TextListsOptionsUnderTheirFormat) {
    auto r = run_cli({"formats"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "  --option compression=rle|none  Virvo RLE for the voxels"));
    EXPECT_TRUE(contains(r.out, "  --option encoding=raw|gzip|bzip2|ascii|hex  how the data is stored"));
    EXPECT_TRUE(contains(r.out, "  --read-option nrrd-endian=little|big|header  "));
    // Each option line follows its own format's lines, before the next format.
    const auto xvf = r.out.find("\nxvf "), raw = r.out.find("\nraw "), flavor = r.out.find("--option flavor=");
    ASSERT_NE(flavor, std::string::npos);
    EXPECT_LT(xvf, flavor);
    EXPECT_LT(flavor, raw);
}

TEST(FormatsCli, ConvertHelpListsWriterOptions) {
    auto r = run_cli({"convert", "--help"});
    ASSERT_EQ(r.exit_code, 0);
    EXPECT_TRUE(contains(r.out, "  xvf: flavor=binary|virvo, compression=rle|none\n")) << r.out;
    EXPECT_TRUE(contains(r.out, "  tiff: compression=none|deflate\n"));
    EXPECT_TRUE(contains(r.out, "  nrrd: detached=1|0,\n"));
    EXPECT_TRUE(contains(r.out, "        encoding=raw|gzip|bzip2|ascii|hex,\n"));
    // The readers' keys are under --read-option, in every reading command.
    for (const char* cmd : {"info", "convert", "validate", "thumb", "render", "compare"}) {
        auto h = run_cli({cmd, "--help"});
        EXPECT_TRUE(contains(h.out, "  nrrd: allow-external-data=1|0,\n")) << cmd;
        EXPECT_TRUE(contains(h.out, "        nrrd-endian=little|big|header\n")) << cmd;
        EXPECT_TRUE(contains(h.out, "  pnm: series-of=yes|no, single-file=yes|no\n")) << cmd;
    }
}

TEST(FormatsCli, UnknownReadOptionIsRefusedByName) {
    const std::string in = (samples_dir() / "checker32.rvf").string();
    auto r = run_cli({"info", in, "--read-option", "nrrd-endain=little"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "--read-option nrrd-endain: no format takes this option")) << r.err;
    EXPECT_EQ(r.out, "");
    // A listed key of another format is fine: one command line may serve several inputs.
    auto ok = run_cli({"info", in, "--read-option", "nrrd-endian=little"});
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST(FormatsCli, UnknownWriterOptionIsRefusedByName) {
    TempDir dir;
    const std::string in = (samples_dir() / "checker32.rvf").string();
    auto r = run_cli({"convert", in, (dir / "o.xvf").string(), "--option", "compresion=none"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "compresion")) << r.err;
    auto ok = run_cli({"convert", in, (dir / "o.nrrd").string(), "--option", "encoding=gzip"});
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

}  // namespace
}  // namespace volio::test::cli
