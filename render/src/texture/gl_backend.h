// The GL plugin (gl_plugin.h) seen from the renderer: loaded and its context
// opened on first use, the functions found once. When it cannot be used every
// texture-mode frame fails with the reason (Errc::unsupported: exit 7 in the
// CLI), and gl_availability() says so for `volio formats` / `--version`.
// Internal header.
#pragma once

#include <mutex>
#include <string>

#include "texture/gl_plugin.h"
#include "volio/error.h"

namespace volio::render {

struct GlBackend {
    void* gl = nullptr;  // the plugin's context
    volio_gl_caps caps{};
    decltype(&volio_gl_texture3d) texture3d = nullptr;
    decltype(&volio_gl_drop_texture) drop_texture = nullptr;
    decltype(&volio_gl_tf) tf = nullptr;
    decltype(&volio_gl_preint) preint = nullptr;
    decltype(&volio_gl_begin) begin = nullptr;
    decltype(&volio_gl_draw_brick) brick = nullptr;
    decltype(&volio_gl_finish) finish = nullptr;
    decltype(&volio_gl_warp) warp = nullptr;
    // Frames are drawn one at a time (one context per process).
    std::mutex frame_mutex;
};

// The backend, or the reason none can be had (unsupported), the same every call.
Result<GlBackend*> gl_backend();

// A failed plugin call as an Error.
Error gl_error(const char* what, const char* message);

}  // namespace volio::render
