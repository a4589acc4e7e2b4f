#include "volio/io.h"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include "io/atomic_file.h"

namespace volio {

Status Reader::read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                           std::span<std::byte> out) {
    FrameBuffer whole(spec_.bytes_per_frame());
    VOLIO_TRY(read_frame(frame, whole.bytes()));
    std::uint64_t slice = spec_.bytes_per_slice();
    if (z1 < z0 || z1 > spec_.dims[2] || out.size() != (z1 - z0) * slice)
        return make_error(Errc::internal, "", std::nullopt, "read_slices: bad slice range");
    std::copy_n(whole.data() + z0 * slice, out.size(), out.data());
    return Status::success();
}

Status Reader::read_slice_list(std::uint64_t frame, std::span<const std::uint64_t> zs, std::span<std::byte> out) {
    const std::uint64_t slice = spec_.bytes_per_slice();
    if (out.size() != zs.size() * slice)
        return make_error(Errc::internal, "", std::nullopt, "read_slice_list: bad buffer size");
    if (random_access_slices(frame)) {
        for (std::size_t i = 0; i < zs.size(); ++i)
            VOLIO_TRY(read_slices(frame, zs[i], zs[i] + 1, out.subspan(i * slice, slice)));
        return Status::success();
    }
    FrameBuffer whole(spec_.bytes_per_frame());
    VOLIO_TRY(read_frame(frame, whole.bytes()));
    for (std::size_t i = 0; i < zs.size(); ++i) {
        if (zs[i] >= spec_.dims[2])
            return make_error(Errc::internal, "", std::nullopt, "read_slice_list: slice out of range");
        std::copy_n(whole.data() + zs[i] * slice, slice, out.data() + i * slice);
    }
    return Status::success();
}

Status Reader::configure(const FormatOptions&) { return Status::success(); }

Result<Spec> Reader::open_path(const std::string& path, const Limits&) {
    return make_error(Errc::cannot_open, path, std::nullopt,
                      "not a regular file (this format reads single files only)");
}

Result<Spec> Reader::open_files(const std::vector<std::string>& paths, const Limits&) {
    return make_error(Errc::unsupported, paths.empty() ? std::string() : paths.front(), std::nullopt,
                      "this format reads one file at a time, not a list of files");
}

Result<OpenedPart> Reader::open_part(std::size_t, const Limits&) {
    return make_error(Errc::internal, "", std::nullopt, "this format has no parts");
}

std::vector<std::string> Writer::drops(const Spec&) const { return {}; }

Status Writer::write_files(const Volume&, const std::string& path, bool) {
    return make_error(Errc::internal, path, std::nullopt, "this format writes one file");
}

std::vector<std::string> unkept(const Spec& s, unsigned keeps) {
    std::vector<std::string> out;
    const Spec d;  // the defaults
    auto lost = [&](unsigned flag, bool differs, std::string what) {
        if (!(keeps & flag) && differs) out.push_back(std::move(what));
    };
    lost(keeps_spacing, s.spacing != d.spacing, "spacing");
    lost(keeps_position, s.position != d.position, "position");
    lost(keeps_orientation, s.orientation != d.orientation, "orientation");
    lost(keeps_frame, s.frame != d.frame, "anatomical frame");
    lost(keeps_frame_duration, s.frame_duration != d.frame_duration, "time-step duration");
    bool ranges = false, names = false;
    Spec typed;
    typed.type = s.type;
    typed.set_channels(s.channel_count());
    typed.reset_ranges();
    for (std::size_t c = 0; c < s.channels.size(); ++c) {
        ranges |= s.channels[c].range != typed.channels[c].range || s.channels[c].mapped != typed.channels[c].mapped;
        names |= !s.channels[c].name.empty();
    }
    lost(keeps_ranges, ranges, "value ranges and mapping");
    lost(keeps_channel_names, names, "channel names");
    lost(keeps_transfer_functions, !s.transfer_functions.empty(),
         "transfer functions (" + std::to_string(s.transfer_functions.size()) + ")");
    lost(keeps_icon, s.icon.size > 0, "icon");
    lost(keeps_rescale, s.rescale.has_value(), "rescale slope/intercept");
    lost(keeps_window, s.window.has_value(), "display window");
    lost(keeps_metadata, !s.metadata.empty(), "metadata (" + std::to_string(s.metadata.size()) + " entries)");
    return out;
}

