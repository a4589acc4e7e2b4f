// Comparing a converted volume with its original: the header fields the target
// format holds, then every voxel, frame by frame (spec/compare.md states the
// rules and tolerances). The result is a report; the library never decides
// what to print or which exit code follows.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "volio/error.h"
#include "volio/format.h"
#include "volio/io.h"
#include "volio/volume.h"

namespace volio {

// exact: the sample type and every channel's value mapping agree, so every
// sample must be bit-equal (a NaN equals any NaN). values: the conversion
// changed the type or the mapping, so the values after each side's mapping
// must agree within one quantisation step of the coarser side.
enum class CompareCheck : std::uint8_t { exact, values };
const char* compare_check_name(CompareCheck c);  // "exact", "values"

// One header field: "dims", "frames", "channels", "spacing", "position",
// "orientation", "frame_duration" (only with several frames), "type",
// "mapping", "rescale" (in that order). A "type" or "mapping" that differs is
// no problem by itself: it makes the check `values`.
struct FieldCheck {
    enum class Outcome : std::uint8_t { agree, differs, not_held };
    std::string field;
    Outcome outcome = Outcome::agree;
    std::string detail;  // "0.5 0.5 2 (original) and 0.5 0.5 2.5 (converted)", or "not held by rvf"
};
const char* field_outcome_name(FieldCheck::Outcome o);  // "agree", "differs", "not held"

// One sample as stored and after its side's mapping (spec/compare.md §5).
struct SampleValue {
    double stored = 0.0;
    double physical = 0.0;
};

// The first differing sample in frame, z, y, x, channel order.
struct FirstDifference {
    std::uint64_t frame = 0;
    std::array<std::uint64_t, 3> voxel{0, 0, 0};  // x, y, z
    std::uint32_t channel = 0;
    SampleValue original, converted;
};

struct VolumeComparison {
    CompareCheck check = CompareCheck::exact;
    std::vector<FieldCheck> fields;      // every header field, in the order above
    std::vector<std::string> problems;   // what fails, in words; empty: the comparison passed
    std::vector<std::string> notes;      // what the reader should know but does not fail
    bool voxels_compared = false;        // false when dims or channel counts differ
    std::uint64_t frames_compared = 0;
    std::uint64_t samples_compared = 0;
    // exact: samples whose bits differ; values: samples off by more than the tolerance.
    std::uint64_t differing_samples = 0;
    std::uint64_t differing_voxels = 0;  // voxels (of one frame) with at least one such sample
    std::optional<FirstDifference> first_difference;
    // Over every compared sample, in physical units (a NaN against a number: infinite).
    double max_abs_error = 0.0;
    double rmse = 0.0;
    // values: the coarser side's quantisation step, largest over the channels
    // (0 when both sides are floating point); exact: 0.
    double step = 0.0;

    bool passed() const { return problems.empty(); }
};

struct CompareOptions {
    // The Keeps bits of what the converted file's format holds; fields outside
    // them are reported "not held by <target_format>" and not compared.
    unsigned held = keeps_everything;
    std::string target_format;  // its name, for those reports
    // For a target that holds no value mapping, when the type changed to an
    // integer one: the original's stored range that the conversion mapped onto
    // the converted type's full range, as `volio convert --type` does (its
    // default: the data's range over all channels). The converted samples are
    // then read with requantised_mapping() of it (spec/compare.md §5).
    std::optional<Range> implied_stored_range;
};

// What `format`'s writer (configured with `writer_options`) keeps of `original`'s
// geometry, time-step duration, mapping and rescale, as Keeps bits, from the
// writer's own drops() (the other bits are always set).
// A format without a writer holds everything it reads.
unsigned held_fields(const FormatInfo& format, const Spec& original, const FormatOptions& writer_options = {});
// CompareOptions for a file of `format` converted from `original`.
CompareOptions compare_options_for(const FormatInfo& format, const Spec& original,
                                   const FormatOptions& writer_options = {});
// The same for an opened converted file, its writer options told from the file
// where they change what it holds (an XVF file is text or binary XVF).
CompareOptions compare_options_for(const OpenedVolume& converted, const Spec& original);

// A comparison fed one frame pair at a time, so that neither volume needs to
// be in memory whole. The header fields are checked on construction.
class VolumeComparer {
public:
    VolumeComparer(const Spec& original, const Spec& converted, const CompareOptions& options = {});
    // Whether voxels can be compared (dims and channel counts agree).
    bool comparable() const { return report_.voxels_compared; }
    // Frames to feed: [0, frames()), the frames both sides have.
    std::uint64_t frames() const { return frames_; }
    // Frame `frame` of both sides (each its spec's bytes_per_frame()), in any order, each once.
    Status add_frame(std::uint64_t frame, std::span<const std::byte> original,
                     std::span<const std::byte> converted);
    // The report; frames not fed are a problem.
    VolumeComparison finish() const;

private:
    struct Channel {
        double a_offset, a_scale, b_offset, b_scale;  // integer types: physical = offset + stored * scale
        bool a_int, b_int;                            // floats: physical = stored
        double step;
    };
    Spec a_, b_;
    VolumeComparison report_;
    std::vector<Channel> channels_;
    std::vector<bool> fed_;
    std::uint64_t frames_ = 0;
    double sum_sq_ = 0.0;
};

// Both volumes, frame by frame (a read error is returned as such).
Result<VolumeComparison> compare_volumes(OpenedVolume& original, OpenedVolume& converted,
                                         const CompareOptions& options = {});
Result<VolumeComparison> compare_volumes(const Volume& original, const Volume& converted,
                                         const CompareOptions& options = {});

}  // namespace volio
