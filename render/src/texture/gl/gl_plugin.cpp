// libvolio-gl.so: the C interface of texture/gl_plugin.h over one OSMesa
// context (core profile 3.3, the frames drawn into an RGBA32F framebuffer
// object: premultiplied float, nothing quantised to 8 bits).
#include "../gl_plugin.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "gl_state.h"

#define VOLIO_GL_EXPORT extern "C" __attribute__((visibility("default")))

namespace volio::gl {

namespace {

void set_error(char* err, std::size_t len, const std::string& msg) {
    if (!err || len == 0) return;
    std::snprintf(err, len, "%s", msg.c_str());
}

int fail(char* err, std::size_t len, const std::string& msg) {
    set_error(err, len, msg);
    return 1;
}

// The GL errors raised since the last check, as text ("" when none).
std::string gl_errors(const char* what) {
    std::string s;
    for (GLenum e = glGetError(); e != GL_NO_ERROR; e = glGetError()) {
        char b[32];
        std::snprintf(b, sizeof b, "0x%04x", e);
        s += s.empty() ? std::string(what) + ": GL error " + b : std::string(", ") + b;
    }
    return s;
}

int check(const char* what, char* err, std::size_t len) {
    const std::string e = gl_errors(what);
    return e.empty() ? 0 : fail(err, len, e);
}

bool make_current(State& s) {
    if (OSMesaGetCurrentContext() == s.context) return true;
    return OSMesaMakeCurrent(s.context, s.dummy, GL_UNSIGNED_BYTE, 4, 4);
}

State* open_state(std::string& why) {
    // Mesa 22.3's OSMesa dereferences a null screen when GALLIUM_DRIVER names
    // a driver it lacks: refuse those before it crashes.
    if (const char* drv = std::getenv("GALLIUM_DRIVER"); drv && *drv) {
        const std::string d = drv;
        if (d != "llvmpipe" && d != "softpipe") {
            why = "GALLIUM_DRIVER=" + d + " is not a driver of this OSMesa (llvmpipe, softpipe)";
            return nullptr;
        }
    }
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    auto* s = new State;
    s->context = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!s->context) {
        why = "OSMesa could not create an OpenGL 3.3 core-profile context";
        delete s;
        return nullptr;
    }
    if (!make_current(*s)) {
        why = "OSMesa could not make its context current";
        OSMesaDestroyContext(s->context);
        delete s;
        return nullptr;
    }
    glGenVertexArrays(1, &s->warp_vao);  // the warp's triangle needs no attributes
    glGenVertexArrays(1, &s->vao);  // the core profile draws nothing without one
    glBindVertexArray(s->vao);
    glGenBuffers(1, &s->vbo);
    glBindBuffer(GL_ARRAY_BUFFER, s->vbo);
    const GLsizei stride = 5 * sizeof(float);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
    glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
    glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(4 * sizeof(float)));
    for (int a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    why = gl_errors("setting up the context");
    if (!why.empty()) {
        OSMesaDestroyContext(s->context);
        delete s;
        return nullptr;
    }
    return s;
}

// A program, compiled by the first frame that needs it (llvmpipe takes a
// while per program; --version and formats only ask for a context).
int ensure_program(State& s, int which, char* err, std::size_t len) {
    GLuint& p = which < 0 ? s.warp_program : s.programs[which];
    if (p) return 0;
    std::string why;
    p = which < 0 ? build_warp_program(why) : build_slice_program(which, why);
    return p ? 0 : fail(err, len, why);
}

std::mutex& state_mutex() {
    static std::mutex m;
    return m;
}

// The process's context, made once (never destroyed: it lives until exit).
State* the_state(std::string& why) {
    static State* state = nullptr;
    static std::string failure;
    static bool tried = false;
    if (!tried) {
        tried = true;
        state = open_state(failure);
    }
    why = failure;
    if (state && !make_current(*state)) {
        why = "OSMesa could not make its context current";
        return nullptr;
    }
    return state;
}

GLuint make_texture(GLenum target, GLuint& name, GLint filter, GLint wrap) {
    if (!name) glGenTextures(1, &name);
    glBindTexture(target, name);
    glTexParameteri(target, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(target, GL_TEXTURE_MAG_FILTER, filter);
    glTexParameteri(target, GL_TEXTURE_WRAP_S, wrap);
    glTexParameteri(target, GL_TEXTURE_WRAP_T, wrap);
    glTexParameteri(target, GL_TEXTURE_WRAP_R, wrap);
    return name;
}

int ensure_target(State& s, int w, int h, char* err, std::size_t len) {
    if (s.fbo && s.fbo_w == w && s.fbo_h == h) return 0;
    if (!s.fbo) glGenFramebuffers(1, &s.fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, s.fbo);
    make_texture(GL_TEXTURE_2D, s.colour, GL_NEAREST, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, nullptr);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, s.colour, 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        s.fbo_w = s.fbo_h = 0;
        gl_errors("");
        return fail(err, len, "no " + std::to_string(w) + "x" + std::to_string(h) + " float framebuffer");
    }
    s.fbo_w = w;
    s.fbo_h = h;
    return check("making the framebuffer", err, len);
}

GLint loc(GLuint p, const char* name) { return glGetUniformLocation(p, name); }

void read_back(State& s, float* rgba) {
    // GL's row 0 is at the bottom; the image's at the top.
    const std::size_t row = static_cast<std::size_t>(s.width) * 4;
    std::vector<float> tmp(row * s.height);
    glReadPixels(0, 0, s.width, s.height, GL_RGBA, GL_FLOAT, tmp.data());
    for (int y = 0; y < s.height; ++y)
        std::memcpy(rgba + row * (s.height - 1 - y), tmp.data() + row * y, row * sizeof(float));
}

}  // namespace

}  // namespace volio::gl

