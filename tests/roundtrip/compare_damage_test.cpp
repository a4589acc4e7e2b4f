// The damage of issue 13 on every writable format: a faithful conversion
// passes the comparison (check `exact`), and a zeroed slice, a flipped axis,
// shifted rows, a wrong z spacing, swapped time steps, swapped channels, a
// truncated last frame, an unrelated volume and off-by-one dims each fail with
// the right problem (spec/compare.md). The converted file is read back frame by
// frame through VolumeComparer, as a CI gate would read it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "test_support.h"
#include "volio/compare.h"
#include "volio/io.h"

namespace {

namespace fs = std::filesystem;
using volio::CompareCheck;
using volio::FieldCheck;
using volio::FormatOptions;
using volio::SampleType;
using volio::Volume;
using volio::VolumeComparison;
using volio::test::TempDir;

// One writable format (and flavour), with the richest volume it holds.
struct Target {
    const char* label;
    const char* format;
    const char* file;       // written into a fresh folder; a pattern for stacks
    FormatOptions options;  // writer options
    SampleType type;
    std::uint32_t channels;
    std::uint64_t frames;
};

const std::vector<Target>& targets() {
    static const std::vector<Target> t = {
        {"rvf", "rvf", "v.rvf", {}, SampleType::u8, 1, 1},
        {"avf", "avf", "v.avf", {}, SampleType::u16, 2, 3},
        {"xvf binary", "xvf", "v.xvf", {}, SampleType::u16, 2, 3},
        {"xvf text", "xvf", "v.xvf", {{"flavor", "virvo"}, {"compression", "none"}}, SampleType::u16, 2, 3},
        {"xvf text rle", "xvf", "v.xvf", {{"flavor", "virvo"}, {"compression", "rle"}}, SampleType::u8, 2, 3},
        {"raw", "raw", "v.raw", {}, SampleType::u16, 2, 3},
        {"tiff", "tiff", "v.tif", {}, SampleType::u16, 2, 3},
        {"tiff deflate", "tiff", "v.tif", {{"compression", "deflate"}}, SampleType::u16, 2, 3},
        {"tiff rgb", "tiff", "v.tif", {}, SampleType::u8, 3, 3},  // RGB pages
        {"nrrd attached", "nrrd", "v.nrrd", {}, SampleType::u16, 2, 3},
        {"nrrd gzip", "nrrd", "v.nrrd", {{"encoding", "gzip"}}, SampleType::u16, 2, 3},
        {"nrrd ascii", "nrrd", "v.nrrd", {{"encoding", "ascii"}}, SampleType::u16, 2, 3},
        {"nrrd detached", "nrrd", "v.nhdr", {}, SampleType::u16, 2, 3},
        {"pgm stack", "pnm", "p%02d.pgm", {}, SampleType::u16, 1, 1},
        {"ppm stack", "pnm", "p%02d.ppm", {}, SampleType::u8, 3, 1},
        {"png stack", "imagestack", "s%02d.png", {}, SampleType::u16, 2, 1},
        {"png rgba stack", "imagestack", "r%02d.png", {}, SampleType::u8, 4, 1},
    };
    return t;
}

constexpr std::uint64_t kX = 16, kY = 12, kZ = 6;

Volume original_for(const Target& t, std::uint32_t seed = 1) {
    Volume v = volio::test::pattern_volume(kX, kY, kZ, t.frames, t.channels, t.type, seed);
    // Numbers with no short binary form and an oblique orientation (30 degrees
    // about z, then 20 about x): what a format computes from them must come back.
    v.spec.spacing = {0.7, 1.1, 2.3};
    v.spec.position = {-123.456, 78.9, 10.5};
    const double c = std::cos(std::numbers::pi / 6), s = std::sin(std::numbers::pi / 6);
    const double c2 = std::cos(std::numbers::pi / 9), s2 = std::sin(std::numbers::pi / 9);
    v.spec.orientation = {c, -s, 0, s * c2, c * c2, -s2, s * s2, c * s2, c2};
    v.spec.frame_duration = 0.3;
    // A mapping of its own, the same for every channel (AVF and text XVF hold one for all).
    for (auto& ch : v.spec.channels) ch.mapped = volio::Range{-100, 400};
    return v;
}

Volume copy(const Volume& v) {
    Volume out = Volume::allocate(v.spec);
    for (std::size_t f = 0; f < v.frames.size(); ++f)
        std::memcpy(out.frames[f].data(), v.frames[f].data(), v.frames[f].size());
    return out;
}

volio::ReadOptions read_options(const Target& t, const volio::Spec& written) {
    volio::ReadOptions o;
    if (std::string(t.format) == "raw") {
        // Raw holds no header: the reader is told the layout that was written.
        o.format = "raw";
        o.options = {{"raw", std::to_string(written.dims[0]) + "x" + std::to_string(written.dims[1]) + "x" +
                                 std::to_string(written.dims[2]) + "x" + std::to_string(written.frames) + ":" +
                                 volio::sample_type_name(written.type) + ":c" +
                                 std::to_string(written.channel_count()) + ":little"}};
    }
    return o;
}

// What a gate sees: the converted file could not be opened or read (`error`),
// or the comparison's report.
struct Verdict {
    std::string error;
    VolumeComparison report;
    bool passed() const { return error.empty() && report.passed(); }
};

std::ostream& operator<<(std::ostream& os, const Verdict& v) {
    if (!v.error.empty()) return os << "error: " << v.error;
    os << volio::compare_check_name(v.report.check) << (v.report.passed() ? " passed" : " failed");
    for (const auto& p : v.report.problems) os << "\n  " << p;
    return os;
}

void write_to(const Target& t, const Volume& v, const fs::path& dir) {
    volio::WriteOptions w;
    w.options = t.options;
    w.format = t.format;
    auto st = volio::write(v, (dir / t.file).string(), w);
    ASSERT_TRUE(st.ok()) << t.label << ": " << st.error().to_string();
}

Verdict compare_file(const Target& t, const Volume& original, const fs::path& dir, const volio::Spec& written) {
    Verdict out;
    auto opened = volio::open((dir / t.file).string(), read_options(t, written));
    if (!opened) {
        out.error = opened.error().to_string();
        return out;
    }
    const volio::CompareOptions options =
        volio::compare_options_for(*volio::find_format(t.format), original.spec, t.options);
    // What the file tells of its writer gives the same (text or binary XVF).
    EXPECT_EQ(volio::compare_options_for(*opened, original.spec).held, options.held) << t.label;
    volio::VolumeComparer cmp(original.spec, opened->spec, options);
    volio::FrameBuffer frame(opened->spec.bytes_per_frame());
    for (std::uint64_t f = 0; cmp.comparable() && f < cmp.frames(); ++f) {
        if (auto st = opened->read_frame(f, frame.bytes()); !st) {
            out.error = st.error().to_string();
            return out;
        }
        if (auto st = cmp.add_frame(f, original.frames[f].bytes(), frame.bytes()); !st) {
            out.error = st.error().to_string();
            return out;
        }
    }
    out.report = cmp.finish();
    return out;
}

// Writes `damaged` as `t` and compares the file with `original`.
Verdict convert_and_compare(const Target& t, const Volume& original, const Volume& damaged) {
    TempDir dir;
    write_to(t, damaged, dir.path());
    return compare_file(t, original, dir.path(), damaged.spec);
}

bool has_problem(const VolumeComparison& r, const std::string& field) {
    return std::any_of(r.problems.begin(), r.problems.end(),
                       [&](const std::string& p) { return p.starts_with(field + ":"); });
}

// Every problem is about `field`.
::testing::AssertionResult fails_only_on(const Verdict& v, const std::string& field) {
    if (!v.error.empty()) return ::testing::AssertionFailure() << v;
    if (v.report.passed()) return ::testing::AssertionFailure() << "passed (a false pass)";
    for (const auto& p : v.report.problems)
        if (!p.starts_with(field + ":")) return ::testing::AssertionFailure() << v;
    return ::testing::AssertionSuccess();
}

// Each voxel's bytes at (x, y, z) of frame f.
std::byte* voxel(Volume& v, std::uint64_t f, std::uint64_t x, std::uint64_t y, std::uint64_t z) {
    return v.frames[f].data() + ((z * kY + y) * kX + x) * v.spec.bytes_per_voxel();
}
const std::byte* voxel(const Volume& v, std::uint64_t f, std::uint64_t x, std::uint64_t y, std::uint64_t z) {
    return v.frames[f].data() + ((z * kY + y) * kX + x) * v.spec.bytes_per_voxel();
}

// The damage, each on a copy.
Volume zero_slice(const Volume& v, std::uint64_t frame, std::uint64_t z) {
    Volume d = copy(v);
    std::memset(voxel(d, frame, 0, 0, z), 0, d.spec.bytes_per_slice());
    return d;
}

Volume flip_y(const Volume& v) {
    Volume d = copy(v);
    const std::size_t row = kX * d.spec.bytes_per_voxel();
    for (std::uint64_t f = 0; f < d.spec.frames; ++f)
        for (std::uint64_t z = 0; z < kZ; ++z)
            for (std::uint64_t y = 0; y < kY / 2; ++y)
                std::swap_ranges(voxel(d, f, 0, y, z), voxel(d, f, 0, y, z) + row, voxel(d, f, 0, kY - 1 - y, z));
    return d;
}

// Every row one voxel to the left (the first voxel wraps to the end).
Volume shift_rows(const Volume& v) {
    Volume d = copy(v);
    const std::size_t bpv = d.spec.bytes_per_voxel();
    for (std::uint64_t f = 0; f < d.spec.frames; ++f)
        for (std::uint64_t z = 0; z < kZ; ++z)
            for (std::uint64_t y = 0; y < kY; ++y)
                std::rotate(voxel(d, f, 0, y, z), voxel(d, f, 0, y, z) + bpv, voxel(d, f, 0, y, z) + kX * bpv);
    return d;
}

Volume swap_frames(const Volume& v) {
    Volume d = copy(v);
    std::swap(d.frames[0], d.frames[1]);
    return d;
}

Volume swap_channels(const Volume& v) {
    Volume d = copy(v);
    const std::size_t ss = volio::sample_size(d.spec.type);
    for (std::uint64_t f = 0; f < d.spec.frames; ++f)
        for (std::uint64_t i = 0; i < d.spec.voxels_per_frame(); ++i) {
            std::byte* p = d.frames[f].data() + i * d.spec.bytes_per_voxel();
            std::swap_ranges(p, p + ss, p + ss);
        }
    return d;
}

TEST(CompareDamage, FaithfulConversionsPassTheExactCheck) {
    for (const Target& t : targets()) {
        SCOPED_TRACE(t.label);
        const Volume v = original_for(t);
        const Verdict r = convert_and_compare(t, v, v);
        EXPECT_TRUE(r.passed()) << r;
        EXPECT_EQ(r.report.check, CompareCheck::exact);
        EXPECT_EQ(r.report.frames_compared, t.frames);
        EXPECT_EQ(r.report.samples_compared, kX * kY * kZ * t.channels * t.frames);
        // What the format holds was compared, the rest reported as not held.
        const unsigned held = volio::held_fields(*volio::find_format(t.format), v.spec, t.options);
        for (const auto& f : r.report.fields) {
            const bool spatial = f.field == "spacing" || f.field == "position" || f.field == "orientation";
            if (!spatial) continue;
            const unsigned bit = f.field == "spacing"    ? volio::keeps_spacing
                                 : f.field == "position" ? volio::keeps_position
                                                         : volio::keeps_orientation;
            EXPECT_EQ(f.outcome, (held & bit) ? FieldCheck::Outcome::agree : FieldCheck::Outcome::not_held)
                << f.field << ": " << f.detail;
        }
    }
}

TEST(CompareDamage, OneSliceZeroedFails) {
    for (const Target& t : targets()) {
        SCOPED_TRACE(t.label);
        const Volume v = original_for(t);
        const std::uint64_t last = t.frames - 1;
        const Verdict r = convert_and_compare(t, v, zero_slice(v, last, 3));
        ASSERT_TRUE(fails_only_on(r, "voxels"));
        ASSERT_TRUE(r.report.first_difference);
        EXPECT_EQ(r.report.first_difference->frame, last);
        EXPECT_EQ(r.report.first_difference->voxel[2], 3u);
        EXPECT_GT(r.report.differing_voxels, kX * kY / 2);
    }
}

TEST(CompareDamage, FlippedYAxisFails) {
    for (const Target& t : targets()) {
        SCOPED_TRACE(t.label);
        const Volume v = original_for(t);
        const Verdict r = convert_and_compare(t, v, flip_y(v));
        ASSERT_TRUE(fails_only_on(r, "voxels"));
        EXPECT_EQ(r.report.first_difference->voxel[1], 0u);
    }
}

TEST(CompareDamage, RowsShiftedByOneVoxelFail) {
    for (const Target& t : targets()) {
        SCOPED_TRACE(t.label);
        const Volume v = original_for(t);
        const Verdict r = convert_and_compare(t, v, shift_rows(v));
        ASSERT_TRUE(fails_only_on(r, "voxels"));
        EXPECT_GT(r.report.differing_voxels, kX * kY * kZ * t.frames * 9 / 10);
    }
}

// Caught where the format holds spacing; elsewhere reported as not held.
TEST(CompareDamage, ZSpacing25PercentOffFails) {
    int held_by = 0;
    for (const Target& t : targets()) {
        SCOPED_TRACE(t.label);
        const Volume v = original_for(t);
        Volume wrong = copy(v);
        wrong.spec.spacing[2] *= 1.25;
        const Verdict r = convert_and_compare(t, v, wrong);
        if (volio::held_fields(*volio::find_format(t.format), v.spec, t.options) & volio::keeps_spacing) {
            ++held_by;
            ASSERT_TRUE(fails_only_on(r, "spacing"));
            EXPECT_EQ(r.report.differing_samples, 0u);
        } else {
            EXPECT_TRUE(r.passed()) << r;
        }
    }
    EXPECT_EQ(held_by, 11);  // AVF, XVF x3, TIFF x3, Nrrd x4
}

TEST(CompareDamage, TwoTimeStepsSwappedFail) {
    int checked = 0;
    for (const Target& t : targets()) {
        if (t.frames < 2) continue;
        SCOPED_TRACE(t.label);
        ++checked;
        const Volume v = original_for(t);
        const Verdict r = convert_and_compare(t, v, swap_frames(v));
        ASSERT_TRUE(fails_only_on(r, "voxels"));
        EXPECT_EQ(r.report.first_difference->frame, 0u);
    }
    EXPECT_EQ(checked, 12);
}

TEST(CompareDamage, TwoChannelsSwappedFail) {
    int checked = 0;
    for (const Target& t : targets()) {
        if (t.channels < 2) continue;
        SCOPED_TRACE(t.label);
        ++checked;
        const Volume v = original_for(t);
        const Verdict r = convert_and_compare(t, v, swap_channels(v));
        ASSERT_TRUE(fails_only_on(r, "voxels"));
    }
    EXPECT_EQ(checked, 15);
}

// The file that holds the last voxels is cut inside them: the open or a read
// fails, or the comparison does; it never passes.
TEST(CompareDamage, TruncatedLastFrameIsCaught) {
    for (const Target& t : targets()) {
        SCOPED_TRACE(t.label);
        const Volume v = original_for(t);
        TempDir dir;
        write_to(t, v, dir.path());
        // The largest file, the last of those by name: the data of the last slice or frame.
        fs::path data;
        std::uintmax_t size = 0;
        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(dir.path())) files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const auto& f : files)
            if (fs::file_size(f) >= size) {
                size = fs::file_size(f);
                data = f;
            }
        ASSERT_FALSE(data.empty());
        // Half of the last frame's share of the file.
        fs::resize_file(data, size - size / (2 * t.frames));
        const Verdict r = compare_file(t, v, dir.path(), v.spec);
        EXPECT_FALSE(r.passed()) << data.filename() << " cut to " << fs::file_size(data) << " bytes: a false pass";
    }
}

