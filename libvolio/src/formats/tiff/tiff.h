// TIFF through libtiff: a multi-page file is a stack of slices (or, with an
// ImageJ description, a hyperstack of slices, time steps and channel pages).
// spec/TIFF.md is the normative description.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "volio/format.h"

namespace volio::tiff {

// Reader options (spec/TIFF.md): "expand-palette" = 1|true|yes gives RGB for palette images.
// Writer options: "compression" = none|deflate.

int sniff(std::span<const std::byte> head, std::uint64_t size);
std::unique_ptr<Reader> make_reader();
std::unique_ptr<Writer> make_writer();

}  // namespace volio::tiff
