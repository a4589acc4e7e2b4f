// JPEG 2000 frames through OpenJPEG (the free DCMTK has no codec for it). The
// codestream's header is checked against the DICOM header before anything is
// decoded: a frame that would decode to another size is refused.
#include <openjpeg.h>

#include <cstring>
#include <memory>

#include "formats/dicom/dicom.h"

namespace volio::dicom {

namespace {

struct Memory {
    const std::uint8_t* data;
    std::size_t size, pos;
};

OPJ_SIZE_T read_fn(void* buf, OPJ_SIZE_T n, void* user) {
    auto* m = static_cast<Memory*>(user);
    if (m->pos >= m->size) return static_cast<OPJ_SIZE_T>(-1);
    const std::size_t k = std::min<std::size_t>(n, m->size - m->pos);
    std::memcpy(buf, m->data + m->pos, k);
    m->pos += k;
    return k;
}
OPJ_OFF_T skip_fn(OPJ_OFF_T n, void* user) {
    auto* m = static_cast<Memory*>(user);
    if (n < 0) {
        const std::size_t back = static_cast<std::size_t>(-n);
        if (back > m->pos) return -1;
        m->pos -= back;
        return n;
    }
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(n), m->size - m->pos);
    m->pos += k;
    return static_cast<OPJ_OFF_T>(k);
}
OPJ_BOOL seek_fn(OPJ_OFF_T pos, void* user) {
    auto* m = static_cast<Memory*>(user);
    if (pos < 0 || static_cast<std::uint64_t>(pos) > m->size) return OPJ_FALSE;
    m->pos = static_cast<std::size_t>(pos);
    return OPJ_TRUE;
}
void quiet(const char*, void*) {}

struct CodecFree {
    void operator()(opj_codec_t* c) const { opj_destroy_codec(c); }
};
struct StreamFree {
    void operator()(opj_stream_t* s) const { opj_stream_destroy(s); }
};
struct ImageFree {
    void operator()(opj_image_t* i) const { opj_image_destroy(i); }
};

}  // namespace

Status decode_j2k(std::span<const std::uint8_t> code, const PixelFormat& px, std::span<std::byte> out,
                  const std::string& name) {
    auto fail = [&](std::string msg) { return make_error(Errc::corrupt, name, std::nullopt, "JPEG 2000: " + msg); };
    if (code.size() < 12) return fail("codestream of " + std::to_string(code.size()) + " bytes");
    // A JP2 file starts with its signature box; a raw codestream with SOC SIZ (FF4F FF51).
    static const std::uint8_t jp2_sig[] = {0, 0, 0, 12, 'j', 'P', ' ', ' '};
    const bool jp2 = std::memcmp(code.data(), jp2_sig, sizeof jp2_sig) == 0;
    std::unique_ptr<opj_codec_t, CodecFree> codec(opj_create_decompress(jp2 ? OPJ_CODEC_JP2 : OPJ_CODEC_J2K));
    if (!codec) return fail("no decoder");
    opj_set_error_handler(codec.get(), quiet, nullptr);
    opj_set_warning_handler(codec.get(), quiet, nullptr);
    opj_set_info_handler(codec.get(), quiet, nullptr);
    opj_dparameters_t prm;
    opj_set_default_decoder_parameters(&prm);
    if (!opj_setup_decoder(codec.get(), &prm)) return fail("decoder set-up failed");

    Memory mem{code.data(), code.size(), 0};
    std::unique_ptr<opj_stream_t, StreamFree> stream(opj_stream_create(OPJ_J2K_STREAM_CHUNK_SIZE, OPJ_TRUE));
    if (!stream) return fail("no stream");
    opj_stream_set_user_data(stream.get(), &mem, nullptr);
    opj_stream_set_user_data_length(stream.get(), code.size());
    opj_stream_set_read_function(stream.get(), read_fn);
    opj_stream_set_skip_function(stream.get(), skip_fn);
    opj_stream_set_seek_function(stream.get(), seek_fn);

    opj_image_t* raw = nullptr;
    if (!opj_read_header(stream.get(), codec.get(), &raw) || !raw) return fail("unreadable codestream header");
    std::unique_ptr<opj_image_t, ImageFree> img(raw);
    const std::uint64_t w = img->x1 - img->x0, h = img->y1 - img->y0;
    if (w != px.cols || h != px.rows || img->numcomps != px.samples)
        return fail("codestream is " + std::to_string(w) + "x" + std::to_string(h) + " with " +
                    std::to_string(img->numcomps) + " component(s), the DICOM header says " +
                    std::to_string(px.cols) + "x" + std::to_string(px.rows) + " with " + std::to_string(px.samples));
    for (OPJ_UINT32 c = 0; c < img->numcomps; ++c)
        if (img->comps[c].dx != 1 || img->comps[c].dy != 1 || img->comps[c].prec > px.bits_allocated)
            return fail("component " + std::to_string(c) + " is subsampled or deeper than BitsAllocated");
    if (!opj_decode(codec.get(), stream.get(), img.get()) || !opj_end_decompress(codec.get(), stream.get()))
        return fail("decoding failed");

    const std::size_t npix = std::size_t{px.rows} * px.cols, spp = px.samples;
    const std::size_t bytes = px.bits_allocated / 8;
    if (out.size() != npix * spp * bytes) return make_error(Errc::internal, name, std::nullopt, "decode_j2k: output size");
    for (std::size_t c = 0; c < spp; ++c) {
        const opj_image_comp_t& comp = img->comps[c];
        if (!comp.data || comp.w != px.cols || comp.h != px.rows) return fail("decoded component has another size");
        for (std::size_t p = 0; p < npix; ++p) {
            const auto v = static_cast<std::uint32_t>(comp.data[p]);
            std::byte* o = out.data() + (p * spp + c) * bytes;
            if (bytes == 1) {
                const auto b = static_cast<std::uint8_t>(v);
                std::memcpy(o, &b, 1);
            } else if (bytes == 2) {
                const auto s = static_cast<std::uint16_t>(v);
                std::memcpy(o, &s, 2);
            } else {
                std::memcpy(o, &v, 4);
            }
        }
    }
    return Status::success();
}

}  // namespace volio::dicom
