// XVF, two flavours behind one registry entry (xvf_format.cpp dispatches):
//  - binary XVF (magic "VIRVO-XVF"): the seed's big-endian format, volio's
//    default for writing (72-byte header, RLE frames, pin-list or table TFs,
//    icon, channel names, volio's trailing key/value section);
//  - text XVF (first line "XVF"): Virvo's VERSION 2.0-4.0 keyword header,
//    written as VERSION 4.0 with the option flavor=virvo.
// spec/XVF.md is the normative description.
#pragma once

#include <memory>

#include "volio/format.h"

namespace volio::xvf {

inline constexpr char kBinaryMagic[] = "VIRVO-XVF";  // 9 bytes, no NUL in the file

std::unique_ptr<Reader> make_binary_reader();
std::unique_ptr<Writer> make_binary_writer();
std::unique_ptr<Reader> make_text_reader();
std::unique_ptr<Writer> make_text_writer();

}  // namespace volio::xvf
