// One image of a slice stack (libvolio's imagestack reader): opened with the
// one OIIO reader its extension or magic number names, never by OIIO's guess
// (it would try every reader it has on a file that fails its own).
#include <cstdio>
#include <memory>
#include <string>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "oiio_plugin.h"

namespace {

struct Handle {
    std::unique_ptr<OIIO::Filesystem::IOMemReader> proxy;
    std::unique_ptr<OIIO::ImageInput> in;
    OIIO::ImageSpec spec;  // of the first subimage, as open() found it
    int channels = 0;
};

void set_error(char* err, std::size_t len, const std::string& what) {
    if (len) std::snprintf(err, len, "%s", what.c_str());
}

// The input's error, else OIIO's global one; without trailing newlines or period.
std::string take_error(OIIO::ImageInput* in) {
    std::string e = in && in->has_error() ? in->geterror() : std::string();
    std::string g = OIIO::geterror();
    if (e.empty()) e = g;
    if (e.empty()) e = "no reason given";
    while (!e.empty() && (e.back() == '\n' || e.back() == '.')) e.pop_back();
    return e;
}

}  // namespace

extern "C" void* volio_oiio_open(const char* format, const char* path, const void* mem, std::size_t mem_len,
                                 volio_oiio_info* info, int* unsupported, char* err, std::size_t err_len) {
    *unsupported = 0;
    try {
        auto h = std::make_unique<Handle>();
        h->in = OIIO::ImageInput::create(format);
        if (!h->in) {
            *unsupported = 1;
            set_error(err, err_len, std::string("this OpenImageIO has no ") + format + " reader (" +
                                        take_error(nullptr) + ")");
            return nullptr;
        }
        std::string open_name = path ? path : "";
        if (!path) {
            if (!h->in->supports("ioproxy")) {
                *unsupported = 1;
                set_error(err, err_len, std::string("OpenImageIO reads ") + format + " from files only");
                return nullptr;
            }
            h->proxy = std::make_unique<OIIO::Filesystem::IOMemReader>(const_cast<void*>(mem), mem_len);
            h->in->set_ioproxy(h->proxy.get());
            open_name = std::string("memory.") + format;
        }
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);  // stored values (TGA, PNG would premultiply)
        OIIO::ImageSpec spec;
        if (!h->in->open(open_name, spec, config)) {
            set_error(err, err_len, std::string("not a readable ") + format + " image: " + take_error(h->in.get()));
            return nullptr;
        }
        info->width = spec.width;
        info->height = spec.height;
        info->depth = spec.depth;
        info->channels = spec.nchannels;
        info->type = spec.format == OIIO::TypeDesc::UINT8    ? VOLIO_OIIO_U8
                     : spec.format == OIIO::TypeDesc::UINT16 ? VOLIO_OIIO_U16
                                                             : VOLIO_OIIO_OTHER;
        std::snprintf(info->type_name, sizeof info->type_name, "%s", spec.format.c_str());
        h->channels = spec.nchannels;
        h->spec = spec;
        info->more_subimages = h->in->seek_subimage(1, 0) ? 1 : 0;
        if (info->more_subimages) {
            if (!h->in->seek_subimage(0, 0)) {
                set_error(err, err_len, "cannot return to the first image: " + take_error(h->in.get()));
                return nullptr;
            }
        } else if (h->in->has_error()) {
            (void)h->in->geterror();  // seeking past the last image set an error: clear it
        }
        return h.release();
    } catch (const std::exception& e) {
        set_error(err, err_len, std::string("OpenImageIO: ") + e.what());
        return nullptr;
    }
}

extern "C" int volio_oiio_read_native(void* handle, int type, void* dst, char* err, std::size_t err_len) {
    auto* h = static_cast<Handle*>(handle);
    try {
        const OIIO::TypeDesc t = type == VOLIO_OIIO_U16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
        const OIIO::ImageSpec& s = h->spec;
        // Scanlines already in the asked type and layout go straight into dst.
        // read_image() would stage them through a 64 MiB buffer of its own per
        // call (OpenImageIO 2.4's read_scanlines chunk), whatever the image's
        // size: nothing in a release build, but 100 ms of poisoning under ASan.
        const bool native = s.tile_width == 0 && s.channelformats.empty() && s.format == t;
        const bool ok = native ? h->in->read_native_scanlines(0, 0, s.y, s.y + s.height, s.z, dst)
                               : h->in->read_image(0, 0, 0, h->channels, t, dst);
        if (!ok) {
            set_error(err, err_len, "cannot decode the image: " + take_error(h->in.get()));
            return 1;
        }
        return 0;
    } catch (const std::exception& e) {
        set_error(err, err_len, std::string("OpenImageIO: ") + e.what());
        return 1;
    }
}

extern "C" void volio_oiio_close(void* handle) { delete static_cast<Handle*>(handle); }
