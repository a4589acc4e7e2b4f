#include <unistd.h>

#include <algorithm>
#include <string>

#include "volio/limits.h"

namespace volio {

bool checked_mul(std::uint64_t a, std::uint64_t b, std::uint64_t& out) {
    return !__builtin_mul_overflow(a, b, &out);
}

bool checked_add(std::uint64_t a, std::uint64_t b, std::uint64_t& out) {
    return !__builtin_add_overflow(a, b, &out);
}

std::uint64_t Limits::default_max_total_bytes() {
    constexpr std::uint64_t cap = std::uint64_t{32} << 30;
    long pages = sysconf(_SC_PHYS_PAGES);
    long page = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || page <= 0) return cap;
    std::uint64_t ram = static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
    return std::min(cap, ram / 2);
}

namespace {

std::string human_bytes(std::uint64_t b) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double v = static_cast<double>(b);
    int u = 0;
    while (v >= 1024.0 && u < 6) { v /= 1024.0; ++u; }
    char buf[64];
    std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
    return buf;
}

}  // namespace

Status check_memory(const Spec& spec, const Limits& limits, const std::string& file,
                    std::uint64_t header_offset) {
    std::uint64_t total = 0;
    const bool ok = checked_mul(spec.dims[0], spec.dims[1], total) && checked_mul(total, spec.dims[2], total) &&
                    checked_mul(total, spec.bytes_per_voxel(), total) && checked_mul(total, spec.frames, total);
    if (ok && total <= limits.max_total_bytes) return Status::success();
    return Status(make_error(Errc::limit_exceeded, file, header_offset,
                             "volume needs " + (ok ? human_bytes(total) : std::string("more than 16 EiB")) +
                                 ", over the memory limit of " + human_bytes(limits.max_total_bytes) +
                                 " (raise it with --max-memory)"));
}

// Beyond this declared size a compressed payload must not claim more than
// 10000:1 (OpenImageIO's decompression-bomb rule).
constexpr std::uint64_t kRatioCheckAbove = std::uint64_t{1} << 30;
constexpr std::uint64_t kMaxRatio = 10000;

Status check_spec(const Spec& spec, const Limits& limits, const Evidence& evidence,
                  const std::string& file, std::uint64_t header_offset) {
    auto fail = [&](Errc code, std::string msg) {
        return Status(make_error(code, file, header_offset, std::move(msg)));
    };
    static const char* axis_name[] = {"width", "height", "depth"};
    for (int a = 0; a < 3; ++a) {
        if (spec.dims[a] == 0)
            return fail(Errc::corrupt, std::string("header declares a ") + axis_name[a] + " of 0");
        if (spec.dims[a] > limits.max_axis)
            return fail(Errc::limit_exceeded,
                        std::string("header declares a ") + axis_name[a] + " of " +
                            std::to_string(spec.dims[a]) + " voxels, over the limit of " +
                            std::to_string(limits.max_axis) + " per axis");
    }
    if (spec.channels.empty()) return fail(Errc::corrupt, "header declares 0 channels");
    if (spec.channels.size() > limits.max_channels)
        return fail(Errc::limit_exceeded, "header declares " + std::to_string(spec.channels.size()) +
                                              " channels, over the limit of " +
                                              std::to_string(limits.max_channels));
    if (spec.frames == 0) return fail(Errc::corrupt, "header declares 0 time steps");
    if (spec.frames > limits.max_frames)
        return fail(Errc::limit_exceeded, "header declares " + std::to_string(spec.frames) +
                                              " time steps, over the limit of " +
                                              std::to_string(limits.max_frames));

    std::uint64_t frame_bytes = 1, total = 0;
    bool ok = checked_mul(spec.dims[0], spec.dims[1], frame_bytes) &&
              checked_mul(frame_bytes, spec.dims[2], frame_bytes) &&
              checked_mul(frame_bytes, spec.bytes_per_voxel(), frame_bytes) &&
              checked_mul(frame_bytes, spec.frames, total);
    // A file that cannot hold what its header declares is corrupt, whatever
    // the limits: check that first so the message points at the real problem.
    if (ok && !evidence.compressed && total > evidence.available_bytes)
        return Status(make_error(
            Errc::corrupt, file, evidence.data_offset,
            "header declares " + std::to_string(total) + " bytes of voxel data but only " +
                std::to_string(evidence.available_bytes) + " bytes follow (truncated file?)"));
    // More than 16 EiB is no header a file can back, whatever the caller reads.
    if (!ok) return fail(Errc::limit_exceeded, "volume needs more than 16 EiB");
    if (!limits.header_only) VOLIO_TRY(check_memory(spec, limits, file, header_offset));
    if (evidence.compressed && total > kRatioCheckAbove && total / kMaxRatio > evidence.available_bytes)
        return Status(make_error(
            Errc::corrupt, file, evidence.data_offset,
            "header declares " + human_bytes(total) + " from " +
                std::to_string(evidence.available_bytes) +
                " compressed bytes, more than 10000:1 (corrupt or a decompression bomb)"));
    return Status::success();
}

}  // namespace volio
