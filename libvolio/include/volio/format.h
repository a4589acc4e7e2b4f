// What a format provides: a reader, a writer, or both, and one descriptor that
// registers them. Adding a format = one folder under libvolio/src/formats/,
// one descriptor, one line in the registry table (libvolio/src/io/registry.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "volio/error.h"
#include "volio/limits.h"
#include "volio/source.h"
#include "volio/volume.h"

namespace volio {

// A non-fatal finding a reader makes (trailing bytes, odd values ...).
// validate --strict turns these into failures.
struct Note {
    std::string code;                     // stable identifier, e.g. "trailing-bytes"
    std::optional<std::uint64_t> offset;
    std::string message;
};

// Format-specific options ("flavor" = "virvo", "series" = "2" ...), in the order given.
using FormatOptions = std::vector<std::pair<std::string, std::string>>;

// The value of a yes/no option: "", 1, true, yes, on -> true; 0, false, no,
// off -> false; anything else nullopt (the caller names the option it refuses).
inline std::optional<bool> option_flag(std::string_view v) {
    if (v.empty() || v == "1" || v == "true" || v == "yes" || v == "on") return true;
    if (v == "0" || v == "false" || v == "no" || v == "off") return false;
    return std::nullopt;
}

// One volume of an input that holds several (a folder or DICOMDIR with several
// DICOM series). Opening such an input without choosing a part fails with
// Errc::usage, listing them; Reader::parts() then tells them.
struct Part {
    std::string kind;       // what the format calls its parts, singular ("series")
    std::string id;         // stable identifier (DICOM: the SeriesInstanceUID)
    FormatOptions select;   // the reader options that open this part alone ({"series", "#2"})
    std::string number;     // the format's own number for it (DICOM: SeriesNumber); "" when none
};

class Reader;
struct OpenedPart {
    std::unique_ptr<Reader> reader;  // opened: reads part `i` alone
    Spec spec;
};

// Two-phase reading: open() parses the header into a Spec (and calls the gate);
// the voxels come later, one frame or a range of slices at a time.
class Reader {
public:
    virtual ~Reader() = default;
    // Reader options (ReadOptions::options, e.g. "series", "raw", "allow-external-data").
    // Called once, before open(). Each reader takes the keys it knows and ignores the
    // others, so one command line can carry options for inputs of several formats;
    // a value it cannot use is a usage error.
    virtual Status configure(const FormatOptions& options);
    // Parse the header. The reader keeps `src`, which must outlive it.
    virtual Result<Spec> open(const Source& src, const Limits& limits) = 0;
    // Inputs that are not one regular file: a folder (of slices, of series), a printf
    // pattern ("slice%03d.pgm"). Formats that take them set FormatInfo::sniff_path and
    // override this; the default says the format reads single files only.
    virtual Result<Spec> open_path(const std::string& path, const Limits& limits);
    // Several regular files that together are one input (the slices of a series
    // named one by one). Formats that take them set FormatInfo::reads_file_lists and
    // override this; the order of `paths` must not matter. The default refuses.
    virtual Result<Spec> open_files(const std::vector<std::string>& paths, const Limits& limits);
    // When the last open(), open_path() or open_files() failed (Errc::usage) because
    // the input holds several volumes and the options chose none: those parts, in
    // the order their select options number them. Empty otherwise (and by default).
    virtual std::vector<Part> parts() const { return {}; }
    // Part `i` of parts() as a reader of its own, opened, configured as this one and
    // without a new scan. It does not refer to this reader's Source. The default
    // refuses (a format with parts overrides both).
    virtual Result<OpenedPart> open_part(std::size_t i, const Limits& limits);
    // Decode frame `frame` into `out` (exactly spec.bytes_per_frame() bytes).
    virtual Status read_frame(std::uint64_t frame, std::span<std::byte> out) = 0;
    // Decode slices [z0, z1) of a frame into `out` (bytes_per_slice * (z1 - z0)).
    // The default decodes the whole frame; formats with random access override it.
    virtual Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                               std::span<std::byte> out);
    // True when read_slices of frame `frame` reads the slices asked and no more
    // (stored uncompressed, one file per slice ...): a strided read then skips
    // the others. The default: false.
    virtual bool random_access_slices(std::uint64_t /*frame*/) const { return false; }
    // Decode slices zs[0] < zs[1] < ... of a frame into `out` (bytes_per_slice
    // each, in that order): what a strided read takes. The default reads them
    // one by one when random_access_slices(frame), else decodes the frame once.
    virtual Status read_slice_list(std::uint64_t frame, std::span<const std::uint64_t> zs,
                                   std::span<std::byte> out);
    // Every file an opened input reads when that is more than its Source (the slices
    // of a series, a detached header's data files; the Source's own path among them),
    // so that `volio info` can count their bytes. Empty: the Source alone.
    virtual std::vector<std::string> input_files() const { return {}; }
    // Findings made so far (open and reads).
    const std::vector<Note>& notes() const { return notes_; }

protected:
    void note(std::string code, std::optional<std::uint64_t> offset, std::string message) {
        notes_.push_back({std::move(code), offset, std::move(message)});
    }
    Spec spec_;  // set by open()

private:
    std::vector<Note> notes_;
};

