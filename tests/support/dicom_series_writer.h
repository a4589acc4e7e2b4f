// Writes a single-frame uint16 MR series with DCMTK: one file per slice, the
// geometry of any acquisition plane (ImageOrientationPatient, ImagePositionPatient,
// PixelSpacing as DICOM states them), the pixels from a function of the voxel index.
// For the tests that need series in several planes or oblique (link DCMTK::dcmdata).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dctk.h"

namespace volio::test {

struct SeriesGeometry {
    int cols = 1, rows = 1, slices = 1;
    double col_spacing = 1, row_spacing = 1, slice_spacing = 1;  // mm along a row, a column, the normal
    std::array<double, 3> row_dir{1, 0, 0}, col_dir{0, 1, 0};   // LPS directions of a row and a column
    std::array<double, 3> centre{0, 0, 0};                      // LPS centre of the volume

    std::array<double, 3> normal() const {
        const auto& a = row_dir;
        const auto& b = col_dir;
        return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    }
    // The LPS position of voxel (c, r, k).
    std::array<double, 3> at(double c, double r, double k) const {
        const auto n = normal();
        std::array<double, 3> p{};
        for (int j = 0; j < 3; ++j)
            p[j] = centre[j] + (c - (cols - 1) / 2.0) * col_spacing * row_dir[j] +
                   (r - (rows - 1) / 2.0) * row_spacing * col_dir[j] + (k - (slices - 1) / 2.0) * slice_spacing * n[j];
        return p;
    }
};

inline std::string dicom_numbers(std::initializer_list<double> v) {
    std::ostringstream s;
    s.precision(17);
    bool first = true;
    for (double x : v) {
        if (!first) s << '\\';
        s << x;
        first = false;
    }
    return s.str();
}

// Files dir/slice_K.dcm; returns false when DCMTK cannot save one.
inline bool write_dicom_series(const std::filesystem::path& dir, const SeriesGeometry& g,
                               const std::function<std::uint16_t(int c, int r, int k)>& value,
                               const std::string& series_uid = "1.2.826.0.1.3680043.9.9999.21.1") {
    std::filesystem::create_directories(dir);
    for (int k = 0; k < g.slices; ++k) {
        DcmFileFormat ff;
        DcmDataset* ds = ff.getDataset();
        ds->putAndInsertString(DCM_SOPClassUID, UID_MRImageStorage);
        ds->putAndInsertString(DCM_SOPInstanceUID, (series_uid + "." + std::to_string(k + 1)).c_str());
        ds->putAndInsertString(DCM_SeriesInstanceUID, series_uid.c_str());
        ds->putAndInsertString(DCM_Modality, "MR");
        ds->putAndInsertString(DCM_InstanceNumber, std::to_string(k + 1).c_str());
        ds->putAndInsertUint16(DCM_Rows, static_cast<Uint16>(g.rows));
        ds->putAndInsertUint16(DCM_Columns, static_cast<Uint16>(g.cols));
        ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
        ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
        ds->putAndInsertUint16(DCM_BitsAllocated, 16);
        ds->putAndInsertUint16(DCM_BitsStored, 16);
        ds->putAndInsertUint16(DCM_HighBit, 15);
        ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
        const auto p = g.at(0, 0, k);
        ds->putAndInsertString(DCM_ImagePositionPatient, dicom_numbers({p[0], p[1], p[2]}).c_str());
        const auto& a = g.row_dir;
        const auto& b = g.col_dir;
        ds->putAndInsertString(DCM_ImageOrientationPatient, dicom_numbers({a[0], a[1], a[2], b[0], b[1], b[2]}).c_str());
        // PixelSpacing: between rows, then between columns.
        ds->putAndInsertString(DCM_PixelSpacing, dicom_numbers({g.row_spacing, g.col_spacing}).c_str());
        ds->putAndInsertString(DCM_SliceThickness, dicom_numbers({g.slice_spacing}).c_str());
        std::vector<Uint16> px(static_cast<std::size_t>(g.cols) * g.rows);
        for (int r = 0; r < g.rows; ++r)
            for (int c = 0; c < g.cols; ++c) px[static_cast<std::size_t>(r) * g.cols + c] = value(c, r, k);
        ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
        const auto file = dir / ("slice_" + std::to_string(k) + ".dcm");
        if (ff.saveFile(file.string().c_str(), EXS_LittleEndianExplicit).bad()) return false;
    }
    return true;
}

}  // namespace volio::test
