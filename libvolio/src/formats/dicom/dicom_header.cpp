// One dataset -> SliceHeader: the pixel format, the geometry tags (classic and
// enhanced multi-frame functional groups, RT dose frame offsets) and metadata.
// Patient-identifying fields are collected only when asked for (show-phi).
#include <cmath>
#include <cstdio>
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

// --- dates and times (DA, TM, DT): seconds, so that they order ------------------

// Days from 1970-01-01 to a proleptic Gregorian date (H. Hinnant's days_from_civil).
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
    y -= m <= 2;
    const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
    const auto yoe = static_cast<unsigned>(y - era * 400);
    const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
    const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

// `n` digits at `at` of `t` as a number, or -1.
int digits(std::string_view t, std::size_t at, std::size_t n) {
    if (at + n > t.size()) return -1;
    int v = 0;
    for (std::size_t i = at; i < at + n; ++i) {
        if (t[i] < '0' || t[i] > '9') return -1;
        v = v * 10 + (t[i] - '0');
    }
    return v;
}

std::string trimmed(std::string_view t, std::string_view drop = "") {
    std::string out;
    for (char c : t)
        if (c != ' ' && drop.find(c) == std::string_view::npos) out += c;
    return out;
}

// DA "YYYYMMDD" (also the old "YYYY.MM.DD") -> days since 1970.
std::optional<std::int64_t> parse_da(std::string_view text) {
    const std::string t = trimmed(text, ".");
    const int y = digits(t, 0, 4), m = digits(t, 4, 2), d = digits(t, 6, 2);
    if (t.size() != 8 || y < 0 || m < 1 || m > 12 || d < 1 || d > 31) return std::nullopt;
    return days_from_civil(y, static_cast<unsigned>(m), static_cast<unsigned>(d));
}

// TM "HH[MM[SS[.F{1,6}]]]" (also the old "HH:MM:SS.frac") -> seconds since midnight.
std::optional<double> parse_tm(std::string_view text) {
    const std::string t = trimmed(text, ":");
    const int h = digits(t, 0, 2);
    if (h < 0 || h > 23) return std::nullopt;
    double s = h * 3600.0;
    std::size_t at = 2;
    for (int unit : {60, 1}) {
        if (at >= t.size() || t[at] == '.') break;
        const int v = digits(t, at, 2);
        if (v < 0 || v > 60) return std::nullopt;
        s += v * unit;
        at += 2;
    }
    if (at < t.size()) {
        if (t[at] != '.') return std::nullopt;
        double scale = 0.1;
        for (++at; at < t.size(); ++at, scale /= 10) {
            if (t[at] < '0' || t[at] > '9') return std::nullopt;
            s += (t[at] - '0') * scale;
        }
    }
    return s;
}

