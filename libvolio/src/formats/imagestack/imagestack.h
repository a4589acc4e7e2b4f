// 2-D image stacks through OpenImageIO: a numbered series of PNG, JPEG, BMP,
// TGA, SGI, GIF or WebP images (or one of them) is a volume, one image per
// slice. PGM/PPM, TIFF, Nrrd and DICOM have readers of their own and are not
// taken here; stacks are written as PNG. spec/imagestack.md is the description.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "volio/format.h"

namespace volio::imagestack {

// The OIIO reader ("png", "jpeg", "targa" ...) for a lower-case extension; "" when not ours.
std::string_view oiio_format_for_extension(std::string_view ext);
// The OIIO reader for content with a magic number; "" when none matches (TGA has none).
std::string_view oiio_format_for_magic(std::span<const std::byte> head);
bool takes_extension(std::string_view ext);

int sniff(std::span<const std::byte> head, std::uint64_t size);
int sniff_path(const std::string& path);
std::unique_ptr<Reader> make_reader();
std::unique_ptr<Writer> make_writer();  // PNG, one per slice (imagestack_writer.cpp)

}  // namespace volio::imagestack
