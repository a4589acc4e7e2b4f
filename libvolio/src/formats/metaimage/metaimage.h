// MetaImage (ITK's and 3D Slicer's MetaIO image files): "Key = Value" text
// lines ending with ElementDataFile, then the samples in the same file (.mha,
// `ElementDataFile = LOCAL`) or in data files beside the header (.mhd: one
// file, a LIST, or a %d template with its range), raw or zlib-compressed.
// spec/MetaImage.md is the normative description of what volio reads and writes.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "volio/format.h"

namespace volio::metaimage {

// A header may name at most this many data files (LIST or a %d template).
constexpr std::uint64_t kMaxDataFiles = 65536;

struct Header {
    unsigned ndims = 0;
    std::vector<std::uint64_t> dim_size;
    std::string element_type;                 // "MET_USHORT" ...
    std::uint32_t channels = 1;               // ElementNumberOfChannels
    std::vector<double> spacing;              // ElementSpacing (else ElementSize)
    std::vector<double> offset;               // Offset / Position / Origin
    std::vector<double> matrix;               // TransformMatrix / Rotation / Orientation (ndims^2)
    std::string anatomical_orientation;
    bool msb = false;                         // BinaryDataByteOrderMSB / ElementByteOrderMSB
    bool compressed = false;
    std::optional<std::uint64_t> compressed_size;
    std::int64_t header_size = 0;             // HeaderSize: bytes skipped in each data file; -1: data at the end
    bool local = false;                       // ElementDataFile = LOCAL
    std::vector<std::string> data_files;      // names as written (templates expanded)
    unsigned file_dims = 0;                   // dimensions per data file (LIST 2D, template's last word); 0: all
    std::uint64_t data_offset = 0;            // LOCAL: the byte after the ElementDataFile line
    std::vector<std::pair<std::string, std::string>> other_fields;  // kept as metadata
};

// Parses the header at the start of `src` (at most limits.max_header_bytes).
Result<Header> parse_header(const Source& src, const Limits& limits);
// Header -> Spec (LPS geometry, as ITK keeps it); the gate is not called here.
Result<Spec> to_spec(const Header& h, const std::string& file);
std::optional<SampleType> sample_type_of(const std::string& element_type);
const char* element_type_name(SampleType t);

// AnatomicalOrientation: ITK's "from" letters (RAI: x runs from Right to Left,
// y from Anterior to Posterior, z from Inferior to Superior: LPS's own axes).
// Whether `code` names an orientation for its first `axes` letters (then the frame is LPS).
bool is_anatomical_code(const std::string& code, unsigned axes);
// The code of the closest axis-aligned orientation to an LPS orientation.
std::string anatomical_code(const std::array<double, 9>& orientation);

std::unique_ptr<Reader> make_reader();
std::unique_ptr<Writer> make_writer();

}  // namespace volio::metaimage
