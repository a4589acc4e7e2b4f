// RVF read throughput against the read floor, and header-only `info`.
//
//   ./build/bench/io_bench --benchmark_counters_tabular=true
//
// The floor is what any loader that allocates the whole volume pays: pread of
// the file's bytes into a freshly allocated buffer (page cache warm), page
// faults included (reference/io-anchors.md, row 41). The figure to report is
// BM_RvfRead's bytes_per_second divided by BM_ReadFloor's.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "codecs/endian.h"
#include "volio/io.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;

fs::path bench_dir() {
    fs::path p = fs::temp_directory_path() / "volio-bench";
    fs::create_directories(p);
    return p;
}

// An RVF of w*h*d voxels with non-trivial content (written once, reused).
fs::path make_rvf(std::uint16_t w, std::uint16_t h, std::uint16_t d, bool sparse) {
    fs::path p = bench_dir() / ("bench_" + std::to_string(w) + "x" + std::to_string(h) + "x" +
                                std::to_string(d) + (sparse ? "_sparse" : "") + ".rvf");
    const std::uint64_t bytes = std::uint64_t{w} * h * d;
    std::error_code ec;
    if (fs::exists(p, ec) && fs::file_size(p, ec) == bytes + 6) return p;
    std::FILE* f = std::fopen(p.c_str(), "wb");
    std::byte hdr[6];
    volio::endian::store_be16(hdr, w);
    volio::endian::store_be16(hdr + 2, h);
    volio::endian::store_be16(hdr + 4, d);
    std::fwrite(hdr, 1, 6, f);
    if (sparse) {
        // Only the header matters for `info`: leave the voxels as a hole.
        std::fclose(f);
        fs::resize_file(p, bytes + 6);
        return p;
    }
    std::vector<unsigned char> slice(std::uint64_t{w} * h);
    for (std::uint32_t z = 0; z < d; ++z) {
        for (std::size_t i = 0; i < slice.size(); ++i) slice[i] = static_cast<unsigned char>((i * 7 + z * 13) >> 3);
        std::fwrite(slice.data(), 1, slice.size(), f);
    }
    std::fclose(f);
    return p;
}

constexpr std::uint16_t kW = 512, kH = 512, kD = 512;  // 128 MiB

void warm(const fs::path& p) {
    int fd = ::open(p.c_str(), O_RDONLY);
    std::vector<char> buf(1 << 20);
    while (::read(fd, buf.data(), buf.size()) > 0) {}
    ::close(fd);
}

void BM_ReadFloor(benchmark::State& state) {
    fs::path p = make_rvf(kW, kH, kD, false);
    warm(p);
    const std::size_t n = fs::file_size(p);
    for (auto _ : state) {
        std::unique_ptr<char[]> buf(new char[n]);
        int fd = ::open(p.c_str(), O_RDONLY);
        std::size_t done = 0;
        while (done < n) {
            ssize_t r = ::pread(fd, buf.get() + done, n - done, static_cast<off_t>(done));
            if (r <= 0) break;
            done += static_cast<std::size_t>(r);
        }
        ::close(fd);
        benchmark::DoNotOptimize(buf.get());
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_ReadFloor)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RvfRead(benchmark::State& state) {
    fs::path p = make_rvf(kW, kH, kD, false);
    warm(p);
    const std::size_t n = fs::file_size(p);
    for (auto _ : state) {
        auto v = volio::read(p.string());
        if (!v) state.SkipWithError(v.error().to_string().c_str());
        benchmark::DoNotOptimize(v);
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_RvfRead)->Unit(benchmark::kMillisecond)->UseRealTime();

// In-process header parse of a 1 GiB RVF (1024^3).
void BM_OpenHeader1GiB(benchmark::State& state) {
    fs::path p = make_rvf(1024, 1024, 1024, true);
    for (auto _ : state) {
        auto ov = volio::open(p.string());
        if (!ov) state.SkipWithError(ov.error().to_string().c_str());
        benchmark::DoNotOptimize(ov);
    }
}
BENCHMARK(BM_OpenHeader1GiB)->Unit(benchmark::kMicrosecond);

// The whole `volio info FILE` process on the 1 GiB RVF, start-up included.
void BM_CliInfo1GiB(benchmark::State& state) {
    fs::path p = make_rvf(1024, 1024, 1024, true);
    std::string cli = VOLIO_CLI, arg1 = "info", arg2 = p.string();
    char* argv[] = {cli.data(), arg1.data(), arg2.data(), nullptr};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    for (auto _ : state) {
        pid_t pid;
        if (posix_spawn(&pid, cli.c_str(), &fa, nullptr, argv, environ) != 0) {
            state.SkipWithError("cannot start volio");
            break;
        }
        int st = 0;
        ::waitpid(pid, &st, 0);
        if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
            state.SkipWithError("volio info failed");
            break;
        }
    }
    posix_spawn_file_actions_destroy(&fa);
}
BENCHMARK(BM_CliInfo1GiB)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
