// One dataset -> SliceHeader: the pixel format, the geometry tags (classic and
// enhanced multi-frame functional groups, RT dose frame offsets) and metadata.
// Patient-identifying fields are collected only when asked for (show-phi).
#include <cmath>
#include <string_view>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dcdeftag.h"
#include "dcmtk/dcmdata/dcfilefo.h"
#include "dcmtk/dcmdata/dcitem.h"
#include "dcmtk/dcmdata/dcpixel.h"
#include "dcmtk/dcmdata/dcpixseq.h"
#include "dcmtk/dcmdata/dcxfer.h"

#include "formats/dicom/dicom.h"

namespace volio::dicom {

namespace {

std::optional<std::string> text(DcmItem& it, const DcmTagKey& tag) {
    OFString s;
    if (it.findAndGetOFStringArray(tag, s).bad()) return std::nullopt;
    return std::string(s.c_str());
}

std::optional<double> number(DcmItem& it, const DcmTagKey& tag, unsigned long pos = 0) {
    Float64 v = 0;
    if (it.findAndGetFloat64(tag, v, pos).bad() || !std::isfinite(v)) return std::nullopt;
    return v;
}

// IS values (InstanceNumber, TemporalPositionIdentifier) do not read as Float64.
std::optional<double> integer(DcmItem& it, const DcmTagKey& tag) {
    Sint32 v = 0;
    if (it.findAndGetSint32(tag, v).bad()) return std::nullopt;
    return v;
}

template <std::size_t N>
std::optional<std::array<double, N>> numbers(DcmItem& it, const DcmTagKey& tag) {
    std::array<double, N> a{};
    for (std::size_t i = 0; i < N; ++i) {
        auto v = number(it, tag, i);
        if (!v) return std::nullopt;
        a[i] = *v;
    }
    return a;
}

std::optional<std::uint32_t> us(DcmItem& it, const DcmTagKey& tag) {
    Uint16 v = 0;
    if (it.findAndGetUint16(tag, v).bad()) return std::nullopt;
    return v;
}

// The first item of sequence `seq` inside `it`, or nullptr.
DcmItem* item(DcmItem* it, const DcmTagKey& seq, unsigned long n = 0) {
    DcmItem* out = nullptr;
    if (!it || it->findAndGetSequenceItem(seq, out, static_cast<signed long>(n)).bad()) return nullptr;
    return out;
}

Photometric photometric_of(std::string_view p) {
    if (p == "MONOCHROME1") return Photometric::mono1;
    if (p == "MONOCHROME2") return Photometric::mono2;
    if (p == "RGB") return Photometric::rgb;
    if (p == "PALETTE COLOR") return Photometric::palette;
    if (p == "YBR_FULL") return Photometric::ybr_full;
    if (p == "YBR_FULL_422") return Photometric::ybr_full_422;
    return Photometric::other;
}

struct Named {
    DcmTagKey tag;
    const char* name;
};
// Kept in the metadata: what describes the acquisition, not the patient.
const Named kPlain[] = {
    {DCM_Modality, "Modality"},
    {DCM_SOPClassUID, "SOPClassUID"},
    {DCM_SeriesInstanceUID, "SeriesInstanceUID"},
    {DCM_SeriesNumber, "SeriesNumber"},
    {DCM_SeriesDescription, "SeriesDescription"},
    {DCM_StudyDescription, "StudyDescription"},
    {DCM_ImageType, "ImageType"},
    {DCM_Manufacturer, "Manufacturer"},
    {DCM_ManufacturerModelName, "ManufacturerModelName"},
    {DCM_BodyPartExamined, "BodyPartExamined"},
    {DCM_ProtocolName, "ProtocolName"},
    {DCM_PhotometricInterpretation, "PhotometricInterpretation"},
    {DCM_BitsStored, "BitsStored"},
    {DCM_SliceThickness, "SliceThickness"},
    {DCM_SpacingBetweenSlices, "SpacingBetweenSlices"},
    {DCM_RescaleType, "RescaleType"},
    {DCM_KVP, "KVP"},
    {DCM_RepetitionTime, "RepetitionTime"},
    {DCM_EchoTime, "EchoTime"},
    {DCM_MagneticFieldStrength, "MagneticFieldStrength"},
    {DCM_GantryDetectorTilt, "GantryDetectorTilt"},
    {DCM_DoseUnits, "DoseUnits"},
    {DCM_DoseGridScaling, "DoseGridScaling"},
    {DCM_LossyImageCompression, "LossyImageCompression"},
    {DCM_LossyImageCompressionMethod, "LossyImageCompressionMethod"},
};
// Patient-identifying (and dates, institutions, people): only with show-phi.
const Named kPhi[] = {
    {DCM_PatientName, "PatientName"},
    {DCM_PatientID, "PatientID"},
    {DCM_PatientBirthDate, "PatientBirthDate"},
    {DCM_PatientSex, "PatientSex"},
    {DCM_PatientAge, "PatientAge"},
    {DCM_RETIRED_OtherPatientIDs, "OtherPatientIDs"},
    {DCM_PatientAddress, "PatientAddress"},
    {DCM_AccessionNumber, "AccessionNumber"},
    {DCM_StudyID, "StudyID"},
    {DCM_StudyDate, "StudyDate"},
    {DCM_SeriesDate, "SeriesDate"},
    {DCM_AcquisitionDate, "AcquisitionDate"},
    {DCM_ContentDate, "ContentDate"},
    {DCM_InstitutionName, "InstitutionName"},
    {DCM_InstitutionAddress, "InstitutionAddress"},
    {DCM_ReferringPhysicianName, "ReferringPhysicianName"},
    {DCM_PerformingPhysicianName, "PerformingPhysicianName"},
    {DCM_OperatorsName, "OperatorsName"},
    {DCM_StudyInstanceUID, "StudyInstanceUID"},
};

std::optional<Palette> read_palette(DcmItem& ds) {
    const DcmTagKey desc[3] = {DCM_RedPaletteColorLookupTableDescriptor, DCM_GreenPaletteColorLookupTableDescriptor,
                               DCM_BluePaletteColorLookupTableDescriptor};
    const DcmTagKey data[3] = {DCM_RedPaletteColorLookupTableData, DCM_GreenPaletteColorLookupTableData,
                               DCM_BluePaletteColorLookupTableData};
    Palette p;
    for (int c = 0; c < 3; ++c) {
        Uint16 d[3] = {0, 0, 0};
        for (unsigned long i = 0; i < 3; ++i)
            if (ds.findAndGetUint16(desc[c], d[i], i).bad()) return std::nullopt;
        const std::uint32_t entries = d[0] == 0 ? 65536u : d[0];
        if (c == 0) {
            p.entries = entries;
            p.first = d[1];  // US; an SS descriptor reads the same for first values >= 0
            p.bits = d[2] <= 8 ? 8 : 16;
        } else if (entries != p.entries) {
            return std::nullopt;
        }
        const Uint16* words = nullptr;
        unsigned long n = 0;
        if (ds.findAndGetUint16Array(data[c], words, &n).bad() || !words) return std::nullopt;
        p.lut[c].resize(entries);
        if (n >= entries) {
            for (std::uint32_t i = 0; i < entries; ++i) p.lut[c][i] = words[i];
        } else if (p.bits == 8 && 2 * n >= entries) {
            // 8-bit entries packed two to a word (little-endian byte order)
            for (std::uint32_t i = 0; i < entries; ++i)
                p.lut[c][i] = static_cast<std::uint16_t>((words[i / 2] >> (8 * (i % 2))) & 0xff);
        } else {
            return std::nullopt;
        }
        if (p.bits == 8)
            for (auto& v : p.lut[c]) v = static_cast<std::uint16_t>(v > 255 ? v >> 8 : v);
    }
    return p;
}

}  // namespace

Result<SliceHeader> read_header(DcmDataset& ds, const std::string& name, bool show_phi) {
    SliceHeader h;
    h.file = name;
    auto fail = [&](std::string msg) { return make_error(Errc::corrupt, name, std::nullopt, std::move(msg)); };

    const DcmXfer xfer(ds.getOriginalXfer());
    h.transfer_syntax_uid = xfer.getXferID();
    h.transfer_syntax_name = xfer.getXferName();
    h.encapsulated = xfer.isEncapsulated();
    h.big_endian = xfer.isBigEndian();
    const E_TransferSyntax xs = xfer.getXfer();
    h.jpeg2000 = xs == EXS_JPEG2000LosslessOnly || xs == EXS_JPEG2000 ||
                 xs == EXS_JPEG2000MulticomponentLosslessOnly || xs == EXS_JPEG2000Multicomponent;

    h.sop_class = text(ds, DCM_SOPClassUID).value_or("");
    if (h.sop_class == "1.2.840.10008.1.3.10" || ds.tagExists(DCM_DirectoryRecordSequence)) {
        h.is_dicomdir = true;
        return h;
    }
    h.series_uid = text(ds, DCM_SeriesInstanceUID).value_or("");
    h.modality = text(ds, DCM_Modality).value_or("");
    h.description = text(ds, DCM_SeriesDescription).value_or("");
    h.series_number = text(ds, DCM_SeriesNumber).value_or("");

    // Pixel format.
    auto rows = us(ds, DCM_Rows), cols = us(ds, DCM_Columns);
    if (!rows || !cols) return fail("no Rows/Columns: not an image");
    h.px.rows = *rows;
    h.px.cols = *cols;
    h.px.samples = us(ds, DCM_SamplesPerPixel).value_or(1);
    h.px.photometric_text = text(ds, DCM_PhotometricInterpretation).value_or("MONOCHROME2");
    h.px.photometric = photometric_of(h.px.photometric_text);
    h.px.planar = us(ds, DCM_PlanarConfiguration).value_or(0) == 1;
    DcmElement* pixel = nullptr;
    if (ds.findAndGetElement(DCM_PixelData, pixel).good() && pixel) {
        auto ba = us(ds, DCM_BitsAllocated);
        if (!ba) return fail("no BitsAllocated");
        h.px.bits_allocated = *ba;
        h.px.bits_stored = us(ds, DCM_BitsStored).value_or(*ba);
        h.px.high_bit = us(ds, DCM_HighBit).value_or(h.px.bits_stored - 1);
        h.px.is_signed = us(ds, DCM_PixelRepresentation).value_or(0) == 1;
    } else if (ds.findAndGetElement(DCM_FloatPixelData, pixel).good() && pixel) {
        h.px.float_bits = h.px.bits_allocated = h.px.bits_stored = 32;
        h.px.high_bit = 31;
        h.px.is_signed = true;
    } else if (ds.findAndGetElement(DCM_DoubleFloatPixelData, pixel).good() && pixel) {
        h.px.float_bits = h.px.bits_allocated = h.px.bits_stored = 64;
        h.px.high_bit = 63;
        h.px.is_signed = true;
    } else {
        return fail("no pixel data");
    }
    if (!h.encapsulated || h.px.float_bits) {
        h.pixel_bytes = pixel->getLengthField();
    } else {
        E_TransferSyntax x = EXS_Unknown;
        const DcmRepresentationParameter* rp = nullptr;
        auto* pd = static_cast<DcmPixelData*>(pixel);
        pd->getOriginalRepresentationKey(x, rp);
        DcmPixelSequence* seq = nullptr;
        if (pd->getEncapsulatedRepresentation(x, rp, seq).good() && seq && seq->card() > 0) h.fragments = seq->card() - 1;
    }
    if (h.px.photometric == Photometric::palette) {
        h.palette = read_palette(ds);
        if (!h.palette) return fail("PALETTE COLOR without a usable lookup table");
    }
    Sint32 frames = 1;
    if (ds.findAndGetSint32(DCM_NumberOfFrames, frames).good()) {
        if (frames < 1) return fail("NumberOfFrames is " + std::to_string(frames));
        h.frames = static_cast<std::uint64_t>(frames);
    }

    // Geometry: the classic tags, then what the enhanced functional groups say.
    h.position = numbers<3>(ds, DCM_ImagePositionPatient);
    h.orientation = numbers<6>(ds, DCM_ImageOrientationPatient);
    if (auto ps = numbers<2>(ds, DCM_PixelSpacing)) h.pixel_spacing = ps;
    else if (auto ips = numbers<2>(ds, DCM_ImagerPixelSpacing)) h.pixel_spacing = ips;
    h.slice_thickness = number(ds, DCM_SliceThickness);
    h.spacing_between_slices = number(ds, DCM_SpacingBetweenSlices);
    if (auto rs = number(ds, DCM_RescaleSlope)) h.rescale = std::pair{*rs, number(ds, DCM_RescaleIntercept).value_or(0)};
    if (auto wc = number(ds, DCM_WindowCenter))
        if (auto ww = number(ds, DCM_WindowWidth)) h.window = std::pair{*wc, *ww};
    {
        // US or SS by PixelRepresentation; both read as numbers here.
        Uint16 u = 0;
        Sint16 v = 0;
        std::optional<double> lo, hi;
        if (ds.findAndGetUint16(DCM_SmallestImagePixelValue, u).good()) lo = h.px.is_signed ? static_cast<Sint16>(u) : u;
        else if (ds.findAndGetSint16(DCM_SmallestImagePixelValue, v).good()) lo = v;
        if (ds.findAndGetUint16(DCM_LargestImagePixelValue, u).good()) hi = h.px.is_signed ? static_cast<Sint16>(u) : u;
        else if (ds.findAndGetSint16(DCM_LargestImagePixelValue, v).good()) hi = v;
        if (lo && hi && *lo <= *hi) h.value_range = std::pair{*lo, *hi};
    }
    h.instance_number = integer(ds, DCM_InstanceNumber).value_or(0);
    h.time_key = integer(ds, DCM_TemporalPositionIdentifier)
                     .value_or(number(ds, DCM_TriggerTime).value_or(number(ds, DCM_AcquisitionTime).value_or(0)));

    DcmItem* shared = item(&ds, DCM_SharedFunctionalGroupsSequence);
    DcmItem* first = item(&ds, DCM_PerFrameFunctionalGroupsSequence);
    for (DcmItem* g : {shared, first}) {
        if (!g) continue;
        if (DcmItem* m = item(g, DCM_PixelMeasuresSequence)) {
            if (auto ps = numbers<2>(*m, DCM_PixelSpacing)) h.pixel_spacing = ps;
            if (auto t = number(*m, DCM_SliceThickness)) h.slice_thickness = t;
            if (auto s = number(*m, DCM_SpacingBetweenSlices)) h.spacing_between_slices = s;
        }
        if (DcmItem* o = item(g, DCM_PlaneOrientationSequence))
            if (auto iop = numbers<6>(*o, DCM_ImageOrientationPatient)) h.orientation = iop;
        if (DcmItem* t = item(g, DCM_PixelValueTransformationSequence))
            if (auto rs = number(*t, DCM_RescaleSlope))
                h.rescale = std::pair{*rs, number(*t, DCM_RescaleIntercept).value_or(0)};
        if (DcmItem* w = item(g, DCM_FrameVOILUTSequence))
            if (auto wc = number(*w, DCM_WindowCenter))
                if (auto ww = number(*w, DCM_WindowWidth)) h.window = std::pair{*wc, *ww};
    }
    if (first) {
        // Per-frame positions; the item count must match NumberOfFrames.
        DcmSequenceOfItems* seq = nullptr;
        if (ds.findAndGetSequence(DCM_PerFrameFunctionalGroupsSequence, seq).good() && seq) {
            if (seq->card() != h.frames)
                return fail("per-frame functional groups list " + std::to_string(seq->card()) +
                            " frames, NumberOfFrames says " + std::to_string(h.frames));
            h.frame_positions.reserve(seq->card());
            for (unsigned long i = 0; i < seq->card(); ++i) {
                DcmItem* p = item(seq->getItem(i), DCM_PlanePositionSequence);
                h.frame_positions.push_back(p ? numbers<3>(*p, DCM_ImagePositionPatient) : std::nullopt);
            }
        }
    }
    if (h.frames > 1 && h.frame_positions.empty()) {
        // RT dose: frame k lies GridFrameOffsetVector[k] along the normal from the position.
        DcmElement* g = nullptr;
        if (ds.findAndGetElement(DCM_GridFrameOffsetVector, g).good() && g && g->getVM() == h.frames) {
            for (unsigned long i = 0; i < h.frames; ++i)
                if (auto v = number(ds, DCM_GridFrameOffsetVector, i)) h.grid_frame_offsets.push_back(*v);
            if (h.grid_frame_offsets.size() != h.frames) h.grid_frame_offsets.clear();
        }
    }

    for (const Named& n : kPlain)
        if (auto v = text(ds, n.tag); v && !v->empty()) h.metadata.emplace_back(std::string("dicom.") + n.name, *v);
    if (show_phi)
        for (const Named& n : kPhi)
            if (auto v = text(ds, n.tag); v && !v->empty()) h.metadata.emplace_back(std::string("dicom.") + n.name, *v);
    return h;
}

}  // namespace volio::dicom
