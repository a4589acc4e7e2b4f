// Transfer-function files: Virvo's .vtf (vvTransFunc::save/load), one widget
// line per line, as spec/TF.md §4 and spec/XVF-text.md describe them.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "volio/error.h"
#include "volio/tf.h"

namespace volio {

// Reads a .vtf file. A file holds one transfer function, or several when it
// has `TF n` lines (as in a text XVF header); always at least one.
Result<std::vector<TransferFunction>> read_vtf(const std::string& path);
// The same from text; `name` is used in error messages.
Result<std::vector<TransferFunction>> parse_vtf(std::string_view text, const std::string& name);
// The widget lines of `tf` (Virvo reads them; volio reads them back exactly).
// A lookup-table TF has no widget lines: the result is empty.
std::string format_vtf(const TransferFunction& tf);
// Writes format_vtf(tf) atomically (a lookup-table TF is refused: unsupported).
Status write_vtf(const TransferFunction& tf, const std::string& path);

}  // namespace volio