Status Writer::configure(const FormatOptions& options) {
    if (options.empty()) return Status::success();
    return make_error(Errc::usage, "", std::nullopt,
                      "this format takes no option '" + options.front().first + "'");
}

namespace {

// Content first: a confident sniff wins over the extension; a weak one only
// when the extension names no readable format.
constexpr int kConfident = 50;

Result<const FormatInfo*> choose_reader(const Source& src, const ReadOptions& opts) {
    if (!opts.format.empty()) {
        const FormatInfo* f = find_format(opts.format);
        if (!f) return make_error(Errc::usage, src.name(), std::nullopt,
                                  "no format named '" + opts.format + "'");
        if (!f->make_reader)
            return make_error(Errc::unsupported, src.name(), std::nullopt,
                              "format '" + opts.format + "' can be written but not read");
        return f;
    }
    std::array<std::byte, 4096> head{};
    auto n = src.read_some(0, head);
    if (!n) return n.take_error();
    std::span<const std::byte> h(head.data(), *n);

    const FormatInfo* best = nullptr;
    int best_score = 0;
    for (const FormatInfo* f : formats()) {
        if (!f->sniff || !f->make_reader) continue;
        int s = f->sniff(h, src.size());
        if (s > best_score) { best = f; best_score = s; }
    }
    if (best && best_score >= kConfident) return best;
    const FormatInfo* by_ext = format_for_extension(src.name());
    if (by_ext && by_ext->make_reader) return by_ext;
    if (best) return best;
    return make_error(Errc::unknown_format, src.name(), std::nullopt,
                      "not a volume format volio reads (no reader recognises the content"
                      " or the extension; `volio formats` lists them)");
}

// The reader made, configured and opened into `ov`; on failure `ov` keeps the
// reader (open_parts() asks it for the parts).
Status open_into(OpenedVolume& ov, std::unique_ptr<Source> source, const ReadOptions& opts) {
    auto fmt = choose_reader(*source, opts);
    if (!fmt) return fmt.take_error();
    ov.format = *fmt;
    ov.source = std::move(source);
    ov.reader = ov.format->make_reader();
    if (Status st = ov.reader->configure(opts.options); !st) {
        Error e = st.take_error();
        e.file = ov.source->name();
        return e;
    }
    auto spec = ov.reader->open(*ov.source, opts.limits);
    if (!spec) return spec.take_error();
    ov.spec = std::move(*spec);
    return Status::success();
}

}  // namespace

Result<OpenedVolume> open(std::unique_ptr<Source> source, const ReadOptions& opts) {
    OpenedVolume ov;
    VOLIO_TRY(open_into(ov, std::move(source), opts));
    return ov;
}

