// Helpers for the CLI tests: a strict JSON reader (so the tests check that
// --json output is valid JSON and assert on values, not on layout) and
// small file helpers.
#pragma once

#include <png.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "test_support.h"
#include "volio/io.h"

namespace volio::test::cli {

struct JValue {
    enum class Kind { null, boolean, number, string, array, object } kind = Kind::null;
    bool b = false;
    double num = 0;
    std::string raw_number;  // the number's text, to check integers exactly
    std::string str;         // decoded (escapes resolved, UTF-8)
    std::vector<JValue> arr;
    std::vector<std::pair<std::string, JValue>> obj;

    bool is_null() const { return kind == Kind::null; }
    bool is_array() const { return kind == Kind::array; }
    bool is_object() const { return kind == Kind::object; }
    bool has(std::string_view key) const {
        for (const auto& [k, v] : obj)
            if (k == key) return true;
        return false;
    }
    const JValue& operator[](std::string_view key) const {
        if (kind != Kind::object) throw std::runtime_error("not an object");
        for (const auto& [k, v] : obj)
            if (k == key) return v;
        throw std::runtime_error("no key " + std::string(key));
    }
    const JValue& operator[](std::size_t i) const {
        if (kind != Kind::array) throw std::runtime_error("not an array");
        return arr.at(i);
    }
    std::size_t size() const { return kind == Kind::array ? arr.size() : obj.size(); }
    std::uint64_t u64() const {
        if (kind != Kind::number) throw std::runtime_error("not a number");
        return std::stoull(raw_number);
    }
};

// RFC 8259, strictly: one value, whitespace around it, nothing else. Raw
// string bytes must be valid UTF-8 and contain no control characters.
class JsonReader {
public:
    explicit JsonReader(std::string_view s) : s_(s) {}

    std::optional<JValue> parse() {
        try {
            ws();
            JValue v = value(0);
            ws();
            if (i_ != s_.size()) fail("trailing characters");
            return v;
        } catch (const std::runtime_error& e) {
            error = e.what();
            return std::nullopt;
        }
    }
    std::string error;

private:
    [[noreturn]] void fail(const std::string& what) {
        throw std::runtime_error(what + " at offset " + std::to_string(i_));
    }
    char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
    void ws() {
        while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r'))
            ++i_;
    }
    void expect(char c) {
        if (peek() != c) fail(std::string("expected '") + c + "'");
        ++i_;
    }
    void literal(std::string_view w) {
        if (s_.substr(i_, w.size()) != w) fail("bad literal");
        i_ += w.size();
    }
    JValue value(int depth) {
        if (depth > 64) fail("too deep");
        JValue v;
        char c = peek();
        if (c == '{') {
            v.kind = JValue::Kind::object;
            ++i_;
            ws();
            if (peek() == '}') { ++i_; return v; }
            for (;;) {
                ws();
                if (peek() != '"') fail("expected a key");
                std::string k = string();
                ws();
                expect(':');
                ws();
                for (const auto& [kk, vv] : v.obj)
                    if (kk == k) fail("duplicate key " + k);
                v.obj.emplace_back(std::move(k), value(depth + 1));
                ws();
                if (peek() == ',') { ++i_; continue; }
                expect('}');
                return v;
            }
        }
        if (c == '[') {
            v.kind = JValue::Kind::array;
            ++i_;
            ws();
            if (peek() == ']') { ++i_; return v; }
            for (;;) {
                ws();
                v.arr.push_back(value(depth + 1));
                ws();
                if (peek() == ',') { ++i_; continue; }
                expect(']');
                return v;
            }
        }
        if (c == '"') {
            v.kind = JValue::Kind::string;
            v.str = string();
            return v;
        }
        if (c == 't') { literal("true"); v.kind = JValue::Kind::boolean; v.b = true; return v; }
        if (c == 'f') { literal("false"); v.kind = JValue::Kind::boolean; return v; }
        if (c == 'n') { literal("null"); return v; }
        return number();
    }
    JValue number() {
        std::size_t start = i_;
        auto digits = [&] {
            std::size_t d = i_;
            while (peek() >= '0' && peek() <= '9') ++i_;
            if (i_ == d) fail("expected a digit");
        };
        if (peek() == '-') ++i_;
        if (peek() == '0') ++i_;
        else digits();
        if (peek() == '.') { ++i_; digits(); }
        if (peek() == 'e' || peek() == 'E') {
            ++i_;
            if (peek() == '+' || peek() == '-') ++i_;
            digits();
        }
        JValue v;
        v.kind = JValue::Kind::number;
        v.raw_number = std::string(s_.substr(start, i_ - start));
        v.num = std::stod(v.raw_number);
        return v;
    }
    static void put_utf8(std::string& out, std::uint32_t cp) {
        if (cp < 0x80) out += static_cast<char>(cp);
        else if (cp < 0x800) {
            out += static_cast<char>(0xC0 | (cp >> 6));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
            out += static_cast<char>(0xE0 | (cp >> 12));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        } else {
            out += static_cast<char>(0xF0 | (cp >> 18));
            out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        }
    }
    std::uint32_t hex4() {
        if (i_ + 4 > s_.size()) fail("short \\u escape");
        std::uint32_t v = 0;
        for (int k = 0; k < 4; ++k) {
            char c = s_[i_++];
            v <<= 4;
            if (c >= '0' && c <= '9') v |= static_cast<std::uint32_t>(c - '0');
            else if (c >= 'a' && c <= 'f') v |= static_cast<std::uint32_t>(c - 'a' + 10);
            else if (c >= 'A' && c <= 'F') v |= static_cast<std::uint32_t>(c - 'A' + 10);
            else fail("bad hex digit");
        }
        return v;
    }
    std::string string() {
        expect('"');
        std::string out;
        for (;;) {
            if (i_ >= s_.size()) fail("unterminated string");
            unsigned char c = static_cast<unsigned char>(s_[i_]);
            if (c == '"') { ++i_; return out; }
            if (c < 0x20) fail("raw control character in a string");
            if (c == '\\') {
                ++i_;
                char e = peek();
                ++i_;
                switch (e) {
                    case '"': out += '"'; break;
                    case '\\': out += '\\'; break;
                    case '/': out += '/'; break;
                    case 'b': out += '\b'; break;
                    case 'f': out += '\f'; break;
                    case 'n': out += '\n'; break;
                    case 'r': out += '\r'; break;
                    case 't': out += '\t'; break;
                    case 'u': {
                        std::uint32_t cp = hex4();
                        if (cp >= 0xD800 && cp < 0xDC00) {
                            if (s_.substr(i_, 2) != "\\u") fail("lone high surrogate");
                            i_ += 2;
                            std::uint32_t lo = hex4();
                            if (lo < 0xDC00 || lo > 0xDFFF) fail("bad low surrogate");
                            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                        } else if (cp >= 0xDC00 && cp < 0xE000) {
                            fail("lone low surrogate");
                        }
                        put_utf8(out, cp);
                        break;
                    }
                    default: fail("bad escape");
                }
                continue;
            }
            // Raw bytes: must be valid UTF-8.
            std::size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
            if (n == 0 || i_ + n > s_.size()) fail("invalid UTF-8");
            for (std::size_t k = 1; k < n; ++k)
                if ((static_cast<unsigned char>(s_[i_ + k]) & 0xC0) != 0x80) fail("invalid UTF-8");
            out.append(s_.substr(i_, n));
            i_ += n;
        }
    }

