// NIfTI header <-> volume model. The geometry: NIfTI maps voxel indices to
// RAS+ millimetres (x to the Right, y Anterior, z Superior) through the sform
// or the qform; the reader gives LPS+ (frame LPS, as ITK reads NIfTI), so x and
// y change sign. The writer converts any patient frame; a frameless volume is taken as LPS.
// Choice on reading, as nibabel and ITK make it: the sform when sform_code > 0,
// else the qform when qform_code > 0, else pixdim alone (spacing, no position
// or orientation). Writing puts the same affine in both.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "formats/nifti/nifti.h"

namespace volio::nifti {

namespace {

using Mat3 = std::array<std::array<double, 3>, 3>;  // [row][column]

const char* datatype_name(int dt) {
    switch (dt) {
        case 1: return "binary";
        case dt_uint8: return "uint8";
        case dt_int16: return "int16";
        case dt_int32: return "int32";
        case dt_float32: return "float32";
        case dt_complex64: return "complex64";
        case dt_float64: return "float64";
        case dt_rgb24: return "RGB24";
        case dt_int8: return "int8";
        case dt_uint16: return "uint16";
        case dt_uint32: return "uint32";
        case dt_int64: return "int64";
        case dt_uint64: return "uint64";
        case dt_float128: return "float128";
        case dt_complex128: return "complex128";
        case dt_complex256: return "complex256";
        case dt_rgba32: return "RGBA32";
    }
    return "unknown";
}

struct TypeMap {
    int datatype;
    SampleType type;
    std::uint32_t channels;
};
constexpr TypeMap kTypes[] = {
    {dt_uint8, SampleType::u8, 1},   {dt_int8, SampleType::i8, 1},       {dt_uint16, SampleType::u16, 1},
    {dt_int16, SampleType::i16, 1},  {dt_uint32, SampleType::u32, 1},    {dt_int32, SampleType::i32, 1},
    {dt_float32, SampleType::f32, 1}, {dt_float64, SampleType::f64, 1}, {dt_rgb24, SampleType::u8, 3},
    {dt_rgba32, SampleType::u8, 4},
};

// Metres, millimetres, micrometres (xyzt_units & 7) to mm; unknown (0) is mm, as nibabel takes it.
double space_factor(int units) {
    switch (units & 7) {
        case 1: return 1000.0;
        case 3: return 0.001;
        default: return 1.0;
    }
}
// Seconds, milliseconds, microseconds (xyzt_units & 0x38) to s; 0 when not a time unit.
double time_factor(int units) {
    switch (units & 0x38) {
        case 8: return 1.0;
        case 16: return 0.001;
        case 24: return 1e-6;
        case 0: return 1.0;  // unknown: taken as seconds
    }
    return 0.0;  // Hz, ppm, rad/s: dim 4 is not time
}

// nifti1_io's nifti_quatern_to_mat44: the rotation of quaternion (a, b, c, d).
Mat3 quatern_to_rotation(double b, double c, double d) {
    double a = 1.0 - (b * b + c * c + d * d);
    if (a < 1e-7) {  // (b, c, d) a unit vector: a 180 degree rotation
        a = 1.0 / std::sqrt(b * b + c * c + d * d);
        b *= a, c *= a, d *= a;
        a = 0.0;
    } else {
        a = std::sqrt(a);
    }
    return {{{a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)},
             {2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b)},
             {2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b}}};
}

// nifti1_io's nifti_mat44_to_quatern for a proper rotation `r`: (b, c, d) with a >= 0.
std::array<double, 3> rotation_to_quatern(const Mat3& r) {
    double a = r[0][0] + r[1][1] + r[2][2] + 1.0, b, c, d;
    if (a > 0.5) {
        a = 0.5 * std::sqrt(a);
        b = 0.25 * (r[2][1] - r[1][2]) / a;
        c = 0.25 * (r[0][2] - r[2][0]) / a;
        d = 0.25 * (r[1][0] - r[0][1]) / a;
    } else {
        const double xd = 1.0 + r[0][0] - (r[1][1] + r[2][2]);
        const double yd = 1.0 + r[1][1] - (r[0][0] + r[2][2]);
        const double zd = 1.0 + r[2][2] - (r[0][0] + r[1][1]);
        if (xd > 1.0) {
            b = 0.5 * std::sqrt(xd);
            c = 0.25 * (r[0][1] + r[1][0]) / b;
            d = 0.25 * (r[0][2] + r[2][0]) / b;
            a = 0.25 * (r[2][1] - r[1][2]) / b;
        } else if (yd > 1.0) {
            c = 0.5 * std::sqrt(yd);
            b = 0.25 * (r[0][1] + r[1][0]) / c;
            d = 0.25 * (r[1][2] + r[2][1]) / c;
            a = 0.25 * (r[0][2] - r[2][0]) / c;
        } else {
            d = 0.5 * std::sqrt(zd);
            b = 0.25 * (r[0][2] + r[2][0]) / d;
            c = 0.25 * (r[1][2] + r[2][1]) / d;
            a = 0.25 * (r[1][0] - r[0][1]) / d;
        }
        if (a < 0.0) b = -b, c = -c, d = -d;
    }
    return {b, c, d};
}