TEST(CompareDamage, AnUnrelatedVolumeFails) {
    for (const Target& t : targets()) {
        SCOPED_TRACE(t.label);
        const Volume v = original_for(t);
        const Volume other = original_for(t, 99);
        const Verdict r = convert_and_compare(t, v, other);
        ASSERT_TRUE(fails_only_on(r, "voxels"));
        EXPECT_GT(r.report.differing_voxels, kX * kY * kZ * t.frames * 9 / 10);
    }
}

TEST(CompareDamage, OffByOneDimsFail) {
    for (const Target& t : targets()) {
        SCOPED_TRACE(t.label);
        const Volume v = original_for(t);
        for (int axis : {0, 2}) {
            SCOPED_TRACE(axis);
            volio::Spec s = v.spec;
            s.dims[axis] -= 1;
            Volume cut = Volume::allocate(s);
            const std::size_t bpv = s.bytes_per_voxel();
            for (std::uint64_t f = 0; f < t.frames; ++f)
                for (std::uint64_t z = 0; z < s.dims[2]; ++z)
                    for (std::uint64_t y = 0; y < s.dims[1]; ++y)
                        std::memcpy(cut.frames[f].data() + ((z * s.dims[1] + y) * s.dims[0]) * bpv,
                                    voxel(v, f, 0, y, z), s.dims[0] * bpv);
            const Verdict r = convert_and_compare(t, v, cut);
            ASSERT_TRUE(r.error.empty()) << r;
            EXPECT_TRUE(has_problem(r.report, "dims")) << r;
            EXPECT_FALSE(r.report.voxels_compared);
        }
    }
}

