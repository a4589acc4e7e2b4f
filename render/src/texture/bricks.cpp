#include "texture/bricks.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "texture/gl_plugin.h"

namespace volio::render {

std::size_t TexelFormat::bytes_per_voxel() const {
    return static_cast<std::size_t>(channels) * (type == VOLIO_GL_U8 ? 1 : type == VOLIO_GL_U16 ? 2 : 4);
}

namespace {

// texel value in [0, 1] of stored sample bits `b` (8 bits: the byte, signed
// types with the sign bit flipped so that the order is kept).
double texel_of_byte(SampleType type, int b) { return (type == SampleType::i8 ? (b ^ 0x80) : b) / 255.0; }

// The 8-bit map t(byte) as scale and offset over the texel, when it is affine.
bool affine_bytes(const Field& f, SampleType type, double& scale, double& offset) {
    const int b0 = type == SampleType::i8 ? 0x80 : 0, b1 = type == SampleType::i8 ? 0x7f : 0xff;
    const double x0 = texel_of_byte(type, b0), x1 = texel_of_byte(type, b1);
    scale = (f.t_of_byte[b1] - f.t_of_byte[b0]) / (x1 - x0);
    offset = f.t_of_byte[b0] - scale * x0;
    for (int b = 0; b < 256; ++b) {
        const double t = std::clamp(texel_of_byte(type, b) * scale + offset, 0.0, 1.0);
        if (std::abs(t - f.t_of_byte[b]) > 1e-6) return false;
    }
    return true;
}

}  // namespace

TexelFormat texel_format(const Volume& v, const Field& f) {
    const SampleType type = v.spec.type;
    TexelFormat fmt;
    fmt.channels = f.data_colour ? 4 : 1;
    if (f.eight_bit && affine_bytes(f, type, fmt.raw_scale, fmt.raw_offset)) {
        // The colour channels must follow the same map (u8: every channel over 0..255).
        bool colour_ok = !f.data_colour || type == SampleType::u8;
        if (colour_ok && f.data_colour)
            for (int b = 0; b < 256; ++b)
                if (std::abs(f.t_of_byte[b] - b / 255.0) > 1e-6) colour_ok = false;
        if (colour_ok) {
            fmt.type = VOLIO_GL_U8;
            return fmt;
        }
    }
    if (!f.data_colour && (type == SampleType::u16 || type == SampleType::i16)) {
        // t = (s - raw_lo) * raw_inv, s = texel * 65535 (- 32768 signed)
        fmt.type = VOLIO_GL_U16;
        fmt.raw_scale = 65535.0 * f.raw_inv;
        fmt.raw_offset = -(f.raw_lo + (type == SampleType::i16 ? 32768.0 : 0.0)) * f.raw_inv;
        return fmt;
    }
    fmt.type = VOLIO_GL_F32;
    fmt.raw_scale = 1;
    fmt.raw_offset = 0;
    fmt.needs_values = true;
    return fmt;
}

BrickGrid make_bricks(const std::array<int, 3>& n, int max_side, std::size_t bytes_per_voxel, std::uint64_t budget) {
    int side = std::max(2, max_side);
    auto brick_bytes = [&](int s) {
        std::size_t b = bytes_per_voxel;
        for (int a = 0; a < 3; ++a) b *= static_cast<std::size_t>(std::min(s, n[a]));
        return b;
    };
    while (budget > 0 && side > 2 && brick_bytes(side) > budget) side = std::max(2, side * 3 / 4);
    BrickGrid g;
    std::array<std::vector<int>, 3> cuts;  // per axis the first voxel of each brick, then n - 1
    for (int a = 0; a < 3; ++a) {
        const int cells = n[a] - 1;  // voxel steps; a brick of s voxels spans s - 1
        g.count[a] = n[a] <= side ? 1 : (cells + side - 2) / (side - 1);
        for (int j = 0; j <= g.count[a]; ++j)
            cuts[a].push_back(static_cast<int>((static_cast<long long>(cells) * j) / g.count[a]));
    }
    for (int k = 0; k < g.count[2]; ++k)
        for (int j = 0; j < g.count[1]; ++j)
            for (int i = 0; i < g.count[0]; ++i) {
                Brick b;
                b.index = {i, j, k};
                const int idx[3] = {i, j, k};
                for (int a = 0; a < 3; ++a) {
                    b.lo[a] = cuts[a][idx[a]];
                    b.hi[a] = std::max(cuts[a][idx[a] + 1], b.lo[a]);
                }
                std::size_t bytes = bytes_per_voxel;
                for (int a = 0; a < 3; ++a) bytes *= static_cast<std::size_t>(b.dims()[a]);
                g.max_brick_bytes = std::max(g.max_brick_bytes, bytes);
                g.bricks.push_back(b);
            }
    return g;
}

namespace {

template <class T, class Out, class Map>
void copy_channel(const Volume& v, const Field& f, const Brick& b, unsigned channel, int out_channels, int out_c,
                  Out* out, Map map) {
    const std::size_t nc = v.spec.channels.size();
    const T* p = reinterpret_cast<const T*>(v.frames[f.frame].data());
    const auto d = b.dims();
    std::size_t o = 0;
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
        for (int j = b.lo[1]; j <= b.hi[1]; ++j) {
            const T* row = p + f.index(b.lo[0], j, k) * nc + channel;
            for (int i = 0; i < d[0]; ++i, ++o) out[o * out_channels + out_c] = map(row[i * nc]);
        }
}

}  // namespace

void brick_texels(const Volume& v, const Field& f, const TexelFormat& fmt, const Brick& b,
                  std::vector<std::byte>& out) {
    const auto d = b.dims();
    const std::size_t voxels = static_cast<std::size_t>(d[0]) * d[1] * d[2];
    out.resize(voxels * fmt.bytes_per_voxel());
    const SampleType type = v.spec.type;
    if (fmt.type == VOLIO_GL_U8) {
        auto* o = reinterpret_cast<std::uint8_t*>(out.data());
        const std::uint8_t flip = type == SampleType::i8 ? 0x80 : 0;
        auto map = [flip](std::uint8_t x) { return static_cast<std::uint8_t>(x ^ flip); };
        if (fmt.channels == 1) {
            copy_channel<std::uint8_t>(v, f, b, f.channel, 1, 0, o, map);
        } else {
            for (unsigned c = 0; c < 3; ++c) copy_channel<std::uint8_t>(v, f, b, c, 4, static_cast<int>(c), o, map);
            copy_channel<std::uint8_t>(v, f, b, f.channel, 4, 3, o, map);
        }
        return;
    }
    if (fmt.type == VOLIO_GL_U16) {
        auto* o = reinterpret_cast<std::uint16_t*>(out.data());
        if (type == SampleType::i16)
            copy_channel<std::int16_t>(v, f, b, f.channel, 1, 0, o, [](std::int16_t x) {
                return static_cast<std::uint16_t>(static_cast<std::uint16_t>(x) ^ 0x8000u);
            });
        else
            copy_channel<std::uint16_t>(v, f, b, f.channel, 1, 0, o, [](std::uint16_t x) { return x; });
        return;
    }
    // Float: the field's t (finite, in [0, 1]) and rgb.
    auto* o = reinterpret_cast<float*>(out.data());
    std::size_t w = 0;
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
        for (int j = b.lo[1]; j <= b.hi[1]; ++j)
            for (int i = b.lo[0]; i <= b.hi[0]; ++i, ++w) {
                const std::size_t src = f.index(i, j, k);
                if (fmt.channels == 1) {
                    o[w] = f.t[src];
                } else {
                    for (int c = 0; c < 3; ++c) o[4 * w + c] = f.rgb[3 * src + c];
                    o[4 * w + 3] = f.t[src];
                }
            }
}

}  // namespace volio::render
