// Hostile raw layouts: past the file's size, huge dims, too many channels,
// bad option text. Refused quickly, before allocating.
#include <gtest/gtest.h>

#include "test_support.h"
#include "volio/io.h"

namespace {

using volio::Errc;

volio::Error refused(std::size_t file_bytes, const std::string& layout) {
    std::vector<std::byte> b(file_bytes, std::byte{1});
    volio::ReadOptions o;
    o.format = "raw";
    o.options = {{"raw", layout}};
    auto ov = volio::open(volio::memory_source(b), o);
    if (ov.ok()) return volio::make_error(Errc::ok, "", std::nullopt, "opened");
    return ov.take_error();
}

TEST(RawHostile, LayoutPastTheFileSize) {
    auto e = refused(1000, "10x10x11:uint8");
    EXPECT_EQ(e.code, Errc::corrupt);
    EXPECT_EQ(e.message, "raw layout 10x10x11:uint8 needs 1100 bytes, the file has only 1000 there");
    auto s = refused(1000, "10x10x10:uint8:skip1");
    EXPECT_EQ(s.code, Errc::corrupt);
    EXPECT_EQ(s.message, "raw layout 10x10x10:uint8:skip1 needs 1000 bytes after the 1 skipped, the file has only 999 there");
    auto k = refused(10, "1x1x1:uint8:skip11");
    EXPECT_EQ(k.code, Errc::corrupt);
    EXPECT_NE(k.message.find("skips 11 bytes, the file has only 10"), std::string::npos) << k.message;
}

TEST(RawHostile, HugeDimsAndChannels) {
    EXPECT_EQ(refused(100, "4000000000x4000000000x4000000000:float64").code, Errc::limit_exceeded);
    EXPECT_EQ(refused(100, "1x1x1:uint8:c1000000000").code, Errc::limit_exceeded);
    EXPECT_EQ(refused(100, "1x1x1x100000000:uint8").code, Errc::corrupt);  // the file cannot hold it
}

TEST(RawHostile, BadLayoutTextIsAUsageError) {
    auto e = refused(100, "10x10:uint8");
    EXPECT_EQ(e.code, Errc::usage);
    EXPECT_NE(e.message.find("WxHxD[xT]:TYPE"), std::string::npos) << e.message;
}

TEST(RawHostile, CliSaysWhatWasGuessed) {
    volio::test::TempDir d;
    volio::test::write_file_bytes(d / "v.dat", std::vector<std::byte>(16 * 16 * 16, std::byte{3}));
    auto r = volio::test::run_cli({"info", (d / "v.dat").string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("raw.guess = 16x16x16:uint8"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("raw.confidence = high (90%)"), std::string::npos) << r.out;
    auto past = volio::test::run_cli({"info", "--raw", "16x16x17:uint8", (d / "v.dat").string()});
    EXPECT_EQ(past.exit_code, 5) << past.err;
    EXPECT_NE(past.err.find("needs 4352 bytes"), std::string::npos) << past.err;
}

}  // namespace
