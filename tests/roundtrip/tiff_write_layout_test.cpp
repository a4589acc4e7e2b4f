// TIFF writer's layout: files written straight into a seekable output are the
// same bytes as those assembled in memory for one that cannot seek; pages,
// strips and IFDs lie in page order, each strip where libtiff says; Deflate
// strips (encoded on all cores) decode through libtiff to the voxels; ten
// thousand pages; a failing output is reported as itself.
#include <gtest/gtest.h>

#include <tiffio.h>

#include <cstring>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::SampleType;
using volio::test::TempDir;

// Collects the output like a pipe: no seeking back.
class PipeSink final : public volio::Sink {
public:
    const std::string& name() const override { return name_; }
    volio::Status write(std::span<const std::byte> b) override {
        data.insert(data.end(), b.begin(), b.end());
        return volio::Status::success();
    }
    using Sink::write;
    std::uint64_t written() const override { return data.size(); }
    std::vector<std::byte> data;

private:
    std::string name_ = "<pipe>";
};

// A seekable output that fails once `limit` bytes are written, as a full disk does.
class FullSink final : public volio::Sink {
public:
    explicit FullSink(std::uint64_t limit) : limit_(limit) {}
    const std::string& name() const override { return name_; }
    volio::Status write(std::span<const std::byte> b) override {
        if (inner_.written() + b.size() > limit_)
            return volio::make_error(volio::Errc::output_failed, name_, std::nullopt, "write failed: No space left");
        return inner_.write(b);
    }
    using Sink::write;
    std::uint64_t written() const override { return inner_.written(); }
    bool seekable() const override { return true; }
    volio::Status overwrite(std::uint64_t at, std::span<const std::byte> b) override { return inner_.overwrite(at, b); }
    volio::Status truncate(std::uint64_t size) override { return inner_.truncate(size); }

private:
    std::string name_ = "full.tif";
    std::uint64_t limit_;
    volio::MemorySink inner_;
};

volio::Status write_to(const volio::Volume& v, volio::Sink& out, const std::string& compression) {
    auto w = volio::find_format("tiff")->make_writer();
    if (auto st = w->configure({{"compression", compression}}); !st) return st;
    return w->write(v, out);
}

TEST(TiffWrite, StreamedFileIsTheBytesOfTheOneAssembledInMemory) {
    std::vector<volio::Volume> volumes;
    volumes.push_back(volio::test::pattern_volume(33, 17, 5, 1, 1, SampleType::u8, 1));
    volumes.push_back(volio::test::pattern_volume(20, 9, 3, 3, 2, SampleType::u16, 2));  // channel pages, frames
    volumes.push_back(volio::test::pattern_volume(12, 7, 4, 1, 3, SampleType::u8, 3));   // RGB pages
    volumes.push_back(volio::test::pattern_volume(9, 5, 2, 2, 1, SampleType::f64, 4));
    volio::Volume pal = volio::test::pattern_volume(16, 4, 3, 1, 1, SampleType::u16, 5);
    volio::TransferFunction tf;
    tf.table.assign(4 * 65536, 255);  // an opaque 16-bit colour map on every page
    pal.spec.transfer_functions = {tf};
    volumes.push_back(std::move(pal));
    for (std::size_t i = 0; i < volumes.size(); ++i)
        for (const char* comp : {"none", "deflate"}) {
            SCOPED_TRACE("volume " + std::to_string(i) + " " + comp);
            volio::MemorySink streamed;
            PipeSink assembled;
            ASSERT_TRUE(write_to(volumes[i], streamed, comp).ok());
            ASSERT_TRUE(write_to(volumes[i], assembled, comp).ok());
            EXPECT_EQ(streamed.data(), assembled.data);
            auto ov = volio::open(volio::memory_source(streamed.data()));
            ASSERT_TRUE(ov.ok()) << ov.error().to_string();
            auto back = ov->read_all();
            ASSERT_TRUE(back.ok()) << back.error().to_string();
            EXPECT_TRUE(volio::test::same_voxels(volumes[i], *back));
        }
}

struct Strip {
    std::uint64_t offset, bytes;
};

// Every page's IFD offset and strips, in chain order.
void read_layout(TIFF* tif, std::vector<std::uint64_t>& ifds, std::vector<std::vector<Strip>>& strips) {
    do {
        ifds.push_back(TIFFCurrentDirOffset(tif));
        std::vector<Strip> s;
        for (tstrip_t k = 0; k < TIFFNumberOfStrips(tif); ++k)
            s.push_back({TIFFGetStrileOffset(tif, k), TIFFGetStrileByteCount(tif, k)});
        strips.push_back(std::move(s));
    } while (TIFFReadDirectory(tif));
}