// DT "YYYYMMDD[HHMMSS[.F]][&ZZXX]" -> seconds since 1970 (UTC when an offset is given).
std::optional<double> parse_dt(std::string_view text) {
    std::string t = trimmed(text);
    double offset = 0;
    if (const auto z = t.find_first_of("+-", 8); z != std::string::npos) {
        const int hh = digits(t, z + 1, 2), mm = digits(t, z + 3, 2);
        if (t.size() != z + 5 || hh < 0 || mm < 0) return std::nullopt;
        offset = (t[z] == '-' ? -1 : 1) * (hh * 3600.0 + mm * 60.0);
        t.resize(z);
    }
    if (t.size() < 8) return std::nullopt;
    const auto days = parse_da(std::string_view(t).substr(0, 8));
    if (!days) return std::nullopt;
    double s = static_cast<double>(*days) * 86400.0;
    if (t.size() > 8) {
        const auto tm = parse_tm(std::string_view(t).substr(8));
        if (!tm) return std::nullopt;
        s += *tm;
    }
    return s - offset;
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

// Numbers as text for a kind: %.6g each, joined by backslashes.
std::optional<std::string> numbers_text(DcmItem& it, const DcmTagKey& tag) {
    std::string out;
    for (unsigned long i = 0;; ++i) {
        auto v = number(it, tag, i);
        if (!v) break;
        char b[32];
        std::snprintf(b, sizeof b, "%.6g", *v == 0 ? 0.0 : *v);
        if (i) out += '\\';
        out += b;
    }
    if (out.empty()) return std::nullopt;
    return out;
}

void set_kind(TimeKeys& k, const std::string& field, std::optional<std::string> value) {
    if (!value || value->empty()) return;
    for (auto& [f, v] : k.kind)
        if (f == field) {
            v = *value;
            return;
        }
    k.kind.emplace_back(field, *value);
}

// The file's own time keys and kind (top level of the dataset).
void read_time_keys(DcmItem& ds, TimeKeys& k) {
    k.temporal = integer(ds, DCM_TemporalPositionIdentifier);
    Uint32 tpi = 0;
    if (!k.temporal && ds.findAndGetUint32(DCM_TemporalPositionIndex, tpi).good()) k.temporal = tpi;
    const auto date = text(ds, DCM_AcquisitionDate), time = text(ds, DCM_AcquisitionTime);
    if (auto dt = text(ds, DCM_AcquisitionDateTime)) k.acquired = parse_dt(*dt);
    const auto tod = time ? parse_tm(*time) : std::nullopt;
    if (!k.acquired && tod)
        if (auto days = date ? parse_da(*date) : std::nullopt) k.acquired = static_cast<double>(*days) * 86400.0 + *tod;
    k.time_of_day = tod;
    if (!k.time_of_day && k.acquired) k.time_of_day = std::fmod(*k.acquired, 86400.0);
    k.trigger = number(ds, DCM_TriggerTime);
    k.instance = integer(ds, DCM_InstanceNumber);
    k.uid = text(ds, DCM_SOPInstanceUID).value_or("");
    set_kind(k, "ImageType", text(ds, DCM_ImageType));
    set_kind(k, "EchoNumbers", text(ds, DCM_EchoNumbers));
    set_kind(k, "DiffusionBValue", numbers_text(ds, DCM_DiffusionBValue));
    set_kind(k, "DiffusionGradientOrientation", numbers_text(ds, DCM_DiffusionGradientOrientation));
    set_kind(k, "ComplexImageComponent", text(ds, DCM_ComplexImageComponent));
}

std::optional<std::pair<double, double>> rescale_in(DcmItem& it) {
    if (auto rs = number(it, DCM_RescaleSlope)) return std::pair{*rs, number(it, DCM_RescaleIntercept).value_or(0)};
    return std::nullopt;
}

std::optional<std::pair<double, double>> window_in(DcmItem& it) {
    if (auto wc = number(it, DCM_WindowCenter))
        if (auto ww = number(it, DCM_WindowWidth)) return std::pair{*wc, *ww};
    return std::nullopt;
}

// The first item of a RealWorldValueMappingSequence in `it`.
std::optional<RealWorld> real_world_in(DcmItem& it) {
    DcmItem* m = item(&it, DCM_RealWorldValueMappingSequence);
    if (!m) return std::nullopt;
    auto slope = number(*m, DCM_RealWorldValueSlope);
    if (!slope) return std::nullopt;
    RealWorld r{*slope, number(*m, DCM_RealWorldValueIntercept).value_or(0), {}};
    if (DcmItem* u = item(m, DCM_MeasurementUnitsCodeSequence)) r.units = text(*u, DCM_CodeValue).value_or("");
    if (r.units.empty()) r.units = text(*m, DCM_LUTLabel).value_or("");
    return r;
}

// What a functional group item (shared, or one frame's) says over `v`.
void read_group(DcmItem* g, ImageValues& v) {
    if (!g) return;
    if (DcmItem* t = item(g, DCM_PixelValueTransformationSequence))
        if (auto r = rescale_in(*t)) v.rescale = r;
    if (DcmItem* w = item(g, DCM_FrameVOILUTSequence))
        if (auto r = window_in(*w)) v.window = r;
    if (auto r = real_world_in(*g)) v.real_world = r;
    TimeKeys& k = v.keys;
    if (DcmItem* c = item(g, DCM_FrameContentSequence)) {
        Uint32 tpi = 0;
        if (c->findAndGetUint32(DCM_TemporalPositionIndex, tpi).good()) k.temporal = tpi;
        if (auto dt = text(*c, DCM_FrameAcquisitionDateTime))
            if (auto s = parse_dt(*dt)) {
                k.acquired = s;
                k.time_of_day = std::fmod(*s, 86400.0);
            }
    }
    for (const DcmTagKey& seq : {DCM_MRImageFrameTypeSequence, DCM_CTImageFrameTypeSequence})
        if (DcmItem* f = item(g, seq)) {
            set_kind(k, "FrameType", text(*f, DCM_FrameType));
            set_kind(k, "ComplexImageComponent", text(*f, DCM_ComplexImageComponent));
        }
    if (DcmItem* e = item(g, DCM_MREchoSequence)) set_kind(k, "EffectiveEchoTime", numbers_text(*e, DCM_EffectiveEchoTime));
    if (DcmItem* d = item(g, DCM_MRDiffusionSequence)) {
        set_kind(k, "DiffusionBValue", numbers_text(*d, DCM_DiffusionBValue));
        if (DcmItem* dir = item(d, DCM_DiffusionGradientDirectionSequence))
            set_kind(k, "DiffusionGradientOrientation", numbers_text(*dir, DCM_DiffusionGradientOrientation));
    }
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

const ImageValues& values_of(const SliceHeader& h, std::uint64_t frame) {
    return frame < h.frame_values.size() ? h.frame_values[frame] : h.values;
}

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
        auto* pd = dynamic_cast<DcmPixelData*>(pixel);  // another class for a forged VR
        if (!pd) return fail(std::string("PixelData has VR ") + DcmVR(pixel->getVR()).getVRName() + ", not OB or OW");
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
    h.values.rescale = rescale_in(ds);
    h.values.window = window_in(ds);
    h.values.real_world = real_world_in(ds);
    read_time_keys(ds, h.values.keys);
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
    }
    read_group(shared, h.values);
    if (first) {
        // Per-frame positions; the item count must match NumberOfFrames.
        DcmSequenceOfItems* seq = nullptr;
        if (ds.findAndGetSequence(DCM_PerFrameFunctionalGroupsSequence, seq).good() && seq) {
            if (seq->card() != h.frames)
                return fail("per-frame functional groups list " + std::to_string(seq->card()) +
                            " frames, NumberOfFrames says " + std::to_string(h.frames));
            h.frame_positions.reserve(seq->card());
            h.frame_values.reserve(seq->card());
            for (unsigned long i = 0; i < seq->card(); ++i) {
                DcmItem* p = item(seq->getItem(i), DCM_PlanePositionSequence);
                h.frame_positions.push_back(p ? numbers<3>(*p, DCM_ImagePositionPatient) : std::nullopt);
                // Each frame's own rescale, window, time and kind over the file's.
                h.frame_values.push_back(h.values);
                read_group(seq->getItem(i), h.frame_values.back());
            }
        }
    }
    const ImageValues& v0 = h.frame_values.empty() ? h.values : h.frame_values.front();
    h.rescale = v0.rescale;
    h.window = v0.window;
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