using volio::gl::State;

VOLIO_GL_EXPORT void* volio_gl_open(volio_gl_caps* caps, char* err, std::size_t err_len) {
    std::lock_guard lock(volio::gl::state_mutex());
    std::string why;
    State* s = volio::gl::the_state(why);
    if (!s) {
        volio::gl::set_error(err, err_len, why);
        return nullptr;
    }
    if (caps) {
        *caps = {};
        glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &caps->max_3d_texture);
        GLint dims[2] = {0, 0}, rb = 0;
        glGetIntegerv(GL_MAX_VIEWPORT_DIMS, dims);
        glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &rb);
        caps->max_viewport = std::min({dims[0], dims[1], rb});
        std::snprintf(caps->renderer, sizeof caps->renderer, "%s",
                      reinterpret_cast<const char*>(glGetString(GL_RENDERER)));
        std::snprintf(caps->version, sizeof caps->version, "%s",
                      reinterpret_cast<const char*>(glGetString(GL_VERSION)));
    }
    return s;
}

VOLIO_GL_EXPORT int volio_gl_texture3d(void* gl, int slot, const int dims[3], int channels, int type,
                                       const void* data, char* err, std::size_t err_len) {
    std::lock_guard lock(volio::gl::state_mutex());
    auto& s = *static_cast<State*>(gl);
    if (!volio::gl::make_current(s)) return volio::gl::fail(err, err_len, "cannot make the context current");
    if (channels != 1 && channels != 4) return volio::gl::fail(err, err_len, "a 3-D texture has 1 or 4 channels");
    static const GLint internal[3][2] = {{GL_R8, GL_RGBA8}, {GL_R16, GL_RGBA16}, {GL_R32F, GL_RGBA32F}};
    static const GLenum types[3] = {GL_UNSIGNED_BYTE, GL_UNSIGNED_SHORT, GL_FLOAT};
    if (type < 0 || type > 2) return volio::gl::fail(err, err_len, "unknown texture type");
    GLuint& name = s.textures[slot];
    glActiveTexture(GL_TEXTURE0);
    volio::gl::make_texture(GL_TEXTURE_3D, name, GL_LINEAR, GL_CLAMP_TO_EDGE);
    glTexImage3D(GL_TEXTURE_3D, 0, internal[type][channels == 4], dims[0], dims[1], dims[2], 0,
                 channels == 4 ? GL_RGBA : GL_RED, types[type], data);
    const std::string e = volio::gl::gl_errors("uploading a 3-D texture");
    if (!e.empty()) {
        glDeleteTextures(1, &name);
        s.textures.erase(slot);
        return volio::gl::fail(err, err_len,
                               e + " (" + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
                                   std::to_string(dims[2]) + ", " + std::to_string(channels) + " channel(s))");
    }
    return 0;
}

VOLIO_GL_EXPORT void volio_gl_drop_texture(void* gl, int slot) {
    std::lock_guard lock(volio::gl::state_mutex());
    auto& s = *static_cast<State*>(gl);
    auto it = s.textures.find(slot);
    if (it == s.textures.end() || !volio::gl::make_current(s)) return;
    glDeleteTextures(1, &it->second);
    s.textures.erase(it);
}

VOLIO_GL_EXPORT int volio_gl_tf(void* gl, int n, const float* rgba, char* err, std::size_t err_len) {
    std::lock_guard lock(volio::gl::state_mutex());
    auto& s = *static_cast<State*>(gl);
    if (!volio::gl::make_current(s)) return volio::gl::fail(err, err_len, "cannot make the context current");
    glActiveTexture(GL_TEXTURE1);
    volio::gl::make_texture(GL_TEXTURE_1D, s.tf, GL_LINEAR, GL_CLAMP_TO_EDGE);
    glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, n, 0, GL_RGBA, GL_FLOAT, rgba);
    s.tf_n = n;
    return volio::gl::check("uploading the transfer function", err, err_len);
}

