// Stored pixels -> volio samples: BitsStored masking with sign extension,
// planar -> interleaved colour, YBR_FULL -> RGB, palette expansion, MONOCHROME1
// inversion and rescale on request. DCMTK decompresses RLE, JPEG and JPEG-LS
// in place; JPEG 2000 goes through OpenJPEG (dicom_j2k.cpp).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dcdeftag.h"
#include "dcmtk/dcmdata/dcfilefo.h"
#include "dcmtk/dcmdata/dcpixel.h"
#include "dcmtk/dcmdata/dcpixseq.h"
#include "dcmtk/dcmdata/dcpxitem.h"

#include "formats/dicom/dicom.h"

namespace volio::dicom {

namespace {

Error corrupt(const std::string& name, std::string msg) {
    return make_error(Errc::corrupt, name, std::nullopt, std::move(msg));
}
Error unsupported(const std::string& name, std::string msg) {
    return make_error(Errc::unsupported, name, std::nullopt, std::move(msg));
}

SampleType stored_type(const PixelFormat& px) {
    if (px.float_bits) return px.float_bits == 64 ? SampleType::f64 : SampleType::f32;
    switch (px.bits_allocated) {
        case 8: return px.is_signed ? SampleType::i8 : SampleType::u8;
        case 16: return px.is_signed ? SampleType::i16 : SampleType::u16;
        default: return px.is_signed ? SampleType::i32 : SampleType::u32;
    }
}

// The stored value range BitsStored allows.
std::pair<double, double> stored_range(const PixelFormat& px) {
    const double top = std::ldexp(1.0, static_cast<int>(px.bits_stored));
    return px.is_signed ? std::pair{-top / 2, top / 2 - 1} : std::pair{0.0, top - 1};
}

bool integral(double d) { return std::fabs(d - std::round(d)) < 1e-9; }

template <class U>
inline std::uint64_t load(const std::byte* p, std::size_t i) {
    U v;
    std::memcpy(&v, p + i * sizeof(U), sizeof(U));
    return v;
}

template <class Out>
inline void store(std::byte* p, std::size_t i, Out v) {
    std::memcpy(p + i * sizeof(Out), &v, sizeof(Out));
}

template <class Out>
Out clamp_to(double v) {
    const double lo = static_cast<double>(std::numeric_limits<Out>::lowest());
    const double hi = static_cast<double>(std::numeric_limits<Out>::max());
    return static_cast<Out>(std::clamp(std::round(v), lo, hi));
}

// Every sample: stored integer of width U -> masked, sign-extended value -> f(value) -> Out.
template <class U, class Out, class F>
void each_sample(const PixelPlan& plan, const std::byte* in, std::byte* out, F f) {
    const PixelFormat& px = plan.px;
    const std::size_t npix = std::size_t{px.rows} * px.cols, spp = px.samples;
    const unsigned shift = px.high_bit + 1 - px.bits_stored;
    const std::uint64_t mask = px.bits_stored >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << px.bits_stored) - 1;
    const std::uint64_t sign = std::uint64_t{1} << (px.bits_stored - 1);
    const bool masked = px.bits_stored != sizeof(U) * 8;
    for (std::size_t p = 0; p < npix; ++p)
        for (std::size_t c = 0; c < spp; ++c) {
            const std::size_t src = px.planar ? c * npix + p : p * spp + c;
            std::uint64_t u = load<U>(in, src);
            std::int64_t v;
            if (masked) {
                u = (u >> shift) & mask;
                v = px.is_signed && (u & sign) ? static_cast<std::int64_t>(u) - static_cast<std::int64_t>(mask) - 1
                                               : static_cast<std::int64_t>(u);
            } else if (px.is_signed) {
                v = static_cast<std::int64_t>(static_cast<std::make_signed_t<U>>(static_cast<U>(u)));
            } else {
                v = static_cast<std::int64_t>(u);
            }
            store<Out>(out, p * spp + c, f(v));
        }
}

template <class U>
void convert_integers(const PixelPlan& plan, const std::byte* in, std::byte* out) {
    const PixelFormat& px = plan.px;
    const auto [lo, hi] = stored_range(px);
    const std::int64_t flip = static_cast<std::int64_t>(lo + hi);  // MONOCHROME1: v -> lo + hi - v
    auto base = [&](std::int64_t v) { return plan.invert ? flip - v : v; };
    if (plan.palette) {
        const Palette& pal = *plan.palette;
        const std::size_t npix = std::size_t{px.rows} * px.cols;
        PixelPlan one = plan;
        std::vector<std::uint32_t> index(npix);
        each_sample<U, std::uint32_t>(one, in, reinterpret_cast<std::byte*>(index.data()), [&](std::int64_t v) {
            const std::int64_t k = std::clamp<std::int64_t>(v - pal.first, 0, std::int64_t{pal.entries} - 1);
            return static_cast<std::uint32_t>(k);
        });
        for (std::size_t p = 0; p < npix; ++p)
            for (int c = 0; c < 3; ++c) {
                const std::uint16_t e = pal.lut[static_cast<std::size_t>(c)][index[p]];
                if (plan.out == SampleType::u8) store<std::uint8_t>(out, p * 3 + static_cast<std::size_t>(c), static_cast<std::uint8_t>(e));
                else store<std::uint16_t>(out, p * 3 + static_cast<std::size_t>(c), e);
            }
        return;
    }
    if (plan.apply_rescale) {
        const double s = plan.slope, b = plan.intercept;
        if (plan.out == SampleType::i16)
            each_sample<U, std::int16_t>(plan, in, out, [&](std::int64_t v) { return clamp_to<std::int16_t>(s * static_cast<double>(base(v)) + b); });
        else
            each_sample<U, float>(plan, in, out, [&](std::int64_t v) { return static_cast<float>(s * static_cast<double>(base(v)) + b); });
        return;
    }
    auto same = [&](auto tag) {
        using Out = decltype(tag);
        each_sample<U, Out>(plan, in, out, [&](std::int64_t v) { return static_cast<Out>(base(v)); });
    };
    switch (plan.out) {
        case SampleType::u8: same(std::uint8_t{}); break;
        case SampleType::i8: same(std::int8_t{}); break;
        case SampleType::u16: same(std::uint16_t{}); break;
        case SampleType::i16: same(std::int16_t{}); break;
        case SampleType::u32: same(std::uint32_t{}); break;
        default: same(std::int32_t{}); break;
    }
    if (px.photometric == Photometric::ybr_full && px.samples == 3 && plan.out == SampleType::u8) {
        auto* o = reinterpret_cast<std::uint8_t*>(out);
        const std::size_t npix = std::size_t{px.rows} * px.cols;
        for (std::size_t p = 0; p < npix; ++p) {
            const double y = o[3 * p], cb = o[3 * p + 1] - 128.0, cr = o[3 * p + 2] - 128.0;
            o[3 * p] = clamp_to<std::uint8_t>(y + 1.402 * cr);
            o[3 * p + 1] = clamp_to<std::uint8_t>(y - 0.344136 * cb - 0.714136 * cr);
            o[3 * p + 2] = clamp_to<std::uint8_t>(y + 1.772 * cb);
        }
    }
}

std::uint64_t stored_frame_bytes(const PixelFormat& px) {
    return std::uint64_t{px.rows} * px.cols * px.samples * (px.bits_allocated / 8);
}

}  // namespace