// A 12-bit-range uint16 volume quantised to uint8 over its data range, the
// mapping following the data (built here as convert_type should build it):
// the values check passes on every format that holds the mapping, and a zeroed
// slice fails it. A format that holds no mapping reads the samples back with
// the default one: the physical values are lost, which the check says.
Volume quantised(const Volume& v16) {
    double lo = 65535, hi = 0;
    for (std::uint64_t f = 0; f < v16.spec.frames; ++f)
        for (auto x : v16.samples<std::uint16_t>(f)) {
            lo = std::min<double>(lo, x);
            hi = std::max<double>(hi, x);
        }
    const volio::Range m = v16.spec.channels[0].mapped;
    auto physical = [&](double x) { return m.min + x / 65535 * (m.max - m.min); };
    volio::Spec s = v16.spec;
    s.type = SampleType::u8;
    s.reset_ranges();
    for (auto& c : s.channels) c.mapped = volio::Range{physical(lo), physical(hi)};
    Volume out = Volume::allocate(s);
    for (std::uint64_t f = 0; f < s.frames; ++f) {
        auto in = v16.samples<std::uint16_t>(f);
        auto o = out.samples<std::uint8_t>(f);
        for (std::size_t i = 0; i < in.size(); ++i)
            o[i] = static_cast<std::uint8_t>(std::nearbyint((in[i] - lo) / (hi - lo) * 255));
    }
    return out;
}

