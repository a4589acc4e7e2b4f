// The texture modes: the bricks uploaded once per frame and channel (kept
// between frames within the texture budget), the transfer function (and the
// pre-integration table) as textures, the camera as GLM matrices, the slices
// per brick front to back; the plugin draws and reads back.
#include "texture/texture_mode.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "common/cut_face.h"
#include "common/view.h"
#include "texture/bricks.h"
#include "texture/gl_backend.h"
#include "texture/slices.h"

namespace volio::render {

namespace {

constexpr std::uint64_t kDefaultTextureBudget = std::uint64_t{1} << 30;
constexpr float kBig = 1e30f;

// Slots of the process's context: each renderer's own range.
int new_slot_base() {
    static std::atomic<int> next{0};
    return (next++ % 32768) * 65536;
}

// The bricks of one frame and channel and where they live in the context.
struct TextureState final : ModeState {
    GlBackend* gl = nullptr;
    const void* data = nullptr;  // the frame's voxels, frame, channel: what the textures hold
    std::uint64_t frame = 0;
    unsigned channel = 0;
    int max_side = 0;
    std::uint64_t budget = 0;
    TexelFormat format;
    BrickGrid grid;
    bool resident = false;  // every brick kept in its slot; else one slot, uploaded per brick
    int slot_base = new_slot_base();
    std::vector<int> uploaded;  // the slots holding textures
    std::vector<std::byte> texels;

    ~TextureState() override {
        for (int s : uploaded) gl->drop_texture(gl->gl, s);
    }
    bool fits(const Volume& v, const Options& o, int side, std::uint64_t b) const {
        return data == v.frames[o.frame].data() && frame == o.frame && channel == o.channel && max_side == side &&
               budget == b;
    }
};

Status upload(TextureState& ts, const Volume& v, const Field& f, int brick, int slot) {
    const Brick& b = ts.grid.bricks[static_cast<std::size_t>(brick)];
    brick_texels(v, f, ts.format, b, ts.texels);
    const auto d = b.dims();
    char err[512] = {};
    if (ts.gl->texture3d(ts.gl->gl, slot, d.data(), ts.format.channels, ts.format.type, ts.texels.data(), err,
                         sizeof err))
        return gl_error("3-D texture", err);
    if (std::find(ts.uploaded.begin(), ts.uploaded.end(), slot) == ts.uploaded.end()) ts.uploaded.push_back(slot);
    return Status::success();
}

Result<TextureState*> textures_for(const Volume& v, const Options& o, SliceStacks& st, GlBackend& gl) {
    const int limit = std::max(2, gl.caps.max_3d_texture);
    const int side = o.texture_brick > 0 ? std::clamp(o.texture_brick, 2, limit) : limit;
    const std::uint64_t budget = o.texture_budget ? o.texture_budget : kDefaultTextureBudget;
    auto* ts = dynamic_cast<TextureState*>(st.mode_state().get());
    if (ts && ts->fits(v, o, side, budget)) return ts;
    st.mode_state().reset();
    auto fresh = std::make_unique<TextureState>();
    ts = fresh.get();
    ts->gl = &gl;
    ts->data = v.frames[o.frame].data();
    ts->frame = o.frame;
    ts->channel = o.channel;
    ts->max_side = side;
    ts->budget = budget;
    const Field& f = st.field();
    ts->format = texel_format(v, f);
    ts->grid = make_bricks(f.n, side, ts->format.bytes_per_voxel(), budget);
    if (ts->grid.bricks.size() > 65536)
        return make_error(Errc::limit_exceeded, "", std::nullopt,
                          "the texture modes would cut this volume into more than 65536 bricks");
    const std::uint64_t total = ts->grid.max_brick_bytes * ts->grid.bricks.size();
    ts->resident = total <= budget;
    st.mode_state() = std::move(fresh);
    if (ts->resident) {
        const Field& fv = ts->format.needs_values ? st.values() : f;
        for (std::size_t i = 0; i < ts->grid.bricks.size(); ++i)
            if (Status s = upload(*ts, v, fv, static_cast<int>(i), ts->slot_base + static_cast<int>(i)); !s) {
                st.mode_state().reset();
                return s.error();
            }
    }
    return ts;
}

void copy3(float* dst, const V3& v) {
    for (int a = 0; a < 3; ++a) dst[a] = static_cast<float>(v[a]);
}

Status upload_tables(GlBackend& gl, const Options& o, SliceStacks& st, int kind) {
    char err[512] = {};
    const TfTable& tf = st.classify_table();
    if (gl.tf(gl.gl, tf.n, tf.rgba.data(), err, sizeof err)) return gl_error("transfer function", err);
    if (kind != VOLIO_GL_PREINT) return Status::success();
    const PreintTable& t = st.preint(o.preint_table_size);
    const std::size_t cells = static_cast<std::size_t>(t.n) * t.n;
    std::vector<float> front(4 * cells), back(4 * cells);
    for (std::size_t e = 0; e < cells; ++e) {
        for (int c = 0; c < 3; ++c) {
            front[4 * e + c] = t.colour[6 * e + c];
            back[4 * e + c] = t.colour[6 * e + 3 + c];
        }
        front[4 * e + 3] = t.tau[2 * e];
        back[4 * e + 3] = t.tau[2 * e + 1];
    }
    if (gl.preint(gl.gl, t.n, front.data(), back.data(), o.preint_bilinear, err, sizeof err))
        return gl_error("pre-integration table", err);
    return Status::success();
}

Result<Image> draw_slices(const Volume& v, const Options& o, SliceStacks& st, int kind) {
    auto backend = gl_backend();
    if (!backend) return backend.take_error();
    GlBackend& gl = **backend;
    if (o.width > gl.caps.max_viewport || o.height > gl.caps.max_viewport)
        return make_error(Errc::unsupported, "", std::nullopt,
                          "GL rendering draws images up to " + std::to_string(gl.caps.max_viewport) + " pixels a side");
    std::lock_guard lock(gl.frame_mutex);
    auto tsr = textures_for(v, o, st, gl);
    if (!tsr) return tsr.take_error();
    TextureState& ts = **tsr;
    const Field& f = ts.format.needs_values ? st.values() : st.field();
    if (Status s = upload_tables(gl, o, st, kind); !s) return s.error();

    const View view = make_view(o.camera, o.width, o.height, f);
    V3 lo, hi;
    drawn_box(f, o, lo, hi);
    Image img;
    img.width = o.width;
    img.height = o.height;
    img.rgba = st.take_image(static_cast<std::size_t>(o.width) * o.height * 4);
    if (o.stats) o.stats->bricks = ts.grid.bricks.size();
    if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]) return img;  // the probe misses the volume

