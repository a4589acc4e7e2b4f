// Preview icons: a maximum-intensity projection of a volume, as the square
// RGBA thumbnail that XVF files carry (Spec::icon).
#pragma once

#include <cstdint>

#include "volio/error.h"
#include "volio/tf.h"
#include "volio/volume.h"

namespace volio {

// The maximum-intensity projection along z of frame 0, channel `channel`,
// resampled to a `size` x `size` RGBA icon (top-left first, rows downwards):
//  - the projected image (width x height voxels, physical aspect from the
//    spacing) is scaled so that its longer side is `size` pixels and centred;
//    the rest is black (letterboxing);
//  - each icon pixel takes the maximum of the projected pixels it covers
//    (nearest pixel when enlarging), NaN samples are skipped;
//  - without `tf`, grey = round(255 * n) with n the maximum normalised over the
//    channel's value range (Channel::range), clamped to [0, 1] (range min ==
//    max: 255 above it, else 0); with `tf`, each component is
//    round(255 * colour * opacity) of the TF at the maximum in mapped units
//    (composited on black);
//    A pixel whose samples are all NaN stays black;
//  - every pixel is opaque (alpha 255).
// Errors (usage): size 0 or over 4096, no such channel, no frame.
Result<Icon> make_icon(const Volume& volume, std::uint32_t size, std::uint32_t channel = 0,
                       const TransferFunction* tf = nullptr);

}  // namespace volio
