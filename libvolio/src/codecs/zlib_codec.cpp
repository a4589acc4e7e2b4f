#include "codecs/zlib_codec.h"

#include <zlib.h>

#include <limits>

namespace volio::zlib_codec {

namespace {
int window_bits(Wrapper w) {
    switch (w) {
        case Wrapper::zlib: return 15;
        case Wrapper::gzip: return 15 + 16;
        case Wrapper::automatic: return 15 + 32;
    }
    return 15;
}
constexpr std::size_t kChunk = std::size_t{1} << 30;  // zlib counts in uInt
}  // namespace

std::optional<std::string> inflate_exact(std::span<const std::byte> in, std::span<std::byte> out,
                                         Wrapper w) {
    z_stream zs{};
    if (inflateInit2(&zs, window_bits(w)) != Z_OK) return "zlib: cannot initialise";
    std::size_t in_pos = 0;   // input handed to zlib so far
    std::size_t out_pos = 0;  // output space handed to zlib so far
    unsigned char probe = 0;  // one byte past the end, to detect surplus output
    bool probing = false;
    std::optional<std::string> err;
    for (;;) {
        if (zs.avail_in == 0 && in_pos < in.size()) {
            std::size_t n = std::min(kChunk, in.size() - in_pos);
            zs.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(in.data() + in_pos));
            zs.avail_in = static_cast<uInt>(n);
            in_pos += n;
        }
        if (zs.avail_out == 0) {
            if (out_pos < out.size()) {
                std::size_t n = std::min(kChunk, out.size() - out_pos);
                zs.next_out = reinterpret_cast<Bytef*>(out.data() + out_pos);
                zs.avail_out = static_cast<uInt>(n);
                out_pos += n;
            } else if (!probing) {
                probing = true;
                zs.next_out = &probe;
                zs.avail_out = 1;
            } else {
                err = "compressed data holds more than the declared " + std::to_string(out.size()) + " bytes";
                break;
            }
        }
        int rc = inflate(&zs, Z_NO_FLUSH);
        if (rc == Z_STREAM_END) {
            if (probing && zs.avail_out == 0)
                err = "compressed data holds more than the declared " + std::to_string(out.size()) + " bytes";
            else if (out_pos - (probing ? 0 : zs.avail_out) != out.size())
                err = "compressed data ends after " + std::to_string(out_pos - zs.avail_out) + " of " +
                      std::to_string(out.size()) + " bytes";
            break;
        }
        if (rc == Z_OK) continue;
        if (rc == Z_BUF_ERROR && zs.avail_in == 0 && in_pos == in.size()) {
            err = "compressed data is truncated (" +
                  std::to_string(probing ? out.size() : out_pos - zs.avail_out) + " of " +
                  std::to_string(out.size()) + " bytes decoded)";
            break;
        }
        if (rc == Z_BUF_ERROR) continue;
        err = std::string("zlib: ") + (zs.msg ? zs.msg : "corrupt data");
        break;
    }
    inflateEnd(&zs);
    return err;
}

std::vector<std::byte> deflate(std::span<const std::byte> in, int level, Wrapper w) {
    z_stream zs{};
    deflateInit2(&zs, level, Z_DEFLATED, w == Wrapper::gzip ? 15 + 16 : 15, 8, Z_DEFAULT_STRATEGY);
    std::vector<std::byte> out(deflateBound(&zs, static_cast<uLong>(in.size())) + 64);
    std::size_t in_pos = 0, out_pos = 0;
    int rc = Z_OK;
    while (rc != Z_STREAM_END) {
        if (zs.avail_in == 0 && in_pos < in.size()) {
            std::size_t n = std::min(kChunk, in.size() - in_pos);
            zs.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(in.data() + in_pos));
            zs.avail_in = static_cast<uInt>(n);
            in_pos += n;
        }
        if (out_pos == out.size()) out.resize(out.size() * 2);
        std::size_t room = std::min(kChunk, out.size() - out_pos);
        zs.next_out = reinterpret_cast<Bytef*>(out.data() + out_pos);
        zs.avail_out = static_cast<uInt>(room);
        rc = ::deflate(&zs, in_pos == in.size() && zs.avail_in == 0 ? Z_FINISH : Z_NO_FLUSH);
        out_pos += room - zs.avail_out;
    }
    deflateEnd(&zs);
    out.resize(out_pos);
    return out;
}

}  // namespace volio::zlib_codec
