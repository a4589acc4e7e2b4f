// Synthetic volumes with known structure for the renderer's accuracy tests and
// benchmarks, with the transfer functions they are measured with.
#pragma once

#include <cstdint>

#include "volio/tf.h"
#include "volio/volume.h"

namespace volio::render {

// Marschner & Lobb's test signal on [-1, 1]^3 sampled at n^3 voxel centres
// (x_i = -1 + 2i/(n-1)): rho = (1 - sin(pi z/2) + a (1 + cos(2 pi fM cos(pi r/2)))) / (2 (1 + a)),
// r = sqrt(x^2 + y^2); values in [0, 1]. Integer types scale [0, 1] to their
// full range (rounded), float types keep the values (channel range [0, 1]).
Volume marschner_lobb(std::uint32_t n, double fm = 6, double alpha = 0.25,
                      SampleType type = SampleType::u8);

// A smooth Gaussian blob exp(-r^2 / (2 sigma^2)) on [-1, 1]^3, sigma = 0.35.
Volume gaussian_blob(std::uint32_t n, SampleType type = SampleType::u8);

// Coloured peak at rho = 0.5 (opacity 0.6 per voxel length, flanks 0.15 wide):
// the iso-surface-like view of Marschner-Lobb measurements use.
TransferFunction marschner_lobb_tf();
// The same peak made steep (flanks 0.02 wide, opacity 0.9): pre-integration's case.
TransferFunction steep_tf();
// A soft ramp 0.1 .. 0.9 up to opacity 0.15, colour blue -> yellow.
TransferFunction blob_tf();

}  // namespace volio::render
