// NIfTI-1 and NIfTI-2 (the neuroimaging formats of nifti.nimh.nih.gov): a
// binary header of 348 (NIfTI-1) or 540 (NIfTI-2) bytes, then the samples,
// in one file (.nii, .nii.gz) or as a header/data pair (.hdr + .img, either
// gzipped). spec/NIfTI.md is the normative description of what volio reads
// and writes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "volio/format.h"

namespace volio::nifti {

// The on-disk layouts, field for field as nifti1.h and nifti2.h declare them
// (both packed: NIfTI-2's 540 bytes are not a multiple of 8).
#pragma pack(push, 1)
struct Header1 {
    std::int32_t sizeof_hdr;  // 348
    char data_type[10];
    char db_name[18];
    std::int32_t extents;
    std::int16_t session_error;
    char regular;
    char dim_info;
    std::int16_t dim[8];
    float intent_p1, intent_p2, intent_p3;
    std::int16_t intent_code;
    std::int16_t datatype;
    std::int16_t bitpix;
    std::int16_t slice_start;
    float pixdim[8];
    float vox_offset;
    float scl_slope, scl_inter;
    std::int16_t slice_end;
    char slice_code;
    char xyzt_units;
    float cal_max, cal_min;
    float slice_duration;
    float toffset;
    std::int32_t glmax, glmin;
    char descrip[80];
    char aux_file[24];
    std::int16_t qform_code, sform_code;
    float quatern_b, quatern_c, quatern_d;
    float qoffset_x, qoffset_y, qoffset_z;
    float srow_x[4], srow_y[4], srow_z[4];
    char intent_name[16];
    char magic[4];  // "n+1\0" (one file) or "ni1\0" (pair)
};

struct Header2 {
    std::int32_t sizeof_hdr;  // 540
    char magic[8];            // "n+2\0\r\n\032\n" or "ni2\0\r\n\032\n"
    std::int16_t datatype;
    std::int16_t bitpix;
    std::int64_t dim[8];
    double intent_p1, intent_p2, intent_p3;
    double pixdim[8];
    std::int64_t vox_offset;
    double scl_slope, scl_inter;
    double cal_max, cal_min;
    double slice_duration;
    double toffset;
    std::int64_t slice_start, slice_end;
    char descrip[80];
    char aux_file[24];
    std::int32_t qform_code, sform_code;
    double quatern_b, quatern_c, quatern_d;
    double qoffset_x, qoffset_y, qoffset_z;
    double srow_x[4], srow_y[4], srow_z[4];
    std::int32_t slice_code;
    std::int32_t xyzt_units;
    std::int32_t intent_code;
    char intent_name[16];
    char dim_info;
    char unused_str[15];
};
#pragma pack(pop)
static_assert(sizeof(Header1) == 348 && sizeof(Header2) == 540);

// Datatype codes (nifti1.h NIFTI_TYPE_*).
enum Datatype : int {
    dt_uint8 = 2, dt_int16 = 4, dt_int32 = 8, dt_float32 = 16, dt_complex64 = 32, dt_float64 = 64,
    dt_rgb24 = 128, dt_int8 = 256, dt_uint16 = 512, dt_uint32 = 768, dt_int64 = 1024, dt_uint64 = 1280,
    dt_float128 = 1536, dt_complex128 = 1792, dt_complex256 = 2048, dt_rgba32 = 2304,
};
constexpr int kIntentVector = 1007;  // NIFTI_INTENT_VECTOR: components in dim 5

// Both versions, widened: what the reader maps and the writer fills.
struct Header {
    int version = 1;            // 1 or 2
    bool big_endian = false;
    bool pair = false;          // magic "ni1"/"ni2": the data are in a .img file
    std::array<std::int64_t, 8> dim{};
    std::array<double, 8> pixdim{};
    int datatype = 0, bitpix = 0;
    std::int64_t vox_offset = 0;
    double scl_slope = 0, scl_inter = 0, cal_min = 0, cal_max = 0;
    double slice_duration = 0, toffset = 0;
    std::int64_t slice_start = 0, slice_end = 0;
    int slice_code = 0, xyzt_units = 0, dim_info = 0;
    int intent_code = 0;
    double intent_p1 = 0, intent_p2 = 0, intent_p3 = 0;
    std::string intent_name, descrip, aux_file;
    int qform_code = 0, sform_code = 0;
    double quatern_b = 0, quatern_c = 0, quatern_d = 0;
    double qoffset_x = 0, qoffset_y = 0, qoffset_z = 0;
    std::array<std::array<double, 4>, 3> srow{};
};

// The size of the header that starts with these 4 bytes (348 or 540, in either
// byte order), or 0 when they are no NIfTI sizeof_hdr; sets `big_endian`.
std::size_t header_size(std::span<const std::byte> first4, bool& big_endian);

// Parses a whole header (header_size() bytes); `src` names errors.
Result<Header> parse_header(std::span<const std::byte> bytes, const Source& src);
// The header's bytes (348 or 540), in its byte order and with its magic.
std::vector<std::byte> encode_header(const Header& h);

// How the samples lie: channels interleaved in a voxel (RGB24, RGBA32) or as
// planes in dim 5, after the time steps.
struct Layout {
    std::uint32_t file_channels = 1;    // interleaved channels per voxel in the file
    std::uint64_t planes = 1;           // dim 5 components (planar)
};

// Header -> Spec (type, dims, geometry in LPS, rescale, window, metadata);
// the gate is not called here. Findings go to `notes`.
Result<std::pair<Spec, Layout>> to_spec(const Header& h, const std::string& file, std::vector<Note>& notes);
// Spec -> Header for the writer (version, byte order, one file or a pair).
Result<Header> from_spec(const Spec& s, int version, bool big_endian, bool pair, const std::string& file);

std::unique_ptr<Reader> make_reader();
std::unique_ptr<Writer> make_writer();

}  // namespace volio::nifti
