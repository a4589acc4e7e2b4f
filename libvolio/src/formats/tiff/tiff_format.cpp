#include <sys/stat.h>

#include <cstring>

#include "formats/tiff/tiff.h"
#include "io/numbered_series.h"
#include "io/plugin.h"

namespace volio {

namespace tiff {

// "II*\0" / "MM\0*" (classic), "II+\0" / "MM\0+" (BigTIFF).
int sniff(std::span<const std::byte> head, std::uint64_t) {
    if (head.size() < 8) return 0;
    static const unsigned char magics[4][4] = {
        {'I', 'I', 42, 0}, {'M', 'M', 0, 42}, {'I', 'I', 43, 0}, {'M', 'M', 0, 43}};
    for (const auto& m : magics)
        if (std::memcmp(head.data(), m, 4) == 0) return 100;
    return 0;
}

bool takes_extension(std::string_view ext) { return ext == "tif" || ext == "tiff"; }

// A pattern or a folder of TIFF files: a numbered series of one-page files.
int sniff_path(const std::string& path) {
    if (series::is_pattern(path)) return takes_extension(series::extension_of(path)) ? 90 : 0;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return 0;
    return series::folder_has(path, takes_extension) ? 80 : 0;
}

// The reader and writer are in libvolio-tiff.so (io/plugin.h: libtiff and its
// codecs are loaded only when a TIFF is read or written), except in builds that
// link every format in (the instrumented fuzzers).
std::unique_ptr<Reader> reader_factory() {
#ifdef VOLIO_FORMATS_LINKED_IN
    return make_reader();
#else
    return plugin::make_reader("tiff");
#endif
}

std::unique_ptr<Writer> writer_factory() {
#ifdef VOLIO_FORMATS_LINKED_IN
    return make_writer();
#else
    return plugin::make_writer("tiff");
#endif
}

}  // namespace tiff

extern const FormatInfo tiff_format{
    .name = "tiff",
    .description = "TIFF through libtiff: a page per slice (ImageJ hyperstacks: slices, frames, channels); "
                   "a numbered series, printf pattern or folder of one-page files",
    .extensions = {"tif", "tiff", "btf", "tf8"},
    .sniff = tiff::sniff,
    .sniff_path = tiff::sniff_path,
    .make_reader = tiff::reader_factory,
    .make_writer = tiff::writer_factory,
    .holds = "every sample type; any channels (8-bit RGB as RGB pages, others as ImageJ channel pages) "
             "and time steps; x/y spacing (resolution), z spacing and time step (ImageJ description); "
             "a palette as a lookup-table transfer function",
    .write_options = {
        {"compression", "none|deflate", "compress each page with deflate (default none)"},
    },
    .read_options = {
        {"expand-palette", "1|0", "palette images as RGB, not indices plus a lookup table (--expand-palette)"},
        {"series-of", "yes|no", "read the numbered series the named file belongs to (--series-of; default no)"},
    },
};

}  // namespace volio
