// The GLSL of the texture renderer. The slices are geometry only: they say
// which pixels a slice covers. Each fragment rebuilds its pixel's ray from the
// camera (spec/render.md §1), so that the sample, the segment it stands for
// and the opacity correction are those of the real ray, in perspective too,
// and the box, the probe and the clip plane cut every ray exactly (a slice
// near a face counts only for its part inside).
#include <string>
#include <vector>

#include "gl_state.h"

namespace volio::gl {

namespace {

const char* kSliceVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in float a_depth;
layout(location = 2) in float a_first;
uniform mat4 u_mvp;
flat out float v_depth;
flat out float v_first;
void main() {
    gl_Position = u_mvp * vec4(a_pos, 1.0);
    v_depth = a_depth;
    v_first = a_first;
}
)";

// Shared by every kind; KIND selects the main().
const char* kSliceFragment = R"(
flat in float v_depth;   // the slice's depth along -d (from the eye; orthographic: from the origin)
flat in float v_first;   // 1: the slice nearest the eye, whose segment reaches back to the ray's start
uniform sampler3D u_vol;
uniform sampler1D u_tf;
uniform sampler2D u_pf, u_pb;
uniform vec2 u_size;
uniform int u_persp, u_clip, u_colour;
uniform vec3 u_eye, u_d, u_r, u_u;
uniform float u_scale, u_aspect, u_tan;
uniform vec3 u_lo, u_hi, u_own_lo, u_own_hi, u_tscale, u_toff;
uniform vec4 u_plane;
uniform float u_delta, u_d0, u_raw_scale, u_raw_off, u_tf_n, u_pi_n;
out vec4 o;

const float BIG = 1e30;

void make_ray(out vec3 org, out vec3 dir) {
    float x = (gl_FragCoord.x / u_size.x * 2.0 - 1.0) * u_aspect;
    float y = gl_FragCoord.y / u_size.y * 2.0 - 1.0;
    if (u_persp != 0) {
        org = u_eye;
        dir = normalize(-u_d + u_tan * (x * u_r + y * u_u));
    } else {
        org = u_scale * (x * u_r + y * u_u);
        dir = -u_d;
    }
}

// Shrinks [t0, t1] to the part of the ray inside the box lo..hi.
void clip_box(vec3 org, vec3 dir, vec3 lo, vec3 hi, inout float t0, inout float t1) {
    for (int i = 0; i < 3; ++i) {
        if (abs(dir[i]) < 1e-30) {
            if (org[i] < lo[i] || org[i] > hi[i]) t1 = -BIG;
        } else {
            float a = (lo[i] - org[i]) / dir[i], b = (hi[i] - org[i]) / dir[i];
            t0 = max(t0, min(a, b));
            t1 = min(t1, max(a, b));
        }
    }
}

// The drawn part of the ray: in the box, in front of the eye, on the kept side.
bool kept_span(vec3 org, vec3 dir, out float t0, out float t1) {
    t0 = u_persp != 0 ? 0.0 : -BIG;
    t1 = BIG;
    clip_box(org, dir, u_lo, u_hi, t0, t1);
    if (u_clip != 0) {
        float g = dot(u_plane.xyz, org) - u_plane.w, nd = dot(u_plane.xyz, dir);
        if (abs(nd) < 1e-30) {
            if (g > 0.0) t1 = -BIG;
        } else {
            float tc = -g / nd;
            if (nd > 0.0) t1 = min(t1, tc); else t0 = max(t0, tc);
        }
    }
    return t1 > t0;
}

float scalar_at(vec3 p, out vec3 rgb) {
    vec4 v = texture(u_vol, p * u_tscale + u_toff);
    rgb = v.rgb;
    float s = u_colour != 0 ? v.a : v.r;
    return clamp(s * u_raw_scale + u_raw_off, 0.0, 1.0);
}

vec4 tf_at(float t) { return texture(u_tf, (t * (u_tf_n - 1.0) + 0.5) / u_tf_n); }

bool owns(vec3 p) { return all(greaterThanEqual(p, u_own_lo)) && all(lessThan(p, u_own_hi)); }

// 1 - e^x for x <= 0, without cancellation near 0.
float one_minus_exp(float x) {
    if (x > -0.01) return -x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x / 24.0)));
    return 1.0 - exp(x);
}
// ln(1 - a) for a in [0, 1), without cancellation near 0.
float log_transparency(float a) {
    if (a < 0.01) return -a * (1.0 + a * (0.5 + a * (1.0 / 3.0 + a * 0.25)));
    return log(1.0 - a);
}
// alpha' = 1 - (1 - alpha)^k
float corrected(float alpha, float k) {
    if (alpha >= 1.0) return 1.0;
    if (alpha <= 0.0) return 0.0;
    return one_minus_exp(log_transparency(alpha) * k);
}