namespace {

// A folder or a pattern: the format whose sniff_path is surest takes it
// (nullptr: none does, and the path is reported as for a file).
const FormatInfo* path_taker(const std::string& path) {
    const FormatInfo* best = nullptr;
    int best_score = 0;
    for (const FormatInfo* f : formats()) {
        if (!f->sniff_path || !f->make_reader) continue;
        int s = f->sniff_path(path);
        if (s > best_score) { best = f; best_score = s; }
    }
    return best;
}

Status open_non_file(OpenedVolume& ov, const FormatInfo* format, const std::string& path,
                     const ReadOptions& opts) {
    ov.format = format;
    ov.source = memory_source({}, path);
    ov.reader = format->make_reader();
    if (Status st = ov.reader->configure(opts.options); !st) {
        Error e = st.take_error();
        e.file = path;
        return e;
    }
    auto spec = ov.reader->open_path(path, opts.limits);
    if (!spec) return spec.take_error();
    ov.spec = std::move(*spec);
    return Status::success();
}

Status open_path_into(OpenedVolume& ov, const std::string& path, const ReadOptions& opts) {
    struct stat st {};
    const bool exists = ::stat(path.c_str(), &st) == 0;
    if ((exists && !S_ISREG(st.st_mode)) || (!exists && path.find('%') != std::string::npos)) {
        const FormatInfo* f = opts.format.empty() ? path_taker(path) : find_format(opts.format);
        if (f && f->make_reader) return open_non_file(ov, f, path, opts);
    }
    auto src = open_file(path);
    if (!src) return src.take_error();
    return open_into(ov, std::move(*src), opts);
}

Status open_files_into(OpenedVolume& ov, const std::vector<std::string>& paths, const ReadOptions& opts) {
    if (paths.empty()) return make_error(Errc::usage, "", std::nullopt, "an empty list of files");
    for (const std::string& p : paths) {
        struct stat st {};
        if (::stat(p.c_str(), &st) != 0)
            return make_error(Errc::cannot_open, p, std::nullopt,
                              std::string("cannot open a file of the list: ") + std::strerror(errno));
        if (!S_ISREG(st.st_mode))
            return make_error(Errc::cannot_open, p, std::nullopt, "a list of files holds regular files only");
    }
    auto first = open_file(paths.front());
    if (!first) return first.take_error();
    auto fmt = choose_reader(**first, opts);
    if (!fmt) return fmt.take_error();
    if (!(*fmt)->reads_file_lists)
        return make_error(Errc::unsupported, paths.front(), std::nullopt,
                          "format '" + std::string((*fmt)->name) + "' reads one file at a time, not a list of " +
                              std::to_string(paths.size()) + " files");
    ov.format = *fmt;
    ov.source = memory_source({}, paths.front());
    ov.reader = ov.format->make_reader();
    if (Status st = ov.reader->configure(opts.options); !st) {
        Error e = st.take_error();
        e.file = paths.front();
        return e;
    }
    auto spec = ov.reader->open_files(paths, opts.limits);
    if (!spec) return spec.take_error();
    ov.spec = std::move(*spec);
    return Status::success();
}

}  // namespace

Result<OpenedVolume> open(const std::string& path, const ReadOptions& opts) {
    OpenedVolume ov;
    VOLIO_TRY(open_path_into(ov, path, opts));
    return ov;
}

Result<OpenedVolume> open_files(const std::vector<std::string>& paths, const ReadOptions& opts) {
    OpenedVolume ov;
    VOLIO_TRY(open_files_into(ov, paths, opts));
    return ov;
}

const FormatInfo* file_list_format(const std::string& path, const ReadOptions& opts) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return nullptr;
    auto src = open_file(path);
    if (!src) return nullptr;
    auto fmt = choose_reader(**src, opts);
    return fmt && (*fmt)->reads_file_lists ? *fmt : nullptr;
}

Result<OpenedParts> open_parts(const std::vector<std::string>& paths, const ReadOptions& opts) {
    OpenedVolume ov;
    Status st = paths.size() == 1 ? open_path_into(ov, paths.front(), opts) : open_files_into(ov, paths, opts);
    OpenedParts out;
    out.format = ov.format;
    if (st) {
        out.volumes.emplace_back(std::move(ov));
        return out;
    }
    if (!ov.reader || st.error().code != Errc::usage) return st.take_error();
    out.parts = ov.reader->parts();
    if (out.parts.empty()) return st.take_error();
    for (std::size_t i = 0; i < out.parts.size(); ++i) {
        auto part = ov.reader->open_part(i, opts.limits);
        if (!part) {
            out.volumes.emplace_back(part.take_error());
            continue;
        }
        OpenedVolume pv;
        pv.format = ov.format;
        pv.source = memory_source({}, ov.source ? ov.source->name() : paths.front());
        pv.reader = std::move(part->reader);
        pv.spec = std::move(part->spec);
        out.volumes.emplace_back(std::move(pv));
    }
    return out;
}

