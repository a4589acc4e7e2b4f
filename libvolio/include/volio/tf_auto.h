// Transfer functions volio chooses itself: one from a volume's histogram (for
// files that carry none) and a few named presets. Both are ordinary widget
// transfer functions in the channel's mapped units (volio/tf.h, spec/TF.md).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "volio/tf.h"
#include "volio/volume.h"

namespace volio {

// The mapped range a channel's transfer function works in: Channel::mapped for
// integer types, Channel::range (the values themselves) for float types.
Range tf_domain(const Spec& spec, std::uint32_t channel);

// The smallest and largest finite sample of frame `frame`, channel `channel`,
// in mapped units; nullopt when the frame has no finite sample there.
std::optional<Range> tf_data_range(const Volume& v, std::uint64_t frame = 0, std::uint32_t channel = 0);
// The range the histogram TF and the presets are laid over: tf_data_range()
// cut to tf_domain() (float samples outside it render clamped) when that leaves
// more than a single value, else tf_domain().
Range tf_range(const Volume& v, std::uint64_t frame = 0, std::uint32_t channel = 0);

// The range the presets are laid over: tf_range() with its top lowered to the
// 99.5th percentile of the finite samples (the upper edge of its bin of 4096),
// so that a few outliers do not squeeze the data into the preset's lowest part.
Range preset_range(const Volume& v, std::uint64_t frame = 0, std::uint32_t channel = 0);

// The histogram TF's opacity per unit length d0 (the smallest spacing):
// min(1, max(0.02, 4 / S)), S the shortest side of the box (voxels x spacing)
// in units of d0, so that a ray across the thinnest side through plateau values
// reaches about 98 %. The presets scale with it.
float auto_opacity(const Spec& spec);

// Label and mask volumes (spec/TF.md §5.1): a frame's channel whose finite
// stored samples take 2 .. kMaxLabelValues distinct values, all integers, and
// (three or more) somewhere two face-adjacent voxels hold values that are not
// next to each other in sorted order (else: a quantised field, a ramp).
inline constexpr std::size_t kMaxLabelValues = 64;
struct LabelSet {
    std::vector<double> values;  // the distinct finite stored values, ascending
    double background = 0;       // drawn transparent: the value the box's faces hold most
};
std::optional<LabelSet> label_set(const Volume& v, std::uint64_t frame = 0, std::uint32_t channel = 0);

// The colour of the label with stored value `value` (an integer): a function of
// the value alone, so a label looks the same in every file. Hues of successive
// integers are 137.5 degrees apart (the golden angle), the saturation is 0.9,
// 0.65 or 0.4 for value mod 3 = 0, 1, 2, and colours of a luminance below
// kLabelLuminance are mixed towards white to reach it.
inline constexpr float kLabelLuminance = 0.35f;
Rgb label_color(double value);

// One opaque (opacity 1 per d0) peak of label_color() per label but the
// background, centred on it, its plateau two classification steps to either
// side (at least 8 float32 steps, at most half way to a neighbouring value),
// named "label N"; the TF is named "auto-labels".
TransferFunction label_transfer_function(const Volume& v, const LabelSet& labels, std::uint32_t channel = 0);

// The steps of the renderer's classification table (render/src/common/tf_table.h).
inline constexpr int kClassificationSteps = 4096;

// The transfer function "auto" for frame `frame`, channel `channel` of `v`
// (spec/TF.md §5 gives the rule): label_transfer_function() for a label volume,
// else a white ascending ramp from the median to the 99th percentile of the
// samples outside bin 0 when it holds at least 10 % of the finite samples
// (256 bins over tf_range(), the data's own range), with the opacity
// auto_opacity(); values that alone hold 10 % (air, padding) at or below the
// median are background, blanked where the ramp reaches them. No finite
// sample: a ramp over the whole domain.
TransferFunction default_transfer_function(const Volume& v, std::uint64_t frame = 0,
                                           std::uint32_t channel = 0);

// True when `tf` has opacity 0 everywhere on `domain` (looked at in 4096 equal
// steps, both ends included, and at each widget's position): such a TF draws
// nothing, whatever the data (Virvo writes one with no widgets into most files).
bool classifies_nothing(const TransferFunction& tf, Range domain);

// The presets, in the order `--help` lists them: grey, hot, bone, cool-warm.
std::span<const std::string_view> tf_preset_names();
// Preset `name` laid over the domain [lo, hi], its opacities multiples of
// `unit` (grey and cool-warm 1, hot 2, bone 8, at most 1; callers pass
// auto_opacity() of the volume); nullopt for an unknown name.
std::optional<TransferFunction> tf_preset(std::string_view name, Range domain, float unit = 0.1f);

}  // namespace volio