#if KIND == 0
void main() {
    vec3 org, dir;
    make_ray(org, dir);
    float t0, t1;
    if (!kept_span(org, dir, t0, t1)) discard;
    float cosv = dot(dir, -u_d);
    float a = v_first > 0.5 ? t0 : (v_depth - 0.5 * u_delta) / cosv;
    float b = (v_depth + 0.5 * u_delta) / cosv;
    a = max(a, t0);
    b = min(b, t1);
    if (b <= a) discard;
    vec3 p = org + dir * (0.5 * (a + b));  // the middle of the slice's segment
    if (!owns(p)) discard;
    vec3 rgb;
    float t = scalar_at(p, rgb);
    vec4 c = tf_at(t);
    if (u_colour == 0) rgb = c.rgb;
    float alpha = corrected(c.a, (b - a) / u_d0);
    if (alpha <= 0.0) discard;
    o = vec4(rgb * alpha, alpha);
}
#elif KIND == 1
void main() {
    vec3 org, dir;
    make_ray(org, dir);
    float t0, t1;
    if (!kept_span(org, dir, t0, t1)) discard;
    clip_box(org, dir, u_own_lo, u_own_hi, t0, t1);  // the part of the ray this brick owns
    float cosv = dot(dir, -u_d);
    float a = v_first > 0.5 ? t0 : v_depth / cosv;  // the slab to the next slice
    float b = (v_depth + u_delta) / cosv;
    a = max(a, t0);
    b = min(b, t1);
    if (b <= a) discard;
    vec3 rgb;
    float sf = scalar_at(org + dir * a, rgb), sb = scalar_at(org + dir * b, rgb);
    vec2 tc = (vec2(sb, sf) * (u_pi_n - 1.0) + 0.5) / u_pi_n;
    vec4 F = texture(u_pf, tc), B = texture(u_pb, tc);
    float k = 0.5 * (b - a) / u_d0;
    float a1 = one_minus_exp(-k * F.a), a2 = one_minus_exp(-k * B.a);
    float t_back = (1.0 - a1) * a2;
    float alpha = a1 + t_back;
    if (alpha <= 0.0) discard;
    o = vec4(F.rgb * a1 + B.rgb * t_back, alpha);
}
#elif KIND == 2
void main() {
    vec3 org, dir;
    make_ray(org, dir);
    float t0, t1;
    if (!kept_span(org, dir, t0, t1)) discard;
    float cosv = dot(dir, -u_d);
    float a = v_first > 0.5 ? t0 : (v_depth - 0.5 * u_delta) / cosv;
    float b = (v_depth + 0.5 * u_delta) / cosv;
    float m = -1.0;
    vec3 rgb;
    // The slice's sample, and the ray's ends where they fall in its segment.
    float ts = v_depth / cosv;
    vec3 p = org + dir * ts;
    if (ts >= t0 && ts <= t1 && owns(p)) m = max(m, scalar_at(p, rgb));
    p = org + dir * t0;
    if (t0 >= a && t0 < b && owns(p)) m = max(m, scalar_at(p, rgb));
    p = org + dir * t1;
    if (t1 >= a && t1 < b && owns(p)) m = max(m, scalar_at(p, rgb));
    if (m < 0.0) discard;
    o = vec4(m, 0.0, 0.0, 0.0);
}
#else
// The opaque cut face: where the ray enters the kept side through the plane
// strictly inside the box (and in front of the eye), the colour there, opaque.
void main() {
    vec3 org, dir;
    make_ray(org, dir);
    float t0 = u_persp != 0 ? 0.0 : -BIG, t1 = BIG;
    clip_box(org, dir, u_lo, u_hi, t0, t1);
    if (t1 <= t0) discard;
    float g = dot(u_plane.xyz, org) - u_plane.w, nd = dot(u_plane.xyz, dir);
    if (!(nd < 0.0)) discard;
    float tc = -g / nd;
    if (!(tc > t0 && tc < t1)) discard;
    vec3 p = org + dir * tc;
    if (!owns(p)) discard;
    vec3 rgb;
    float t = scalar_at(p, rgb);
    vec4 c = tf_at(t);
    if (!(c.a > 0.0)) discard;
    if (u_colour == 0) rgb = c.rgb;
    o = vec4(rgb, 1.0);
}
#endif
)";