    std::string_view s_;
    std::size_t i_ = 0;
};

inline std::optional<JValue> parse_json(std::string_view s, std::string* error = nullptr) {
    JsonReader r(s);
    auto v = r.parse();
    if (!v && error) *error = r.error;
    return v;
}

// Parses or fails the test with the reader's message and the text.
#define VOLIO_PARSE_JSON(var, text)                                              \
    std::string var##_error_;                                                    \
    auto var##_opt_ = ::volio::test::cli::parse_json((text), &var##_error_);     \
    ASSERT_TRUE(var##_opt_.has_value()) << var##_error_ << "\n" << (text);       \
    const ::volio::test::cli::JValue& var = *var##_opt_

// A PNG decoded with libpng: 8-bit samples, row 0 at the top; `format` is
// libpng's PNG_FORMAT_* of the file itself (PNG_FORMAT_RGB for volio's images).
struct Png {
    int width = 0, height = 0;
    std::uint32_t format = 0;
    std::vector<std::uint8_t> px;  // width * height * channels, as stored (RGB or RGBA)
};
inline Png read_png(const std::string& path) {
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, path.c_str()))
        throw std::runtime_error("cannot read " + path + ": " + image.message);
    Png p;
    p.width = static_cast<int>(image.width);
    p.height = static_cast<int>(image.height);
    p.format = image.format;
    p.px.resize(PNG_IMAGE_SIZE(image));
    if (!png_image_finish_read(&image, nullptr, p.px.data(), 0, nullptr))
        throw std::runtime_error("cannot decode " + path + ": " + image.message);
    return p;
}

// Reads a file the CLI wrote back with the library (throws on failure).
inline Volume read_back(const std::string& path) {
    auto v = volio::read(path);
    if (!v) throw std::runtime_error(v.error().to_string());
    return std::move(*v);
}

inline bool contains(const std::string& haystack, std::string_view needle) {
    return haystack.find(needle) != std::string::npos;
}

// Writes `v` with the library (format from the extension) and returns the path.
inline std::string write_volume(const TempDir& dir, const std::string& name, const Volume& v) {
    std::string path = (dir / name).string();
    Status st = volio::write(v, path);
    if (!st) throw std::runtime_error("volio::write " + path + ": " + st.error().to_string());
    return path;
}

// Runs `command` with /bin/sh in `dir` (pipes, redirections), "$VOLIO" being
// the built CLI; its stdout and stderr are captured (stdin: /dev/null unless the
// command redirects it). The exit code is the shell's.
inline CommandResult run_shell(const TempDir& dir, const std::string& command) {
    const std::string out = (dir / ".sh-stdout").string(), err = (dir / ".sh-stderr").string();
    const std::string full = "cd '" + dir.path().string() + "' && VOLIO='" + std::string(VOLIO_CLI) +
                             "' && export VOLIO && (" + command + ") < /dev/null > '" + out + "' 2> '" + err + "'";
    const int status = std::system(full.c_str());
    CommandResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    auto text = [](const std::string& p) {
        auto b = read_file_bytes(p);
        std::filesystem::remove(p);
        return std::string(reinterpret_cast<const char*>(b.data()), b.size());
    };
    r.out = text(out);
    r.err = text(err);
    return r;
}

inline bool avf_available() {
    const FormatInfo* f = find_format("avf");
    return f && f->make_reader && f->make_writer;
}

#define VOLIO_REQUIRE_AVF()                                                          \
    do {                                                                             \
        if (!::volio::test::cli::avf_available())                                    \
            GTEST_SKIP() << "AVF (reader and writer) not registered yet; skipping";  \
    } while (0)

}  // namespace volio::test::cli
