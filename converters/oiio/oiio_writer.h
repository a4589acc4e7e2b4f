// The C entry point of the OpenImageIO plugin (libvolio-oiio.so), which
// converters/image_out.cpp finds with dlsym(). Pixels are interleaved, row 0 at
// the top: uint8 (is_float 0) or float32 (is_float 1). Returns 0 on success,
// else 1 with a message in `err` (NUL-terminated, at most err_len bytes).
#pragma once

#include <cstddef>

extern "C" int volio_oiio_write(const char* path, int width, int height, int channels, int is_float,
                                const void* pixels, char* err, std::size_t err_len);

// The plugin's file name, beside the `volio` binary or in LIBDIR/volio.
#define VOLIO_OIIO_PLUGIN "libvolio-oiio.so"
