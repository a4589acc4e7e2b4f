// Pure operations on volumes: each takes a volume and returns a new one.
#pragma once

#include <cstdint>
#include <optional>

#include "volio/error.h"
#include "volio/volume.h"

namespace volio {

// The smallest and largest finite sample of channel `channel` over all frames
// (NaN and infinities are skipped). nullopt when there is no finite sample.
std::optional<Range> data_range(const Volume& v, std::uint32_t channel);

// Converts the sample type. For an integer target, [range.min, range.max] maps
// linearly onto the target's full range, clamped and rounded to nearest (NaN
// maps to the target's minimum); `range` defaults to the data's range over all
// channels. For a float target the values are kept, clamped to `range` when
// one is given. Channel ranges of the result describe the new samples. The
// physical meaning is kept: an integer target's Channel::mapped becomes the
// physical interval [range.min, range.max] stood for (through the source's
// mapping, or the values themselves for float sources), so that the new full
// range means what the data meant (a single value: that value, with the
// source mapping's width, or 1).
Result<Volume> convert_type(const Volume& v, SampleType target,
                            std::optional<Range> range = std::nullopt);

// The mapping convert_type() gives channel `channel` when the stored values
// [stored.min, stored.max] of `source` map onto an integer type's full range:
// the physical interval those values stood for (the source's mapping for an
// integer source, the values themselves for a float one). A single value keeps
// the source mapping's width (1 for a float source).
Range requantised_mapping(const Spec& source, std::uint32_t channel, Range stored);

// Keeps time steps [first, first + count).
Result<Volume> select_frames(Volume v, std::uint64_t first, std::uint64_t count);

// Keeps one channel.
Result<Volume> select_channel(const Volume& v, std::uint32_t channel);

}  // namespace volio
