#include "texture/gl_backend.h"

#include <string>

#include "io/plugin.h"
#include "volio/render_modes.h"

namespace volio::render {

namespace {

struct Loaded {
    GlBackend backend;
    std::string failure;  // empty: usable
};

template <class Fn>
bool find(Fn& fn, const char* name, std::string& why) {
    fn = reinterpret_cast<Fn>(plugin::symbol("gl", name, why));
    return fn != nullptr;
}

Loaded* load() {
    auto* l = new Loaded;  // kept until exit, as the plugin and its context
    std::string why;
    decltype(&volio_gl_open) open = nullptr;
    GlBackend& b = l->backend;
    if (!find(open, "volio_gl_open", why) || !find(b.texture3d, "volio_gl_texture3d", why) ||
        !find(b.drop_texture, "volio_gl_drop_texture", why) || !find(b.tf, "volio_gl_tf", why) ||
        !find(b.preint, "volio_gl_preint", why) || !find(b.begin, "volio_gl_begin", why) ||
        !find(b.brick, "volio_gl_draw_brick", why) || !find(b.finish, "volio_gl_finish", why) ||
        !find(b.warp, "volio_gl_warp", why)) {
        l->failure = why;
        return l;
    }
    char err[512] = {};
    b.gl = open(&b.caps, err, sizeof err);
    if (!b.gl) l->failure = err[0] ? err : "no OpenGL context";
    return l;
}

const Loaded& loaded() {
    static const Loaded* l = load();
    return *l;
}

}  // namespace

Result<GlBackend*> gl_backend() {
    const Loaded& l = loaded();
    if (!l.failure.empty())
        return make_error(Errc::unsupported, "", std::nullopt, "GL rendering is unavailable: " + l.failure);
    return const_cast<GlBackend*>(&l.backend);
}

Error gl_error(const char* what, const char* message) {
    return make_error(Errc::unsupported, "", std::nullopt,
                      std::string("GL rendering failed (") + what + "): " + (message[0] ? message : "no reason given"));
}

GlAvailability gl_availability() {
    const Loaded& l = loaded();
    if (!l.failure.empty()) return {false, l.failure};
    return {true, std::string(l.backend.caps.renderer) + ", OpenGL " + l.backend.caps.version};
}

}  // namespace volio::render