double det(const Mat3& m) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

std::string num(double v) {
    char buf[40];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

}  // namespace

Result<std::pair<Spec, Layout>> to_spec(const Header& h, const std::string& file, std::vector<Note>& notes) {
    auto fail = [&](Errc c, std::uint64_t offset, std::string msg) -> Error {
        return make_error(c, file, offset, std::move(msg));
    };
    const std::uint64_t dim_at = h.version == 1 ? 40 : 16, type_at = h.version == 1 ? 70 : 12;
    Spec s;
    Layout L;
    const TypeMap* tm = nullptr;
    for (const auto& t : kTypes)
        if (t.datatype == h.datatype) tm = &t;
    if (!tm)
        return fail(Errc::unsupported, type_at,
                    "NIfTI datatype " + std::to_string(h.datatype) + " (" + datatype_name(h.datatype) +
                        ") is not a type the volume model holds; volio reads uint8, int8, uint16, int16, uint32, "
                        "int32, float32, float64, RGB24 and RGBA32 (and --type converts between those)");
    const int want_bits = static_cast<int>(sample_size(tm->type) * 8 * tm->channels);
    if (h.bitpix != want_bits)
        return fail(Errc::corrupt, type_at + 2,
                    "NIfTI bitpix " + std::to_string(h.bitpix) + " does not match datatype " + datatype_name(h.datatype) +
                        " (" + std::to_string(want_bits) + " bits)");
    s.type = tm->type;
    L.file_channels = tm->channels;

    const std::int64_t nd = h.dim[0];
    if (nd < 1 || nd > 7)
        return fail(Errc::corrupt, dim_at, "NIfTI dim[0] is " + std::to_string(nd) + " (the number of dimensions, 1 to 7)");
    std::array<std::uint64_t, 8> n{};
    n.fill(1);
    for (int i = 1; i <= nd; ++i) {
        if (h.dim[i] < 1)
            return fail(Errc::corrupt, dim_at + static_cast<std::uint64_t>(i) * (h.version == 1 ? 2 : 8),
                        "NIfTI dim[" + std::to_string(i) + "] is " + std::to_string(h.dim[i]) + " (sizes must be positive)");
        n[i] = static_cast<std::uint64_t>(h.dim[i]);
    }
    if (n[6] > 1 || n[7] > 1)
        return fail(Errc::unsupported, dim_at,
                    "NIfTI dims 6 and 7 are " + std::to_string(n[6]) + " and " + std::to_string(n[7]) +
                        "; volio holds at most 5 (x, y, z, time, components)");
    if (n[5] > 1 && tm->channels > 1)
        return fail(Errc::unsupported, dim_at, "NIfTI " + std::string(datatype_name(h.datatype)) +
                                                   " data with components in dim 5: volio holds one channel axis");
    s.dims = {n[1], n[2], n[3]};
    s.frames = n[4];
    L.planes = n[5];
    // Checked before set_channels() allocates one entry per channel; the gate checks the limit.
    if (L.planes > 65536)
        return fail(Errc::limit_exceeded, dim_at, "NIfTI dim[5] of " + std::to_string(L.planes) + " components");
    s.set_channels(static_cast<std::uint32_t>(L.planes * tm->channels));
    s.reset_ranges();

    // Spacing, time step.
    const double sf = space_factor(h.xyzt_units);
    for (int i = 0; i < 3; ++i) {
        const double p = std::fabs(h.pixdim[i + 1]) * sf;
        if (std::isfinite(p) && p > 0) s.spacing[i] = p;
        else if (static_cast<std::int64_t>(i) < nd)
            notes.push_back({"pixdim-invalid", 76, "NIfTI pixdim[" + std::to_string(i + 1) + "] is " +
                                                      num(h.pixdim[i + 1]) + ": spacing 1 mm taken"});
    }
    const double tf = time_factor(h.xyzt_units);
    if (s.frames > 1 && tf > 0 && std::isfinite(h.pixdim[4]) && h.pixdim[4] > 0) s.frame_duration = h.pixdim[4] * tf;

    // Geometry: the affine's columns are the axes (RAS, in the file's units).
    std::optional<std::array<std::array<double, 4>, 3>> affine;
    if (h.sform_code > 0) {
        affine = h.srow;
    } else if (h.qform_code > 0) {
        const Mat3 r = quatern_to_rotation(h.quatern_b, h.quatern_c, h.quatern_d);
        const double qfac = h.pixdim[0] < 0 ? -1.0 : 1.0;
        std::array<std::array<double, 4>, 3> a{};
        const double step[3] = {h.pixdim[1], h.pixdim[2], h.pixdim[3] * qfac};
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 3; ++col) a[row][col] = r[row][col] * step[col];
        a[0][3] = h.qoffset_x, a[1][3] = h.qoffset_y, a[2][3] = h.qoffset_z;
        affine = a;
    }
    if (affine) {
        const auto& a = *affine;
        bool ok = true;
        std::array<double, 3> len{};
        for (int col = 0; col < 3; ++col) {
            len[col] = std::sqrt(a[0][col] * a[0][col] + a[1][col] * a[1][col] + a[2][col] * a[2][col]);
            if (!std::isfinite(len[col]) || len[col] <= 0) ok = false;
        }
        for (int row = 0; row < 3; ++row)
            if (!std::isfinite(a[row][3])) ok = false;
        if (!ok) {
            notes.push_back({"affine-invalid", std::nullopt,
                             std::string("NIfTI ") + (h.sform_code > 0 ? "sform" : "qform") +
                                 " has a zero or non-finite axis: pixdim alone taken (no position or orientation)"});
        } else {
            const double flip[3] = {-1, -1, 1};  // RAS -> LPS
            s.frame = Frame::lps;
            std::array<double, 3> origin{};
            for (int i = 0; i < 3; ++i) {
                s.spacing[i] = len[i] * sf;
                for (int j = 0; j < 3; ++j) s.orientation[3 * i + j] = flip[j] * a[j][i] / len[i];
                origin[i] = flip[i] * a[i][3] * sf;
            }
            // The model keeps the centre of the volume, NIfTI the centre of voxel (0, 0, 0).
            for (int j = 0; j < 3; ++j) {
                s.position[j] = origin[j];
                for (int i = 0; i < 3; ++i)
                    s.position[j] += s.orientation[3 * i + j] * s.spacing[i] * (static_cast<double>(s.dims[i]) - 1) / 2;
            }
        }
    }

    if (std::isfinite(h.scl_slope) && h.scl_slope != 0 && std::isfinite(h.scl_inter) &&
        (h.scl_slope != 1 || h.scl_inter != 0))
        s.rescale = Rescale{h.scl_slope, h.scl_inter};
    if (std::isfinite(h.cal_min) && std::isfinite(h.cal_max) && h.cal_max > h.cal_min)
        s.window = Window{(h.cal_min + h.cal_max) / 2, h.cal_max - h.cal_min};

    s.metadata.emplace_back("nifti:version", std::to_string(h.version));
    s.metadata.emplace_back("nifti:qform_code", std::to_string(h.qform_code));
    s.metadata.emplace_back("nifti:sform_code", std::to_string(h.sform_code));
    if (h.intent_code != 0) s.metadata.emplace_back("nifti:intent_code", std::to_string(h.intent_code));
    if (!h.intent_name.empty()) s.metadata.emplace_back("nifti:intent_name", h.intent_name);
    if (!h.descrip.empty()) s.metadata.emplace_back("nifti:descrip", h.descrip);
    if (!h.aux_file.empty()) s.metadata.emplace_back("nifti:aux_file", h.aux_file);
    return std::pair<Spec, Layout>{std::move(s), L};
}

