#include <array>

#include "formats/nifti/nifti.h"
#include "formats/nifti/nifti_files.h"
#include "codecs/inflate_stream.h"

namespace volio {

namespace {
// sizeof_hdr (348 or 540, either byte order) and the magic ("n+1"/"ni1" at 344,
// "n+2"/"ni2" at 4); inside a gzip stream, on the decoded start.
bool nifti_magic(std::span<const std::byte> h) {
    bool big = false;
    const std::size_t n = nifti::header_size(h, big);
    auto at = [&](std::size_t off, const char* m) {
        return h.size() >= off + 4 && h[off] == std::byte(m[0]) && h[off + 1] == std::byte(m[1]) &&
               h[off + 2] == std::byte(m[2]) && h[off + 3] == std::byte{0};
    };
    if (n == 348) return at(344, "n+1") || at(344, "ni1");
    if (n == 540) return at(4, "n+2") || at(4, "ni2");
    return false;
}

int sniff_nifti(std::span<const std::byte> head, std::uint64_t) {
    if (nifti_magic(head)) return 100;
    if (!nifti::gzip_magic(head)) return 0;
    auto src = memory_source(head);
    auto z = codecs::open_inflate(codecs::Compression::gzip, *src, 0, 348);
    if (!z) return 0;
    std::array<std::byte, 348> d{};
    if (!(*z)->read(d)) return 0;
    return nifti_magic(d) ? 100 : 0;
}
}  // namespace

extern const FormatInfo nifti_format{
    .name = "nifti",
    .description = "NIfTI-1 and NIfTI-2 (.nii, .nii.gz, .hdr/.img pairs; both byte orders)",
    .extensions = {"nii", "nii.gz", "hdr", "img", "hdr.gz", "img.gz"},
    .sniff = sniff_nifti,
    .make_reader = nifti::make_reader,
    .make_writer = nifti::make_writer,
    .holds = "every volio sample type, RGB24/RGBA32 as 3/4 channels, other channels in dim 5; x, y, z, time; "
             "spacing, position, orientation (qform and sform), time step, rescale, window, intent and descrip",
    .write_options = {
        {"version", "1|2", "NIfTI-1 or NIfTI-2 (default 1, 2 when an axis passes 32767)"},
        {"endian", "little|big", "the byte order written (default little)"},
    },
    .read_options = {
        {"rescale", "1|0", "apply scl_slope/scl_inter to the samples (--rescale)"},
    },
};

}  // namespace volio