Result<PixelPlan> plan_pixels(const SliceHeader& h, bool rescale, bool invert_mono1, const std::string& name) {
    PixelPlan plan;
    plan.px = h.px;
    PixelFormat& px = plan.px;
    if (px.rows == 0 || px.cols == 0) return corrupt(name, "image of " + std::to_string(px.cols) + "x" + std::to_string(px.rows) + " pixels");
    if (px.bits_allocated != 8 && px.bits_allocated != 16 && px.bits_allocated != 32 &&
        !(px.float_bits == 64 && px.bits_allocated == 64))
        return unsupported(name, "BitsAllocated " + std::to_string(px.bits_allocated) + " (volio reads 8, 16 and 32)");
    if (px.bits_stored == 0 || px.bits_stored > px.bits_allocated || px.high_bit >= px.bits_allocated ||
        px.high_bit + 1 < px.bits_stored)
        return corrupt(name, "BitsStored " + std::to_string(px.bits_stored) + " / HighBit " + std::to_string(px.high_bit) +
                                 " do not fit BitsAllocated " + std::to_string(px.bits_allocated));
    if (px.samples != 1 && px.samples != 3)
        return unsupported(name, "SamplesPerPixel " + std::to_string(px.samples) + " (volio reads 1 and 3)");
    plan.channels = px.samples;
    plan.out = stored_type(px);
    if (px.float_bits) return plan;

    const std::string_view pt = px.photometric_text;
    if (px.samples == 3) {
        // Compressed YBR comes out of the decoders as RGB.
        const bool decoded_rgb = h.encapsulated && (px.photometric == Photometric::ybr_full_422 ||
                                                    pt.starts_with("YBR_RCT") || pt.starts_with("YBR_ICT") ||
                                                    pt.starts_with("YBR_PARTIAL"));
        if (decoded_rgb) px.photometric = Photometric::rgb;
        if (px.photometric == Photometric::ybr_full && px.bits_allocated != 8)
            return unsupported(name, "YBR_FULL with " + std::to_string(px.bits_allocated) + " bits per sample");
        if (px.photometric != Photometric::rgb && px.photometric != Photometric::ybr_full)
            return unsupported(name, "colour PhotometricInterpretation " + std::string(pt));
        return plan;
    }
    if (px.photometric == Photometric::palette) {
        if (!h.palette) return corrupt(name, "PALETTE COLOR without lookup tables");
        plan.palette = &*h.palette;
        plan.channels = 3;
        plan.out = h.palette->bits == 8 ? SampleType::u8 : SampleType::u16;
        return plan;
    }
    if (px.photometric != Photometric::mono1 && px.photometric != Photometric::mono2)
        return unsupported(name, "PhotometricInterpretation " + std::string(pt));
    plan.invert = invert_mono1 && px.photometric == Photometric::mono1;
    if (rescale && h.rescale) {
        plan.apply_rescale = true;
        plan.slope = h.rescale->first;
        plan.intercept = h.rescale->second;
        // The file's stated value range when it has one, else what BitsStored allows.
        const auto [lo, hi] = h.value_range.value_or(stored_range(px));
        const double a = plan.slope * lo + plan.intercept, b = plan.slope * hi + plan.intercept;
        const bool fits = std::min(a, b) >= -32768.0 && std::max(a, b) <= 32767.0;
        plan.out = integral(plan.slope) && integral(plan.intercept) && fits ? SampleType::i16 : SampleType::f32;
    }
    return plan;
}

