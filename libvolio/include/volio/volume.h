// The one volume model every format reads into and writes from.
//
// Voxel order in memory: channels interleaved per voxel, then x fastest, then
// y (top to bottom), then z (front to back); one buffer per time step.
// Multi-byte samples are held in the host's byte order.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "volio/error.h"
#include "volio/tf.h"

namespace volio {

enum class SampleType : std::uint8_t { u8, i8, u16, i16, u32, i32, f32, f64 };

constexpr std::array<SampleType, 8> all_sample_types{
    SampleType::u8,  SampleType::i8,  SampleType::u16, SampleType::i16,
    SampleType::u32, SampleType::i32, SampleType::f32, SampleType::f64};

std::size_t sample_size(SampleType t);          // bytes per sample
const char* sample_type_name(SampleType t);     // "uint8", "int16", "float32" ...
std::optional<SampleType> parse_sample_type(std::string_view s);  // names above, plus u8/i16/f32 ...
bool is_float(SampleType t);
bool is_signed(SampleType t);
// The representable range of an integer type; for float types [0, 1].
std::pair<double, double> natural_range(SampleType t);

struct Range {
    double min = 0.0;
    double max = 1.0;
    bool operator==(const Range&) const = default;
};

struct Channel {
    std::string name;
    // Value range of the samples, in sample units (declared by the file or
    // computed from the data); defaults to natural_range() of the type.
    Range range;
    // Physical interval onto which an integer type's full range maps
    // (Virvo's "mapping": 0..255 -> 0..1 by default). Unused for float data.
    Range mapped;
    bool operator==(const Channel&) const = default;
};

struct Icon {
    std::uint32_t size = 0;           // width == height
    std::vector<std::uint8_t> rgba;   // size*size*4 bytes, top-left first
    bool operator==(const Icon&) const = default;
};

// Stored value -> physical value: physical = slope * stored + intercept (DICOM
// RescaleSlope/Intercept, e.g. CT Hounsfield units).
struct Rescale {
    double slope = 1.0, intercept = 0.0;
    bool operator==(const Rescale&) const = default;
};

// Display window in physical units (DICOM WindowCenter/Width).
struct Window {
    double center = 0.0, width = 0.0;
    bool operator==(const Window&) const = default;
};

// The frame a spec's position and orientation are given in. Readers keep the
// file's numbers and record its frame; writers convert to what their format states.
enum class Frame : std::uint8_t {
    none,     // no stated frame: the volume's geometry relative to nothing in particular
    lps,      // the patient's: x to the Left, y Posterior, z Superior (DICOM, ITK, MetaImage)
    ras,      // the patient's: x to the Right, y Anterior, z Superior (NIfTI, Nrrd)
    las,      // the patient's: x to the Left, y Anterior, z Superior (Nrrd)
    scanner,  // the scanner's (Nrrd scanner-xyz): a device frame, not the patient's
};

const char* frame_name(Frame f);                      // "none", "LPS", "RAS", "LAS", "scanner"
std::optional<Frame> parse_frame(std::string_view s);  // the names above
bool is_patient(Frame f);                              // LPS, RAS or LAS

struct Spec;
// Re-expresses position and orientation in patient frame `to` (each patient
// frame is LPS with some axes negated). Unchanged unless both frames are patient frames.
void convert_frame(Spec& s, Frame to);

// Everything known about a volume without its voxels.
struct Spec {
    std::array<std::uint64_t, 3> dims{0, 0, 0};  // x, y, z
    std::uint64_t frames = 1;                     // time steps
    SampleType type = SampleType::u8;
    std::vector<Channel> channels{Channel{"", Range{0, 255}, Range{0, 1}}};  // size() = channel count
    std::array<double, 3> spacing{1.0, 1.0, 1.0}; // mm
    std::array<double, 3> position{0.0, 0.0, 0.0};  // centre of the volume, mm
    std::array<double, 9> orientation{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major direction cosines
    Frame frame = Frame::none;                    // what position and orientation are in
    double frame_duration = 1.0;                  // seconds per time step
    std::vector<TransferFunction> transfer_functions;
    Icon icon;
    std::optional<Rescale> rescale;
    std::optional<Window> window;
    std::vector<std::pair<std::string, std::string>> metadata;  // free key/value pairs
    // How the reader found the voxels stored ("none", "rle", "text" ...).
    std::string compression = "none";

    std::uint32_t channel_count() const { return static_cast<std::uint32_t>(channels.size()); }
    std::size_t bytes_per_voxel() const { return sample_size(type) * channels.size(); }
    // These assume the gate has accepted the spec (no overflow possible then).
    std::uint64_t voxels_per_frame() const { return dims[0] * dims[1] * dims[2]; }
    std::uint64_t bytes_per_slice() const { return dims[0] * dims[1] * bytes_per_voxel(); }
    std::uint64_t bytes_per_frame() const { return voxels_per_frame() * bytes_per_voxel(); }

    // Set the channel count, giving new channels the type's default range.
    void set_channels(std::uint32_t n);
    // Reset every channel's range and mapping to the defaults of `type`.
    void reset_ranges();
};

// One time step's voxels. Not zero-initialised: readers fill every byte.
// Large buffers are mapped in 2 MiB huge pages where the kernel allows it:
// first-touch page faults, not copying, dominate loading on many machines.
class FrameBuffer {
public:
    FrameBuffer() = default;
    explicit FrameBuffer(std::size_t bytes);
    std::byte* data() { return data_.get(); }
    const std::byte* data() const { return data_.get(); }
    std::size_t size() const { return size_; }
    std::span<std::byte> bytes() { return {data_.get(), size_}; }
    std::span<const std::byte> bytes() const { return {data_.get(), size_}; }

private:
    struct Release {
        std::size_t mapped;  // bytes mapped with mmap; 0: allocated with new[]
        void operator()(std::byte* p) const;
    };
    std::unique_ptr<std::byte, Release> data_;
    std::size_t size_ = 0;
};

struct Volume {
    Spec spec;
    std::vector<FrameBuffer> frames;  // spec.frames buffers of spec.bytes_per_frame()

    // A volume with frames allocated (uninitialised). The spec must have passed the gate.
    static Volume allocate(Spec spec);
    template <class T>
    std::span<T> samples(std::size_t frame) {
        return {reinterpret_cast<T*>(frames[frame].data()), frames[frame].size() / sizeof(T)};
    }
    template <class T>
    std::span<const T> samples(std::size_t frame) const {
        return {reinterpret_cast<const T*>(frames[frame].data()), frames[frame].size() / sizeof(T)};
    }
};

}  // namespace volio