Result<Volume> OpenedVolume::read_frames(std::uint64_t first, std::uint64_t count,
                                         const std::function<void(std::uint64_t)>& progress) {
    if (count == 0 || first >= spec.frames || count > spec.frames - first)
        return make_error(Errc::usage, source->name(), std::nullopt,
                          "time steps " + std::to_string(first) + ".." +
                              std::to_string(first + count) + " asked, file has " +
                              std::to_string(spec.frames) + " (0.." +
                              std::to_string(spec.frames - 1) + ")");
    Spec s = spec;
    s.frames = count;
    Volume v = Volume::allocate(std::move(s));
    for (std::uint64_t i = 0; i < count; ++i) {
        VOLIO_TRY(reader->read_frame(first + i, v.frames[i].bytes()));
        if (progress) progress(i + 1);
    }
    return v;
}

namespace {

// Samples (ox + x * sx, oy + y * sy) of one slice (nx voxels a row, `bpv` bytes a
// voxel) into `out`, rows of dx voxels, dy rows.
void subsample_slice(const std::byte* in, std::uint64_t nx, std::size_t bpv, std::uint64_t ox,
                     std::uint64_t oy, std::uint64_t sx, std::uint64_t sy, std::uint64_t dx, std::uint64_t dy,
                     std::byte* out) {
    for (std::uint64_t y = 0; y < dy; ++y) {
        const std::byte* row = in + (oy + y * sy) * nx * bpv;
        for (std::uint64_t x = 0; x < dx; ++x, out += bpv) std::memcpy(out, row + (ox + x * sx) * bpv, bpv);
    }
}

// Slices read at a time by a strided read: few enough to stay small, many
// enough for a reader that decodes a list on several cores (DICOM series).
constexpr std::uint64_t kStridedChunkBytes = 32ull << 20;

}  // namespace

Result<Volume> OpenedVolume::read_strided(std::uint64_t frame, const std::array<std::uint64_t, 3>& step) {
    if (frame >= spec.frames)
        return make_error(Errc::usage, source->name(), std::nullopt,
                          "time step " + std::to_string(frame) + " asked, file has " + std::to_string(spec.frames));
    if (step[0] == 0 || step[1] == 0 || step[2] == 0)
        return make_error(Errc::internal, source->name(), std::nullopt, "read_strided: a step of 0");
    if (step[0] == 1 && step[1] == 1 && step[2] == 1) return read_frames(frame, 1);
    Spec s = spec;
    s.frames = 1;
    std::array<std::uint64_t, 3> off{};
    for (int a = 0; a < 3; ++a) {
        const std::uint64_t n = spec.dims[a];
        s.dims[a] = (n - 1) / step[a] + 1;
        off[a] = (n - 1) % step[a] / 2;
        s.spacing[a] = spec.spacing[a] * static_cast<double>(step[a]);
        // The sampled grid's centre, in voxels of the source from its centre.
        const double shift = static_cast<double>(off[a]) + static_cast<double>((s.dims[a] - 1) * step[a]) / 2 -
                             static_cast<double>(n - 1) / 2;
        for (int j = 0; j < 3; ++j) s.position[j] += shift * spec.spacing[a] * spec.orientation[3 * a + j];
    }
    Volume v = Volume::allocate(std::move(s));
    const std::size_t bpv = spec.bytes_per_voxel();
    const std::uint64_t in_slice = spec.bytes_per_slice(), out_slice = v.spec.bytes_per_slice();
    auto keep = [&](const std::byte* in, std::uint64_t k) {
        subsample_slice(in, spec.dims[0], bpv, off[0], off[1], step[0], step[1], v.spec.dims[0], v.spec.dims[1],
                        v.frames[0].data() + k * out_slice);
    };
    if (!reader->random_access_slices(frame)) {
        FrameBuffer whole(spec.bytes_per_frame());
        VOLIO_TRY(reader->read_frame(frame, whole.bytes()));
        for (std::uint64_t k = 0; k < v.spec.dims[2]; ++k) keep(whole.data() + (off[2] + k * step[2]) * in_slice, k);
        return v;
    }
    const std::uint64_t chunk = std::max<std::uint64_t>(1, kStridedChunkBytes / in_slice);
    std::vector<std::uint64_t> zs;
    FrameBuffer buf(static_cast<std::size_t>(std::min(chunk, v.spec.dims[2]) * in_slice));
    for (std::uint64_t k0 = 0; k0 < v.spec.dims[2]; k0 += chunk) {
        const std::uint64_t k1 = std::min(v.spec.dims[2], k0 + chunk);
        zs.clear();
        for (std::uint64_t k = k0; k < k1; ++k) zs.push_back(off[2] + k * step[2]);
        VOLIO_TRY(reader->read_slice_list(frame, zs, buf.bytes().first(zs.size() * in_slice)));
        for (std::uint64_t k = k0; k < k1; ++k) keep(buf.data() + (k - k0) * in_slice, k);
    }
    return v;
}

