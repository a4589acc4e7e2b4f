// AVF text throughput: parsing (MB/s of text) and writing (MB/s of text made).
//
//   ./build/bench/avf_bench --benchmark_counters_tabular=true
//
// The texts are generated once and held in memory (~50 MB each): 8-bit
// samples with every value 0..255 (3.6 bytes a value on average) and float32
// samples with all significant digits (~12 bytes a value). Parsing goes
// through memory_source + the AVF reader, as `volio` does for a buffer; the
// *File variant reads the same 8-bit text from a file in 4 MiB chunks
// (page cache warm). Writing goes to a sink that only counts.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "formats/avf/avf.h"
#include "volio/io.h"

namespace {

using namespace volio;

Volume make_volume(SampleType t, std::uint64_t nx, std::uint64_t ny, std::uint64_t nz) {
    Spec s;
    s.dims = {nx, ny, nz};
    s.type = t;
    s.set_channels(1);
    s.reset_ranges();
    if (t == SampleType::f32) s.channels[0].range = Range{-1000, 1000};
    Volume v = Volume::allocate(s);
    std::mt19937 rng(7);
    if (t == SampleType::u8) {
        for (auto& x : v.samples<std::uint8_t>(0)) x = static_cast<std::uint8_t>(rng() >> 24);
    } else {
        std::uniform_real_distribution<float> d(-1000.0f, 1000.0f);
        for (auto& x : v.samples<float>(0)) x = d(rng);
    }
    return v;
}

class CountingSink final : public Sink {
public:
    const std::string& name() const override { return name_; }
    Status write(std::span<const std::byte> b) override {
        n_ += b.size();
        if (!b.empty()) benchmark::DoNotOptimize(b[b.size() - 1]);
        return Status::success();
    }
    using Sink::write;
    std::uint64_t written() const override { return n_; }

private:
    std::string name_ = "<count>";
    std::uint64_t n_ = 0;
};

struct Fixture {
    Volume volume;
    std::vector<std::byte> text;
};

Fixture make_fixture(SampleType t) {
    // ~50 MB of text either way.
    Fixture f{t == SampleType::u8 ? make_volume(t, 256, 256, 212) : make_volume(t, 160, 160, 164), {}};
    MemorySink sink;
    if (!avf::make_writer()->write(f.volume, sink).ok()) std::abort();
    f.text = sink.data();
    return f;
}

const Fixture& fixture(SampleType t) {
    static const Fixture u8 = make_fixture(SampleType::u8);
    static const Fixture f32 = make_fixture(SampleType::f32);
    return t == SampleType::u8 ? u8 : f32;
}

void parse(benchmark::State& state, const Source& src, std::uint64_t text_bytes) {
    FrameBuffer out;
    for (auto _ : state) {
        auto r = avf::make_reader();
        auto spec = r->open(src, {});
        if (!spec) {
            state.SkipWithError(spec.error().to_string().c_str());
            return;
        }
        if (out.size() != spec->bytes_per_frame()) out = FrameBuffer(spec->bytes_per_frame());
        Status st = r->read_frame(0, out.bytes());
        if (!st) {
            state.SkipWithError(st.error().to_string().c_str());
            return;
        }
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text_bytes));
    state.counters["text_MB"] = static_cast<double>(text_bytes) / 1e6;
}

void BM_AvfParse8(benchmark::State& state) {
    const auto& f = fixture(SampleType::u8);
    auto src = memory_source(f.text);
    parse(state, *src, f.text.size());
}
BENCHMARK(BM_AvfParse8)->Unit(benchmark::kMillisecond);

void BM_AvfParseFloat(benchmark::State& state) {
    const auto& f = fixture(SampleType::f32);
    auto src = memory_source(f.text);
    parse(state, *src, f.text.size());
}
BENCHMARK(BM_AvfParseFloat)->Unit(benchmark::kMillisecond);

void BM_AvfParse8File(benchmark::State& state) {
    const auto& f = fixture(SampleType::u8);
    const auto path = std::filesystem::temp_directory_path() / "volio-avf-bench.avf";
    {
        std::FILE* fp = std::fopen(path.c_str(), "wb");
        if (!fp || std::fwrite(f.text.data(), 1, f.text.size(), fp) != f.text.size()) std::abort();
        std::fclose(fp);
    }
    auto src = open_file(path.string());
    if (!src) {
        state.SkipWithError(src.error().to_string().c_str());
        return;
    }
    parse(state, **src, f.text.size());
    src->reset();
    std::filesystem::remove(path);
}
BENCHMARK(BM_AvfParse8File)->Unit(benchmark::kMillisecond);

void write(benchmark::State& state, const Volume& v) {
    std::uint64_t bytes = 0;
    for (auto _ : state) {
        CountingSink sink;
        Status st = avf::make_writer()->write(v, sink);
        if (!st) {
            state.SkipWithError(st.error().to_string().c_str());
            return;
        }
        bytes = sink.written();
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
    state.counters["text_MB"] = static_cast<double>(bytes) / 1e6;
}

void BM_AvfWrite8(benchmark::State& state) { write(state, fixture(SampleType::u8).volume); }
BENCHMARK(BM_AvfWrite8)->Unit(benchmark::kMillisecond);

void BM_AvfWriteFloat(benchmark::State& state) { write(state, fixture(SampleType::f32).volume); }
BENCHMARK(BM_AvfWriteFloat)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
