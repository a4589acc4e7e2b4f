// The one place the CLI touches OpenImageIO: a plugin the CLI loads with
// dlopen() only when it writes an image (the CLI tests load it to read them back). Linking OIIO into `volio` itself would
// load its ~260 shared libraries on every run (`volio info` went from about a
// millisecond to seconds of start-up); a plain C entry point keeps the two C++
// runtimes (static in the CLI, shared here) apart.
#include <cstddef>
#include <cstdio>
#include <string>

#include <OpenImageIO/imageio.h>

#include "oiio_writer.h"

namespace {

void set_error(char* err, std::size_t len, const std::string& what) {
    if (len) std::snprintf(err, len, "%s", what.c_str());
}

}  // namespace

extern "C" int volio_oiio_write(const char* path, int width, int height, int channels, int is_float,
                                const void* pixels, char* err, std::size_t err_len) {
    try {
        auto out = OIIO::ImageOutput::create(path);
        if (!out) {
            set_error(err, err_len, "cannot write this image type: " + OIIO::geterror());
            return 1;
        }
        const OIIO::TypeDesc type = is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
        OIIO::ImageSpec spec(width, height, channels, type);
        if (channels == 4) spec.alpha_channel = 3;  // premultiplied ("associated"), OIIO's meaning
        if (is_float) spec.attribute("compression", "zip");  // TIFF and EXR both know it
        if (!out->open(path, spec)) {
            set_error(err, err_len, "cannot create: " + out->geterror());
            return 1;
        }
        const bool wrote = out->write_image(type, pixels);
        const bool closed = out->close();
        if (!wrote || !closed) {
            set_error(err, err_len, "cannot write: " + out->geterror());
            return 1;
        }
        return 0;
    } catch (const std::exception& e) {
        set_error(err, err_len, std::string("OpenImageIO: ") + e.what());
        return 1;
    }
}

extern "C" int volio_oiio_read(const char* path, float* pixels, std::size_t capacity, int* width, int* height,
                               int* channels, int* is_float, char* err, std::size_t err_len) {
    try {
        auto in = OIIO::ImageInput::open(path);
        if (!in) {
            set_error(err, err_len, "cannot open: " + OIIO::geterror());
            return 1;
        }
        const OIIO::ImageSpec& spec = in->spec();
        *width = spec.width;
        *height = spec.height;
        *channels = spec.nchannels;
        *is_float = spec.format == OIIO::TypeDesc::FLOAT ? 1 : 0;
        const std::size_t need = static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels;
        if (!pixels || capacity < need) return 2;
        if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels)) {
            set_error(err, err_len, "cannot read: " + in->geterror());
            return 1;
        }
        in->close();
        return 0;
    } catch (const std::exception& e) {
        set_error(err, err_len, std::string("OpenImageIO: ") + e.what());
        return 1;
    }
}
