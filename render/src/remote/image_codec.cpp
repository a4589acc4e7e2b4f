// Encodings of the intermediate image (image_codec.h).
#include "remote/image_codec.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace volio::render::remote {

namespace {

constexpr std::size_t kPixel = 16;
constexpr std::uint32_t kRepeat = 0x80000000u, kMaxRun = 0x7fffffffu;

Error corrupt(std::string msg) { return make_error(Errc::corrupt, "", std::nullopt, "FRAME_RESULT image: " + msg); }

const std::byte* px(std::span<const float> rgba, std::size_t i) {
    return reinterpret_cast<const std::byte*>(rgba.data() + 4 * i);
}
bool same(const std::byte* a, const std::byte* b) { return std::memcmp(a, b, kPixel) == 0; }
bool empty(const std::byte* a) {
    static constexpr std::byte zero[kPixel] = {};
    return same(a, zero);
}

void put_u32(std::vector<std::byte>& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::byte>(v >> (8 * i)));
}
std::uint32_t get_u32(const std::byte* p) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
    return v;
}

// Runs over the pixels at(0) .. at(n - 1): repeats of two or more equal pixels,
// literal stretches between them.
template <class At>
void rle(std::size_t n, At&& at, std::vector<std::byte>& out) {
    std::size_t i = 0;
    while (i < n) {
        std::size_t j = i + 1;
        while (j < n && j - i < kMaxRun && same(at(j), at(i))) ++j;
        if (j - i >= 2) {
            put_u32(out, kRepeat | static_cast<std::uint32_t>(j - i));
            out.insert(out.end(), at(i), at(i) + kPixel);
            i = j;
            continue;
        }
        // A literal stretch up to the next pair of equal pixels.
        j = i + 1;
        while (j < n && j - i < kMaxRun && !(j + 1 < n && same(at(j), at(j + 1)))) ++j;
        put_u32(out, static_cast<std::uint32_t>(j - i));
        for (std::size_t k = i; k < j; ++k) out.insert(out.end(), at(k), at(k) + kPixel);
        i = j;
    }
}

// Runs from `in` at `pos` into pixels put(0) .. put(n - 1).
template <class Put>
Status unrle(std::span<const std::byte> in, std::size_t& pos, std::size_t n, Put&& put) {
    std::size_t done = 0;
    while (done < n) {
        if (in.size() - pos < 4) return corrupt("runs end after " + std::to_string(done) + " of " + std::to_string(n) + " pixels");
        const std::uint32_t c = get_u32(in.data() + pos);
        pos += 4;
        const std::size_t count = c & kMaxRun;
        if (count == 0) return corrupt("a run of 0 pixels");
        if (count > n - done)
            return corrupt("a run of " + std::to_string(count) + " pixels where " + std::to_string(n - done) + " are left");
        const std::size_t need = (c & kRepeat) ? kPixel : count * kPixel;
        if (in.size() - pos < need) return corrupt("a run's pixels are cut off");
        for (std::size_t k = 0; k < count; ++k) put(done + k, in.data() + pos + ((c & kRepeat) ? 0 : k * kPixel));
        pos += need;
        done += count;
    }
    return Status::success();
}

}  // namespace

std::vector<std::byte> encode_image(std::span<const float> rgba, int w, int h, Encoding e) {
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    std::vector<std::byte> out;
    if (e == Encoding::none) {
        const auto* b = reinterpret_cast<const std::byte*>(rgba.data());
        out.assign(b, b + n * kPixel);
        return out;
    }
    if (e == Encoding::rle) {
        rle(n, [&](std::size_t i) { return px(rgba, i); }, out);
        return out;
    }
    // The window: the bounding box of the non-empty pixels.
    int x0 = w, y0 = h, x1 = -1, y1 = -1;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (!empty(px(rgba, static_cast<std::size_t>(y) * w + x))) {
                x0 = std::min(x0, x);
                x1 = std::max(x1, x);
                y0 = std::min(y0, y);
                y1 = std::max(y1, y);
            }
    if (x1 < 0) x0 = y0 = 0;
    for (int v : {x0, y0, x1, y1}) put_u32(out, static_cast<std::uint32_t>(v));
    if (x1 < x0) return out;
    const std::size_t ww = static_cast<std::size_t>(x1 - x0 + 1), wh = static_cast<std::size_t>(y1 - y0 + 1);
    rle(ww * wh, [&](std::size_t i) { return px(rgba, (y0 + i / ww) * static_cast<std::size_t>(w) + x0 + i % ww); }, out);
    return out;
}

