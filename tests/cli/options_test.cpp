// The shared parser and error policy: help, version, usage errors, option
// placement, `--`, SIZE values; and `volio formats`.
#include "cli_util.h"
#include "volio/format.h"

namespace volio::test::cli {
namespace {

const std::vector<std::string> kCommands{"info", "convert", "validate", "formats"};

TEST(OptionsCli, EveryCommandHasHelp) {
    for (const auto& c : kCommands) {
        for (const char* flag : {"--help", "-h"}) {
            auto r = run_cli({c, flag});
            EXPECT_EQ(r.exit_code, 0) << c << " " << flag;
            EXPECT_TRUE(r.out.starts_with("usage: volio " + c + " ")) << r.out;
            EXPECT_TRUE(contains(r.out, "--help")) << r.out;
            EXPECT_TRUE(contains(r.out, "exit status")) << r.out;
            EXPECT_EQ(r.err, "");
        }
        // Help wins over missing arguments and comes after other options too.
        EXPECT_EQ(run_cli({c, "--json", "--help"}).exit_code, c == "convert" ? 2 : 0);
        auto h = run_cli({"help", c});
        EXPECT_EQ(h.exit_code, 0);
        EXPECT_EQ(h.out, run_cli({c, "--help"}).out);
    }
}

TEST(OptionsCli, MainHelpAndVersion) {
    auto r = run_cli({"--help"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_TRUE(r.out.starts_with("usage: volio COMMAND")) << r.out;
    for (const auto& c : kCommands) EXPECT_TRUE(contains(r.out, "\n  " + c + " ")) << c;
    EXPECT_TRUE(contains(r.out, "   9  output exists")) << r.out;
    auto v = run_cli({"--version"});
    EXPECT_EQ(v.exit_code, 0);
    EXPECT_TRUE(v.out.starts_with("volio ")) << v.out;
    EXPECT_EQ(v.out.back(), '\n');
}

TEST(OptionsCli, NoCommandOrAnUnknownOneIsAUsageError) {
    auto none = run_cli({});
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_TRUE(contains(none.err, "usage")) << none.err;
    auto bad = run_cli({"frobnicate"});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_TRUE(contains(bad.err, "volio: no command named 'frobnicate'")) << bad.err;
    EXPECT_TRUE(contains(bad.err, "volio --help")) << bad.err;
    EXPECT_EQ(run_cli({"--bogus"}).exit_code, 2);
}

TEST(OptionsCli, UnknownOptionIsAUsageErrorPointingAtHelp) {
    for (const auto& c : kCommands) {
        auto r = run_cli({c, "--bogus"});
        EXPECT_EQ(r.exit_code, 2) << c;
        EXPECT_EQ(r.out, "");
        EXPECT_TRUE(contains(r.err, "volio " + c + ": unknown option '--bogus'")) << r.err;
        EXPECT_TRUE(contains(r.err, "volio " + c + " --help")) << r.err;
    }
    EXPECT_EQ(run_cli({"info", "-x", "a.rvf"}).exit_code, 2);
    EXPECT_EQ(run_cli({"info", "--json=yes", "a.rvf"}).exit_code, 2);
}

TEST(OptionsCli, MissingArguments) {
    auto r = run_cli({"info", "a.rvf", "--max-memory"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "--max-memory needs an argument SIZE")) << r.err;
    auto range = run_cli({"convert", "a.rvf", "b.rvf", "--type", "uint8", "--range", "0"});
    EXPECT_EQ(range.exit_code, 2);
    EXPECT_TRUE(contains(range.err, "--range needs 2 arguments MIN MAX")) << range.err;
    auto nofile = run_cli({"info"});
    EXPECT_EQ(nofile.exit_code, 2);
    EXPECT_TRUE(contains(nofile.err, "missing FILE")) << nofile.err;
    EXPECT_EQ(run_cli({"validate", "--json"}).exit_code, 2);
    EXPECT_EQ(run_cli({"formats", "extra"}).exit_code, 2);
}

TEST(OptionsCli, OptionsGoAnywhereAndDoubleDashEndsThem) {
    TempDir dir;
    write_volume(dir, "-odd.rvf", pattern_volume(3, 3, 3, 1, 1, SampleType::u8));
    std::string plain = write_volume(dir, "a.rvf", pattern_volume(3, 3, 3, 1, 1, SampleType::u8));
    EXPECT_EQ(run_cli({"info", "--json", plain}).out, run_cli({"info", plain, "--json"}).out);
    // "-odd.rvf" without a folder looks like an option; after "--" it is a file.
    auto opt = run_cli({"info", "-odd.rvf"});
    EXPECT_EQ(opt.exit_code, 2);
    auto cwd = std::filesystem::current_path();
    std::filesystem::current_path(dir.path());
    auto r = run_cli({"info", "--json", "--", "-odd.rvf"});
    std::filesystem::current_path(cwd);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    VOLIO_PARSE_JSON(j, r.out);
    EXPECT_EQ(j["path"].str, "-odd.rvf");
}

TEST(OptionsCli, SizesTakeSuffixes) {
    TempDir dir;
    std::string p = write_volume(dir, "c.rvf", pattern_volume(16, 16, 16, 1, 1, SampleType::u8));
    // validate holds the volume against the limit (info only reports it).
    for (const char* ok : {"4096", "4K", "4k", "4KiB", "4KB", "1M", "0.5M", "1G", "1T", "4096B"})
        EXPECT_EQ(run_cli({"validate", p, "--max-memory", ok}).exit_code, 0) << ok;
    for (const char* small : {"4095", "3K", "0.001M"})
        EXPECT_EQ(run_cli({"validate", p, "--max-memory", small}).exit_code, 6) << small;
    for (const char* bad : {"", "K", "12Q", "-1", "1KK", "0", "99999999999T", "1 K"}) {
        auto r = run_cli({"info", p, "--max-memory", bad});
        EXPECT_EQ(r.exit_code, 2) << bad;
        EXPECT_TRUE(contains(r.err, "--max-memory")) << r.err;
    }
}

TEST(FormatsCli, ListsTheRegistry) {
    auto r = run_cli({"formats"});
    ASSERT_EQ(r.exit_code, 0);
    EXPECT_TRUE(r.out.starts_with("NAME ")) << r.out;
    // Column widths follow the longest name and extension list: compare the words.
    std::string words;
    for (char c : r.out)
        if (c != ' ' || (!words.empty() && words.back() != ' ')) words += c;
    EXPECT_TRUE(contains(words, "\nrvf yes yes .rvf ")) << r.out;
    EXPECT_TRUE(contains(r.out, std::string(find_format("rvf")->holds))) << r.out;

    auto j = run_cli({"formats", "--json"});
    ASSERT_EQ(j.exit_code, 0);
    VOLIO_PARSE_JSON(doc, j.out);
    EXPECT_EQ(doc["schema"].str, "volio-formats/1");
    ASSERT_EQ(doc["formats"].size(), volio::formats().size());
    for (std::size_t i = 0; i < doc["formats"].size(); ++i) {
        const JValue& f = doc["formats"][i];
        const FormatInfo* info = volio::formats()[i];
        EXPECT_EQ(f["name"].str, info->name);
        EXPECT_EQ(f["holds"].str, info->holds);
        EXPECT_EQ(f["description"].str, info->description);
        EXPECT_EQ(f["read"].b, info->make_reader != nullptr);
        EXPECT_EQ(f["write"].b, info->make_writer != nullptr);
        ASSERT_EQ(f["extensions"].size(), info->extensions.size());
    }
    EXPECT_EQ(doc["formats"][0]["name"].str, "rvf");
    EXPECT_EQ(doc["formats"][0]["extensions"][0].str, "rvf");
}

}  // namespace
}  // namespace volio::test::cli
