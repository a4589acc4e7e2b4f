// TIFF through libtiff: a multi-page file is a stack of slices (or, with an
// ImageJ description, a hyperstack of slices, time steps and channel pages).
// spec/TIFF.md is the normative description.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "volio/format.h"

namespace volio::tiff {

// Reader options (spec/TIFF.md): "expand-palette" = 1|true|yes gives RGB for palette images.
// Writer options: "compression" = none|deflate.

int sniff(std::span<const std::byte> head, std::uint64_t size);
// A folder or printf pattern of .tif/.tiff files: a numbered series of slices.
int sniff_path(const std::string& path);
bool takes_extension(std::string_view ext);  // tif, tiff
// One TIFF file (tiff_reader.cpp).
std::unique_ptr<Reader> make_file_reader();
// One file, or a numbered series of one-page files (tiff_series.cpp).
std::unique_ptr<Reader> make_reader();
std::unique_ptr<Writer> make_writer();

}  // namespace volio::tiff
