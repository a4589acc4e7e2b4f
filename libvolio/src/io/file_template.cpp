// Data file templates: see file_template.h.
#include "io/file_template.h"

#include <algorithm>
#include <cctype>

namespace volio {

std::optional<std::string> parse_file_template(std::string_view t, FileTemplate& out) {
    bool found = false;
    std::string* part = &out.before;
    for (std::size_t i = 0; i < t.size(); ++i) {
        if (t[i] != '%') {
            *part += t[i];
            continue;
        }
        if (i + 1 < t.size() && t[i + 1] == '%') {
            *part += '%';
            ++i;
            continue;
        }
        if (found) return std::string("holds more than one % conversion");
        std::size_t j = i + 1;
        if (j < t.size() && t[j] == '0') { out.zero_pad = true; ++j; }
        while (j < t.size() && std::isdigit(static_cast<unsigned char>(t[j])) && out.width < 100)
            out.width = out.width * 10 + static_cast<unsigned>(t[j++] - '0');
        if (j >= t.size() || (t[j] != 'd' && t[j] != 'i' && t[j] != 'u'))
            return "holds the conversion '%" + std::string(t.substr(i + 1, std::min<std::size_t>(j + 1, t.size()) - i - 1)) +
                   "'; only %d (with an optional 0 flag and width) is allowed";
        found = true;
        part = &out.after;
        i = j;
    }
    if (!found) return std::string("has no %d conversion");
    return std::nullopt;
}

std::string expand_file_template(const FileTemplate& t, std::int64_t v) {
    std::string digits = std::to_string(v < 0 ? -v : v);
    std::string sign = v < 0 ? "-" : "";
    std::size_t len = digits.size() + sign.size();
    std::string pad = len < t.width ? std::string(t.width - len, t.zero_pad ? '0' : ' ') : "";
    return t.before + (t.zero_pad ? sign + pad + digits : pad + sign + digits) + t.after;
}

}  // namespace volio