EncodedImage encode_smallest(std::span<const float> rgba, int w, int h) {
    EncodedImage best{Encoding::window, encode_image(rgba, w, h, Encoding::window)};
    std::vector<std::byte> r = encode_image(rgba, w, h, Encoding::rle);
    if (r.size() < best.bytes.size()) best = {Encoding::rle, std::move(r)};
    const std::size_t raw = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * kPixel;
    if (raw <= best.bytes.size()) best = {Encoding::none, encode_image(rgba, w, h, Encoding::none)};
    return best;
}

Status decode_image(Encoding e, std::span<const std::byte> in, int w, int h, std::size_t max_pixels,
                    std::vector<float>& out) {
    if (w < 0 || h < 0 || w > kMaxIntermediateSide || h > kMaxIntermediateSide)
        return corrupt("a size of " + std::to_string(w) + "x" + std::to_string(h));
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    if (n > max_pixels)
        return make_error(Errc::limit_exceeded, "", std::nullopt,
                          "FRAME_RESULT image: " + std::to_string(w) + "x" + std::to_string(h) +
                              " intermediate pixels, more than the " + std::to_string(max_pixels) + " allowed");
    // A pixel takes at least 16 / 2^31 bytes of runs (one repeat per 2^31 pixels):
    // an image this encoding cannot hold is refused before it is allocated.
    const std::size_t floor_bytes = e == Encoding::none ? n * kPixel : n / kMaxRun * (4 + kPixel);
    if (in.size() < floor_bytes) return corrupt(std::to_string(in.size()) + " bytes cannot hold " + std::to_string(n) + " pixels");
    out.assign(n * 4, 0.0f);
    auto* dst = reinterpret_cast<std::byte*>(out.data());
    std::size_t pos = 0;
    if (e == Encoding::none) {
        if (in.size() != n * kPixel) return corrupt(std::to_string(in.size()) + " bytes for " + std::to_string(n) + " pixels");
        if (n) std::memcpy(dst, in.data(), n * kPixel);
        return Status::success();
    }
    if (e == Encoding::rle) {
        if (Status s = unrle(in, pos, n, [&](std::size_t i, const std::byte* p) { std::memcpy(dst + i * kPixel, p, kPixel); });
            !s)
            return s;
    } else if (e == Encoding::window) {
        if (in.size() < 16) return corrupt("no window");
        int v[4];
        for (int i = 0; i < 4; ++i) v[i] = static_cast<std::int32_t>(get_u32(in.data() + 4 * i));
        pos = 16;
        const bool none = v[0] > v[2];
        if (!none && (v[0] < 0 || v[1] < 0 || v[2] >= w || v[3] >= h || v[1] > v[3]))
            return corrupt("a window (" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + ") .. (" + std::to_string(v[2]) +
                           ", " + std::to_string(v[3]) + ") outside the " + std::to_string(w) + "x" + std::to_string(h) + " image");
        if (!none) {
            const std::size_t ww = static_cast<std::size_t>(v[2] - v[0] + 1), wh = static_cast<std::size_t>(v[3] - v[1] + 1);
            if (Status s = unrle(in, pos, ww * wh,
                                 [&](std::size_t i, const std::byte* p) {
                                     const std::size_t at = (v[1] + i / ww) * static_cast<std::size_t>(w) + v[0] + i % ww;
                                     std::memcpy(dst + at * kPixel, p, kPixel);
                                 });
                !s)
                return s;
        }
    } else {
        return corrupt("unknown encoding");
    }
    if (pos != in.size()) return corrupt(std::to_string(in.size() - pos) + " bytes after the runs");
    return Status::success();
}

}  // namespace volio::render::remote
