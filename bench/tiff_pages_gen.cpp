// Writes a TIFF of N pages of SIDE x SIDE 8-bit grey (one strip each), as a
// time-lapse microscope does, for bench/tiff_pages.sh (issue 23 section 4):
//   tiff_pages_gen OUT.tif N SIDE
#include <tiffio.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: %s OUT.tif PAGES SIDE\n", argv[0]);
        return 2;
    }
    const long pages = std::atol(argv[2]), side = std::atol(argv[3]);
    if (pages < 1 || side < 1 || side > 65535) return 2;
    TIFF* t = TIFFOpen(argv[1], pages * side * side > (1L << 31) ? "w8" : "w");
    if (!t) return 1;
    std::vector<unsigned char> strip(static_cast<std::size_t>(side * side));
    for (long p = 0; p < pages; ++p) {
        TIFFSetField(t, TIFFTAG_IMAGEWIDTH, static_cast<unsigned>(side));
        TIFFSetField(t, TIFFTAG_IMAGELENGTH, static_cast<unsigned>(side));
        TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 8);
        TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
        TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
        TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, static_cast<unsigned>(side));
        TIFFSetField(t, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
        TIFFSetField(t, TIFFTAG_PAGENUMBER, static_cast<unsigned>(p), static_cast<unsigned>(pages));
        for (std::size_t i = 0; i < strip.size(); ++i) strip[i] = static_cast<unsigned char>(p + i);
        if (TIFFWriteEncodedStrip(t, 0, strip.data(), static_cast<tmsize_t>(strip.size())) < 0 ||
            !TIFFWriteDirectory(t))
            return 1;
    }
    TIFFClose(t);
    return 0;
}