// A triangle over the whole image; the fragment maps its pixel through the warp matrix.
const char* kWarpVertex = R"(#version 330 core
void main() {
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    gl_Position = vec4(p, 0.0, 1.0);
}
)";

const char* kWarpFragment = R"(#version 330 core
uniform sampler2D u_src;
uniform vec2 u_src_size;
uniform float u_height;
uniform mat3 u_m;  // rows of the warp matrix as columns: (x, y, w) = m * (c, r, 1)
out vec4 o;
void main() {
    vec3 q = vec3(gl_FragCoord.x - 0.5, u_height - gl_FragCoord.y - 0.5, 1.0) * u_m;
    if (!(q.z > 0.0)) { o = vec4(0.0); return; }
    vec2 xy = q.xy / q.z;
    // Pixel centres on integers; outside the image is transparent (the border).
    o = texture(u_src, (xy + 0.5) / u_src_size);
}
)";

GLuint compile(GLenum type, const std::vector<const char*>& parts, std::string& why) {
    GLuint s = glCreateShader(type);
    glShaderSource(s, static_cast<GLsizei>(parts.size()), parts.data(), nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048] = {};
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        why = std::string("shader compilation failed: ") + log;
        glDeleteShader(s);
        return 0;
    }
    return s;
}

GLuint link(GLuint vs, GLuint fs, std::string& why) {
    if (!vs || !fs) {
        if (vs) glDeleteShader(vs);
        if (fs) glDeleteShader(fs);
        return 0;
    }
    GLuint p = glCreateProgram();
    glAttachShader(p, vs);
    glAttachShader(p, fs);
    glLinkProgram(p);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048] = {};
        glGetProgramInfoLog(p, sizeof log, nullptr, log);
        why = std::string("shader linking failed: ") + log;
        glDeleteProgram(p);
        return 0;
    }
    return p;
}

}  // namespace

GLuint build_program(const char* vertex, const char* fragment, std::string& why) {
    return link(compile(GL_VERTEX_SHADER, {vertex}, why), compile(GL_FRAGMENT_SHADER, {fragment}, why), why);
}

GLuint build_slice_program(int which, std::string& why) {
    static const char* kinds[] = {"#version 330 core\n#define KIND 0\n", "#version 330 core\n#define KIND 1\n",
                                  "#version 330 core\n#define KIND 2\n", "#version 330 core\n#define KIND 3\n"};
    return link(compile(GL_VERTEX_SHADER, {kSliceVertex}, why),
                compile(GL_FRAGMENT_SHADER, {kinds[which], kSliceFragment}, why), why);
}

GLuint build_warp_program(std::string& why) { return build_program(kWarpVertex, kWarpFragment, why); }

}  // namespace volio::gl
