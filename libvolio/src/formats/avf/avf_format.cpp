#include <algorithm>
#include <cctype>
#include <string>

#include "formats/avf/avf.h"

namespace volio {

namespace avf {

// Text that starts (after white space, '=' and comments) with a header
// keyword followed by a separator looks like AVF. Only `head` is looked at.
int sniff(std::span<const std::byte> head, std::uint64_t) {
    const char* p = reinterpret_cast<const char*>(head.data());
    const char* e = p + head.size();
    for (;;) {
        while (p < e && kClass[*p] == kSeparator) ++p;
        if (p == e) return 0;
        if (kClass[*p] != kComment) break;
        while (p < e && *p != '\n') ++p;
    }
    std::string word;
    while (p < e && std::isalpha(static_cast<unsigned char>(*p)) && word.size() < 16)
        word += static_cast<char>(std::toupper(static_cast<unsigned char>(*p++)));
    if (p == e || kClass[*p] != kSeparator) return 0;
    return std::find(kKeywords.begin(), kKeywords.end(), word) != kKeywords.end() ? 90 : 0;
}

}  // namespace avf

extern const FormatInfo avf_format{
    .name = "avf",
    .description = "Virvo ASCII volume file (KEYWORD value header, samples as decimal text)",
    .extensions = {"avf"},
    .sniff = avf::sniff,
    .make_reader = avf::make_reader,
    .make_writer = avf::make_writer,
    .holds = "uint8, uint16, float32; any channels (interleaved) and time steps; spacing, "
             "position, time step; one MIN/MAX for all channels; no transfer functions",
};

}  // namespace volio