VOLIO_GL_EXPORT int volio_gl_preint(void* gl, int n, const float* front, const float* back, int bilinear,
                                    char* err, std::size_t err_len) {
    std::lock_guard lock(volio::gl::state_mutex());
    auto& s = *static_cast<State*>(gl);
    if (!volio::gl::make_current(s)) return volio::gl::fail(err, err_len, "cannot make the context current");
    glActiveTexture(GL_TEXTURE2);
    volio::gl::make_texture(GL_TEXTURE_2D, s.preint_front, bilinear ? GL_LINEAR : GL_NEAREST, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, n, n, 0, GL_RGBA, GL_FLOAT, front);
    glActiveTexture(GL_TEXTURE3);
    volio::gl::make_texture(GL_TEXTURE_2D, s.preint_back, bilinear ? GL_LINEAR : GL_NEAREST, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, n, n, 0, GL_RGBA, GL_FLOAT, back);
    s.preint_n = n;
    return volio::gl::check("uploading the pre-integration table", err, err_len);
}

namespace {

// The uniforms of a frame, for one program.
void set_frame_uniforms(GLuint p, const volio_gl_frame& f, const State& s) {
    using volio::gl::loc;
    glUseProgram(p);
    glUniformMatrix4fv(loc(p, "u_mvp"), 1, GL_FALSE, f.mvp);
    glUniform1i(loc(p, "u_vol"), 0);
    glUniform1i(loc(p, "u_tf"), 1);
    glUniform1i(loc(p, "u_pf"), 2);
    glUniform1i(loc(p, "u_pb"), 3);
    glUniform2f(loc(p, "u_size"), static_cast<float>(f.width), static_cast<float>(f.height));
    glUniform1i(loc(p, "u_persp"), f.perspective);
    glUniform1i(loc(p, "u_clip"), f.clip);
    glUniform1i(loc(p, "u_colour"), f.colour);
    glUniform3fv(loc(p, "u_eye"), 1, f.eye);
    glUniform3fv(loc(p, "u_d"), 1, f.d);
    glUniform3fv(loc(p, "u_r"), 1, f.r);
    glUniform3fv(loc(p, "u_u"), 1, f.u);
    glUniform1f(loc(p, "u_scale"), f.scale);
    glUniform1f(loc(p, "u_aspect"), f.aspect);
    glUniform1f(loc(p, "u_tan"), f.tan_half);
    glUniform3fv(loc(p, "u_lo"), 1, f.box_lo);
    glUniform3fv(loc(p, "u_hi"), 1, f.box_hi);
    glUniform4fv(loc(p, "u_plane"), 1, f.clip_plane);
    glUniform1f(loc(p, "u_delta"), f.delta);
    glUniform1f(loc(p, "u_d0"), f.d0);
    glUniform1f(loc(p, "u_raw_scale"), f.raw_scale);
    glUniform1f(loc(p, "u_raw_off"), f.raw_offset);
    glUniform1f(loc(p, "u_tf_n"), static_cast<float>(s.tf_n));
    glUniform1f(loc(p, "u_pi_n"), static_cast<float>(s.preint_n));
}

void set_brick_uniforms(GLuint p, const volio_gl_brick& b) {
    using volio::gl::loc;
    glUseProgram(p);
    glUniform3fv(loc(p, "u_own_lo"), 1, b.own_lo);
    glUniform3fv(loc(p, "u_own_hi"), 1, b.own_hi);
    glUniform3fv(loc(p, "u_tscale"), 1, b.tex_scale);
    glUniform3fv(loc(p, "u_toff"), 1, b.tex_offset);
}

}  // namespace

VOLIO_GL_EXPORT int volio_gl_begin(void* gl, const volio_gl_frame* frame, char* err, std::size_t err_len) {
    std::lock_guard lock(volio::gl::state_mutex());
    auto& s = *static_cast<State*>(gl);
    if (!volio::gl::make_current(s)) return volio::gl::fail(err, err_len, "cannot make the context current");
    if (frame->kind < VOLIO_GL_POST || frame->kind > VOLIO_GL_MIP)
        return volio::gl::fail(err, err_len, "unknown frame kind");
    if (volio::gl::ensure_program(s, frame->kind, err, err_len)) return 1;
    if (frame->clip && volio::gl::ensure_program(s, volio::gl::kProgramFace, err, err_len)) return 1;
    if (volio::gl::ensure_target(s, frame->width, frame->height, err, err_len)) return 1;
    s.kind = frame->kind;
    s.width = frame->width;
    s.height = frame->height;
    s.clip = frame->clip != 0;
    glBindFramebuffer(GL_FRAMEBUFFER, s.fbo);
    glViewport(0, 0, s.width, s.height);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    if (s.kind == VOLIO_GL_MIP)
        glClearColor(-1, 0, 0, 0);  // no sample yet
    else
        glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    set_frame_uniforms(s.programs[s.kind], *frame, s);
    if (s.clip) set_frame_uniforms(s.programs[volio::gl::kProgramFace], *frame, s);
    return volio::gl::check("starting a frame", err, err_len);
}