Result<Header> from_spec(const Spec& spec, int version, bool big_endian, bool pair, const std::string& file) {
    Spec s = spec;
    convert_frame(s, Frame::lps);
    Header h;
    h.big_endian = big_endian;
    h.pair = pair;
    const std::uint32_t c = s.channel_count();
    const bool rgb = s.type == SampleType::u8 && (c == 3 || c == 4);
    std::array<std::uint64_t, 5> n{s.dims[0], s.dims[1], s.dims[2], s.frames, rgb ? 1u : c};
    int nd = 3;
    if (n[3] > 1) nd = 4;
    if (n[4] > 1) nd = 5;
    const bool fits1 = std::all_of(n.begin(), n.end(), [](std::uint64_t v) { return v <= 32767; });
    if (version == 1 && !fits1)
        return make_error(Errc::unsupported, file, std::nullopt,
                          "NIfTI-1 holds at most 32767 samples along an axis; write NIfTI-2 (option version=2)");
    h.version = version == 0 ? (fits1 ? 1 : 2) : version;
    h.dim[0] = nd;
    for (int i = 0; i < 5; ++i) h.dim[i + 1] = static_cast<std::int64_t>(n[i]);
    for (int i = 6; i < 8; ++i) h.dim[i] = 1;
    for (const auto& t : kTypes)
        if (t.type == s.type && t.channels == (rgb ? c : 1)) h.datatype = t.datatype;
    h.bitpix = static_cast<int>(sample_size(s.type) * 8 * (rgb ? c : 1));
    if (n[4] > 1) h.intent_code = kIntentVector;
    h.xyzt_units = 2 | 8;  // mm, s
    h.pixdim = {1, s.spacing[0], s.spacing[1], s.spacing[2], s.frames > 1 ? s.frame_duration : 0, 0, 0, 0};
    h.scl_slope = s.rescale ? s.rescale->slope : 1.0;
    h.scl_inter = s.rescale ? s.rescale->intercept : 0.0;
    if (s.window && s.window->width > 0) {
        h.cal_min = s.window->center - s.window->width / 2;
        h.cal_max = s.window->center + s.window->width / 2;
    }

    // The affine (RAS) from the model's LPS geometry.
    const double flip[3] = {-1, -1, 1};
    Mat3 axes{};  // [row][column]: column i is axis i's unit vector
    std::array<double, 3> origin{};
    for (int j = 0; j < 3; ++j) {
        double o = s.position[j];
        for (int i = 0; i < 3; ++i) o -= s.orientation[3 * i + j] * s.spacing[i] * (static_cast<double>(s.dims[i]) - 1) / 2;
        origin[j] = flip[j] * o;
        for (int i = 0; i < 3; ++i) axes[j][i] = flip[j] * s.orientation[3 * i + j];
    }
    for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) h.srow[j][i] = axes[j][i] * s.spacing[i];
        h.srow[j][3] = origin[j];
    }
    // The qform: a rotation and qfac = -1 for a left-handed frame (the third axis negated).
    Mat3 r = axes;
    if (det(r) < 0) {
        h.pixdim[0] = -1;
        for (int j = 0; j < 3; ++j) r[j][2] = -r[j][2];
    }
    const auto q = rotation_to_quatern(r);
    h.quatern_b = q[0], h.quatern_c = q[1], h.quatern_d = q[2];
    h.qoffset_x = origin[0], h.qoffset_y = origin[1], h.qoffset_z = origin[2];

    // Codes: kept from a NIfTI source, else scanner-anatomical (1) as dcm2niix writes.
    h.qform_code = h.sform_code = 1;
    for (const auto& entry : s.metadata) {
        // Named, not structured bindings: clang 14 (the fuzz build) cannot capture those.
        const std::string& k = entry.first;
        const std::string& v = entry.second;
        auto code = [&](int& out, int max) {
            int x = 0;
            auto rc = std::from_chars(v.data(), v.data() + v.size(), x);
            if (rc.ec == std::errc() && rc.ptr == v.data() + v.size() && x >= 0 && x <= max) out = x;
        };
        if (k == "nifti:qform_code") code(h.qform_code, 5);
        else if (k == "nifti:sform_code") code(h.sform_code, 5);
        else if (k == "nifti:intent_code" && n[4] <= 1) code(h.intent_code, 32767);
        else if (k == "nifti:intent_name") h.intent_name = v;
        else if (k == "nifti:descrip") h.descrip = v;
        else if (k == "nifti:aux_file") h.aux_file = v;
    }
    return h;
}

}  // namespace volio::nifti
