// Nrrd (teem's "nearly raw raster data"): a text header, then the samples in
// one of several encodings, in the same file (.nrrd) or in data files next to a
// detached header (.nhdr). As in teem, the container (header, axes, data files)
// is kept apart from the encoding (raw, gzip, bzip2, ascii, hex).
// spec/Nrrd.md is the normative description of what volio reads and writes.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "volio/format.h"

namespace volio::nrrd {

enum class Encoding { raw, gzip, bzip2, ascii, hex };
const char* encoding_name(Encoding e);  // as written in the header: "raw", "gzip" ...

enum class Endian { unspecified, little, big };

// Teem's hard cap; volio maps at most 5 of them (channels, x, y, z, time).
constexpr unsigned kMaxDimension = 16;
// A header may name at most this many data files (LIST or a %d template).
constexpr std::uint64_t kMaxDataFiles = 65536;

// Everything the header says, close to the text; no interpretation yet.
struct Header {
    int version = 0;                        // the digit of NRRD000N
    std::uint64_t data_offset = 0;          // attached data starts here (after the blank line)
    bool ended_by_blank_line = false;
    std::string type_text;                  // as written ("unsigned short")
    unsigned dimension = 0;
    std::vector<std::uint64_t> sizes;
    std::vector<double> spacings;           // NaN where not given
    std::vector<std::string> kinds;         // empty when the field is absent
    unsigned space_dimension = 0;           // from `space` or `space dimension`
    std::string space;                      // the `space` name, when given
    // Per axis: the direction vector (space_dimension components), or none.
    std::vector<std::optional<std::array<double, 3>>> space_directions;
    std::optional<std::array<double, 3>> space_origin;
    Encoding encoding = Encoding::raw;
    bool has_encoding = false;
    Endian endian = Endian::unspecified;
    std::int64_t byte_skip = 0;             // -1: the data are the last bytes
    std::uint64_t line_skip = 0;
    // Detached data: the files in order, as named (templates already expanded).
    std::vector<std::string> data_files;
    unsigned data_subdim = 0;               // dimensions per data file (0: dimension - 1)
    std::string data_file_text;             // the field as written
    // Fields volio does not map, comments and key/value pairs, in file order.
    std::vector<std::pair<std::string, std::string>> other_fields;
    std::vector<std::string> comments;
    std::vector<std::pair<std::string, std::string>> key_values;
};

// Parses the header at the start of `src` (at most limits.max_header_bytes).
Result<Header> parse_header(const Source& src, const Limits& limits);

// Number parsing shared by the header parser and the ascii decoder.
bool parse_u64(std::string_view s, std::uint64_t& out);
bool parse_i64(std::string_view s, std::int64_t& out);
bool parse_double(std::string_view s, double& out);  // also nan, inf

// How the Nrrd axes land on the volume model.
struct Layout {
    static constexpr int none = -1;
    int channel_axis = none;   // axis 0 (interleaved) or the last axis (planar)
    int frame_axis = none;     // the last axis
    std::array<int, 3> spatial{none, none, none};  // Nrrd axis of x, y, z
    bool planar_channels() const { return channel_axis > 0; }
};

// The model's frame of a 3-D Nrrd space (none for 3D-right-handed, 3D-left-handed
// and a 2-D space), and the space the writer names for a frame (nullptr: none).
Frame frame_of_space(const std::string& space);
const char* space_of_frame(Frame f);

// Header -> Spec (type, axes, geometry, metadata); the gate is not called here.
Result<std::pair<Spec, Layout>> to_spec(const Header& h, const std::string& file);

std::unique_ptr<Reader> make_reader();
std::unique_ptr<Writer> make_writer();

}  // namespace volio::nrrd
