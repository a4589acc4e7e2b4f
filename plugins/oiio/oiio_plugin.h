// The C entry points of the OpenImageIO plugin (libvolio-oiio.so). volio never
// links OpenImageIO itself: it brings ~260 shared libraries whose loading took
// `volio info` from milliseconds to most of a second. libvolio's plugin loader
// (libvolio/src/io/plugin.h) opens this module the first time an image is read
// or written, and finds these functions with dlsym(). A C interface keeps the
// two C++ runtimes (the caller's, OIIO's) apart.
//
// Every function returns 0 on success, else 1 with a NUL-terminated message in
// `err` (at most err_len bytes) unless said otherwise.
#pragma once

#include <cstddef>

extern "C" {

// Sample types of the interface, and (or'ed into volio_oiio_write's type) the
// flag to write the values as given (alpha not premultiplied).
enum { VOLIO_OIIO_U8 = 0, VOLIO_OIIO_F32 = 1, VOLIO_OIIO_U16 = 2, VOLIO_OIIO_OTHER = 3, VOLIO_OIIO_UNASSOCIATED = 0x100 };

// Writes an image, channels interleaved, row 0 at the top (OIIO picks the file
// type by the extension). 4 channels: premultiplied alpha unless VOLIO_OIIO_UNASSOCIATED.
int volio_oiio_write(const char* path, int width, int height, int channels, int type, const void* pixels,
                     char* err, std::size_t err_len);

// Encodes an image in memory as the file type `format` names ("png", "tif",
// "exr"), channels interleaved, row 0 at the top, samples VOLIO_OIIO_U8, _U16
// (host order) or _F32 (4 channels: premultiplied, as volio_oiio_write);
// 2 or 4 channels: the last is alpha, stored as given with
// VOLIO_OIIO_UNASSOCIATED. On success *out is a buffer of *out_len bytes that
// the caller frees with volio_oiio_free.
int volio_oiio_encode(const char* format, int width, int height, int channels, int type, const void* pixels,
                      unsigned char** out, std::size_t* out_len, char* err, std::size_t err_len);
void volio_oiio_free(void* p);

// Reads an image as float (integers scaled to 0..1), channels interleaved, row 0
// at the top. Sets the size, channel count and whether the file holds float32;
// returns 0 when `pixels` (room for `capacity` floats) received them, 2 when it
// is null or too small (call again), 1 on failure.
int volio_oiio_read(const char* path, float* pixels, std::size_t capacity, int* width, int* height,
                    int* channels, int* is_float, char* err, std::size_t err_len);

// What volio_oiio_open found.
struct volio_oiio_info {
    int width, height, depth, channels;
    int type;                 // VOLIO_OIIO_U8, _U16 or _OTHER
    char type_name[32];       // OIIO's name of the sample type
    int more_subimages;       // the file holds more than one image
};

// Opens one image with the OIIO reader named `format` only ("png", "targa" ...),
// from `path`, or from `mem` (mem_len bytes, kept alive by the caller) when
// path is null. Stored values: alpha is not premultiplied. Returns a handle, or
// null with the reason in `err` and *unsupported set when this OIIO cannot do
// it at all (no such reader, no memory reading).
void* volio_oiio_open(const char* format, const char* path, const void* mem, std::size_t mem_len,
                      volio_oiio_info* info, int* unsupported, char* err, std::size_t err_len);
// Decodes the first image into `dst` (width * height * channels samples of `type`).
int volio_oiio_read_native(void* handle, int type, void* dst, char* err, std::size_t err_len);
void volio_oiio_close(void* handle);

}  // extern "C"

// The plugin's file name (in the build tree and installed: LIBDIR/volio/).
#define VOLIO_OIIO_PLUGIN "libvolio-oiio.so"
