// The C entry points of the GL plugin (libvolio-gl.so, built from
// render/src/texture/gl/). The renderer never links OpenGL: the plugin links
// OSMesa alone (offscreen, Mesa's llvmpipe on the CPU) and is opened the first
// time a frame needs GL (libvolio/src/io/plugin.h). Everything the renderer
// knows (the camera, the slices, the bricks, the tables) is computed on this
// side of the boundary; the plugin holds the context, the shaders and the
// textures, draws and reads back. A C interface, as the OpenImageIO plugin's.
//
// Every function returns 0 on success, else 1 with a NUL-terminated message in
// `err` (at most err_len bytes). One context per process, behind a mutex: the
// calls of one frame (begin ... finish) must come from one thread, and the
// caller serialises frames (texture/gl_backend.cpp).
#pragma once

#include <cstddef>

extern "C" {

enum { VOLIO_GL_U8 = 0, VOLIO_GL_U16 = 1, VOLIO_GL_F32 = 2 };
// What a frame composites: post-classified slices, pre-integrated slabs, the
// maximum of the scalar (MIP; the caller classifies the maxima).
enum { VOLIO_GL_POST = 0, VOLIO_GL_PREINT = 1, VOLIO_GL_MIP = 2 };

struct volio_gl_caps {
    int max_3d_texture;  // GL_MAX_3D_TEXTURE_SIZE
    int max_viewport;    // the largest image side (GL_MAX_VIEWPORT_DIMS, GL_MAX_RENDERBUFFER_SIZE)
    char renderer[128];  // GL_RENDERER
    char version[128];   // GL_VERSION
};

// Opens the process's context (the first call; later ones return it) and
// fills `caps`. Null with the reason in `err` when no context can be made.
void* volio_gl_open(volio_gl_caps* caps, char* err, std::size_t err_len);

// A 3-D texture into `slot` (any number), replacing what it held: dims x, y, z;
// 1 or 4 channels interleaved, x fastest; VOLIO_GL_U8 / _U16 (normalised) or
// _F32. Linear filtering, clamped to the edge texels' centres.
int volio_gl_texture3d(void* gl, int slot, const int dims[3], int channels, int type, const void* data,
                       char* err, std::size_t err_len);
// Frees the 3-D texture of `slot`.
void volio_gl_drop_texture(void* gl, int slot);
// The transfer function: n RGBA entries over t in [0, 1] (colour not
// premultiplied, opacity per d0), linear between entries.
int volio_gl_tf(void* gl, int n, const float* rgba, char* err, std::size_t err_len);
// The pre-integration table (shearwarp/preint_table.cpp): n x n entries over
// (front, back) scalars, front the row; `front` / `back` hold per entry the
// mean colour (RGB) and mean extinction per d0 of the segment's front and back half;
// looked up bilinear, else nearest.
int volio_gl_preint(void* gl, int n, const float* front, const float* back, int bilinear, char* err,
                    std::size_t err_len);

// One frame's camera and what every slice shares (world mm).
struct volio_gl_frame {
    int width, height;
    int kind;            // VOLIO_GL_POST, _PREINT, _MIP
    float mvp[16];       // world -> clip, column-major (GLM's layout)
    int perspective;
    float eye[3];        // perspective: the eye
    float d[3], r[3], u[3];  // origin -> eye, image right, image up (unit)
    float scale;         // orthographic half-height
    float aspect;        // width / height
    float tan_half;      // perspective: tan(fov / 2)
    float box_lo[3], box_hi[3];  // the drawn box (the voxel centres cut to the probe)
    int clip;            // the clip plane: dot(clip_plane.xyz, x) > clip_plane.w is removed
    float clip_plane[4];
    float delta;         // slice distance along -d
    float d0;            // the TF's opacity unit length
    int colour;          // the texture holds the data colour (RGB) and t (A)
    float raw_scale, raw_offset;  // texel value -> t (clamped to [0, 1])
};
int volio_gl_begin(void* gl, const volio_gl_frame* frame, char* err, std::size_t err_len);

// One brick: its texture, the part of space it owns (world mm: a sample there
// reads this brick; +-inf at the volume's faces), world -> texture coordinates
// (tex = x * tex_scale + tex_offset), and its slices as triangles of five
// floats per vertex (x, y, z, the slice's depth along -d, 1 for the slice
// nearest the eye else 0), front to back. Bricks come front to back.
struct volio_gl_brick {
    int slot;
    float own_lo[3], own_hi[3];
    float tex_scale[3], tex_offset[3];
    const float* vertices;
    int vertex_count;
    // The clip plane's opaque cut face inside this brick: triangles of the
    // plane cut to the brick (five floats per vertex as above; 0: none).
    const float* face_vertices;
    int face_vertex_count;
};
int volio_gl_draw_brick(void* gl, const volio_gl_brick* brick, char* err, std::size_t err_len);

// Reads the frame back: width * height premultiplied RGBA floats, row 0 at the
// top (MIP: the largest t in R, -1 where no sample fell; G, B, A zero).
int volio_gl_finish(void* gl, float* rgba, char* err, std::size_t err_len);

// The shear-warp's 2-D warp as one textured quad: out(c, r) = the bilinear
// sample of the intermediate image (iw x ih premultiplied RGBA, pixel centres
// on integers, transparent outside) at (m0 c + m1 r + m2, m3 c + m4 r + m5) /
// (m6 c + m7 r + m8); out is width x height RGBA, row 0 at the top.
int volio_gl_warp(void* gl, int iw, int ih, const float* intermediate, const double m[9], int width, int height,
                  float* out, char* err, std::size_t err_len);

}  // extern "C"
