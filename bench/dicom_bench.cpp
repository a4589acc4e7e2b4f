// DICOM series -> XVF with volio against dcm2niix -> NIfTI, in the same run
// (issue 5). The series is generated here with DCMTK: 300 slices of 512x512
// 16-bit CT-like data, once uncompressed and once JPEG-LS lossless. Each
// benchmark converts the whole folder; the ratio goes into bench/RESULTS.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dctk.h"
#include "dcmtk/dcmjpls/djencode.h"
#include "dcmtk/dcmjpls/djrparam.h"
#include "dcmtk/oflog/oflog.h"

#include "volio/io.h"

namespace {

namespace fs = std::filesystem;

constexpr int kSlices = 300, kSide = 512;

// VOLIO_DICOM_BENCH_DIR keeps the generated series between runs (for profiling);
// otherwise they go to a temporary folder removed at exit.
const char* kept_dir() { return std::getenv("VOLIO_DICOM_BENCH_DIR"); }

const fs::path& work_dir() {
    static const fs::path dir = [] {
        fs::path d = kept_dir() ? fs::path(kept_dir())
                                : fs::temp_directory_path() / ("volio-dicom-bench-" + std::to_string(::getpid()));
        fs::create_directories(d);
        return d;
    }();
    return dir;
}

bool complete(const fs::path& dir) {
    char last[32];
    std::snprintf(last, sizeof last, "IM%04d.dcm", kSlices - 1);
    std::error_code ec;
    return fs::exists(dir / last, ec);
}

// A body: soft tissue (about 40 HU) inside an ellipse, bone ring, air outside, noise.
void fill_slice(std::vector<Uint16>& px, int z) {
    unsigned seed = 12345u + static_cast<unsigned>(z) * 7919u;
    for (int y = 0; y < kSide; ++y)
        for (int x = 0; x < kSide; ++x) {
            const double dx = (x - 256.0) / 220.0, dy = (y - 256.0) / 170.0;
            const double r = std::sqrt(dx * dx + dy * dy);
            seed = seed * 1664525u + 1013904223u;
            const int noise = static_cast<int>((seed >> 24) % 21) - 10;
            int hu = r > 1.0 ? -1000 : r > 0.93 ? 700 : 40 + static_cast<int>(30 * std::sin(x * 0.05 + z * 0.1));
            px[static_cast<std::size_t>(y) * kSide + static_cast<std::size_t>(x)] = static_cast<Uint16>(hu + 1024 + noise);
        }
}

void write_series(const fs::path& dir, bool jpeg_ls) {
    fs::create_directories(dir);
    std::vector<Uint16> px(static_cast<std::size_t>(kSide) * kSide);
    DJLSRepresentationParameter lossless(2, OFTrue);
    for (int z = 0; z < kSlices; ++z) {
        DcmFileFormat ff;
        DcmDataset* ds = ff.getDataset();
        char uid[100];
        ds->putAndInsertString(DCM_SOPClassUID, UID_CTImageStorage);
        ds->putAndInsertString(DCM_SOPInstanceUID, dcmGenerateUniqueIdentifier(uid));
        ds->putAndInsertString(DCM_StudyInstanceUID, "1.2.826.0.1.3680043.9.9999.300");
        ds->putAndInsertString(DCM_SeriesInstanceUID, "1.2.826.0.1.3680043.9.9999.301");
        ds->putAndInsertString(DCM_Modality, "CT");
        ds->putAndInsertString(DCM_InstanceNumber, std::to_string(z + 1).c_str());
        ds->putAndInsertUint16(DCM_Rows, kSide);
        ds->putAndInsertUint16(DCM_Columns, kSide);
        ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
        ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
        ds->putAndInsertUint16(DCM_BitsAllocated, 16);
        ds->putAndInsertUint16(DCM_BitsStored, 12);
        ds->putAndInsertUint16(DCM_HighBit, 11);
        ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
        char pos[64];
        std::snprintf(pos, sizeof pos, "-250\\-250\\%.2f", z * 1.25);
        ds->putAndInsertString(DCM_ImagePositionPatient, pos);
        ds->putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\1\\0");
        ds->putAndInsertString(DCM_PixelSpacing, "0.9765625\\0.9765625");
        ds->putAndInsertString(DCM_SliceThickness, "1.25");
        ds->putAndInsertString(DCM_RescaleSlope, "1");
        ds->putAndInsertString(DCM_RescaleIntercept, "-1024");
        fill_slice(px, z);
        ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
        char name[32];
        std::snprintf(name, sizeof name, "IM%04d.dcm", z);
        E_TransferSyntax xfer = EXS_LittleEndianExplicit;
        if (jpeg_ls) {
            xfer = EXS_JPEGLSLossless;
            if (ds->chooseRepresentation(xfer, &lossless).bad()) std::abort();
        }
        if (ff.saveFile((dir / name).c_str(), xfer).bad()) std::abort();
    }
}

const fs::path& series(bool jpeg_ls) {
    static const fs::path raw = [] {
        fs::path d = work_dir() / "ct_raw";
        if (!complete(d)) write_series(d, false);
        return d;
    }();
    static const fs::path jpls = [] {
        DJLSEncoderRegistration::registerCodecs();
        fs::path d = work_dir() / "ct_jpls";
        if (!complete(d)) write_series(d, true);
        return d;
    }();
    return jpeg_ls ? jpls : raw;
}

// Args: series (0 uncompressed, 1 JPEG-LS), XVF compression (1 the default RLE,
// 0 none: like dcm2niix's -z n).
void BM_VolioSeriesToXvf(benchmark::State& state) {
    const fs::path& in = series(state.range(0) != 0);
    const std::string out = (work_dir() / "out.xvf").string();
    volio::WriteOptions wo;
    if (state.range(1) == 0) wo.options.emplace_back("compression", "none");
    for (auto _ : state) {
        auto v = volio::read(in.string());
        if (!v.ok()) {
            state.SkipWithError(v.error().to_string().c_str());
            return;
        }
        auto st = volio::write(*v, out, wo);
        if (!st.ok()) {
            state.SkipWithError(st.error().to_string().c_str());
            return;
        }
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * kSlices * kSide * kSide * 2);
}

void BM_Dcm2niixSeriesToNifti(benchmark::State& state) {
    const fs::path& in = series(state.range(0) != 0);
    const fs::path out = work_dir() / "nii";
    fs::create_directories(out);
    const std::string cmd = "dcm2niix -z n -b n -f series -o '" + out.string() + "' '" + in.string() + "' >/dev/null 2>&1";
    for (auto _ : state) {
        fs::remove(out / "series.nii");
        const int rc = std::system(cmd.c_str());
        if (rc != 0 || !fs::exists(out / "series.nii")) {
            state.SkipWithError(("dcm2niix failed (exit " + std::to_string(rc) + ")").c_str());
            return;
        }
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * kSlices * kSide * kSide * 2);
}

// dcm2niix 1.0.20220720 (Debian 12) refuses JPEG-LS; its way there is dcmdjpls on
// every file (two at a time, as volio uses both cores), then dcm2niix.
void BM_DcmdjplsThenDcm2niix(benchmark::State& state) {
    const fs::path& in = series(true);
    const fs::path plain = work_dir() / "djpls", out = work_dir() / "nii";
    fs::create_directories(out);
    const std::string cmd = "cd '" + in.string() + "' && ls | xargs -P 2 -I{} dcmdjpls {} '" + plain.string() +
                            "/{}' && dcm2niix -z n -b n -f series -o '" + out.string() + "' '" + plain.string() +
                            "' >/dev/null 2>&1";
    for (auto _ : state) {
        fs::remove_all(plain);
        fs::create_directories(plain);
        fs::remove(out / "series.nii");
        const int rc = std::system(cmd.c_str());
        if (rc != 0 || !fs::exists(out / "series.nii")) {
            state.SkipWithError(("dcmdjpls + dcm2niix failed (exit " + std::to_string(rc) + ")").c_str());
            return;
        }
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * kSlices * kSide * kSide * 2);
}

BENCHMARK(BM_VolioSeriesToXvf)->Args({0, 1})->Args({0, 0})->Args({1, 1})->Args({1, 0})->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_Dcm2niixSeriesToNifti)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_DcmdjplsThenDcm2niix)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    OFLog::configure(OFLogger::WARN_LOG_LEVEL);  // the JPEG-LS encoder reports each slice at INFO
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    std::error_code ec;
    if (!kept_dir()) fs::remove_all(work_dir(), ec);
    return 0;
}
