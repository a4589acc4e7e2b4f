// Every DICOM series of ../shared/corpus/real/dicom that volio reads as one
// volume and dcm2niix converts to one NIfTI: volio's NIfTI of it holds, after
// nibabel reorients both to the closest canonical orientation, the same voxels
// and the same affine. Needs dcm2niix and nibabel (skips without them).
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;

std::string system_python() {
    for (const char* p : {"/usr/bin/python3", "/usr/local/bin/python3"})
        if (fs::exists(p)) return p;
    return "";
}

TEST(NiftiDcm2niix, SeriesAgreeAfterCanonicalReorientation) {
    VOLIO_REQUIRE_CORPUS();
    const fs::path root = volio::test::corpus_dir() / "real" / "dicom";
    if (!fs::is_directory(root)) GTEST_SKIP() << root << " not found; skipping";
    const std::string py = system_python();
    if (py.empty() || volio::test::run_program(py, {"-c", "import nibabel"}).exit_code != 0)
        GTEST_SKIP() << "nibabel is not installed (apt-get install python3-nibabel); skipping";
    if (!fs::exists("/usr/bin/dcm2niix")) GTEST_SKIP() << "dcm2niix is not installed; skipping";
    const std::string script =
        "import sys, numpy as np, nibabel as nib\n"
        "a = nib.as_closest_canonical(nib.load(sys.argv[1]))\n"
        "b = nib.as_closest_canonical(nib.load(sys.argv[2]))\n"
        "A, B = np.asanyarray(a.dataobj), np.asanyarray(b.dataobj)\n"
        "print(A.shape == B.shape and np.array_equal(A, B), repr(float(np.abs(a.affine[:3, :3] - b.affine[:3, :3]).max())),"
        " repr(float(np.abs(a.affine[:3, 3] - b.affine[:3, 3]).max())))\n";
    volio::test::TempDir tmp;
    int compared = 0;
    std::string left_out;
    for (const auto& e : fs::directory_iterator(root)) {
        if (!e.is_directory()) continue;
        const std::string name = e.path().filename().string();
        SCOPED_TRACE(name);
        auto v = volio::read(e.path().string());
        if (!v) {
            left_out += " " + name + " (volio: one volume needs an option)";
            continue;
        }
        const fs::path out = tmp / name;
        fs::create_directories(out);
        auto r = volio::test::run_program("/usr/bin/dcm2niix", {"-z", "n", "-f", "d2n", "-o", out.string(), e.path().string()});
        std::vector<fs::path> made;
        for (const auto& f : fs::directory_iterator(out))
            if (f.path().extension() == ".nii") made.push_back(f.path());
        if (r.exit_code != 0 || made.size() != 1) {
            left_out += " " + name + " (dcm2niix: " + std::to_string(made.size()) + " files)";
            continue;
        }
        const fs::path mine = out / "volio.nii";
        ASSERT_TRUE(volio::write(*v, mine.string()));
        auto c = volio::test::run_program(py, {"-c", script, mine.string(), made[0].string()});
        ASSERT_EQ(c.exit_code, 0) << c.err;
        std::istringstream in(c.out);
        std::string same;
        double axes = 1, origin = 1;
        in >> same >> axes >> origin;
        if (same != "True" && v->spec.frames > 1) {  // dcm2niix splits or drops same-position time points
            left_out += " " + name + " (dcm2niix keeps another frame count)";
            continue;
        }
        EXPECT_EQ(same, "True") << "voxels differ";
        EXPECT_LT(axes, 1e-4);
        // dcm2niix estimates the slice spacing in float (4.7999954 where the positions step by 4.8):
        // reorienting flips an axis, which moves the origin by (n - 1) times that difference.
        EXPECT_LT(origin, 2e-4);
        ++compared;
    }
    EXPECT_GE(compared, 3) << "left out:" << left_out;
    std::cout << compared << " series compared; left out:" << left_out << "\n";
}

}  // namespace
