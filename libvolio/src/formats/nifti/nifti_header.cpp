// The NIfTI header bytes: the two on-disk layouts (nifti.h) in either byte
// order, widened to one Header and back. Nothing here interprets the values.
#include <algorithm>
#include <bit>
#include <cstring>

#include "formats/nifti/nifti.h"

namespace volio::nifti {

namespace {

template <class T>
void swap(T& v) {
    auto* p = reinterpret_cast<unsigned char*>(&v);
    std::reverse(p, p + sizeof(T));
}
template <class T, std::size_t N>
void swap(T (&a)[N]) {
    for (auto& v : a) swap(v);
}

// Every multi-byte field of a layout, for a header in the other byte order.
void swap_fields(Header1& h) {
    swap(h.sizeof_hdr); swap(h.extents); swap(h.session_error); swap(h.dim);
    swap(h.intent_p1); swap(h.intent_p2); swap(h.intent_p3); swap(h.intent_code);
    swap(h.datatype); swap(h.bitpix); swap(h.slice_start); swap(h.pixdim); swap(h.vox_offset);
    swap(h.scl_slope); swap(h.scl_inter); swap(h.slice_end); swap(h.cal_max); swap(h.cal_min);
    swap(h.slice_duration); swap(h.toffset); swap(h.glmax); swap(h.glmin);
    swap(h.qform_code); swap(h.sform_code); swap(h.quatern_b); swap(h.quatern_c); swap(h.quatern_d);
    swap(h.qoffset_x); swap(h.qoffset_y); swap(h.qoffset_z); swap(h.srow_x); swap(h.srow_y); swap(h.srow_z);
}
void swap_fields(Header2& h) {
    swap(h.sizeof_hdr); swap(h.datatype); swap(h.bitpix); swap(h.dim);
    swap(h.intent_p1); swap(h.intent_p2); swap(h.intent_p3); swap(h.pixdim); swap(h.vox_offset);
    swap(h.scl_slope); swap(h.scl_inter); swap(h.cal_max); swap(h.cal_min); swap(h.slice_duration);
    swap(h.toffset); swap(h.slice_start); swap(h.slice_end); swap(h.qform_code); swap(h.sform_code);
    swap(h.quatern_b); swap(h.quatern_c); swap(h.quatern_d); swap(h.qoffset_x); swap(h.qoffset_y);
    swap(h.qoffset_z); swap(h.srow_x); swap(h.srow_y); swap(h.srow_z); swap(h.slice_code);
    swap(h.xyzt_units); swap(h.intent_code);
}

// A fixed char field as text: up to its first NUL.
template <std::size_t N>
std::string text(const char (&f)[N]) {
    return std::string(f, static_cast<std::size_t>(std::find(f, f + N, '\0') - f));
}
template <std::size_t N>
void set_text(char (&f)[N], const std::string& s) {
    std::memset(f, 0, N);
    std::memcpy(f, s.data(), std::min(s.size(), N - 1));  // always NUL-terminated
}

// NIfTI-1 keeps these codes in a char, NIfTI-2 in an int32.
int code(char c) { return static_cast<unsigned char>(c); }
int code(std::int32_t v) { return v; }

constexpr char kMagic2Tail[] = {'\r', '\n', '\032', '\n'};

// Both layouts have the same fields under the same names: one widening for both.
template <class H>
void widen(const H& r, Header& h) {
    for (int i = 0; i < 8; ++i) {
        h.dim[i] = r.dim[i];
        h.pixdim[i] = r.pixdim[i];
    }
    h.datatype = r.datatype;
    h.bitpix = r.bitpix;
    h.scl_slope = r.scl_slope;
    h.scl_inter = r.scl_inter;
    h.cal_min = r.cal_min;
    h.cal_max = r.cal_max;
    h.slice_duration = r.slice_duration;
    h.toffset = r.toffset;
    h.slice_start = r.slice_start;
    h.slice_end = r.slice_end;
    h.slice_code = code(r.slice_code);
    h.xyzt_units = code(r.xyzt_units);
    h.dim_info = static_cast<unsigned char>(r.dim_info);
    h.intent_code = r.intent_code;
    h.intent_p1 = r.intent_p1;
    h.intent_p2 = r.intent_p2;
    h.intent_p3 = r.intent_p3;
    h.intent_name = text(r.intent_name);
    h.descrip = text(r.descrip);
    h.aux_file = text(r.aux_file);
    h.qform_code = r.qform_code;
    h.sform_code = r.sform_code;
    h.quatern_b = r.quatern_b;
    h.quatern_c = r.quatern_c;
    h.quatern_d = r.quatern_d;
    h.qoffset_x = r.qoffset_x;
    h.qoffset_y = r.qoffset_y;
    h.qoffset_z = r.qoffset_z;
    for (int j = 0; j < 4; ++j) {
        h.srow[0][j] = r.srow_x[j];
        h.srow[1][j] = r.srow_y[j];
        h.srow[2][j] = r.srow_z[j];
    }
}

template <class H, class Int, class Real>
void narrow(const Header& h, H& r) {
    for (int i = 0; i < 8; ++i) {
        r.dim[i] = static_cast<decltype(r.dim[0] + 0)>(h.dim[i]);
        r.pixdim[i] = static_cast<Real>(h.pixdim[i]);
    }
    r.datatype = static_cast<std::int16_t>(h.datatype);
    r.bitpix = static_cast<std::int16_t>(h.bitpix);
    r.scl_slope = static_cast<Real>(h.scl_slope);
    r.scl_inter = static_cast<Real>(h.scl_inter);
    r.cal_min = static_cast<Real>(h.cal_min);
    r.cal_max = static_cast<Real>(h.cal_max);
    r.slice_duration = static_cast<Real>(h.slice_duration);
    r.toffset = static_cast<Real>(h.toffset);
    r.slice_start = static_cast<decltype(r.slice_start + 0)>(h.slice_start);
    r.slice_end = static_cast<decltype(r.slice_end + 0)>(h.slice_end);
    r.slice_code = static_cast<decltype(r.slice_code)>(h.slice_code);
    r.xyzt_units = static_cast<decltype(r.xyzt_units)>(h.xyzt_units);
    r.dim_info = static_cast<char>(h.dim_info);
    r.intent_code = static_cast<decltype(r.intent_code)>(h.intent_code);
    r.intent_p1 = static_cast<Real>(h.intent_p1);
    r.intent_p2 = static_cast<Real>(h.intent_p2);
    r.intent_p3 = static_cast<Real>(h.intent_p3);
    set_text(r.intent_name, h.intent_name);
    set_text(r.descrip, h.descrip);
    set_text(r.aux_file, h.aux_file);
    r.qform_code = static_cast<Int>(h.qform_code);
    r.sform_code = static_cast<Int>(h.sform_code);
    r.quatern_b = static_cast<Real>(h.quatern_b);
    r.quatern_c = static_cast<Real>(h.quatern_c);
    r.quatern_d = static_cast<Real>(h.quatern_d);
    r.qoffset_x = static_cast<Real>(h.qoffset_x);
    r.qoffset_y = static_cast<Real>(h.qoffset_y);
    r.qoffset_z = static_cast<Real>(h.qoffset_z);
    for (int j = 0; j < 4; ++j) {
        r.srow_x[j] = static_cast<Real>(h.srow[0][j]);
        r.srow_y[j] = static_cast<Real>(h.srow[1][j]);
        r.srow_z[j] = static_cast<Real>(h.srow[2][j]);
    }
}

}  // namespace

std::size_t header_size(std::span<const std::byte> first4, bool& big_endian) {
    if (first4.size() < 4) return 0;
    std::int32_t v = 0;
    std::memcpy(&v, first4.data(), 4);
    for (int order = 0; order < 2; ++order) {
        if (v == 348 || v == 540) {
            // Swapped once: the file is in the other order than the host's.
            big_endian = (order == 1) == (std::endian::native == std::endian::little);
            return static_cast<std::size_t>(v);
        }
        swap(v);
    }
    return 0;
}

Result<Header> parse_header(std::span<const std::byte> bytes, const Source& src) {
    Header h;
    const std::size_t n = header_size(bytes, h.big_endian);
    if (n == 0) return src.error(Errc::corrupt, 0, "NIfTI sizeof_hdr is neither 348 nor 540 (in either byte order)");
    if (bytes.size() < n)
        return src.error(Errc::corrupt, bytes.size(), "NIfTI header ends after " + std::to_string(bytes.size()) +
                                                          " of " + std::to_string(n) + " bytes");
    const bool other_order = h.big_endian == (std::endian::native == std::endian::little);
    if (n == 348) {
        Header1 r;
        std::memcpy(&r, bytes.data(), sizeof r);
        if (other_order) swap_fields(r);
        const std::string m(r.magic, 4);
        if (m != std::string("n+1\0", 4) && m != std::string("ni1\0", 4))
            return src.error(Errc::unsupported, 344,
                             "no NIfTI-1 magic (\"n+1\" or \"ni1\") at offset 344: an Analyze 7.5 header, "
                             "which volio does not read");
        h.version = 1;
        h.pair = m[1] == 'i';
        widen(r, h);
        // vox_offset is a float in NIfTI-1: a whole number of bytes.
        if (!(r.vox_offset >= 0 && r.vox_offset < 9.0e15f) || r.vox_offset != static_cast<float>(static_cast<std::int64_t>(r.vox_offset)))
            return src.error(Errc::corrupt, 108, "NIfTI vox_offset " + std::to_string(r.vox_offset) +
                                                     " is not a byte offset");
        h.vox_offset = static_cast<std::int64_t>(r.vox_offset);
    } else {
        Header2 r;
        std::memcpy(&r, bytes.data(), sizeof r);
        if (other_order) swap_fields(r);
        const bool one = std::memcmp(r.magic, "n+2\0", 4) == 0, two = std::memcmp(r.magic, "ni2\0", 4) == 0;
        if (!one && !two) return src.error(Errc::corrupt, 4, "no NIfTI-2 magic (\"n+2\" or \"ni2\") at offset 4");
        if (std::memcmp(r.magic + 4, kMagic2Tail, 4) != 0)
            return src.error(Errc::corrupt, 8, "NIfTI-2 magic is not followed by \\r\\n\\032\\n (a text-mode transfer?)");
        h.version = 2;
        h.pair = two;
        widen(r, h);
        if (r.vox_offset < 0)
            return src.error(Errc::corrupt, 168, "NIfTI vox_offset " + std::to_string(r.vox_offset) + " is negative");
        h.vox_offset = r.vox_offset;
    }
    return h;
}

std::vector<std::byte> encode_header(const Header& h) {
    std::vector<std::byte> out;
    const bool other_order = h.big_endian == (std::endian::native == std::endian::little);
    if (h.version == 2) {
        Header2 r{};
        narrow<Header2, std::int32_t, double>(h, r);
        r.sizeof_hdr = 540;
        std::memcpy(r.magic, h.pair ? "ni2\0" : "n+2\0", 4);
        std::memcpy(r.magic + 4, kMagic2Tail, 4);
        r.vox_offset = h.vox_offset;
        if (other_order) swap_fields(r);
        out.resize(sizeof r);
        std::memcpy(out.data(), &r, sizeof r);
    } else {
        Header1 r{};
        narrow<Header1, std::int16_t, float>(h, r);
        r.sizeof_hdr = 348;
        r.regular = 'r';
        std::memcpy(r.magic, h.pair ? "ni1\0" : "n+1\0", 4);
        r.vox_offset = static_cast<float>(h.vox_offset);
        if (other_order) swap_fields(r);
        out.resize(sizeof r);
        std::memcpy(out.data(), &r, sizeof r);
    }
    return out;
}

}  // namespace volio::nifti
