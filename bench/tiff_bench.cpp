// TIFF read throughput: volio against the read floor and against libtiff's
// own TIFFReadEncodedStrip loop over the same file (teem-unu reads no TIFF).
//
//   ./build/bench/tiff_bench --benchmark_counters_tabular=true
//
// The file: 300 pages of 512x512 int16 (150 MiB, the size of io-anchors.md's
// ct_i16.tif), written by volio (one strip per page, as ImageJ and tifffile
// write), plus the same with 16-row strips and with Deflate. The figures to
// report are bytes_per_second of BM_TiffRead over BM_ReadFloor, and over
// BM_LibtiffStripLoop (which decodes into the same kind of buffer volio uses,
// so the difference is the reader, not the page faults).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <tiffio.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "volio/io.h"

namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kW = 512, kH = 512, kPages = 300;

fs::path bench_dir() {
    fs::path p = fs::temp_directory_path() / "volio-bench";
    fs::create_directories(p);
    return p;
}

// CT-like int16 content: smooth tissue, a bright ring, noise in the low bits.
volio::Volume ct_volume() {
    volio::Spec s;
    s.dims = {kW, kH, kPages};
    s.type = volio::SampleType::i16;
    s.reset_ranges();
    volio::Volume v = volio::Volume::allocate(s);
    auto d = v.samples<std::int16_t>(0);
    std::uint32_t noise = 12345;
    for (std::uint32_t z = 0; z < kPages; ++z)
        for (std::uint32_t y = 0; y < kH; ++y)
            for (std::uint32_t x = 0; x < kW; ++x) {
                const int dx = static_cast<int>(x) - 256, dy = static_cast<int>(y) - 256;
                const int r2 = dx * dx + dy * dy;
                noise = noise * 1103515245u + 12345u;
                int val = r2 > 230 * 230 ? -1000 : r2 > 200 * 200 ? 1200 : 40 + (x + y + z) % 60;
                d[(std::size_t{z} * kH + y) * kW + x] = static_cast<std::int16_t>(val + static_cast<int>((noise >> 16) & 7));
            }
    return v;
}

// Written once per process and layout, then reused (page cache warm).
fs::path make_tiff(const std::string& layout) {
    fs::path p = bench_dir() / ("bench_ct_i16_" + layout + ".tif");
    std::error_code ec;
    if (fs::exists(p, ec)) return p;
    static volio::Volume v = ct_volume();
    if (layout == "strips16") {
        // libtiff directly: 16-row strips, uncompressed.
        TIFF* tif = TIFFOpen(p.c_str(), "w");
        const std::size_t page = std::size_t{kW} * kH * 2;
        std::vector<std::byte> strip(std::size_t{kW} * 16 * 2);
        for (std::uint32_t z = 0; z < kPages; ++z) {
            TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, kW);
            TIFFSetField(tif, TIFFTAG_IMAGELENGTH, kH);
            TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 16);
            TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
            TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_INT);
            TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
            TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, 16);
            for (std::uint32_t s = 0; s < kH / 16; ++s) {
                std::memcpy(strip.data(), v.frames[0].data() + z * page + s * strip.size(), strip.size());
                TIFFWriteEncodedStrip(tif, s, strip.data(), static_cast<tmsize_t>(strip.size()));
            }
            TIFFWriteDirectory(tif);
        }
        TIFFClose(tif);
        return p;
    }
    volio::WriteOptions o;
    o.options = {{"compression", layout == "deflate" ? "deflate" : "none"}};
    if (auto st = volio::write(v, p.string(), o); !st) std::fprintf(stderr, "%s\n", st.error().to_string().c_str());
    return p;
}

void warm(const fs::path& p) {
    int fd = ::open(p.c_str(), O_RDONLY);
    std::vector<char> buf(1 << 20);
    while (::read(fd, buf.data(), buf.size()) > 0) {}
    ::close(fd);
}

const std::size_t kVoxelBytes = std::size_t{kW} * kH * kPages * 2;

