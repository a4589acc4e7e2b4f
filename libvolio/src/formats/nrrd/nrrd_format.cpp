#include <cctype>

#include "formats/nrrd/nrrd.h"

namespace volio {

namespace {
// Every Nrrd file, attached or detached, starts with its magic "NRRD000N".
int sniff_nrrd(std::span<const std::byte> head, std::uint64_t) {
    static const char magic[] = "NRRD000";
    if (head.size() < 8) return 0;
    for (int i = 0; i < 7; ++i)
        if (head[i] != std::byte(magic[i])) return 0;
    return std::isdigit(std::to_integer<int>(head[7])) ? 100 : 0;
}
}  // namespace

extern const FormatInfo nrrd_format{
    .name = "nrrd",
    .description = "teem Nrrd (.nrrd attached, .nhdr detached; raw, gzip, bzip2, ascii, hex)",
    .extensions = {"nrrd", "nhdr", "nrd"},
    .sniff = sniff_nrrd,
    .make_reader = nrrd::make_reader,
    .make_writer = nrrd::make_writer,
    .holds = "every volio sample type (no 64-bit integers); channels, x, y, z, time; spacing, "
             "orientation, position; comments and key/value pairs",
    .write_options = {
        {"detached", "1|0", "header and data in two files, NAME.nhdr + NAME.raw (default: 1 for .nhdr, 0 for .nrrd)"},
        {"encoding", "raw|gzip|bzip2|ascii|hex", "how the data is stored (default raw)"},
        {"endian", "little|big", "the byte order of raw data (default little)"},
    },
    .read_options = {
        {"allow-external-data", "1|0", "read detached data files outside the header's folder (--allow-external-data)"},
        {"nrrd-endian", "little|big|header", "read the data in this byte order, whatever the header says (default header)"},
    },
};

}  // namespace volio
