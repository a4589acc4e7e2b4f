// RVF: three big-endian u16 (width, height, slices), then 8-bit voxels.
// spec/RVF.md is the normative description.
#pragma once

#include <memory>

#include "volio/format.h"

namespace volio::rvf {

constexpr std::uint64_t kHeaderBytes = 6;
constexpr std::uint64_t kMaxSide = 65535;

std::unique_ptr<Reader> make_reader();
std::unique_ptr<Writer> make_writer();

}  // namespace volio::rvf
