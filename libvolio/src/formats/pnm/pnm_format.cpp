#include <sys/stat.h>

#include "formats/pnm/pnm.h"
#include "io/numbered_series.h"

namespace volio {

namespace pnm {

bool takes_extension(std::string_view ext) { return ext == "pgm" || ext == "ppm" || ext == "pnm"; }

// "P1".."P7" and white space (or a comment) after it. P1, P4 and P7 are claimed
// too, so that the reader can say by name that it does not read them.
int sniff(std::span<const std::byte> head, std::uint64_t) {
    if (head.size() < 3 || head[0] != std::byte{'P'}) return 0;
    const char m = static_cast<char>(head[1]), c = static_cast<char>(head[2]);
    if (m < '1' || m > '7') return 0;
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '#' ? 90 : 0;
}

int sniff_path(const std::string& path) {
    if (series::is_pattern(path)) return takes_extension(series::extension_of(path)) ? 90 : 0;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return 0;
    return series::folder_has(path, takes_extension) ? 80 : 0;
}

}  // namespace pnm

extern const FormatInfo pnm_format{
    .name = "pnm",
    .description = "Netpbm PGM/PPM (P2, P3, P5, P6), one image per slice: a file, a numbered series, "
                   "a printf pattern or a folder",
    .extensions = {"pgm", "ppm", "pnm"},
    .sniff = pnm::sniff,
    .sniff_path = pnm::sniff_path,
    .make_reader = pnm::make_reader,
    .make_writer = pnm::make_writer,
    .holds = "uint8, uint16 (any maxval; kept as the value range); 1 (PGM) or 3 (PPM) channels; "
             "one time step; writes one file per slice",
    .read_options = {
        {"series-of", "yes|no", "read the numbered series the named file belongs to (--series-of; default no)"},
        {"single-file", "yes|no", "the inverse of series-of, kept for older scripts (default yes)"},
    },
};

}  // namespace volio
