// Data file templates: a name with one printf-style integer conversion ("%d",
// "%03d"; "%%" is a literal %), as Nrrd's `data file: slice%03d.raw 1 20 1` and
// MetaImage's `ElementDataFile = slice%03d.raw 1 20 1` write them. Only the
// integer conversions with an optional 0 flag and width are allowed: a
// template is never handed to printf.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace volio {

struct FileTemplate {
    std::string before, after;
    bool zero_pad = false;
    unsigned width = 0;
};

// Parses `t` into `out`; returns why it is not a template (words that follow
// "template 'x' ...": "has no %d conversion").
std::optional<std::string> parse_file_template(std::string_view t, FileTemplate& out);

// The name for index `v`, as printf would write it.
std::string expand_file_template(const FileTemplate& t, std::int64_t v);

}  // namespace volio
