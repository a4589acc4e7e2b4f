// DICOM through DCMTK (and OpenJPEG for JPEG 2000). spec/DICOM.md is the
// description of what is read and how it maps onto the volume model.
//
// The reader is split by concern:
//   dicom_format.cpp    descriptor, sniffers
//   dicom_setup.cpp     DCMTK set-up (codecs once, dictionary check), loading a dataset
//   dicom_header.cpp    one dataset -> SliceHeader (pixel format, geometry tags, metadata)
//   dicom_series.cpp    folders, DICOMDIRs: scanning and grouping by SeriesInstanceUID
//   dicom_geometry.cpp  slice ordering, spacing, gaps, tilt, time points
//   dicom_pixels.cpp    stored pixels -> volio samples (bits, sign, colour, rescale)
//   dicom_j2k.cpp       JPEG 2000 fragments through OpenJPEG
//   dicom_reader.cpp    the Reader
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "volio/format.h"

class DcmDataset;
class DcmFileFormat;
class DcmItem;

namespace volio::dicom {

std::unique_ptr<Reader> make_reader();
int sniff(std::span<const std::byte> head, std::uint64_t size);
int sniff_path(const std::string& path);

// --- set-up and loading -------------------------------------------------------

// Registers the decoders once and checks the data dictionary (errors: internal).
Status init(const std::string& file);

// A parsed file. Values past kLazyBytes (pixel data) stay in the file until used.
struct Loaded {
    std::unique_ptr<DcmFileFormat> file;
    DcmDataset* dataset() const;
};
Result<Loaded> load_path(const std::string& path);
Result<Loaded> load_memory(std::span<const std::byte> bytes, const std::string& name);

// --- one file's header ----------------------------------------------------------

enum class Photometric { mono1, mono2, rgb, palette, ybr_full, ybr_full_422, other };

struct PixelFormat {
    std::uint32_t rows = 0, cols = 0, samples = 1;
    std::uint32_t bits_allocated = 0, bits_stored = 0, high_bit = 0;
    bool is_signed = false;
    bool planar = false;           // PlanarConfiguration 1: colour planes one after another
    int float_bits = 0;            // 32 or 64: (Double)FloatPixelData instead of integers
    Photometric photometric = Photometric::mono2;
    std::string photometric_text;  // as in the file
    bool operator==(const PixelFormat&) const = default;
};

// A colour palette (PALETTE COLOR): three tables of `entries` values each.
struct Palette {
    std::uint32_t entries = 0;
    std::int32_t first = 0;        // stored value mapped to entry 0
    std::uint32_t bits = 16;       // 8 or 16 bits per entry
    std::array<std::vector<std::uint16_t>, 3> lut;
};

// What orders the images at one position in time (spec/DICOM.md "Time points").
// Each key is used only when every image of the series has it.
struct TimeKeys {
    std::optional<double> temporal;     // TemporalPositionIdentifier, else TemporalPositionIndex
    std::optional<double> acquired;     // AcquisitionDateTime, else AcquisitionDate + AcquisitionTime (s)
    std::optional<double> time_of_day;  // AcquisitionTime alone (s since midnight), for images without a date
    std::optional<double> trigger;      // TriggerTime (ms)
    std::optional<double> instance;     // InstanceNumber
    std::string uid;                    // SOPInstanceUID: the last tie-break
    // What makes two images at one position different images, (field, value) in a
    // fixed field order: ImageType, EchoNumbers, diffusion b-value and direction, ...
    std::vector<std::pair<std::string, std::string>> kind;
};

// RealWorldValueMapping: stored value -> slope * v + intercept in `units` (reported, never applied).
struct RealWorld {
    double slope = 1, intercept = 0;
    std::string units;
    bool operator==(const RealWorld&) const = default;
};

// The values one image (a file, or one frame of an enhanced file) carries.
struct ImageValues {
    TimeKeys keys;
    std::optional<std::pair<double, double>> rescale;  // slope, intercept
    std::optional<std::pair<double, double>> window;   // centre, width
    std::optional<RealWorld> real_world;
};

struct SliceHeader {
    std::string file;            // path ("" for memory)
    std::string series_uid, modality, description, series_number;
    std::string sop_class, transfer_syntax_uid, transfer_syntax_name;
    bool encapsulated = false, big_endian = false, jpeg2000 = false;
    PixelFormat px;
    std::uint64_t frames = 1;    // NumberOfFrames
    std::optional<std::array<double, 3>> position;     // ImagePositionPatient
    std::optional<std::array<double, 6>> orientation;  // ImageOrientationPatient
    std::optional<std::array<double, 2>> pixel_spacing;  // row spacing (y), column spacing (x)
    std::optional<double> slice_thickness, spacing_between_slices;
    std::vector<std::optional<std::array<double, 3>>> frame_positions;  // per-frame groups
    std::vector<double> grid_frame_offsets;                            // RT dose
    ImageValues values;                      // the file's (top level, shared functional groups)
    std::vector<ImageValues> frame_values;   // enhanced files: each frame's (its groups over the file's)
    // The first frame's rescale and window (what Spec::rescale/window record).
    std::optional<std::pair<double, double>> rescale;  // slope, intercept
    std::optional<std::pair<double, double>> window;   // centre, width
    std::optional<std::pair<double, double>> value_range;  // Smallest/LargestImagePixelValue
    std::optional<Palette> palette;
    std::uint64_t pixel_bytes = 0;  // length of native pixel data (0 when encapsulated)
    std::uint64_t fragments = 0;    // encapsulated: fragments after the offset table
    // Native little-endian pixel data that ends the file (locate_native_pixels):
    // where its value starts, and the file's size then. 0: read through DCMTK.
    std::uint64_t pixel_offset = 0, file_size = 0;
    std::vector<std::pair<std::string, std::string>> metadata;  // PHI only with show_phi
    bool is_dicomdir = false;
};

Result<SliceHeader> read_header(DcmDataset& ds, const std::string& name, bool show_phi);

// --- geometry -------------------------------------------------------------------

// One 2-D image of a series: its position (if known) and where its pixels are.
struct Place {
    std::optional<std::array<double, 3>> position;
    std::size_t source = 0;   // index of the file
    std::uint64_t frame = 0;  // frame within that file
    const ImageValues* values = nullptr;  // orders images at the same position (never null in assemble)
};

// The frame's values: its own for enhanced files, else the file's.
const ImageValues& values_of(const SliceHeader& h, std::uint64_t frame);

struct GeometryInput {
    std::vector<Place> places;  // in stored order
    std::array<double, 6> orientation{1, 0, 0, 0, 1, 0};
    bool has_orientation = false;
    std::array<double, 2> pixel_spacing{1, 1};  // x (column spacing), y (row spacing)
    std::optional<double> lone_spacing;         // SpacingBetweenSlices, else SliceThickness
    std::uint32_t rows = 1, cols = 1;
    bool keep_stored_order = false;  // multi-frame files: stored order unless it is not monotonic
    bool allow_irregular = false;
};

struct Finding {
    std::string code, message;
};

struct Geometry {
    std::uint64_t depth = 1, time_points = 1;
    std::vector<Place> order;  // time_points * depth images: frame-major, then z
    std::array<double, 3> spacing{1, 1, 1};
    std::array<double, 3> centre{0, 0, 0};
    std::array<double, 3> first_position{0, 0, 0};
    std::array<double, 9> orientation{1, 0, 0, 0, 1, 0, 0, 0, 1};
    bool patient = false;  // the images give an ImageOrientation or ImagePosition (Patient): frame LPS
    std::vector<Finding> findings;
    std::vector<std::pair<std::string, std::string>> metadata;
    bool irregular = false;
};

// Orders and measures; irregular series are errors unless allow_irregular.
Result<Geometry> assemble(GeometryInput in, const std::string& name);

// --- pixels ---------------------------------------------------------------------

struct PixelPlan {
    PixelFormat px;            // as stored (after any decompression)
    SampleType out = SampleType::u16;
    std::uint32_t channels = 1;
    bool invert = false;       // MONOCHROME1 inverted on request
    bool apply_rescale = false;
    double slope = 1, intercept = 0;
    const Palette* palette = nullptr;  // expand indices to RGB
};

// The sample type and channel count a file's pixels become.
Result<PixelPlan> plan_pixels(const SliceHeader& h, bool rescale, bool invert_mono1,
                              const std::string& name);
// Stored frame bytes (host order, native layout) -> volio samples in `out`
// (rows * cols * channels samples of plan.out).
Status convert_frame(const PixelPlan& plan, std::span<const std::byte> stored, std::span<std::byte> out,
                     const std::string& name);

// Decodes frame `frame` of a loaded dataset into `out` through `plan` (native,
// DCMTK-decompressed or JPEG 2000 data). `cache` keeps the decompressed pixels
// of a multi-frame file between calls.
Status decode_frame(DcmDataset& ds, const SliceHeader& h, const PixelPlan& plan, std::uint64_t frame,
                    std::span<std::byte> out, const std::string& name);

// For a file's header `h` (parsed from `ds`): when its pixel data is native little
// endian integers, the dataset's last element and the file's last bytes (as is
// usual), sets h.pixel_offset and h.file_size after checking the element's tag,
// VR and length in the file itself; otherwise leaves them 0.
void locate_native_pixels(DcmDataset& ds, SliceHeader& h);
// Frame `frame` of a file located so, read with pread at its offset (no DCMTK
// parse) and converted through `plan` into `out`. The file must still have the
// size it had when scanned.
Status read_native_frame(const SliceHeader& h, const PixelPlan& plan, std::uint64_t frame, std::span<std::byte> out);

// JPEG 2000 codestream (J2K or JP2) -> exactly px's samples for one frame, host
// order, interleaved, in the stored integer width (bits_allocated).
Status decode_j2k(std::span<const std::uint8_t> code, const PixelFormat& px, std::span<std::byte> out,
                  const std::string& name);

// --- folders and DICOMDIRs ------------------------------------------------------

struct SeriesEntry {
    std::string uid;
    std::vector<SliceHeader> slices;
};
// Every DICOM file under `folder` (recursively, links not followed), grouped by
// series in order of first appearance (paths sorted).
Result<std::vector<SeriesEntry>> scan_folder(const std::string& folder, const Limits& limits,
                                             bool show_phi, std::vector<Finding>& skipped);
// The image files a DICOMDIR names, resolved inside its folder.
Result<std::vector<std::string>> dicomdir_files(DcmDataset& ds, const std::string& dicomdir_path);
// `strict` (files named by the user): a file that is no readable DICOM image is
// an error naming it; otherwise (DICOMDIR, folder) it is skipped with a finding.
Result<std::vector<SeriesEntry>> scan_files(const std::vector<std::string>& files, const Limits& limits,
                                            bool show_phi, std::vector<Finding>& skipped, bool strict);

// " #1: 1.2.3...  CT  512x512  35 image(s)  SeriesNumber 4  "desc"", the series
// joined by "; ": how the errors list them.
std::string series_list(const std::vector<SeriesEntry>& series);

// The SeriesNumber of a series (its first image's) when it is an integer.
std::optional<std::int64_t> series_number(const SeriesEntry& series);

// The series the reader option `series` names (spec/DICOM.md "Several series"):
// "#K" the K-th in the list (1-based), else a SeriesInstanceUID, else a
// SeriesNumber, which must name exactly one. Usage errors list the series.
Result<std::size_t> pick_series(const std::vector<SeriesEntry>& series, const std::string& value,
                                const std::string& name);

}  // namespace volio::dicom

namespace volio::dicom {
// Runs f(0) .. f(n-1) on up to all cores; returns the first failure (by index).
Status parallel_for(std::size_t n, const std::function<Status(std::size_t)>& f);
}  // namespace volio::dicom