// The file's bytes into a fresh buffer: malloc (what io_bench calls the floor),
// or the huge-page FrameBuffer volio allocates volumes in.
template <bool FrameBuf>
void BM_ReadFloor(benchmark::State& state) {
    fs::path p = make_tiff("volio");
    warm(p);
    const std::size_t n = fs::file_size(p);
    for (auto _ : state) {
        std::unique_ptr<char[]> heap;
        volio::FrameBuffer fb;
        char* buf = nullptr;
        if (FrameBuf) {
            fb = volio::FrameBuffer(n);
            buf = reinterpret_cast<char*>(fb.data());
        } else {
            heap.reset(new char[n]);
            buf = heap.get();
        }
        int fd = ::open(p.c_str(), O_RDONLY);
        std::size_t done = 0;
        while (done < n) {
            ssize_t r = ::pread(fd, buf + done, n - done, static_cast<off_t>(done));
            if (r <= 0) break;
            done += static_cast<std::size_t>(r);
        }
        ::close(fd);
        benchmark::DoNotOptimize(buf);
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK_TEMPLATE(BM_ReadFloor, false)->Name("BM_ReadFloor")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(BM_ReadFloor, true)->Name("BM_ReadFloorFrameBuffer")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TiffRead(benchmark::State& state, const std::string& layout) {
    fs::path p = make_tiff(layout);
    warm(p);
    for (auto _ : state) {
        auto v = volio::read(p.string());
        if (!v) {
            state.SkipWithError(v.error().to_string().c_str());
            break;
        }
        benchmark::DoNotOptimize(v->frames[0].data());
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * kVoxelBytes));
}
BENCHMARK_CAPTURE(BM_TiffRead, volio, std::string("volio"))->Name("BM_TiffRead")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_TiffRead, strips16, std::string("strips16"))->Name("BM_TiffReadStrips16")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_TiffRead, deflate, std::string("deflate"))->Name("BM_TiffReadDeflate")->Unit(benchmark::kMillisecond)->UseRealTime();

// libtiff alone: every page, every strip, TIFFReadEncodedStrip into a volume-sized buffer.
void BM_LibtiffStripLoop(benchmark::State& state, const std::string& layout) {
    fs::path p = make_tiff(layout);
    warm(p);
    TIFFSetWarningHandler(nullptr);
    for (auto _ : state) {
        volio::FrameBuffer out(kVoxelBytes);
        TIFF* tif = TIFFOpen(p.c_str(), "r");
        std::size_t at = 0;
        do {
            const tstrip_t n = TIFFNumberOfStrips(tif);
            for (tstrip_t s = 0; s < n; ++s) {
                tmsize_t got = TIFFReadEncodedStrip(tif, s, out.data() + at, static_cast<tmsize_t>(kVoxelBytes - at));
                if (got < 0) {
                    state.SkipWithError("TIFFReadEncodedStrip failed");
                    break;
                }
                at += static_cast<std::size_t>(got);
            }
        } while (TIFFReadDirectory(tif));
        TIFFClose(tif);
        if (at != kVoxelBytes) state.SkipWithError("short read");
        benchmark::DoNotOptimize(out.data());
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * kVoxelBytes));
}
BENCHMARK_CAPTURE(BM_LibtiffStripLoop, volio, std::string("volio"))->Name("BM_LibtiffStripLoop")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_LibtiffStripLoop, strips16, std::string("strips16"))->Name("BM_LibtiffStripLoopStrips16")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_LibtiffStripLoop, deflate, std::string("deflate"))->Name("BM_LibtiffStripLoopDeflate")->Unit(benchmark::kMillisecond)->UseRealTime();

// Writing the volume (uncompressed and Deflate) to a file, as `volio convert` does
// (atomic: temporary file, fsync, rename).
void BM_TiffWrite(benchmark::State& state, const std::string& compression) {
    static volio::Volume v = ct_volume();
    const fs::path out = bench_dir() / ("bench_write_" + compression + ".tif");
    volio::WriteOptions o;
    o.options = {{"compression", compression}};
    for (auto _ : state) {
        if (auto st = volio::write(v, out.string(), o); !st) {
            state.SkipWithError(st.error().to_string().c_str());
            break;
        }
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * kVoxelBytes));
}
BENCHMARK_CAPTURE(BM_TiffWrite, none, std::string("none"))->Name("BM_TiffWrite")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_TiffWrite, deflate, std::string("deflate"))->Name("BM_TiffWriteDeflate")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
