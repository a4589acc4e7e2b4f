// Transfer functions volio chooses itself: one from a volume's histogram (for
// files that carry none) and a few named presets. Both are ordinary widget
// transfer functions in the channel's mapped units (volio/tf.h, spec/TF.md).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "volio/tf.h"
#include "volio/volume.h"

namespace volio {

// The mapped range a channel's transfer function works in: Channel::mapped for
// integer types, Channel::range (the values themselves) for float types.
Range tf_domain(const Spec& spec, std::uint32_t channel);

// The transfer function "auto" for frame `frame`, channel `channel` of `v`
// (spec/TF.md §5 gives the rule): a white ascending ramp from the median to the
// 99th percentile of the non-background samples (256 bins over tf_domain();
// bin 0 is background when it holds at least 10 % of the finite samples), with
// an opacity per unit length of min(1, max(0.02, 4 / L)), L the longest side of
// the volume in units of its smallest spacing. No finite sample: a ramp over
// the whole domain.
TransferFunction default_transfer_function(const Volume& v, std::uint64_t frame = 0,
                                           std::uint32_t channel = 0);

// The presets, in the order `--help` lists them: grey, hot, bone, cool-warm.
std::span<const std::string_view> tf_preset_names();
// Preset `name` laid over the domain [lo, hi]; nullopt for an unknown name.
std::optional<TransferFunction> tf_preset(std::string_view name, Range domain);

}  // namespace volio
