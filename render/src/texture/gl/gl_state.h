// The GL plugin's one context and what it keeps between calls (gl_plugin.cpp);
// the shaders' sources and their compilation (gl_shaders.cpp). Internal to
// libvolio-gl.so.
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <map>
#include <string>

namespace volio::gl {

// A linked program; 0 with the compiler's log in `why` on failure.
GLuint build_program(const char* vertex, const char* fragment, std::string& why);
// The slice programs, one per volio_gl_frame::kind, and the cut face's.
enum { kProgramPost = 0, kProgramPreint = 1, kProgramMip = 2, kProgramFace = 3, kSliceProgramCount = 4 };
GLuint build_slice_program(int which, std::string& why);
GLuint build_warp_program(std::string& why);

struct State {
    OSMesaContext context = nullptr;
    unsigned char dummy[4 * 4 * 4] = {};  // the context's own 4x4 buffer: frames draw into `fbo`
    GLuint vao = 0, vbo = 0, warp_vao = 0;
    GLuint programs[kSliceProgramCount] = {};
    GLuint warp_program = 0;
    GLuint fbo = 0, colour = 0;  // RGBA32F target
    int fbo_w = 0, fbo_h = 0;
    GLuint tf = 0, preint_front = 0, preint_back = 0, warp_source = 0;
    int tf_n = 0, preint_n = 0;
    std::map<int, GLuint> textures;  // 3-D textures by slot
    // The frame being drawn (volio_gl_begin .. volio_gl_finish).
    int kind = 0, width = 0, height = 0;
    bool clip = false;
};

}  // namespace volio::gl
