// PGM/PPM (Netpbm): P2/P5 grey, P3/P6 RGB, 8- or 16-bit samples (16-bit big-endian
// in the binary forms), any maxval 1..65535. One file is one slice (or, for the
// binary forms, a stream of concatenated images: one slice each); a volume is a
// numbered series of files (io/numbered_series.h). spec/PNM.md is the description.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "volio/format.h"

namespace volio::pnm {

// One image header: "P5 <w> <h> <maxval>" + one white-space byte.
struct Header {
    int magic = 0;               // 2, 3, 5 or 6
    std::uint64_t width = 0, height = 0;
    std::uint32_t maxval = 0;
    std::uint64_t data_offset = 0;  // absolute offset of the first sample

    bool binary() const { return magic == 5 || magic == 6; }
    std::uint32_t channels() const { return magic == 3 || magic == 6 ? 3 : 1; }
    std::uint32_t sample_bytes() const { return maxval < 256 ? 1 : 2; }
    // Bytes of a binary raster (no overflow: the caller checked the dims).
    std::uint64_t raster_bytes() const { return width * height * channels() * sample_bytes(); }
    // "P5 64x64 maxval 255": for messages about differing slices.
    std::string describe() const;
    bool same_layout(const Header& o) const {
        return channels() == o.channels() && width == o.width && height == o.height && maxval == o.maxval;
    }
};

// Largest header (with comments) the reader looks at.
constexpr std::uint64_t kMaxHeader = std::uint64_t{1} << 16;

// Parses the header at `offset` of `src`; the dims are not yet checked against limits.
Result<Header> read_header(const Source& src, std::uint64_t offset);

int sniff(std::span<const std::byte> head, std::uint64_t size);
int sniff_path(const std::string& path);
bool takes_extension(std::string_view ext);  // pgm, ppm, pnm
std::unique_ptr<Reader> make_reader();
std::unique_ptr<Writer> make_writer();

}  // namespace volio::pnm
