#include "volio/error.h"

namespace volio {

const char* errc_name(Errc c) {
    switch (c) {
        case Errc::ok: return "ok";
        case Errc::validation_failed: return "validation_failed";
        case Errc::usage: return "usage";
        case Errc::cannot_open: return "cannot_open";
        case Errc::unknown_format: return "unknown_format";
        case Errc::corrupt: return "corrupt";
        case Errc::limit_exceeded: return "limit_exceeded";
        case Errc::unsupported: return "unsupported";
        case Errc::output_failed: return "output_failed";
        case Errc::output_exists: return "output_exists";
        case Errc::internal: return "internal";
    }
    return "internal";
}

std::string Error::to_string() const {
    std::string s;
    if (!file.empty()) s += file + ": ";
    if (offset) s += "offset " + std::to_string(*offset) + ": ";
    s += message;
    return s;
}

Error make_error(Errc code, std::string file, std::optional<std::uint64_t> offset,
                 std::string message) {
    return Error{code, std::move(file), offset, std::move(message)};
}

}  // namespace volio