class Writer {
public:
    virtual ~Writer() = default;
    // Takes the format's own options; the default knows none and refuses any.
    virtual Status configure(const FormatOptions& options);
    // Can this format hold the volume? The error says which option converts it.
    virtual Status accepts(const Spec& spec) const = 0;
    // Can it write to `path` (a writer that only takes some of its format's
    // extensions says so here)? Checked with accepts(), before any voxel is read.
    virtual Status accepts_path(const std::string& /*path*/) const { return Status::success(); }
    virtual Status write(const Volume& volume, Sink& out) = 0;
    // What of `spec` this writer will not store, in words ("transfer functions (2)",
    // "orientation"), so that a converter can say so. Empty: nothing is lost.
    virtual std::vector<std::string> drops(const Spec& spec) const;
    // Formats that store a volume as several files (PNM: one per slice; a
    // detached Nrrd: header and data) write to the destination path themselves,
    // all or nothing; volio::write() then calls write_files() instead of write().
    // The default: one file through a Sink.
    virtual bool writes_files(const Spec&, const std::string& /*path*/) const { return false; }
    // Can it write `spec` as one stream named `name` (stdout, a FIFO, a device:
    // no path beside it, nothing to take back)? Checked before any voxel is read;
    // write() then gets the stream. The default: yes.
    virtual Status accepts_stream(const Spec&, const std::string& /*name*/) const { return Status::success(); }
    virtual Status write_files(const Volume& volume, const std::string& path, bool no_clobber);
};

// The parts of the model beyond dims, type, channels and voxels that a format may keep.
enum Keeps : unsigned {
    keeps_spacing = 1u << 0,
    keeps_position = 1u << 1,
    keeps_orientation = 1u << 2,
    keeps_frame_duration = 1u << 3,
    keeps_ranges = 1u << 4,        // per-channel value range and mapping
    keeps_channel_names = 1u << 5,
    keeps_transfer_functions = 1u << 6,
    keeps_icon = 1u << 7,
    keeps_rescale = 1u << 8,
    keeps_window = 1u << 9,
    keeps_metadata = 1u << 10,
    keeps_frame = 1u << 11,        // the anatomical frame (Spec::frame) of position and orientation
    keeps_everything = (1u << 12) - 1,
};

// The parts of `spec` that differ from their defaults and that `keeps` does not
// cover, in words: what a writer with those capabilities drops.
std::vector<std::string> unkept(const Spec& spec, unsigned keeps);

// A format option: KEY=VALUE given to a writer (`volio convert --option`) or to a
// reader (`--read-option`; the CLI's --series, --raw ... set some). `volio formats`
// and the commands' --help list them from here, so a key a format takes must be here.
struct OptionInfo {
    std::string_view key;
    // The values it takes: a list "rle|none" (each one valid), else a form ("ID").
    std::string_view values;
    std::string_view description;  // one line: what it does, its default
};

struct FormatInfo {
    std::string_view name;                      // "rvf", "avf", "raw" ...
    std::string_view description;
    std::vector<std::string_view> extensions;   // lower case, without the dot
    // How sure the content looks like this format: 0 = no, 100 = magic matched.
    // `head` is the first bytes of the file (up to 4096), `size` the whole size.
    int (*sniff)(std::span<const std::byte> head, std::uint64_t size) = nullptr;
    // For a path that is not a regular file (a folder, a pattern): how sure it is
    // this format's input, 0..100 as above. Such inputs go to Reader::open_path().
    int (*sniff_path)(const std::string& path) = nullptr;
    std::unique_ptr<Reader> (*make_reader)() = nullptr;
    std::unique_ptr<Writer> (*make_writer)() = nullptr;
    // Human-readable capability line for the README/`volio formats`.
    std::string_view holds;
    // Whether several files of this format can be one input (Reader::open_files).
    bool reads_file_lists = false;
    // The option keys its writer's and its reader's configure() take.
    std::vector<OptionInfo> write_options = {};
    std::vector<OptionInfo> read_options = {};
};

// All registered formats, in registry order.
std::span<const FormatInfo* const> formats();
const FormatInfo* find_format(std::string_view name);
// By extension of `path` (case-insensitive); nullptr when none matches.
const FormatInfo* format_for_extension(std::string_view path);

}  // namespace volio
