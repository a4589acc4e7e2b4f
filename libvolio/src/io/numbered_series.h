// Numbered file series (slice001.pgm, slice002.pgm ...): found from one member,
// from a printf pattern ("slice%03d.pgm") or from a folder. Shared by the
// formats that read one 2-D image per slice (PNM, the OIIO image stacks).
//
// Order is numeric (slice9 before slice10); a missing number between the first
// and the last is refused by name, as are two files with the same number
// (slice1 and slice001) and, in a folder, two different series.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "volio/error.h"
#include "volio/format.h"

namespace volio::series {

// One file name split around its last run of digits: "scan_012.pgm" ->
// {"scan_", "012", 12, ".pgm"}. has_number is false when the name has no digits.
struct NameParts {
    std::string prefix, digits, suffix;
    std::uint64_t number = 0;
    bool has_number = false;
};
NameParts split_name(std::string_view file_name);

struct Series {
    std::vector<std::string> files;  // full paths, in slice order
    std::uint64_t first = 0;         // number of the first file
    std::string how;                 // "pattern scan%03d.pgm", "folder d/", "siblings of x"
};

// Which file names (lower-case extension, without the dot) a format takes.
using ExtensionFilter = std::function<bool(std::string_view ext)>;

// The siblings of `member` in its folder: same prefix and suffix, any number.
// A name without digits is a series of one. At most `max_files` files.
Result<Series> from_member(const std::string& member, std::uint64_t max_files);
// A printf pattern with one %d or %0Nd (and %% for a percent sign; nothing
// else): the files of that folder it matches.
Result<Series> from_pattern(const std::string& pattern, std::uint64_t max_files);
// Every regular file of `folder` whose extension `accept` takes; they must be
// one series (hidden files and sub-folders are ignored).
Result<Series> from_folder(const std::string& folder, const ExtensionFilter& accept,
                           std::uint64_t max_files);

// A printf pattern taken apart: files are folder/prefix + number (at least
// `width` digits, zero-padded) + suffix.
struct Pattern {
    std::string folder, base, prefix, suffix;
    std::size_t width = 0;
};
Result<Pattern> parse_pattern(const std::string& pattern);

// Where a writer of one file per slice puts slice z of `count`: a printf
// pattern's file for z ("cut%03d.png" -> cut007.png); else the path itself for
// one slice, and for several "stack.pgm" -> stack-0.pgm ... stack-9.pgm, the
// number zero-padded to the width of the last (Virvo's naming).
Result<std::string> slice_path(const std::string& path, std::uint64_t z, std::uint64_t count);

// The lower-case extension of a file name, without the dot ("" when none).
std::string extension_of(std::string_view file_name);
// Is `path` a printf pattern the way from_pattern() reads them?
bool is_pattern(std::string_view path);
// Does `folder` hold at least one file `accept` takes (a cheap look, for sniff_path)?
bool folder_has(const std::string& folder, const ExtensionFilter& accept);

// A path that is not one file: a printf pattern, else a folder.
Result<Series> from_pattern_or_folder(const std::string& path, const ExtensionFilter& accept,
                                      std::uint64_t max_files);

// A named file is that file alone (as other tools read it). The readers'
// `series-of` option (yes/no/1/0/true/false; the CLI's --series-of) makes a
// named member bring its numbered series; the older `single-file` is its
// inverse, still accepted. Sets `series_of` when either option is there.
Status series_of_option(const FormatOptions& options, bool& series_of);

}  // namespace volio::series
