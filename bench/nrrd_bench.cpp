// Nrrd read throughput against its floors, and teem's `unu` on the same files.
//
//   ./build/bench/nrrd_bench --benchmark_counters_tabular=true
//
// - gzip: volio::read of a gzip Nrrd vs zlib's own inflate of the same gzip
//   payload (in memory) into a fresh buffer. Target: volio within 1.2x.
// - raw: volio::read of a raw Nrrd vs pread of the file's bytes into a fresh
//   buffer (page cache warm, page faults included). Target: volio >= 0.7x.
// - unu: `teem-unu save -f nrrd -e raw` converting each file (process included),
//   to report the ratio; skipped when teem-unu is missing.
// The volume: 256^3 int16 (32 MiB), a smooth field plus noise (gzip ~2.5:1).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "volio/io.h"

namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kN = 256;

fs::path bench_dir() {
    fs::path p = fs::temp_directory_path() / "volio-bench";
    fs::create_directories(p);
    return p;
}

// ct.raw.nrrd and ct.gz.nrrd, written once by volio.
const fs::path& file(bool gzip) {
    static const fs::path raw = bench_dir() / "nrrd_ct_i16.raw.nrrd";
    static const fs::path gz = bench_dir() / "nrrd_ct_i16.gz.nrrd";
    static bool made = false;
    if (!made) {
        volio::Spec s;
        s.dims = {kN, kN, kN};
        s.type = volio::SampleType::i16;
        s.set_channels(1);
        s.reset_ranges();
        volio::Volume v = volio::Volume::allocate(s);
        auto smp = v.samples<std::int16_t>(0);
        std::uint32_t r = 12345;
        for (std::uint64_t z = 0, i = 0; z < kN; ++z)
            for (std::uint64_t y = 0; y < kN; ++y)
                for (std::uint64_t x = 0; x < kN; ++x, ++i) {
                    r = r * 1664525u + 1013904223u;
                    const double d = std::sqrt(double((x - 128) * (x - 128) + (y - 128) * (y - 128) + (z - 128) * (z - 128)));
                    smp[i] = static_cast<std::int16_t>((d < 100 ? 1000 - 4 * d : -1000) + ((r >> 24) & 31));
                }
        volio::WriteOptions wo;
        if (!volio::write(v, raw.string()).ok()) std::abort();
        wo.options = {{"encoding", "gzip"}};
        if (!volio::write(v, gz.string(), wo).ok()) std::abort();
        made = true;
    }
    return gzip ? gz : raw;
}

std::vector<char> slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const std::uint64_t kBytes = kN * kN * kN * 2;

// Fresh output memory for each iteration: malloc'd (as a plain loader would), or
// the model's FrameBuffer (what volio itself uses: huge pages where allowed),
// to separate the decoder's cost from the page faults of a fresh buffer.
template <bool kFrameBuffer>
struct Fresh {
    std::unique_ptr<char[]> heap;
    volio::FrameBuffer fb;
    explicit Fresh(std::size_t n) {
        if constexpr (kFrameBuffer) fb = volio::FrameBuffer(n);
        else heap.reset(new char[n]);
    }
    char* get() { return kFrameBuffer ? reinterpret_cast<char*>(fb.data()) : heap.get(); }
};

template <bool kFrameBuffer>
void BM_ZlibInflate(benchmark::State& state) {
    const auto f = slurp(file(true));
    const std::string text(f.data(), std::min<std::size_t>(f.size(), 4096));
    const std::size_t payload = text.find("\n\n") + 2;  // after the attached header
    state.counters["file_MB"] = static_cast<double>(f.size()) / 1e6;
    for (auto _ : state) {
        Fresh<kFrameBuffer> out(kBytes);
        z_stream zs{};
        inflateInit2(&zs, 15 + 32);
        zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(f.data() + payload));
        zs.avail_in = static_cast<uInt>(f.size() - payload);
        zs.next_out = reinterpret_cast<Bytef*>(out.get());
        zs.avail_out = static_cast<uInt>(kBytes);
        if (inflate(&zs, Z_FINISH) != Z_STREAM_END) state.SkipWithError("inflate failed");
        inflateEnd(&zs);
        benchmark::DoNotOptimize(out.get());
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * kBytes));
}

void BM_NrrdGzipRead(benchmark::State& state) {
    const std::string p = file(true).string();
    for (auto _ : state) {
        auto v = volio::read(p);
        if (!v.ok()) state.SkipWithError(v.error().to_string().c_str());
        benchmark::DoNotOptimize(v);
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * kBytes));
}

template <bool kFrameBuffer>
void BM_ReadFloor(benchmark::State& state) {
    const fs::path p = file(false);
    (void)slurp(p);  // page cache warm
    const std::size_t n = fs::file_size(p);
    for (auto _ : state) {
        Fresh<kFrameBuffer> buf(n);
        int fd = ::open(p.c_str(), O_RDONLY);
        std::size_t done = 0;
        while (done < n) {
            ssize_t k = ::pread(fd, buf.get() + done, n - done, static_cast<off_t>(done));
            if (k <= 0) break;
            done += static_cast<std::size_t>(k);
        }
        ::close(fd);
        benchmark::DoNotOptimize(buf.get());
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * kBytes));
}

void BM_NrrdRawRead(benchmark::State& state) {
    const std::string p = file(false).string();
    for (auto _ : state) {
        auto v = volio::read(p);
        if (!v.ok()) state.SkipWithError(v.error().to_string().c_str());
        benchmark::DoNotOptimize(v);
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * kBytes));
}

// The same conversion in volio (read + atomic write, fsync included), to compare with unu.
void BM_NrrdConvertGzipToRaw(benchmark::State& state) {
    const std::string in = file(true).string(), out = (bench_dir() / "volio_out.nrrd").string();
    for (auto _ : state) {
        auto v = volio::read(in);
        if (!v.ok() || !volio::write(*v, out).ok()) state.SkipWithError("convert failed");
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * kBytes));
}

// teem-unu save converting the file to raw (a whole process: read, decode, write).
void unu_save(benchmark::State& state, bool gzip) {
    if (std::system("teem-unu about > /dev/null 2>&1") != 0) {
        state.SkipWithError("teem-unu not installed");
        return;
    }
    const std::string cmd = "teem-unu save -i " + file(gzip).string() + " -f nrrd -e raw -o " +
                            (bench_dir() / "unu_out.nrrd").string();
    for (auto _ : state)
        if (std::system(cmd.c_str()) != 0) state.SkipWithError("teem-unu failed");
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * kBytes));
}
void BM_UnuSaveGzipToRaw(benchmark::State& state) { unu_save(state, true); }
void BM_UnuSaveRawToRaw(benchmark::State& state) { unu_save(state, false); }

}  // namespace

BENCHMARK(BM_ZlibInflate<false>)->Name("BM_ZlibInflate/malloc")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ZlibInflate<true>)->Name("BM_ZlibInflate/framebuffer")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NrrdGzipRead)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadFloor<false>)->Name("BM_ReadFloor/malloc")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadFloor<true>)->Name("BM_ReadFloor/framebuffer")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NrrdRawRead)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NrrdConvertGzipToRaw)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_UnuSaveGzipToRaw)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_UnuSaveRawToRaw)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