    // Slices one d0 / quality apart.
    const double quality = o.quality > 0 ? o.quality : 1.0;
    const double delta = f.d0 / quality;
    double radius = 0;
    for (int m = 0; m < 8; ++m) {
        const V3 p{(m & 1) ? hi[0] : lo[0], (m & 2) ? hi[1] : lo[1], (m & 4) ? hi[2] : lo[2]};
        radius = std::max(radius, std::sqrt(dot(p, p)));
    }
    const double near = std::max(1e-6, 1e-4 * (radius + std::abs(view.D)));
    const SliceSet slices = make_slices(view, lo, hi, delta, near);
    if (o.stats) o.stats->slices = static_cast<std::uint64_t>(slices.count());
    if (slices.count() == 0) return img;  // behind the eye

    // The camera (spec/render.md §1) as GLM matrices; the fragments rebuild their rays from the same axes.
    const glm::dvec3 d(view.d[0], view.d[1], view.d[2]), up(view.u[0], view.u[1], view.u[2]);
    const double aspect = static_cast<double>(o.width) / o.height;
    const double reach = radius + slices.margin + 2 * delta + 1;
    glm::dmat4 proj, look;
    if (view.perspective) {
        const glm::dvec3 eye = view.D * d;
        look = glm::lookAt(eye, eye - d, up);
        const double far = std::abs(view.D) + reach;
        proj = glm::perspective(o.camera.fov_deg * M_PI / 180, aspect, near, far);
    } else {
        const glm::dvec3 eye = reach * d;
        look = glm::lookAt(eye, glm::dvec3(0), up);
        proj = glm::ortho(-view.S * aspect, view.S * aspect, -view.S, view.S, 0.0, 2 * reach);
    }
    const glm::mat4 mvp(proj * look);

    volio_gl_frame fr{};
    fr.width = o.width;
    fr.height = o.height;
    fr.kind = kind;
    std::copy_n(glm::value_ptr(mvp), 16, fr.mvp);
    fr.perspective = view.perspective;
    copy3(fr.eye, view.eye());
    copy3(fr.d, view.d);
    copy3(fr.r, view.r);
    copy3(fr.u, view.u);
    fr.scale = static_cast<float>(view.S);
    fr.aspect = static_cast<float>(aspect);
    fr.tan_half = static_cast<float>(view.tan_half);
    copy3(fr.box_lo, lo);
    copy3(fr.box_hi, hi);
    fr.clip = o.clip.has_value();
    if (o.clip) {
        copy3(fr.clip_plane, o.clip->normal);
        fr.clip_plane[3] = static_cast<float>(o.clip->offset);
    }
    fr.delta = static_cast<float>(delta);
    fr.d0 = static_cast<float>(f.d0);
    fr.colour = ts.format.channels == 4;
    fr.raw_scale = static_cast<float>(ts.format.raw_scale);
    fr.raw_offset = static_cast<float>(ts.format.raw_offset);
    char err[512] = {};
    if (gl.begin(gl.gl, &fr, err, sizeof err)) return gl_error("starting the frame", err);

