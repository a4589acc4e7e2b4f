// The shared checks of the reader targets (harness.h).
#include "harness.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "volio/format.h"

namespace volio::fuzz {

Limits limits() {
    Limits l;
    l.max_total_bytes = std::uint64_t{1} << 20;
    l.max_axis = std::uint64_t{1} << 16;
    l.max_channels = 16;
    l.max_frames = 64;
    l.max_header_bytes = std::uint64_t{1} << 20;
    return l;
}

void check(bool ok, const char* what) {
    // The message is for whoever reads the crash in a debugger; the trap is the finding.
    if (!ok) {
        (void)what;
        __builtin_trap();
    }
}

// A buffer left uninitialised: a header may claim megabytes that the input
// does not hold, and zeroing them before the read fails was most of an
// execution's time (a memset of every claimed byte, then the page faults).
struct Buffer {
    explicit Buffer(std::size_t n) : data(new std::byte[n]), size(n) {}
    std::unique_ptr<std::byte[]> data;
    std::size_t size;
    std::span<std::byte> span() { return {data.get(), size}; }
};

// VOLIO_FUZZ_VERBOSE=1: why each input was refused (to see what seeds reach).
static bool verbose() {
    static const bool on = std::getenv("VOLIO_FUZZ_VERBOSE") != nullptr;
    return on;
}

std::span<const std::byte> bytes(const std::uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const std::byte*>(data), size};
}

void exercise(std::span<const std::byte> data, const std::string& format, const FormatOptions& options,
              const ReadbackOptions& readback) {
    ReadOptions opts;
    opts.limits = limits();
    opts.format = format;
    opts.options = options;
    auto ov = open(memory_source(data), opts);
    if (!ov.ok()) {
        if (verbose()) std::fprintf(stderr, "%s: %s\n", format.c_str(), ov.error().message.c_str());
        // Errors are values with a reason; never "ok" nor an exit status of 0.
        check(ov.error().code != Errc::ok, "error with code ok");
        check(!ov.error().message.empty(), "error without a message");
        return;
    }
    const Spec& s = ov->spec;
    // The gate accepted it: the sizes must be within the limits and consistent.
    check(s.dims[0] > 0 && s.dims[1] > 0 && s.dims[2] > 0, "zero axis accepted");
    check(s.frames > 0 && s.frames <= opts.limits.max_frames, "frames out of limits");
    check(s.channel_count() > 0 && s.channel_count() <= opts.limits.max_channels, "channels out of limits");
    check(s.bytes_per_frame() * s.frames <= opts.limits.max_total_bytes, "over max_total_bytes");
    check(ov->format != nullptr && ov->format->make_reader != nullptr, "format without reader");

    const std::size_t frame_bytes = s.bytes_per_frame();
    Buffer frame(frame_bytes);
    bool all_frames = true;
    for (std::uint64_t f = 0; f < s.frames; ++f) {
        Status st = ov->read_frame(f, frame.span());
        if (!st.ok()) {
            check(st.error().code != Errc::ok, "read error with code ok");
            all_frames = false;
            break;
        }
    }
    // Slices of the first frame: the first, the last, the middle range, all of them;
    // they must equal the same bytes of the whole frame when both reads succeed.
    Buffer first(frame_bytes);
    const bool have_first = ov->read_frame(0, first.span()).ok();
    const std::uint64_t nz = s.dims[2], slice = s.bytes_per_slice();
    const std::uint64_t ranges[][2] = {{0, 1}, {nz - 1, nz}, {nz / 3, nz - nz / 3}, {0, nz}};
    for (const auto& r : ranges) {
        if (r[0] >= r[1]) continue;
        Buffer out((r[1] - r[0]) * slice);
        Status st = ov->reader->read_slices(0, r[0], r[1], out.span());
        if (st.ok() && have_first)
            check(std::memcmp(out.data.get(), first.data.get() + r[0] * slice, out.size) == 0,
                  "read_slices differs from read_frame");
    }
    // read_frames agrees with read_frame.
    if (all_frames && s.frames <= 4) {
        auto v = ov->read_frames(0, s.frames);
        if (v.ok() && have_first)
            check(v->frames[0].size() == frame_bytes &&
                      std::memcmp(v->frames[0].data(), first.data.get(), frame_bytes) == 0,
                  "read_frames differs from read_frame");
        // Write -> read round trip in the same format: what a writer accepts it
        // must read back bit-exactly (integer samples; small volumes only).
        if (v.ok() && !is_float(s.type) && frame_bytes * s.frames <= (std::size_t{1} << 20) &&
            ov->format->make_writer) {
            auto writer = ov->format->make_writer();
            if (writer->accepts(v->spec).ok()) {
                MemorySink sink;
                check(writer->write(*v, sink).ok(), "writer accepted the spec but failed to write");
                ReadOptions again = opts;
                again.format = std::string(ov->format->name);
                again.options = readback ? readback(v->spec) : FormatOptions{};
                auto back = open(memory_source(sink.data()), again);
                if (!back.ok() && verbose())
                    std::fprintf(stderr, "written %s does not open: %s\n", ov->format->name.data(),
                                 back.error().message.c_str());
                check(back.ok(), "written output does not open");
                auto bv = back->read_all();
                check(bv.ok(), "written output does not read");
                check(bv->spec.dims == v->spec.dims && bv->spec.frames == v->spec.frames &&
                          bv->spec.type == v->spec.type &&
                          bv->spec.channel_count() == v->spec.channel_count(),
                      "round trip changed the shape");
                for (std::size_t f = 0; f < v->frames.size(); ++f)
                    check(std::memcmp(bv->frames[f].data(), v->frames[f].data(), frame_bytes) == 0,
                          "round trip changed the voxels");
            }
        }
    }
    (void)ov->reader->notes();
}

}  // namespace volio::fuzz
