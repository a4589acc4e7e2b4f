// The pieces every text header (Nrrd's "field: value", MetaImage's "Key =
// Value") is read with: the bounded read of the header text, and the trimming,
// lower-casing and word splitting of its lines.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "volio/limits.h"
#include "volio/source.h"

namespace volio {

// The first min(size, limits.max_header_bytes + 1) bytes of `src`: one byte
// more than the limit, so a parser can tell "too long" from "ends here".
Result<std::string> read_header_text(const Source& src, const Limits& limits);

std::string_view trim(std::string_view s);  // ASCII white space at both ends
std::string lower(std::string_view s);      // ASCII
std::vector<std::string_view> words(std::string_view s);  // split at white space

}  // namespace volio
