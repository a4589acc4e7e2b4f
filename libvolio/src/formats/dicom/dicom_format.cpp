// The DICOM descriptor and sniffers: a file is DICOM when "DICM" follows the
// 128-byte preamble; a folder when it holds a DICOMDIR or such a file.
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "formats/dicom/dicom.h"
#include "io/plugin.h"

namespace volio {

namespace dicom {

int sniff(std::span<const std::byte> head, std::uint64_t) {
    if (head.size() < 132) return 0;
    const char magic[] = "DICM";
    for (int i = 0; i < 4; ++i)
        if (std::to_integer<char>(head[static_cast<std::size_t>(128 + i)]) != magic[i]) return 0;
    return 100;
}

int sniff_path(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_directory(path, ec)) return 0;
    if (fs::is_regular_file(fs::path(path) / "DICOMDIR", ec)) return 90;
    // Look at a bounded number of entries: a folder of DICOM files, or of series folders.
    std::size_t seen = 0;
    fs::recursive_directory_iterator it(path, fs::directory_options::skip_permission_denied, ec), end;
    for (; !ec && it != end && seen < 64; it.increment(ec)) {
        if (it.depth() > 2) {
            it.disable_recursion_pending();
            continue;
        }
        if (it->is_symlink(ec) || !it->is_regular_file(ec)) continue;
        ++seen;
        std::FILE* f = std::fopen(it->path().c_str(), "rb");
        if (!f) continue;
        char b[132];
        const bool dicm = std::fread(b, 1, sizeof b, f) == sizeof b && std::equal(b + 128, b + 132, "DICM");
        std::fclose(f);
        if (dicm) return 80;
    }
    return 0;
}

// The reader itself is in libvolio-dicom.so (io/plugin.h: DCMTK is loaded only
// when a DICOM file is read), except in builds that link every format in (the
// instrumented fuzzers).
std::unique_ptr<Reader> reader_factory() {
#ifdef VOLIO_FORMATS_LINKED_IN
    return make_reader();
#else
    return plugin::make_reader("dicom");
#endif
}

}  // namespace dicom

extern const FormatInfo dicom_format{
    .name = "dicom",
    .description = "DICOM images: single and multi-frame files, series folders, DICOMDIRs (DCMTK, OpenJPEG)",
    .extensions = {"dcm", "dicom"},
    .sniff = dicom::sniff,
    .sniff_path = dicom::sniff_path,
    .make_reader = dicom::reader_factory,
    .make_writer = nullptr,
    .holds = "read only: 8/16/32-bit integer, float32/64, 1 or 3 channels, time points; "
             "spacing, position (LPS centre), orientation, rescale, window, metadata",
    .reads_file_lists = true,
    .read_options = {
        {"series", "ID", "the series to read: its SeriesInstanceUID or its number as `volio info` lists them (--series)"},
        {"allow-irregular", "1|0", "keep a series with gaps, uneven spacing or duplicates (--allow-irregular)"},
        {"rescale", "1|0", "apply RescaleSlope/Intercept (--rescale)"},
        {"invert-monochrome1", "1|0", "invert MONOCHROME1 images, higher is brighter (--invert-monochrome1)"},
        {"show-phi", "1|0", "keep patient-identifying fields in the metadata (--show-phi)"},
    },
};

}  // namespace volio