Status convert_frame(const PixelPlan& plan, std::span<const std::byte> stored, std::span<std::byte> out,
                     const std::string& name) {
    const PixelFormat& px = plan.px;
    const std::uint64_t need = stored_frame_bytes(px);
    const std::uint64_t npix = std::uint64_t{px.rows} * px.cols;
    if (stored.size() < need)
        return corrupt(name, "a frame's pixel data is " + std::to_string(stored.size()) + " bytes, " +
                                 std::to_string(need) + " expected");
    if (out.size() != npix * plan.channels * sample_size(plan.out))
        return make_error(Errc::internal, name, std::nullopt, "convert_frame: output size mismatch");
    if (px.float_bits) {
        std::memcpy(out.data(), stored.data(), out.size());
        return Status::success();
    }
    switch (px.bits_allocated) {
        case 8: convert_integers<std::uint8_t>(plan, stored.data(), out.data()); break;
        case 16: convert_integers<std::uint16_t>(plan, stored.data(), out.data()); break;
        default: convert_integers<std::uint32_t>(plan, stored.data(), out.data()); break;
    }
    return Status::success();
}

namespace {

// The codestream of frame `frame` from the fragments of an encapsulated pixel sequence.
Result<std::vector<std::uint8_t>> frame_fragments(DcmPixelSequence& seq, std::uint64_t frames, std::uint64_t frame,
                                                  const std::string& name) {
    const unsigned long items = seq.card();
    if (items < 2) return corrupt(name, "encapsulated pixel data holds no fragment");
    auto bytes_of = [&](unsigned long i, Uint8*& p, Uint32& n) -> Status {
        DcmPixelItem* it = nullptr;
        if (seq.getItem(it, i).bad() || !it) return corrupt(name, "pixel data fragment " + std::to_string(i) + " missing");
        n = it->getLength();
        p = nullptr;
        if (n && (it->getUint8Array(p).bad() || !p)) return corrupt(name, "pixel data fragment " + std::to_string(i) + " unreadable");
        return Status::success();
    };
    std::vector<std::uint8_t> code;
    auto append = [&](unsigned long i) -> Status {
        Uint8* p = nullptr;
        Uint32 n = 0;
        VOLIO_TRY(bytes_of(i, p, n));
        code.insert(code.end(), p, p + n);
        return Status::success();
    };
    const std::uint64_t fragments = items - 1;
    if (fragments == frames) {
        VOLIO_TRY(append(static_cast<unsigned long>(frame + 1)));
        return code;
    }
    if (frames == 1) {
        for (unsigned long i = 1; i < items; ++i) VOLIO_TRY(append(i));
        return code;
    }
    // Several fragments per frame: the basic offset table says where each frame starts.
    Uint8* table = nullptr;
    Uint32 table_bytes = 0;
    VOLIO_TRY(bytes_of(0, table, table_bytes));
    if (table_bytes != frames * 4)
        return corrupt(name, std::to_string(fragments) + " fragments for " + std::to_string(frames) +
                                 " frames and no basic offset table");
    auto offset = [&](std::uint64_t f) -> std::uint64_t {
        const Uint8* q = table + 4 * f;
        return std::uint64_t{q[0]} | std::uint64_t{q[1]} << 8 | std::uint64_t{q[2]} << 16 | std::uint64_t{q[3]} << 24;
    };
    const std::uint64_t begin = offset(frame);
    const std::uint64_t end = frame + 1 < frames ? offset(frame + 1) : std::numeric_limits<std::uint64_t>::max();
    std::uint64_t at = 0;
    for (unsigned long i = 1; i < items; ++i) {
        Uint8* p = nullptr;
        Uint32 n = 0;
        VOLIO_TRY(bytes_of(i, p, n));
        if (at >= begin && at < end) code.insert(code.end(), p, p + n);
        at += 8 + std::uint64_t{n};
    }
    if (code.empty()) return corrupt(name, "the basic offset table points at no fragment for frame " + std::to_string(frame));
    return code;
}

// The transfer syntaxes DCMTK's dcmjpeg decodes (baseline, extended, spectral,
// progressive, lossless process 14 and its first-order prediction).
bool dcmjpeg_syntax(const std::string& uid) {
    static const char* const uids[] = {"1.2.840.10008.1.2.4.50", "1.2.840.10008.1.2.4.51",
                                       "1.2.840.10008.1.2.4.53", "1.2.840.10008.1.2.4.55",
                                       "1.2.840.10008.1.2.4.57", "1.2.840.10008.1.2.4.70"};
    for (const char* u : uids)
        if (uid == u) return true;
    return false;
}

// dcmjpeg (3.6.7) finds a frame's bit depth by walking the markers of its first
// fragment, and does not step past a TEM marker (FF01): a fragment whose walk
// reaches one before a frame header hangs the process (found by fuzz_dicom).
// The same walk, here first; true where dcmjpeg's would never end.
bool dcmjpeg_scan_would_hang(const Uint8* d, std::size_t n) {
    std::size_t at = 0;
    while (at + 4 < n) {
        if (d[at] != 0xff) return false;  // not a marker: dcmjpeg stops
        const unsigned m = d[at + 1];
        const auto segment = [&] { return (std::size_t{d[at + 2]} << 8 | d[at + 3]) + 2; };
        if (m == 0x01) return true;                                            // TEM
        if (m == 0xff) at += 1;                                                // fill byte
        else if (m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc) return false;  // SOFn
        else if (m >= 0xd0 && m <= 0xd9) at += 2;                              // RSTn, SOI, EOI
        else if (m == 0xc4 || m == 0xc8 || m == 0xcc || m >= 0xda) at += segment();
        else if (m > 2 && m <= 0xbf) at += 2;                                  // reserved
        else return false;                                                     // invalid: it stops
    }
    return false;
}

}  // namespace

