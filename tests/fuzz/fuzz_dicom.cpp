// libFuzzer target for the DICOM reader through an in-memory stream (DCMTK's
// DcmInputBufferStream behind volio::memory_source). The first byte picks the
// reader options (rescale, MONOCHROME1 inversion, PHI); the rest is the file.
// Whatever opens is decoded in full; small limits keep forged headers on the
// library's error path.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "volio/io.h"

namespace {

void check(bool ok) {
    if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    volio::ReadOptions opts;
    opts.format = "dicom";
    opts.limits.max_total_bytes = std::uint64_t{64} << 20;
    opts.limits.max_axis = std::uint64_t{1} << 14;
    opts.limits.max_frames = 64;
    const std::uint8_t pick = data[0];
    if (pick & 1) opts.options.emplace_back("rescale", "1");
    if (pick & 2) opts.options.emplace_back("invert-monochrome1", "1");
    if (pick & 4) opts.options.emplace_back("show-phi", "1");
    if (pick & 8) opts.options.emplace_back("allow-irregular", "1");
    std::span<const std::byte> file(reinterpret_cast<const std::byte*>(data + 1), size - 1);
    auto ov = volio::open(volio::memory_source(file), opts);
    if (!ov.ok()) {
        check(ov.error().code != volio::Errc::ok && !ov.error().message.empty());
        return 0;
    }
    const volio::Spec& s = ov->spec;
    check(s.bytes_per_frame() * s.frames <= opts.limits.max_total_bytes);
    std::vector<std::byte> frame(s.bytes_per_frame());
    for (std::uint64_t f = 0; f < s.frames; ++f) {
        volio::Status st = ov->read_frame(f, frame);
        if (!st.ok()) {
            check(st.error().code != volio::Errc::ok);
            break;
        }
    }
    return 0;
}
