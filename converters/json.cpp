#include "json.h"

#include <charconv>
#include <cmath>

namespace volio::cli {

std::string shortest(double x) {
    if (std::isnan(x)) return "nan";
    if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

std::string shortest(float x) {
    if (std::isnan(x)) return "nan";
    if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

std::size_t utf8_length(std::string_view s, std::size_t i) {
    auto at = [&](std::size_t k) -> unsigned {
        return i + k < s.size() ? static_cast<unsigned char>(s[i + k]) : 0x100u;
    };
    auto cont = [&](std::size_t k, unsigned lo = 0x80, unsigned hi = 0xBF) {
        unsigned c = at(k);
        return c >= lo && c <= hi;
    };
    unsigned c = at(0);
    if (c < 0x80) return 1;
    if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : 0;
    if (c == 0xE0) return cont(1, 0xA0) && cont(2) ? 3 : 0;
    if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) return cont(1) && cont(2) ? 3 : 0;
    if (c == 0xED) return cont(1, 0x80, 0x9F) && cont(2) ? 3 : 0;
    if (c == 0xF0) return cont(1, 0x90) && cont(2) && cont(3) ? 4 : 0;
    if (c >= 0xF1 && c <= 0xF3) return cont(1) && cont(2) && cont(3) ? 4 : 0;
    if (c == 0xF4) return cont(1, 0x80, 0x8F) && cont(2) && cont(3) ? 4 : 0;
    return 0;
}

std::string json_quote(std::string_view s) {
    static const char* hex = "0123456789abcdef";
    std::string out;
    out.reserve(s.size() + 2);
    out += '"';
    for (std::size_t i = 0; i < s.size();) {
        unsigned char c = static_cast<unsigned char>(s[i]);
        std::size_t n = utf8_length(s, i);
        if (n == 0) {
            out += "\\ufffd";
            ++i;
            continue;
        }
        if (n == 1) {
            switch (c) {
                case '"': out += "\\\""; break;
                case '\\': out += "\\\\"; break;
                case '\b': out += "\\b"; break;
                case '\f': out += "\\f"; break;
                case '\n': out += "\\n"; break;
                case '\r': out += "\\r"; break;
                case '\t': out += "\\t"; break;
                default:
                    if (c < 0x20 || c == 0x7F) {
                        out += "\\u00";
                        out += hex[c >> 4];
                        out += hex[c & 15];
                    } else {
                        out += static_cast<char>(c);
                    }
            }
        } else if (n == 3 && c == 0xE2 && static_cast<unsigned char>(s[i + 1]) == 0x80 &&
                   (static_cast<unsigned char>(s[i + 2]) == 0xA8 ||
                    static_cast<unsigned char>(s[i + 2]) == 0xA9)) {
            // Line and paragraph separators: valid JSON, but not valid JavaScript.
            out += static_cast<unsigned char>(s[i + 2]) == 0xA8 ? "\\u2028" : "\\u2029";
        } else {
            out.append(s.substr(i, n));
        }
        i += n;
    }
    out += '"';
    return out;
}

Json& Json::push(Json v) {
    items_.push_back(std::move(v));
    return items_.back();
}

Json& Json::set(std::string key, Json v) {
    keys_.push_back(std::move(key));
    items_.push_back(std::move(v));
    return items_.back();
}

bool Json::is_flat() const {
    if (kind_ != Kind::array) return !is_container() || items_.empty();
    for (const Json& j : items_) {
        if (j.kind_ == Kind::object && !j.items_.empty()) return false;
        if (j.kind_ == Kind::array)
            for (const Json& k : j.items_)
                if (k.is_container() && !k.items_.empty()) return false;
    }
    return true;
}

void Json::write(std::string& out, int indent, int depth, bool one_line) const {
    switch (kind_) {
        case Kind::null: out += "null"; return;
        case Kind::boolean: out += b_ ? "true" : "false"; return;
        case Kind::integer: out += std::to_string(i_); return;
        case Kind::unsigned_integer: out += std::to_string(u_); return;
        case Kind::number: out += std::isfinite(d_) ? shortest(d_) : "null"; return;
        case Kind::single: out += std::isfinite(f_) ? shortest(f_) : "null"; return;
        case Kind::string: out += json_quote(s_); return;
        case Kind::array:
        case Kind::object: break;
    }
    const bool obj = kind_ == Kind::object;
    const char open = obj ? '{' : '[', close = obj ? '}' : ']';
    if (items_.empty()) {
        out += open;
        out += close;
        return;
    }
    const bool inline_ = one_line || indent <= 0 || is_flat();
    const char* comma = indent > 0 ? ", " : ",";
    auto newline = [&](int d) {
        out += '\n';
        out.append(static_cast<std::size_t>(indent * d), ' ');
    };
    out += open;
    for (std::size_t i = 0; i < items_.size(); ++i) {
        if (i) out += inline_ ? comma : ",";
        if (!inline_) newline(depth + 1);
        if (obj) {
            out += json_quote(keys_[i]);
            out += indent > 0 ? ": " : ":";
        }
        items_[i].write(out, indent, depth + 1, inline_);
    }
    if (!inline_) newline(depth);
    out += close;
}

std::string Json::dump(int indent) const {
    std::string out;
    write(out, indent, 0, false);
    return out;
}

std::string json_document(std::vector<Json> per_file) {
    if (per_file.size() == 1) return per_file.front().dump();
    Json a = Json::array();
    for (Json& j : per_file) a.push(std::move(j));
    return a.dump();
}

}  // namespace volio::cli
