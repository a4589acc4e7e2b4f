#include "io/text_header.h"

#include <algorithm>
#include <cctype>

namespace volio {

Result<std::string> read_header_text(const Source& src, const Limits& limits) {
    const std::uint64_t want = std::min<std::uint64_t>(src.size(), limits.max_header_bytes + 1);
    std::string text(static_cast<std::size_t>(want), '\0');
    auto got = src.read_some(0, std::as_writable_bytes(std::span<char>(text.data(), text.size())));
    if (!got) return got.take_error();
    text.resize(*got);
    return text;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
    return s;
}

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

std::vector<std::string_view> words(std::string_view s) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
        std::size_t b = i;
        while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
        if (i > b) out.push_back(s.substr(b, i - b));
    }
    return out;
}

}  // namespace volio
