// Errors are values: every failure carries the file, the byte offset and the
// reason. The library never prints; converters/ decides what to say and which
// exit code to use (exit_code() below is the one documented table).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace volio {

// Each code is also a process exit status of the `volio` CLI (README, "Exit codes").
enum class Errc : int {
    ok = 0,
    validation_failed = 1,   // validate found problems (or warnings under --strict)
    usage = 2,               // bad command line
    cannot_open = 3,         // input missing, unreadable, a directory ...
    unknown_format = 4,      // no reader recognises the content or the extension
    corrupt = 5,             // malformed or truncated input
    limit_exceeded = 6,      // a header asks for more than the limits allow
    unsupported = 7,         // valid, but this format/option cannot hold or do it
    output_failed = 8,       // output not writable, disk full, rename failed
    output_exists = 9,       // --no-clobber and the destination exists
    internal = 70,           // a bug in volio
};

const char* errc_name(Errc c);  // "corrupt", "limit_exceeded", ...

struct Error {
    Errc code = Errc::internal;
    std::string file;                   // may be empty for in-memory sources
    std::optional<std::uint64_t> offset;  // byte offset in `file` where it went wrong
    std::string message;                // the reason, in words, no trailing period

    // "FILE: offset N: MESSAGE" (parts omitted when unknown)
    std::string to_string() const;
};

inline int exit_code(Errc c) { return static_cast<int>(c); }

Error make_error(Errc code, std::string file, std::optional<std::uint64_t> offset,
                 std::string message);

// A value or an Error. Small on purpose: std::expected is C++23.
template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : v_(std::move(value)) {}
    Result(Error err) : v_(std::move(err)) {}

    bool ok() const { return v_.index() == 0; }
    explicit operator bool() const { return ok(); }

    T& value() & { return std::get<0>(v_); }
    const T& value() const& { return std::get<0>(v_); }
    T&& value() && { return std::get<0>(std::move(v_)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }

    const Error& error() const { return std::get<1>(v_); }
    Error&& take_error() { return std::get<1>(std::move(v_)); }

private:
    std::variant<T, Error> v_;
};

// Success or an Error.
class [[nodiscard]] Status {
public:
    Status() = default;
    Status(Error err) : err_(std::move(err)) {}
    static Status success() { return {}; }

    bool ok() const { return !err_.has_value(); }
    explicit operator bool() const { return ok(); }
    const Error& error() const { return *err_; }
    Error&& take_error() { return std::move(*err_); }

private:
    std::optional<Error> err_;
};

}  // namespace volio

// Propagate a failed Status or Result out of a function returning Status/Result.
#define VOLIO_TRY(expr)                                  \
    do {                                                 \
        auto&& volio_try_ = (expr);                      \
        if (!volio_try_.ok()) return volio_try_.take_error(); \
    } while (0)