Status decode_frame(DcmDataset& ds, const SliceHeader& h, const PixelPlan& plan, std::uint64_t frame,
                    std::span<std::byte> out, const std::string& name) {
    if (frame >= h.frames) return make_error(Errc::internal, name, std::nullopt, "frame index past NumberOfFrames");
    const std::uint64_t frame_bytes = stored_frame_bytes(plan.px);

    if (plan.px.float_bits) {
        DcmElement* el = nullptr;
        const DcmTagKey tag = plan.px.float_bits == 64 ? DCM_DoubleFloatPixelData : DCM_FloatPixelData;
        Uint8* p = nullptr;
        if (ds.findAndGetElement(tag, el).bad() || !el) return corrupt(name, "no float pixel data");
        const std::uint64_t have = el->getLength();
        if (have < (frame + 1) * frame_bytes)
            return corrupt(name, "float pixel data is " + std::to_string(have) + " bytes, " +
                                     std::to_string(h.frames * frame_bytes) + " expected");
        Float64* p64 = nullptr;
        Float32* p32 = nullptr;
        OFCondition c = plan.px.float_bits == 64 ? el->getFloat64Array(p64) : el->getFloat32Array(p32);
        p = plan.px.float_bits == 64 ? reinterpret_cast<Uint8*>(p64) : reinterpret_cast<Uint8*>(p32);
        if (c.bad() || !p) return corrupt(name, std::string("float pixel data unreadable: ") + c.text());
        return convert_frame(plan, {reinterpret_cast<const std::byte*>(p) + frame * frame_bytes, frame_bytes}, out, name);
    }

    DcmElement* el = nullptr;
    if (ds.findAndGetElement(DCM_PixelData, el).bad() || !el) return corrupt(name, "no pixel data");
    // DCMTK makes PixelData a DcmPixelData only for the VRs pixel data may have
    // (OB, OW, an undefined length); a forged VR gives another class.
    auto* pd = dynamic_cast<DcmPixelData*>(el);
    if (!pd) return corrupt(name, std::string("PixelData has VR ") + DcmVR(el->getVR()).getVRName() + ", not OB or OW");

    if (h.jpeg2000) {
        E_TransferSyntax x = EXS_Unknown;
        const DcmRepresentationParameter* rp = nullptr;
        pd->getOriginalRepresentationKey(x, rp);
        DcmPixelSequence* seq = nullptr;
        if (pd->getEncapsulatedRepresentation(x, rp, seq).bad() || !seq)
            return corrupt(name, "JPEG 2000 pixel data is not encapsulated");
        auto code = frame_fragments(*seq, h.frames, frame, name);
        if (!code) return code.take_error();
        std::vector<std::byte> stored(frame_bytes);
        VOLIO_TRY(decode_j2k(*code, plan.px, stored, name));
        PixelPlan interleaved = plan;
        interleaved.px.planar = false;
        return convert_frame(interleaved, stored, out, name);
    }

    PixelPlan now = plan;
    // Once, before DCMTK decodes: after it, the decoded representation is there.
    if (h.encapsulated && dcmjpeg_syntax(h.transfer_syntax_uid) && !pd->hasRepresentation(EXS_LittleEndianExplicit)) {
        E_TransferSyntax x = EXS_Unknown;
        const DcmRepresentationParameter* rp = nullptr;
        pd->getOriginalRepresentationKey(x, rp);
        DcmPixelSequence* seq = nullptr;
        if (pd->getEncapsulatedRepresentation(x, rp, seq).good() && seq)
            for (unsigned long i = 1; i < seq->card(); ++i) {
                DcmPixelItem* item = nullptr;
                Uint8* d = nullptr;
                if (seq->getItem(item, i).good() && item && item->getUint8Array(d).good() && d &&
                    dcmjpeg_scan_would_hang(d, item->getLength()))
                    return corrupt(name, "JPEG fragment " + std::to_string(i) +
                                             " has a TEM marker (FF01) before its frame header");
            }
    }
    if (h.encapsulated) {
        // DCMTK decompresses every frame in place once; later calls find it done.
        OFCondition c = ds.chooseRepresentation(EXS_LittleEndianExplicit, nullptr);
        if (c.bad())
            return make_error(Errc::corrupt, name, std::nullopt,
                              "cannot decode " + h.transfer_syntax_name + " pixel data: " + c.text());
        // Decoders may change the colour model (YBR -> RGB) and the planar configuration.
        OFString pt;
        if (ds.findAndGetOFString(DCM_PhotometricInterpretation, pt).good()) {
            if (pt == "RGB") now.px.photometric = Photometric::rgb;
            now.px.photometric_text = pt.c_str();
        }
        Uint16 planar = 0;
        if (ds.findAndGetUint16(DCM_PlanarConfiguration, planar).good()) now.px.planar = planar == 1;
        if (now.px.samples == 1) now.px.planar = false;
    }
    Uint8* p = nullptr;
    OFCondition c = el->getUint8Array(p);
    const std::uint64_t have = el->getLength();
    if (c.bad() || (!p && have)) return corrupt(name, std::string("pixel data unreadable: ") + c.text());
    if (have < (frame + 1) * frame_bytes)
        return corrupt(name, "pixel data is " + std::to_string(have) + " bytes, the header needs " +
                                 std::to_string(h.frames * frame_bytes) + " (" + std::to_string(h.frames) +
                                 " frame(s) of " + std::to_string(frame_bytes) + ")");
    std::span<const std::byte> stored(reinterpret_cast<const std::byte*>(p) + frame * frame_bytes, frame_bytes);
    if (h.big_endian && !h.encapsulated && now.px.bits_allocated == 32) {
        // DCMTK swaps OW pixel data as 16-bit words; 32-bit samples need their halves swapped too.
        std::vector<std::byte> fixed(stored.begin(), stored.end());
        for (std::size_t i = 0; i + 3 < fixed.size(); i += 4) {
            std::swap(fixed[i], fixed[i + 2]);
            std::swap(fixed[i + 1], fixed[i + 3]);
        }
        return convert_frame(now, fixed, out, name);
    }
    return convert_frame(now, stored, out, name);
}

