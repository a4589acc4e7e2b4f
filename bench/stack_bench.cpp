// PGM stack read throughput: 256 slices of 512x512 16-bit (128 MiB of voxels),
// against the read floor (pread of the same files into one fresh buffer) and
// teem's `unu join` of the same stack (which refuses 16-bit PGM) and of an
// 8-bit one of the same shape.
//
//   ./build/bench/stack_bench --benchmark_counters_tabular=true
//
// Target (issue 6): BM_PgmStack16Read >= 500 MB/s of voxels.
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

#include "volio/io.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;

constexpr int kW = 512, kH = 512, kD = 256;

// The stack slice_000.pgm .. slice_255.pgm (written once, reused).
fs::path make_stack(int bytes_per_sample) {
    fs::path dir = fs::temp_directory_path() / ("volio-bench-pgm" + std::to_string(8 * bytes_per_sample));
    fs::create_directories(dir);
    const std::size_t raster = std::size_t{kW} * kH * static_cast<std::size_t>(bytes_per_sample);
    std::vector<unsigned char> slice(raster);
    for (int z = 0; z < kD; ++z) {
        char name[32];
        std::snprintf(name, sizeof name, "slice_%03d.pgm", z);
        const fs::path p = dir / name;
        std::error_code ec;
        if (fs::exists(p, ec) && fs::file_size(p, ec) > raster) continue;
        for (std::size_t i = 0; i < raster; ++i) slice[i] = static_cast<unsigned char>((i * 7 + z * 13) >> 2);
        std::FILE* f = std::fopen(p.c_str(), "wb");
        std::fprintf(f, "P5\n%d %d\n%d\n", kW, kH, bytes_per_sample == 1 ? 255 : 65535);
        std::fwrite(slice.data(), 1, slice.size(), f);
        std::fclose(f);
    }
    return dir;
}

std::vector<fs::path> members(const fs::path& dir) {
    std::vector<fs::path> out;
    for (int z = 0; z < kD; ++z) {
        char name[32];
        std::snprintf(name, sizeof name, "slice_%03d.pgm", z);
        out.push_back(dir / name);
    }
    return out;
}

void warm(const fs::path& dir) {
    std::vector<char> buf(1 << 20);
    for (const auto& p : members(dir)) {
        int fd = ::open(p.c_str(), O_RDONLY);
        while (::read(fd, buf.data(), buf.size()) > 0) {}
        ::close(fd);
    }
}

constexpr std::size_t voxel_bytes(int bps) { return std::size_t{kW} * kH * kD * static_cast<std::size_t>(bps); }

void BM_ReadFloor16(benchmark::State& state) {
    const fs::path dir = make_stack(2);
    warm(dir);
    const auto files = members(dir);
    std::size_t total = 0;
    for (const auto& p : files) total += fs::file_size(p);
    for (auto _ : state) {
        std::unique_ptr<char[]> buf(new char[total]);
        std::size_t at = 0;
        for (const auto& p : files) {
            int fd = ::open(p.c_str(), O_RDONLY);
            ssize_t r;
            while ((r = ::read(fd, buf.get() + at, total - at)) > 0) at += static_cast<std::size_t>(r);
            ::close(fd);
        }
        benchmark::DoNotOptimize(buf.get());
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * voxel_bytes(2)));
}
BENCHMARK(BM_ReadFloor16)->Unit(benchmark::kMillisecond)->UseRealTime();

void read_stack(benchmark::State& state, int bps, const std::string& how) {
    const fs::path dir = make_stack(bps);
    warm(dir);
    const std::string input = how == "folder" ? dir.string() : (dir / "slice_%03d.pgm").string();
    for (auto _ : state) {
        auto v = volio::read(input);
        if (!v) {
            state.SkipWithError(v.error().to_string().c_str());
            break;
        }
        benchmark::DoNotOptimize(v->frames[0].data());
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * voxel_bytes(bps)));
}

void BM_PgmStack16Read(benchmark::State& state) { read_stack(state, 2, "folder"); }
BENCHMARK(BM_PgmStack16Read)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_PgmStack16ReadPattern(benchmark::State& state) { read_stack(state, 2, "pattern"); }
BENCHMARK(BM_PgmStack16ReadPattern)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_PgmStack8Read(benchmark::State& state) { read_stack(state, 1, "folder"); }
BENCHMARK(BM_PgmStack8Read)->Unit(benchmark::kMillisecond)->UseRealTime();

// teem-unu join -i slice_*.pgm -a 2 -incr -o OUT (process start included).
int run_unu(const fs::path& dir, const fs::path& out) {
    std::vector<std::string> args{"teem-unu", "join", "-i"};
    for (const auto& p : members(dir)) args.push_back(p.string());
    for (const char* a : {"-a", "2", "-incr", "-o"}) args.emplace_back(a);
    args.push_back(out.string());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    int rc = posix_spawnp(&pid, "teem-unu", &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return -1;
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void unu_join(benchmark::State& state, int bps) {
    const fs::path dir = make_stack(bps);
    warm(dir);
    const fs::path out = dir.parent_path() / ("volio-bench-unu" + std::to_string(8 * bps) + ".nrrd");
    for (auto _ : state) {
        const int rc = run_unu(dir, out);
        if (rc != 0) {
            state.SkipWithError(("teem-unu join exited with " + std::to_string(rc)).c_str());
            break;
        }
    }
    fs::remove(out);
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * voxel_bytes(bps)));
}

void BM_TeemUnuJoin16(benchmark::State& state) { unu_join(state, 2); }
BENCHMARK(BM_TeemUnuJoin16)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
void BM_TeemUnuJoin8(benchmark::State& state) { unu_join(state, 1); }
BENCHMARK(BM_TeemUnuJoin8)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