TEST(CompareDamage, QuantisedTo8BitWithTheMappingFollowingTheDataPassesTheValuesCheck) {
    Target t16 = targets()[2];  // any u16 target: only its volume is used
    Volume v = original_for(t16, 5);
    for (std::uint64_t f = 0; f < v.spec.frames; ++f)
        for (auto& x : v.samples<std::uint16_t>(f)) x = static_cast<std::uint16_t>(100 + x % 3900);
    const Volume q = quantised(v);
    int held_by = 0;
    for (const Target& t0 : targets()) {
        if (t0.frames < 3 || t0.channels < 2) continue;
        Target t = t0;
        t.type = SampleType::u8;
        SCOPED_TRACE(t.label);
        const bool holds = volio::held_fields(*volio::find_format(t.format), v.spec, t.options) & volio::keeps_ranges;
        const Verdict r = convert_and_compare(t, v, q);
        ASSERT_TRUE(r.error.empty()) << r;
        EXPECT_EQ(r.report.check, CompareCheck::values);
        if (!holds) {
            EXPECT_FALSE(r.report.passed());
            ASSERT_EQ(r.report.notes.size(), 1u);
            EXPECT_NE(r.report.notes[0].find("holds no value mapping"), std::string::npos) << r.report.notes[0];
            continue;
        }
        ++held_by;
        EXPECT_TRUE(r.passed()) << r;
        EXPECT_LE(r.report.max_abs_error, 0.5 * r.report.step * (1 + 1e-6));
        EXPECT_NEAR(r.report.step, (q.spec.channels[0].mapped.max - q.spec.channels[0].mapped.min) / 255, 1e-9);
        const Verdict z = convert_and_compare(t, v, zero_slice(q, 1, 2));
        ASSERT_TRUE(fails_only_on(z, "voxels"));
        EXPECT_EQ(z.report.first_difference->frame, 1u);
        EXPECT_EQ(z.report.first_difference->voxel[2], 2u);
    }
    EXPECT_EQ(held_by, 4);  // AVF, XVF binary, text XVF (raw and RLE)
}

}  // namespace
