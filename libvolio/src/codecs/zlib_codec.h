// zlib/gzip streams through zlib itself, with a bounded output.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace volio::zlib_codec {

enum class Wrapper { zlib, gzip, automatic };  // automatic = zlib or gzip by header

// Inflates `in` into `out`, which must be filled exactly; extra output or a
// short stream is an error. Returns the reason on failure.
std::optional<std::string> inflate_exact(std::span<const std::byte> in, std::span<std::byte> out,
                                         Wrapper w = Wrapper::automatic);

std::vector<std::byte> deflate(std::span<const std::byte> in, int level = 6,
                               Wrapper w = Wrapper::zlib);

}  // namespace volio::zlib_codec