VOLIO_GL_EXPORT int volio_gl_draw_brick(void* gl, const volio_gl_brick* b, char* err, std::size_t err_len) {
    std::lock_guard lock(volio::gl::state_mutex());
    auto& s = *static_cast<State*>(gl);
    if (!volio::gl::make_current(s)) return volio::gl::fail(err, err_len, "cannot make the context current");
    auto it = s.textures.find(b->slot);
    if (it == s.textures.end()) return volio::gl::fail(err, err_len, "no texture in the brick's slot");
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, it->second);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_1D, s.tf);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, s.preint_front);
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, s.preint_back);
    glBindVertexArray(s.vao);
    glBindBuffer(GL_ARRAY_BUFFER, s.vbo);
    if (b->vertex_count > 0) {
        const GLuint p = s.programs[s.kind];
        set_brick_uniforms(p, *b);
        glEnable(GL_BLEND);
        if (s.kind == VOLIO_GL_MIP) {
            glBlendEquation(GL_MAX);
        } else {
            glBlendEquation(GL_FUNC_ADD);
            glBlendFunc(GL_ONE_MINUS_DST_ALPHA, GL_ONE);  // front to back: "under"
        }
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(b->vertex_count) * 5 * sizeof(float), b->vertices,
                     GL_STREAM_DRAW);
        glDrawArrays(GL_TRIANGLES, 0, b->vertex_count);
    }
    if (s.clip && b->face_vertex_count > 0) {
        // After the brick's slices: in front of the face the ray is on the removed side.
        const GLuint p = s.programs[volio::gl::kProgramFace];
        set_brick_uniforms(p, *b);
        glDisable(GL_BLEND);
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(b->face_vertex_count) * 5 * sizeof(float),
                     b->face_vertices, GL_STREAM_DRAW);
        glDrawArrays(GL_TRIANGLES, 0, b->face_vertex_count);
    }
    return volio::gl::check("drawing a brick", err, err_len);
}

VOLIO_GL_EXPORT int volio_gl_finish(void* gl, float* rgba, char* err, std::size_t err_len) {
    std::lock_guard lock(volio::gl::state_mutex());
    auto& s = *static_cast<State*>(gl);
    if (!volio::gl::make_current(s)) return volio::gl::fail(err, err_len, "cannot make the context current");
    glBindFramebuffer(GL_FRAMEBUFFER, s.fbo);
    volio::gl::read_back(s, rgba);
    return volio::gl::check("reading the frame back", err, err_len);
}

VOLIO_GL_EXPORT int volio_gl_warp(void* gl, int iw, int ih, const float* intermediate, const double m[9], int width,
                                  int height, float* out, char* err, std::size_t err_len) {
    std::lock_guard lock(volio::gl::state_mutex());
    auto& s = *static_cast<State*>(gl);
    if (!volio::gl::make_current(s)) return volio::gl::fail(err, err_len, "cannot make the context current");
    if (volio::gl::ensure_program(s, -1, err, err_len)) return 1;
    if (volio::gl::ensure_target(s, width, height, err, err_len)) return 1;
    s.width = width;
    s.height = height;
    glBindFramebuffer(GL_FRAMEBUFFER, s.fbo);
    glViewport(0, 0, width, height);
    glDisable(GL_BLEND);
    glActiveTexture(GL_TEXTURE4);
    volio::gl::make_texture(GL_TEXTURE_2D, s.warp_source, GL_LINEAR, GL_CLAMP_TO_BORDER);
    const float border[4] = {0, 0, 0, 0};
    glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, iw, ih, 0, GL_RGBA, GL_FLOAT, intermediate);
    const GLuint p = s.warp_program;
    glUseProgram(p);
    glUniform1i(volio::gl::loc(p, "u_src"), 4);
    glUniform2f(volio::gl::loc(p, "u_src_size"), static_cast<float>(iw), static_cast<float>(ih));
    glUniform1f(volio::gl::loc(p, "u_height"), static_cast<float>(height));
    float mf[9];
    for (int i = 0; i < 9; ++i) mf[i] = static_cast<float>(m[i]);
    glUniformMatrix3fv(volio::gl::loc(p, "u_m"), 1, GL_FALSE, mf);
    glBindVertexArray(s.warp_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    volio::gl::read_back(s, out);
    return volio::gl::check("warping", err, err_len);
}