    const bool face = o.clip && o.clip->opaque && kind != VOLIO_GL_MIP;
    V3 eye_voxel{};
    for (int a = 0; a < 3; ++a) eye_voxel[a] = f.voxel(a, view.eye()[a]);
    std::vector<float> tris, face_tris;
    for (int bi : brick_order(ts.grid, view, eye_voxel)) {
        const Brick& b = ts.grid.bricks[static_cast<std::size_t>(bi)];
        V3 blo, bhi;
        bool empty = false;
        for (int a = 0; a < 3; ++a) {
            blo[a] = std::max(lo[a], f.world(a, b.lo[a]));
            bhi[a] = std::min(hi[a], f.world(a, b.hi[a]));
            empty = empty || blo[a] > bhi[a];
        }
        if (empty) continue;
        tris.clear();
        slice_triangles(view, slices, blo, bhi, tris);
        face_tris.clear();
        if (face) {
            const V3 m{delta, delta, delta};
            plane_in_box(o.clip->normal, o.clip->offset, blo - m, bhi + m, 0, 0, face_tris);
        }
        if (tris.empty() && face_tris.empty()) continue;
        volio_gl_brick br{};
        br.slot = ts.resident ? ts.slot_base + bi : ts.slot_base;
        if (!ts.resident)
            if (Status s = upload(ts, v, f, bi, br.slot); !s) return s.error();
        const auto dims = b.dims();
        for (int a = 0; a < 3; ++a) {
            br.own_lo[a] = b.index[a] == 0 ? -kBig : static_cast<float>(f.world(a, b.lo[a]));
            br.own_hi[a] = b.index[a] == ts.grid.count[a] - 1 ? kBig : static_cast<float>(f.world(a, b.hi[a]));
            // tex = (voxel - lo + 1/2) / dims, voxel = x / s + (n - 1) / 2
            br.tex_scale[a] = static_cast<float>(1.0 / (f.s[a] * dims[a]));
            br.tex_offset[a] = static_cast<float>(((f.n[a] - 1) * 0.5 - b.lo[a] + 0.5) / dims[a]);
        }
        br.vertices = tris.data();
        br.vertex_count = static_cast<int>(tris.size() / 5);
        br.face_vertices = face_tris.data();
        br.face_vertex_count = static_cast<int>(face_tris.size() / 5);
        if (gl.brick(gl.gl, &br, err, sizeof err)) return gl_error("drawing a brick", err);
    }
    if (gl.finish(gl.gl, img.rgba.data(), err, sizeof err)) return gl_error("reading the frame back", err);
    if (kind == VOLIO_GL_MIP) {
        // R holds each pixel's largest t (-1: no sample), classified as every MIP is (spec/render.md 2.4).
        const TfTable& fine = st.fine_table();
        float* px = img.rgba.data();
        const std::size_t n = static_cast<std::size_t>(o.width) * o.height;
        for (std::size_t i = 0; i < n; ++i, px += 4) {
            const float best = px[0];
            px[0] = px[1] = px[2] = px[3] = 0;
            if (best >= 0) fine.classify_maximum(best, px);
        }
    }
    return img;
}

}  // namespace

Result<Image> draw_texture(const Volume& v, const Options& o, SliceStacks& st) {
    return draw_slices(v, o, st, VOLIO_GL_POST);
}
Result<Image> draw_texture_preint(const Volume& v, const Options& o, SliceStacks& st) {
    return draw_slices(v, o, st, VOLIO_GL_PREINT);
}
Result<Image> draw_texture_mip(const Volume& v, const Options& o, SliceStacks& st) {
    return draw_slices(v, o, st, VOLIO_GL_MIP);
}

Status gl_warp(const Intermediate& im, const std::array<double, 9>& m, Image& out) {
    auto backend = gl_backend();
    if (!backend) return backend.error();
    GlBackend& gl = **backend;
    if (out.width > gl.caps.max_viewport || out.height > gl.caps.max_viewport)
        return make_error(Errc::unsupported, "", std::nullopt,
                          "the GL warp draws images up to " + std::to_string(gl.caps.max_viewport) + " pixels a side");
    std::lock_guard lock(gl.frame_mutex);
    char err[512] = {};
    if (gl.warp(gl.gl, im.w, im.h, im.rgba.data(), m.data(), out.width, out.height, out.rgba.data(), err, sizeof err))
        return gl_error("warp", err);
    return Status::success();
}

}  // namespace volio::render
