// Writing and reading whole images (the CLI's thumbnails and float images, and
// its tests reading them back). See oiio_plugin.h for why this is a plugin.
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>

#include <OpenImageIO/imageio.h>

#include "oiio_plugin.h"

namespace {

void set_error(char* err, std::size_t len, const std::string& what) {
    if (len) std::snprintf(err, len, "%s", what.c_str());
}

}  // namespace

namespace {

// Opens `out` as `name`, writes the image and closes it; false with the reason in err.
bool write_through(OIIO::ImageOutput& out, const std::string& name, int width, int height, int channels,
                   int type_code, const void* pixels, char* err, std::size_t err_len) {
    const bool unassociated = (type_code & VOLIO_OIIO_UNASSOCIATED) != 0;
    type_code &= ~VOLIO_OIIO_UNASSOCIATED;
    const bool is_float = type_code == VOLIO_OIIO_F32;
    const OIIO::TypeDesc type = is_float                        ? OIIO::TypeDesc::FLOAT
                                : type_code == VOLIO_OIIO_U16 ? OIIO::TypeDesc::UINT16
                                                              : OIIO::TypeDesc::UINT8;
    OIIO::ImageSpec spec(width, height, channels, type);
    // The last of 2 or 4 channels is alpha: premultiplied ("associated", OIIO's
    // meaning) unless the values are to be stored as given.
    if (channels == 2 || channels == 4) spec.alpha_channel = channels - 1;
    if (unassociated) spec.attribute("oiio:UnassociatedAlpha", 1);
    if (is_float) spec.attribute("compression", "zip");  // TIFF and EXR both know it
    if (!out.open(name, spec)) {
        set_error(err, err_len, "cannot create: " + out.geterror());
        return false;
    }
    const bool wrote = out.write_image(type, pixels);
    const bool closed = out.close();
    if (!wrote || !closed) {
        set_error(err, err_len, "cannot write: " + out.geterror());
        return false;
    }
    return true;
}

}  // namespace

extern "C" int volio_oiio_write(const char* path, int width, int height, int channels, int type_code,
                                const void* pixels, char* err, std::size_t err_len) {
    try {
        auto out = OIIO::ImageOutput::create(path);
        if (!out) {
            set_error(err, err_len, "cannot write this image type: " + OIIO::geterror());
            return 1;
        }
        return write_through(*out, path, width, height, channels, type_code, pixels, err, err_len) ? 0 : 1;
    } catch (const std::exception& e) {
        set_error(err, err_len, std::string("OpenImageIO: ") + e.what());
        return 1;
    }
}

extern "C" int volio_oiio_encode(const char* format, int width, int height, int channels, int type_code,
                                 const void* pixels, unsigned char** out_bytes, std::size_t* out_len, char* err,
                                 std::size_t err_len) {
    try {
        std::vector<unsigned char> buf;
        OIIO::Filesystem::IOVecOutput proxy(buf);
        // The name only picks the writer: nothing is written to a file.
        const std::string name = std::string("volio-memory.") + format;
        auto out = OIIO::ImageOutput::create(name, &proxy);
        if (!out || !out->supports("ioproxy")) {
            set_error(err, err_len, std::string("OpenImageIO cannot write ") + format + " to memory: " + OIIO::geterror());
            return 1;
        }
        if (!write_through(*out, name, width, height, channels, type_code, pixels, err, err_len)) return 1;
        *out_len = buf.size();
        *out_bytes = static_cast<unsigned char*>(std::malloc(buf.size() ? buf.size() : 1));
        if (!*out_bytes) {
            set_error(err, err_len, "out of memory");
            return 1;
        }
        std::memcpy(*out_bytes, buf.data(), buf.size());
        return 0;
    } catch (const std::exception& e) {
        set_error(err, err_len, std::string("OpenImageIO: ") + e.what());
        return 1;
    }
}

extern "C" void volio_oiio_free(void* p) { std::free(p); }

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
