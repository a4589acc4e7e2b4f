// Writes a DICOM series for bench/dicom_series.sh: N files of SIDE x SIDE
// 16-bit MR images, explicit VR little endian, with a header the size and shape
// of a scanner's (about 60 attributes, a referenced-image sequence and an 8 kB
// private block as Siemens' CSA headers are). File names are shuffled.
//   dicom_series_gen OUTDIR N SIDE
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dctk.h"

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: dicom_series_gen OUTDIR N SIDE\n");
        return 2;
    }
    const std::filesystem::path dir = argv[1];
    const int n = std::atoi(argv[2]), side = std::atoi(argv[3]);
    if (n < 1 || side < 1 || side > 65535) return 2;
    std::filesystem::create_directories(dir);
    std::vector<int> names(static_cast<std::size_t>(n));
    std::iota(names.begin(), names.end(), 0);
    std::shuffle(names.begin(), names.end(), std::mt19937(7));
    std::vector<Uint16> px(static_cast<std::size_t>(side) * static_cast<std::size_t>(side));
    std::vector<Uint8> csa(8192);
    for (std::size_t i = 0; i < csa.size(); ++i) csa[i] = static_cast<Uint8>(i * 31 + 7);
    char uid[100];
    for (int z = 0; z < n; ++z) {
        DcmFileFormat ff;
        DcmDataset* ds = ff.getDataset();
        ds->putAndInsertString(DCM_SpecificCharacterSet, "ISO_IR 100");
        ds->putAndInsertString(DCM_ImageType, "ORIGINAL\\PRIMARY\\M\\ND");
        ds->putAndInsertString(DCM_SOPClassUID, UID_MRImageStorage);
        ds->putAndInsertString(DCM_SOPInstanceUID, dcmGenerateUniqueIdentifier(uid));
        for (auto tag : {DCM_StudyDate, DCM_SeriesDate, DCM_AcquisitionDate, DCM_ContentDate})
            ds->putAndInsertString(tag, "20240115");
        ds->putAndInsertString(DCM_StudyTime, "101500.000000");
        ds->putAndInsertString(DCM_AcquisitionTime, "101733.125000");
        ds->putAndInsertString(DCM_Modality, "MR");
        ds->putAndInsertString(DCM_Manufacturer, "SIEMENS");
        ds->putAndInsertString(DCM_InstitutionName, "Bench Hospital");
        ds->putAndInsertString(DCM_ReferringPhysicianName, "Doe^John");
        ds->putAndInsertString(DCM_StudyDescription, "bench^head");
        ds->putAndInsertString(DCM_SeriesDescription, "t1_bench");
        ds->putAndInsertString(DCM_ManufacturerModelName, "Prisma");
        ds->putAndInsertString(DCM_PatientName, "Bench^Patient");
        ds->putAndInsertString(DCM_PatientID, "B0001");
        ds->putAndInsertString(DCM_PatientBirthDate, "19700101");
        ds->putAndInsertString(DCM_PatientSex, "O");
        ds->putAndInsertString(DCM_PatientAge, "054Y");
        ds->putAndInsertString(DCM_BodyPartExamined, "HEAD");
        ds->putAndInsertString(DCM_ScanningSequence, "GR\\IR");
        ds->putAndInsertString(DCM_SequenceVariant, "SK\\SP\\MP");
        ds->putAndInsertString(DCM_SliceThickness, "1");
        ds->putAndInsertString(DCM_RepetitionTime, "2300");
        ds->putAndInsertString(DCM_EchoTime, "2.98");
        ds->putAndInsertString(DCM_InversionTime, "900");
        ds->putAndInsertString(DCM_MagneticFieldStrength, "3");
        ds->putAndInsertString(DCM_SpacingBetweenSlices, "1");
        ds->putAndInsertString(DCM_ProtocolName, "t1_mprage_bench");
        ds->putAndInsertString(DCM_FlipAngle, "9");
        ds->putAndInsertString(DCM_PatientPosition, "HFS");
        ds->putAndInsertString(DCM_StudyInstanceUID, "1.2.826.0.1.3680043.9.9999.16.1");
        ds->putAndInsertString(DCM_SeriesInstanceUID, "1.2.826.0.1.3680043.9.9999.16.2");
        ds->putAndInsertString(DCM_StudyID, "1");
        ds->putAndInsertString(DCM_SeriesNumber, "3");
        ds->putAndInsertString(DCM_AcquisitionNumber, "1");
        ds->putAndInsertString(DCM_InstanceNumber, std::to_string(z + 1).c_str());
        char pos[96];
        std::snprintf(pos, sizeof pos, "-%d.5\\-%d.25\\%.4f", side / 2, side / 2, -40.0 + 1.0 * z);
        ds->putAndInsertString(DCM_ImagePositionPatient, pos);
        ds->putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\1\\0");
        ds->putAndInsertString(DCM_FrameOfReferenceUID, "1.2.826.0.1.3680043.9.9999.16.3");
        ds->putAndInsertString(DCM_SliceLocation, std::to_string(-40 + z).c_str());
        ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
        ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
        ds->putAndInsertUint16(DCM_Rows, static_cast<Uint16>(side));
        ds->putAndInsertUint16(DCM_Columns, static_cast<Uint16>(side));
        ds->putAndInsertString(DCM_PixelSpacing, "1\\1");
        ds->putAndInsertUint16(DCM_BitsAllocated, 16);
        ds->putAndInsertUint16(DCM_BitsStored, 12);
        ds->putAndInsertUint16(DCM_HighBit, 11);
        ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
        ds->putAndInsertString(DCM_WindowCenter, "600");
        ds->putAndInsertString(DCM_WindowWidth, "1200");
        DcmItem* ref = nullptr;
        if (ds->findOrCreateSequenceItem(DCM_ReferencedImageSequence, ref, -2).good() && ref) {
            ref->putAndInsertString(DCM_ReferencedSOPClassUID, UID_MRImageStorage);
            ref->putAndInsertString(DCM_ReferencedSOPInstanceUID, "1.2.826.0.1.3680043.9.9999.16.4");
        }
        // A private block as scanners write one (Siemens CSA image header: OB, some kB).
        ds->putAndInsertString(DcmTag(0x0029, 0x0010, EVR_LO), "SIEMENS CSA HEADER");
        auto* block = new DcmOtherByteOtherWord(DcmTag(0x0029, 0x1010, EVR_OB));
        block->putUint8Array(csa.data(), static_cast<unsigned long>(csa.size()));
        ds->insert(block, true);
        for (std::size_t i = 0; i < px.size(); ++i)
            px[i] = static_cast<Uint16>((i * 7 + static_cast<std::size_t>(z) * 131) % 4096);
        ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
        char name[32];
        std::snprintf(name, sizeof name, "IM%05d.dcm", names[static_cast<std::size_t>(z)]);
        if (ff.saveFile((dir / name).c_str(), EXS_LittleEndianExplicit).bad()) {
            std::fprintf(stderr, "dicom_series_gen: cannot write %s\n", (dir / name).c_str());
            return 1;
        }
    }
    return 0;
}