Result<Spec> read_spec(const std::string& path, const ReadOptions& opts) {
    auto ov = open(path, opts);
    if (!ov) return ov.take_error();
    return std::move(ov->spec);
}

Result<Volume> read(const std::string& path, const ReadOptions& opts) {
    auto ov = open(path, opts);
    if (!ov) return ov.take_error();
    return ov->read_all();
}

Result<const FormatInfo*> writer_for(const std::string& path, const WriteOptions& opts) {
    const FormatInfo* f = opts.format.empty() ? format_for_extension(path) : find_format(opts.format);
    if (!f) {
        if (!opts.format.empty())
            return make_error(Errc::usage, path, std::nullopt,
                              "no format named '" + opts.format + "'");
        return make_error(Errc::unknown_format, path, std::nullopt,
                          "cannot tell the output format from the extension; use --format");
    }
    if (!f->make_writer)
        return make_error(Errc::unsupported, path, std::nullopt,
                          "format '" + std::string(f->name) + "' can be read but not written");
    return f;
}

namespace {

Status named(Status st, const std::string& name) {
    if (st) return st;
    Error e = st.take_error();
    e.file = name;
    return e;
}

}  // namespace

Result<OutputKind> output_kind(const std::string& path, bool no_clobber) {
    auto out = classify_output(path, no_clobber);
    if (!out) return out.take_error();
    return out->kind;
}

Status write(const Volume& volume, const std::string& path, const WriteOptions& opts) {
    auto fmt = writer_for(path, opts);
    if (!fmt) return fmt.take_error();
    auto writer = (*fmt)->make_writer();
    VOLIO_TRY(named(writer->configure(opts.options), path));
    VOLIO_TRY(named(writer->accepts(volume.spec), path));
    VOLIO_TRY(named(writer->accepts_path(path), path));
    // A FIFO or a device takes one stream, whatever the path would make of it as
    // a file; a set of files checks each of its own as it creates it.
    auto kind = output_kind(path, false);
    if (kind && *kind == OutputKind::stream)
        VOLIO_TRY(named(writer->accepts_stream(volume.spec, path), path));
    else if (writer->writes_files(volume.spec, path))
        return writer->write_files(volume, path, opts.no_clobber);
    auto file = AtomicFile::create(path, opts.no_clobber);
    if (!file) return file.take_error();
    VOLIO_TRY(writer->write(volume, **file));
    return (*file)->commit();
}

Status write_stream(const Volume& volume, int fd, const std::string& name, const WriteOptions& opts) {
    if (opts.format.empty())
        return make_error(Errc::usage, name, std::nullopt,
                          "a stream has no extension to tell the format by; name it (--format)");
    auto fmt = writer_for(name, opts);
    if (!fmt) return fmt.take_error();
    auto writer = (*fmt)->make_writer();
    VOLIO_TRY(named(writer->configure(opts.options), name));
    VOLIO_TRY(named(writer->accepts(volume.spec), name));
    VOLIO_TRY(named(writer->accepts_stream(volume.spec, name), name));
    auto out = AtomicFile::stream(fd, name);
    VOLIO_TRY(writer->write(volume, *out));
    return out->commit();
}

}  // namespace volio
