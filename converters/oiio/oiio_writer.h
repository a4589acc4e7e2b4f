// The C entry points of the OpenImageIO plugin (libvolio-oiio.so), which
// converters/image_out.cpp finds with dlsym(). Pixels are interleaved, row 0 at
// the top: uint8 (is_float 0) or float32 (is_float 1). Returns 0 on success,
// else 1 with a message in `err` (NUL-terminated, at most err_len bytes).
#pragma once

#include <cstddef>

extern "C" int volio_oiio_write(const char* path, int width, int height, int channels, int is_float,
                                const void* pixels, char* err, std::size_t err_len);

// Reads an image as float (uint8 scaled to 0..1), channels interleaved, row 0
// at the top. Sets the size, channel count and whether the file holds float32;
// returns 0 when `pixels` (room for `capacity` floats) received them, 2 when it
// is null or too small (call again), 1 with a message in `err` on failure.
// (For the tests, which load the plugin as the CLI does.)
extern "C" int volio_oiio_read(const char* path, float* pixels, std::size_t capacity, int* width, int* height,
                               int* channels, int* is_float, char* err, std::size_t err_len);

// The plugin's file name, beside the `volio` binary or in LIBDIR/volio.
#define VOLIO_OIIO_PLUGIN "libvolio-oiio.so"
