// The front door: open a file or buffer, read its spec and voxels, write a volume.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "volio/error.h"
#include "volio/format.h"
#include "volio/limits.h"
#include "volio/source.h"
#include "volio/volume.h"

namespace volio {

struct ReadOptions {
    Limits limits;
    std::string format;  // force a reader by name; empty = sniff, then extension
    FormatOptions options;  // passed to the reader's configure()
};

// An opened input: the spec is parsed and accepted by the gate; voxels are not read.
struct OpenedVolume {
    const FormatInfo* format = nullptr;
    std::unique_ptr<Source> source;
    std::unique_ptr<Reader> reader;
    Spec spec;

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) {
        return reader->read_frame(frame, out);
    }
    // Reads frames [first, first + count) into a Volume whose spec says so.
    Result<Volume> read_frames(std::uint64_t first, std::uint64_t count,
                               const std::function<void(std::uint64_t done)>& progress = {});
    Result<Volume> read_all() { return read_frames(0, spec.frames); }
    // Frame `frame` sampled every step[a]-th voxel along axis a (each >= 1), for
    // a preview of a volume much larger than its picture: the samples
    // offset + i * step, offset = ((n - 1) mod step) / 2 (rounded down), so that
    // they sit centred in the volume. The result has (n - 1) / step + 1 voxels
    // per axis, spacing * step, its position the sampled grid's centre; the rest
    // of the spec is kept. Only the chosen slices are read where the reader can
    // (Reader::random_access_slices), a few at a time; else the frame is decoded
    // once. All steps 1: read_frames(frame, 1).
    Result<Volume> read_strided(std::uint64_t frame, const std::array<std::uint64_t, 3>& step);
};

// Chooses the reader by content (sniffers), then by extension. A path that is not
// a regular file (a folder, a printf pattern) goes to the format whose sniff_path
// claims it; its OpenedVolume::source is then empty and named after the path.
Result<OpenedVolume> open(const std::string& path, const ReadOptions& opts = {});
Result<OpenedVolume> open(std::unique_ptr<Source> source, const ReadOptions& opts = {});

// Several regular files that are one input together (Reader::open_files): the
// format is opts.format or the first file's (as open() would choose it) and must
// read file lists. A path that is not a regular file is an error naming it.
Result<OpenedVolume> open_files(const std::vector<std::string>& paths, const ReadOptions& opts = {});

// The format of `path` when it is a regular file and its format (opts.format, or
// chosen as open() would) reads file lists; nullptr otherwise.
const FormatInfo* file_list_format(const std::string& path, const ReadOptions& opts = {});

// Every volume of one input: `paths` is one path (open()) or several files
// (open_files()). An input of several parts opened without choosing one (a folder
// of several DICOM series) gives one volume per part, in the order of `parts`,
// each opened alone; a part that fails keeps its error in its slot. Any other
// input gives one volume and no parts; its failure is the outer error.
struct OpenedParts {
    const FormatInfo* format = nullptr;
    std::vector<Part> parts;
    std::vector<Result<OpenedVolume>> volumes;
};
Result<OpenedParts> open_parts(const std::vector<std::string>& paths, const ReadOptions& opts = {});

Result<Spec> read_spec(const std::string& path, const ReadOptions& opts = {});
Result<Volume> read(const std::string& path, const ReadOptions& opts = {});

struct WriteOptions {
    std::string format;       // writer by name; empty = by the extension of the path
    bool no_clobber = false;  // refuse to replace an existing file
    FormatOptions options;    // passed to the writer's configure()
};

// Writes atomically: a temporary file in the destination folder, fsync,
// rename. On any failure the temporary is removed and the destination is
// untouched. Writing onto the file the volume was read from is safe.
// Through a symbolic link the link's target is replaced so (the temporary
// beside the target; the link stays). A FIFO or a character device (/dev/null)
// is a stream: written directly as one file (Writer::accepts_stream), and
// --no-clobber does not refuse it (nothing is replaced). A folder, a socket, a
// block device or a dangling link is refused (output_failed). See output_kind().
Status write(const Volume& volume, const std::string& path, const WriteOptions& opts = {});
// Writes the one file of `volume` to the open descriptor `fd` (stdout, a pipe)
// as it is made: no temporary, nothing renamed, `fd` left open. The format is
// opts.format (there is no path to take it from: usage error without one); a
// format that would store this volume as several files refuses (unsupported).
// `name` is for messages ("-").
Status write_stream(const Volume& volume, int fd, const std::string& name, const WriteOptions& opts);
// The writer for `path` under `opts` (errors: unknown_format, unsupported).
Result<const FormatInfo*> writer_for(const std::string& path, const WriteOptions& opts);

// How volio::write() would write `path`: a file (new, regular, or a symbolic
// link's regular target: temporary and rename) or a stream (FIFO, character
// device). Errors as write() gives them, before anything is created: a
// destination that cannot be written (output_failed), an existing file under
// --no-clobber (output_exists).
enum class OutputKind { file, stream };
Result<OutputKind> output_kind(const std::string& path, bool no_clobber);

}  // namespace volio
