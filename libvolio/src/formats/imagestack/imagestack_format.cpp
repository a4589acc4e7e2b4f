#include <sys/stat.h>

#include <array>
#include <cstring>
#include <utility>

#include "formats/imagestack/imagestack.h"
#include "io/numbered_series.h"

namespace volio {

namespace imagestack {

namespace {

// Extension -> OIIO format name. Only formats of 8/16-bit integer images that
// no other volio reader owns.
constexpr std::array<std::pair<std::string_view, std::string_view>, 15> kExtensions{{
    {"png", "png"},   {"jpg", "jpeg"},  {"jpeg", "jpeg"}, {"jpe", "jpeg"}, {"bmp", "bmp"},
    {"dib", "bmp"},   {"tga", "targa"}, {"tpic", "targa"}, {"rgb", "sgi"}, {"rgba", "sgi"},
    {"bw", "sgi"},    {"sgi", "sgi"},   {"int", "sgi"},   {"gif", "gif"},  {"webp", "webp"},
}};

bool starts_with(std::span<const std::byte> h, const char* magic, std::size_t n, std::size_t at = 0) {
    return h.size() >= at + n && std::memcmp(h.data() + at, magic, n) == 0;
}

}  // namespace

std::string_view oiio_format_for_extension(std::string_view ext) {
    for (auto [e, f] : kExtensions)
        if (e == ext) return f;
    return {};
}

bool takes_extension(std::string_view ext) { return !oiio_format_for_extension(ext).empty(); }

std::string_view oiio_format_for_magic(std::span<const std::byte> h) {
    if (starts_with(h, "\x89PNG\r\n\x1a\n", 8)) return "png";
    if (starts_with(h, "\xff\xd8\xff", 3)) return "jpeg";
    if (starts_with(h, "GIF87a", 6) || starts_with(h, "GIF89a", 6)) return "gif";
    if (starts_with(h, "RIFF", 4) && starts_with(h, "WEBP", 4, 8)) return "webp";
    // SGI: magic 474 (big-endian), storage 0 or 1, bytes per channel 1 or 2.
    if (h.size() >= 4 && starts_with(h, "\x01\xda", 2) && static_cast<unsigned>(h[2]) <= 1 &&
        (h[3] == std::byte{1} || h[3] == std::byte{2}))
        return "sgi";
    // BMP: "BM", then a header size of 12, 40, 52, 56, 64, 108 or 124 at offset 14.
    if (h.size() >= 18 && starts_with(h, "BM", 2)) {
        const unsigned hs = static_cast<unsigned>(h[14]) | static_cast<unsigned>(h[15]) << 8;
        if ((hs == 12 || hs == 40 || hs == 52 || hs == 56 || hs == 64 || hs == 108 || hs == 124) &&
            h[16] == std::byte{0} && h[17] == std::byte{0})
            return "bmp";
    }
    return {};
}

int sniff(std::span<const std::byte> head, std::uint64_t) { return oiio_format_for_magic(head).empty() ? 0 : 85; }

int sniff_path(const std::string& path) {
    if (series::is_pattern(path)) return takes_extension(series::extension_of(path)) ? 85 : 0;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return 0;
    return series::folder_has(path, takes_extension) ? 70 : 0;
}

}  // namespace imagestack

extern const FormatInfo imagestack_format{
    .name = "imagestack",
    .description = "2-D images through OpenImageIO (PNG, JPEG, BMP, TGA, SGI, GIF, WebP), one per slice: "
                   "a file, a numbered series, a printf pattern or a folder",
    .extensions = {"png", "jpg", "jpeg", "jpe", "bmp", "dib", "tga", "tpic", "rgb", "rgba", "bw", "sgi", "int",
                   "gif", "webp"},
    .sniff = imagestack::sniff,
    .sniff_path = imagestack::sniff_path,
    .make_reader = imagestack::make_reader,
    .make_writer = imagestack::make_writer,
    .holds = "uint8 or uint16 images of 1 to 4 channels, one per slice; one time step; written as PNG only",
    .read_options = {
        {"series-of", "yes|no", "read the numbered series the named file belongs to (--series-of; default no)"},
        {"single-file", "yes|no", "the inverse of series-of, kept for older scripts (default yes)"},
    },
};

}  // namespace volio