// Each page's strips follow the previous page's IFD, in order, and its IFD follows them.
void expect_pages_in_order(const std::vector<std::uint64_t>& ifds, const std::vector<std::vector<Strip>>& strips) {
    std::uint64_t end = 8;  // the classic header
    for (std::size_t p = 0; p < ifds.size(); ++p) {
        for (const Strip& s : strips[p]) {
            ASSERT_GE(s.offset, end) << "page " << p;
            end = s.offset + s.bytes;
        }
        ASSERT_GE(ifds[p], end) << "page " << p;
        end = ifds[p];
    }
}

TEST(TiffWrite, DeflateStripsDecodeThroughLibtiffInPageOrder) {
    TempDir tmp;
    // 300 x 1000 uint16, two channels: 600-byte rows, 436-row strips (256 KiB), three per page.
    volio::Volume v = volio::test::pattern_volume(300, 1000, 3, 1, 2, SampleType::u16, 6);
    auto s = v.samples<std::uint16_t>(0);
    for (std::size_t i = 0; i < s.size(); ++i)
        if (i % 7 < 4) s[i] = static_cast<std::uint16_t>(i / 600);  // runs a predictor and zlib shrink
    volio::WriteOptions w;
    w.options = {{"compression", "deflate"}};
    ASSERT_TRUE(volio::write(v, (tmp / "d.tif").string(), w).ok());
    TIFF* tif = TIFFOpen((tmp / "d.tif").c_str(), "r");
    ASSERT_NE(tif, nullptr);
    std::vector<std::uint64_t> ifds;
    std::vector<std::vector<Strip>> strips;
    read_layout(tif, ifds, strips);
    ASSERT_EQ(ifds.size(), 6u);  // 2 channels x 3 slices
    expect_pages_in_order(ifds, strips);
    for (std::size_t p = 0; p < 6; ++p) {
        SCOPED_TRACE("page " + std::to_string(p));
        ASSERT_TRUE(TIFFSetDirectory(tif, static_cast<tdir_t>(p)));
        std::uint16_t compression = 0, predictor = 0;
        std::uint32_t rows = 0;
        TIFFGetField(tif, TIFFTAG_COMPRESSION, &compression);
        TIFFGetField(tif, TIFFTAG_PREDICTOR, &predictor);
        TIFFGetField(tif, TIFFTAG_ROWSPERSTRIP, &rows);
        EXPECT_EQ(compression, COMPRESSION_ADOBE_DEFLATE);
        EXPECT_EQ(predictor, PREDICTOR_HORIZONTAL);
        EXPECT_EQ(rows, 436u);
        ASSERT_EQ(TIFFNumberOfStrips(tif), 3u);
        const std::size_t c = p % 2, z = p / 2;
        std::vector<std::uint16_t> strip(436 * 300);
        for (tstrip_t k = 0; k < 3; ++k) {
            const std::size_t n = k < 2 ? 436 : 128;
            ASSERT_EQ(TIFFReadEncodedStrip(tif, k, strip.data(), -1), static_cast<tmsize_t>(n * 600));
            for (std::size_t i = 0; i < n * 300; ++i)
                ASSERT_EQ(strip[i], s[((z * 1000 + k * 436) * 300 + i) * 2 + c]) << "strip " << k << " sample " << i;
        }
    }
    TIFFClose(tif);
}

TEST(TiffWrite, TenThousandPagesOneStripEach) {
    TempDir tmp;
    volio::Volume v = volio::test::pattern_volume(3, 2, 10000, 1, 1, SampleType::u8, 8);
    ASSERT_TRUE(volio::write(v, (tmp / "many.tif").string()).ok());
    auto back = volio::read((tmp / "many.tif").string());
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(volio::test::same_voxels(v, *back));
    TIFF* tif = TIFFOpen((tmp / "many.tif").c_str(), "r");
    ASSERT_NE(tif, nullptr);
    std::vector<std::uint64_t> ifds;
    std::vector<std::vector<Strip>> strips;
    read_layout(tif, ifds, strips);
    TIFFClose(tif);
    ASSERT_EQ(ifds.size(), 10000u);
    expect_pages_in_order(ifds, strips);
    for (const auto& s : strips) {
        ASSERT_EQ(s.size(), 1u);
        ASSERT_EQ(s[0].bytes, 6u);
    }
}

TEST(TiffWrite, AFailingOutputIsReportedAsItself) {
    volio::Volume v = volio::test::pattern_volume(64, 64, 8, 1, 1, SampleType::u8, 9);
    for (const char* comp : {"none", "deflate"})
        for (std::uint64_t limit : {4u, 5000u, 20000u}) {
            SCOPED_TRACE(std::string(comp) + " after " + std::to_string(limit) + " bytes");
            FullSink out(limit);
            auto st = write_to(v, out, comp);
            ASSERT_FALSE(st.ok());
            EXPECT_EQ(st.error().code, volio::Errc::output_failed);
            EXPECT_NE(st.error().to_string().find("No space left"), std::string::npos) << st.error().to_string();
        }
}

}  // namespace