void locate_native_pixels(DcmDataset& ds, SliceHeader& h) {
    h.pixel_offset = h.file_size = 0;
    const bool implicit = h.transfer_syntax_uid == "1.2.840.10008.1.2";
    const bool explicit_le = h.transfer_syntax_uid == "1.2.840.10008.1.2.1";
    if (h.file.empty() || h.encapsulated || h.big_endian || h.px.float_bits || !(implicit || explicit_le) ||
        h.pixel_bytes == 0 || h.pixel_bytes == 0xFFFFFFFFu)
        return;
    const unsigned long n = ds.card();
    DcmElement* last = n ? ds.getElement(n - 1) : nullptr;
    if (!last || last->getTag() != DCM_PixelData) return;
    const int fd = ::open(h.file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st {};
    unsigned char head[12];
    const std::uint64_t size = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) ? static_cast<std::uint64_t>(st.st_size) : 0;
    const std::uint64_t header_bytes = implicit ? 8 : 12;
    bool ok = size >= h.pixel_bytes + header_bytes + 132;
    if (ok) {
        const std::uint64_t at = size - h.pixel_bytes - header_bytes;
        ok = ::pread(fd, head, header_bytes, static_cast<off_t>(at)) == static_cast<ssize_t>(header_bytes);
    }
    ::close(fd);
    if (!ok) return;
    // (7FE0,0010), then VR OB/OW and two reserved bytes when explicit, then the 32-bit length.
    if (!(head[0] == 0xE0 && head[1] == 0x7F && head[2] == 0x10 && head[3] == 0x00)) return;
    const unsigned char* len = head + 4;
    if (!implicit) {
        if (!(head[4] == 'O' && (head[5] == 'W' || head[5] == 'B') && head[6] == 0 && head[7] == 0)) return;
        len = head + 8;
    }
    const std::uint64_t length = std::uint64_t{len[0]} | std::uint64_t{len[1]} << 8 | std::uint64_t{len[2]} << 16 |
                                 std::uint64_t{len[3]} << 24;
    if (length != h.pixel_bytes) return;
    h.pixel_offset = size - h.pixel_bytes;
    h.file_size = size;
}

