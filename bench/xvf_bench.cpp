// Binary XVF: Virvo RLE encode/decode throughput on a 256^3 8-bit CT-like
// volume (a smooth blob on a noise-free background, so RLE matters), and the
// whole file written and read through volio::write / volio::read (through
// the XVF factories directly while the registry has no "xvf" entry).
//
//   ./build/bench/xvf_bench --benchmark_counters_tabular=true
//
// Targets: RLE decode >= 1 GB/s, encode >= 500 MB/s (the voxel_bytes counter,
// in decimal units: 10^9 bytes per second = 1G/s).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "codecs/rle.h"
#include "formats/xvf/xvf.h"
#include "io/atomic_file.h"
#include "volio/format.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::Volume;

constexpr std::uint64_t kN = 256;

// Body: an ellipsoid of soft tissue whose value falls off smoothly towards the
// skin, a brighter "bone" shell, gentle slow variation; air (0) around it.
const Volume& ct_volume() {
    static const Volume v = [] {
        volio::Spec s;
        s.dims = {kN, kN, kN};
        Volume out = Volume::allocate(s);
        auto* p = reinterpret_cast<std::uint8_t*>(out.frames[0].data());
        const double cx = 128, cy = 120, cz = 128, rx = 110, ry = 90, rz = 120;
        for (std::uint64_t z = 0; z < kN; ++z)
            for (std::uint64_t y = 0; y < kN; ++y)
                for (std::uint64_t x = 0; x < kN; ++x) {
                    const double dx = (x - cx) / rx, dy = (y - cy) / ry, dz = (z - cz) / rz;
                    const double r2 = dx * dx + dy * dy + dz * dz;
                    double val = 0;
                    if (r2 < 1.0) {
                        val = 70 + 50 * (1 - r2) + 6 * std::sin(x * 0.05) * std::sin(y * 0.07 + z * 0.03);
                        if (r2 > 0.85) val = 200;  // shell
                    }
                    *p++ = static_cast<std::uint8_t>(val);
                }
        return out;
    }();
    return v;
}

std::span<const std::byte> voxels() { return ct_volume().frames[0].bytes(); }

void rate(benchmark::State& state, std::uint64_t bytes) {
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
    // Decimal units: "1.2G/s" = 1.2 * 10^9 bytes of voxels per second.
    state.counters["voxel_bytes"] = benchmark::Counter(static_cast<double>(bytes),
                                                       benchmark::Counter::kIsIterationInvariantRate,
                                                       benchmark::Counter::OneK::kIs1000);
}

void BM_RleEncode(benchmark::State& state) {
    const auto in = voxels();
    std::size_t out = 0;
    for (auto _ : state) {
        auto enc = volio::rle::encode(in, 1, in.size() - 1);
        out = enc ? enc->size() : in.size();
        benchmark::DoNotOptimize(enc);
    }
    rate(state, in.size());
    state.counters["ratio"] = static_cast<double>(out) / static_cast<double>(in.size());
}
BENCHMARK(BM_RleEncode)->Unit(benchmark::kMillisecond);

void BM_RleDecode(benchmark::State& state) {
    const auto in = voxels();
    const auto enc = volio::rle::encode(in, 1, in.size() - 1);
    if (!enc) {
        state.SkipWithError("volume does not compress");
        return;
    }
    std::vector<std::byte> out(in.size());
    for (auto _ : state) {
        std::size_t bad = 0;
        auto err = volio::rle::decode(*enc, 1, out, bad);
        if (err) state.SkipWithError(err->c_str());
        benchmark::DoNotOptimize(out.data());
    }
    rate(state, in.size());
}
BENCHMARK(BM_RleDecode)->Unit(benchmark::kMillisecond);

fs::path bench_file() {
    fs::path p = fs::temp_directory_path() / "volio-bench";
    fs::create_directories(p);
    return p / "ct256.xvf";
}

bool registered() { return volio::find_format("xvf") != nullptr; }

volio::Status write_file(const Volume& v, const fs::path& p) {
    if (registered()) {
        volio::WriteOptions o;
        o.format = "xvf";
        return volio::write(v, p.string(), o);
    }
    auto f = volio::AtomicFile::create(p.string(), false);
    if (!f) return f.take_error();
    auto w = volio::xvf::make_binary_writer();
    VOLIO_TRY(w->write(v, **f));
    return (*f)->commit();
}

volio::Result<Volume> read_file(const fs::path& p) {
    if (registered()) return volio::read(p.string());
    auto src = volio::open_file(p.string());
    if (!src) return src.take_error();
    auto r = volio::xvf::make_binary_reader();
    auto spec = r->open(**src, volio::Limits{});
    if (!spec) return spec.take_error();
    Volume v = Volume::allocate(*spec);
    for (std::uint64_t f = 0; f < v.spec.frames; ++f) VOLIO_TRY(r->read_frame(f, v.frames[f].bytes()));
    return v;
}

void BM_XvfWriteFile(benchmark::State& state) {
    const Volume& v = ct_volume();
    const fs::path p = bench_file();
    for (auto _ : state) {
        auto st = write_file(v, p);
        if (!st) state.SkipWithError(st.error().to_string().c_str());
    }
    rate(state, v.spec.bytes_per_frame());
    state.counters["file_bytes"] = static_cast<double>(fs::file_size(p));
    state.SetLabel(registered() ? "volio::write" : "make_binary_writer (no registry entry)");
}
BENCHMARK(BM_XvfWriteFile)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_XvfReadFile(benchmark::State& state) {
    const Volume& v = ct_volume();
    const fs::path p = bench_file();
    if (!write_file(v, p)) {
        state.SkipWithError("cannot write the file");
        return;
    }
    for (auto _ : state) {
        auto r = read_file(p);
        if (!r) state.SkipWithError(r.error().to_string().c_str());
        else if (std::memcmp(r->frames[0].data(), v.frames[0].data(), v.frames[0].size()) != 0)
            state.SkipWithError("read back different voxels");
        benchmark::DoNotOptimize(r);
    }
    rate(state, v.spec.bytes_per_frame());
    state.SetLabel(registered() ? "volio::read" : "make_binary_reader (no registry entry)");
}
BENCHMARK(BM_XvfReadFile)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

// `xvf_bench --write-rvf PATH` writes the CT-like volume as RVF and exits:
// the input of bench/cli_bench.sh, which times the `volio` CLI on it.
int main(int argc, char** argv) {
    if (argc == 3 && std::string_view(argv[1]) == "--write-rvf") {
        auto st = volio::write(ct_volume(), argv[2]);
        if (!st) {
            std::fprintf(stderr, "%s\n", st.error().to_string().c_str());
            return 1;
        }
        return 0;
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
