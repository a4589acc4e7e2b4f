// The Netpbm header: magic, then width, height and maxval as decimal numbers
// separated by white space and '#' comments (to the end of the line), then
// exactly one white-space byte before the raster.
#include <array>
#include <cctype>
#include <vector>

#include "formats/pnm/pnm.h"

namespace volio::pnm {

std::string Header::describe() const {
    std::string s(1, 'P');
    s += std::to_string(magic);
    s += ' ';
    s += std::to_string(width);
    s += 'x';
    s += std::to_string(height);
    s += " maxval ";
    s += std::to_string(maxval);
    return s;
}

namespace {

bool is_space(unsigned char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

}  // namespace

Result<Header> read_header(const Source& src, std::uint64_t offset) {
    // Headers are short; one read of up to kMaxHeader bytes covers any we accept.
    const std::uint64_t left = src.size() > offset ? src.size() - offset : 0;
    std::vector<std::byte> buf(static_cast<std::size_t>(std::min<std::uint64_t>(left, kMaxHeader)));
    auto n = src.read_some(offset, buf);
    if (!n) return n.take_error();
    const auto* p = reinterpret_cast<const unsigned char*>(buf.data());
    const std::size_t size = *n;
    std::size_t i = 0;
    auto err = [&](Errc code, std::string msg) { return src.error(code, offset + i, std::move(msg)); };

    if (size < 2 || p[0] != 'P' || p[1] < '1' || p[1] > '7')
        return err(Errc::corrupt, "not a Netpbm image (no P2, P3, P5 or P6 magic)");
    Header h;
    h.magic = p[1] - '0';
    if (h.magic == 1 || h.magic == 4)
        return err(Errc::unsupported, std::string(h.magic == 1 ? "P1" : "P4") +
                                          " (a Netpbm bitmap) is not read; convert it to PGM (P5)");
    if (h.magic == 7)
        return err(Errc::unsupported, "P7 (PAM) is not read; convert it to PGM (P5) or PPM (P6)");
    i = 2;
    if (i < size && !is_space(p[i]) && p[i] != '#')
        return err(Errc::corrupt, "the magic is not followed by white space");

    static const char* field_name[] = {"width", "height", "maxval"};
    std::array<std::uint64_t, 3> v{};
    for (int f = 0; f < 3; ++f) {
        for (;;) {  // white space and comments
            while (i < size && is_space(p[i])) ++i;
            if (i < size && p[i] == '#') {
                while (i < size && p[i] != '\n' && p[i] != '\r') ++i;
                continue;
            }
            break;
        }
        if (i >= size)
            return err(Errc::corrupt, size >= kMaxHeader
                                          ? "header longer than " + std::to_string(kMaxHeader) + " bytes"
                                          : std::string("file ends in the header, before the ") + field_name[f]);
        if (!std::isdigit(p[i]))
            return err(Errc::corrupt, std::string("the ") + field_name[f] + " is not a decimal number");
        const std::size_t start = i;
        std::uint64_t x = 0;
        while (i < size && std::isdigit(p[i])) {
            if (i - start >= 10) {
                i = start;
                return err(Errc::limit_exceeded, std::string("the ") + field_name[f] + " has more than 10 digits");
            }
            x = x * 10 + (p[i++] - '0');
        }
        v[f] = x;
    }
    // One white-space byte ends the header (the raster may start with any byte).
    if (i >= size) return err(Errc::corrupt, "file ends right after the maxval (no raster)");
    if (!is_space(p[i])) return err(Errc::corrupt, "the maxval is not followed by white space");
    h.width = v[0];
    h.height = v[1];
    if (v[2] == 0 || v[2] > 65535) {
        i = 0;
        return err(Errc::corrupt, "maxval " + std::to_string(v[2]) + " (Netpbm allows 1 to 65535)");
    }
    h.maxval = static_cast<std::uint32_t>(v[2]);
    if (h.width == 0 || h.height == 0) {
        i = 0;
        return err(Errc::corrupt, "image of " + std::to_string(h.width) + "x" + std::to_string(h.height) + " pixels");
    }
    h.data_offset = offset + i + 1;
    return h;
}

}  // namespace volio::pnm