Status read_native_frame(const SliceHeader& h, const PixelPlan& plan, std::uint64_t frame, std::span<std::byte> out) {
    const std::uint64_t frame_bytes = stored_frame_bytes(plan.px);
    if (!h.pixel_offset || frame >= h.frames || (frame + 1) * frame_bytes > h.pixel_bytes)
        return make_error(Errc::internal, h.file, std::nullopt, "read_native_frame: frame not in the located pixel data");
    const int fd = ::open(h.file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return make_error(Errc::cannot_open, h.file, std::nullopt, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0 || static_cast<std::uint64_t>(st.st_size) != h.file_size) {
        ::close(fd);
        return make_error(Errc::cannot_open, h.file, std::nullopt, "changed while the series was being read");
    }
    // Same-width samples, interleaved, no palette: converted in place in `out`;
    // otherwise through a buffer of the stored frame.
    const bool in_place = !plan.palette && !(plan.px.planar && plan.px.samples > 1) &&
                          sample_size(plan.out) * plan.channels == std::uint64_t{plan.px.samples} * (plan.px.bits_allocated / 8) &&
                          out.size() == frame_bytes;
    std::vector<std::byte> buffer;
    std::span<std::byte> target = out;
    if (!in_place) {
        buffer.resize(static_cast<std::size_t>(frame_bytes));
        target = buffer;
    }
    std::uint64_t done = 0;
    const std::uint64_t at = h.pixel_offset + frame * frame_bytes;
    while (done < frame_bytes) {
        const ssize_t r = ::pread(fd, target.data() + done, static_cast<std::size_t>(frame_bytes - done),
                                  static_cast<off_t>(at + done));
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) {
            const int e = errno;
            ::close(fd);
            return make_error(r < 0 ? Errc::cannot_open : Errc::corrupt, h.file, at + done,
                              r < 0 ? std::string("read failed: ") + std::strerror(e) : std::string("pixel data cut short"));
        }
        done += static_cast<std::uint64_t>(r);
    }
    ::close(fd);
    return convert_frame(plan, std::span<const std::byte>(target.data(), static_cast<std::size_t>(frame_bytes)), out,
                         h.file);
}

}  // namespace volio::dicom
