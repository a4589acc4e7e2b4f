// A small JSON value and writer for the CLI's --json output (spec/cli-json.md).
// Objects keep insertion order; strings are escaped so that any byte string,
// valid UTF-8 or not, yields valid JSON; non-finite numbers become null.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace volio::cli {

// Shortest text that reads back as exactly `x` (std::to_chars); "nan", "inf"
// and "-inf" for the non-finite values (text output; JSON writes null).
std::string shortest(double x);
// The same for a float32 value: the shortest text that reads back as exactly
// `x` when read as a float32 ("0.1" for 0.1f, not 0.10000000149011612).
std::string shortest(float x);

// `s` as a JSON string literal, quotes included. Control characters, '"',
// '\\', DEL and U+2028/U+2029 are escaped; bytes that are not part of valid
// UTF-8 become U+FFFD.
std::string json_quote(std::string_view s);

// Length of the valid UTF-8 sequence that starts at s[i], or 0 when the bytes
// there are not one (RFC 3629: no overlongs, no surrogates, nothing past U+10FFFF).
std::size_t utf8_length(std::string_view s, std::size_t i);

class Json {
public:
    Json() = default;  // null
    Json(std::nullptr_t) {}
    Json(bool b) : kind_(Kind::boolean), b_(b) {}
    template <class T>
        requires(std::is_integral_v<T> && !std::is_same_v<T, bool>)
    Json(T v) {
        if constexpr (std::is_signed_v<T>) {
            kind_ = Kind::integer;
            i_ = v;
        } else {
            kind_ = Kind::unsigned_integer;
            u_ = v;
        }
    }
    Json(double d) : kind_(Kind::number), d_(d) {}
    // Written as the shortest text that reads back as the same float32
    // (transfer-function parameters are float32).
    Json(float f) : kind_(Kind::single), f_(f) {}
    Json(std::string s) : kind_(Kind::string), s_(std::move(s)) {}
    Json(std::string_view s) : Json(std::string(s)) {}
    Json(const char* s) : Json(std::string(s)) {}

    static Json array() { Json j; j.kind_ = Kind::array; return j; }
    static Json object() { Json j; j.kind_ = Kind::object; return j; }
    template <class It>
    static Json array(It first, It last) {
        Json j = array();
        for (; first != last; ++first) j.push(Json(*first));
        return j;
    }
    template <class C>
    static Json array_of(const C& c) { return array(std::begin(c), std::end(c)); }

    // Arrays: append. Objects: append a member (keys are not de-duplicated;
    // callers keep them unique).
    Json& push(Json v);
    Json& set(std::string key, Json v);

    std::size_t size() const { return items_.size(); }

    // Pretty-printed with `indent` spaces per level; arrays holding only
    // scalars (or only such arrays) stay on one line. No trailing newline.
    std::string dump(int indent = 2) const;

private:
    enum class Kind { null, boolean, integer, unsigned_integer, number, single, string, array, object };
    bool is_container() const { return kind_ == Kind::array || kind_ == Kind::object; }
    bool is_flat() const;
    void write(std::string& out, int indent, int depth, bool one_line) const;

    Kind kind_ = Kind::null;
    bool b_ = false;
    std::int64_t i_ = 0;
    std::uint64_t u_ = 0;
    double d_ = 0.0;
    float f_ = 0.0f;
    std::string s_;
    std::vector<std::string> keys_;  // objects: keys_[i] names items_[i]
    std::vector<Json> items_;
};

// The --json output of a command over FILE...: the one object alone when
// there is one file, else an array of them. No trailing newline.
std::string json_document(std::vector<Json> per_file);

}  // namespace volio::cli
