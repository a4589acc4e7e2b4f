// MetaImage header <-> volume model. ITK keeps LPS (frame LPS where the header
// names an AnatomicalOrientation, none otherwise):
// TransformMatrix row i is the direction of axis i (ITK's SetDirection(i, ...)),
// Offset the centre of the first voxel; the model keeps the volume's centre.
// A 2-D image gets z = (0, 0, 1); a 4-D one puts its 4th axis in the time steps.
#include <algorithm>
#include <cctype>
#include <cmath>

#include "formats/metaimage/metaimage.h"

namespace volio::metaimage {

namespace {
struct TypeName {
    const char* name;
    SampleType type;
};
constexpr TypeName kTypes[] = {
    {"MET_UCHAR", SampleType::u8},   {"MET_CHAR", SampleType::i8},   {"MET_USHORT", SampleType::u16},
    {"MET_SHORT", SampleType::i16},  {"MET_UINT", SampleType::u32},  {"MET_INT", SampleType::i32},
    {"MET_FLOAT", SampleType::f32},  {"MET_DOUBLE", SampleType::f64},
};
}  // namespace

std::optional<SampleType> sample_type_of(const std::string& element_type) {
    std::string t = element_type;
    if (t.size() > 6 && t.compare(t.size() - 6, 6, "_ARRAY") == 0) t.resize(t.size() - 6);
    for (const auto& k : kTypes)
        if (t == k.name) return k.type;
    return std::nullopt;
}

const char* element_type_name(SampleType t) {
    for (const auto& k : kTypes)
        if (k.type == t) return k.name;
    return "MET_UCHAR";
}

bool is_anatomical_code(const std::string& code, unsigned axes) {
    if (axes > 3 || code.size() < axes) return false;
    bool used[3] = {false, false, false};  // R/L, A/P, I/S
    for (unsigned i = 0; i < axes; ++i) {
        const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(code[i])));
        const int pair = c == 'R' || c == 'L' ? 0 : c == 'A' || c == 'P' ? 1 : c == 'I' || c == 'S' ? 2 : -1;
        if (pair < 0 || used[pair]) return false;
        used[pair] = true;
    }
    return true;
}

std::string anatomical_code(const std::array<double, 9>& o) {
    // The permutation of world axes that the rows follow most closely (all six tried:
    // a row at 45 degrees must not take the axis another row needs).
    static constexpr int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    int best = 0;
    double best_sum = -1;
    for (int p = 0; p < 6; ++p) {
        double sum = 0;
        for (int i = 0; i < 3; ++i) sum += std::fabs(o[3 * i + perms[p][i]]);
        if (sum > best_sum + 1e-12) best = p, best_sum = sum;
    }
    static constexpr char from_plus[3] = {'R', 'A', 'I'}, from_minus[3] = {'L', 'P', 'S'};
    std::string code;
    for (int i = 0; i < 3; ++i) {
        const int j = perms[best][i];
        code += o[3 * i + j] >= 0 ? from_plus[j] : from_minus[j];
    }
    return code;
}

Result<Spec> to_spec(const Header& h, const std::string& file) {
    auto fail = [&](Errc c, std::string msg) -> Error { return make_error(c, file, 0, std::move(msg)); };
    Spec s;
    auto type = sample_type_of(h.element_type);
    if (!type)
        return fail(Errc::unsupported,
                    "MetaImage ElementType " + h.element_type.substr(0, 40) +
                        " is not a type the volume model holds; volio reads MET_UCHAR, MET_CHAR, MET_USHORT, "
                        "MET_SHORT, MET_UINT, MET_INT, MET_FLOAT and MET_DOUBLE (and --type converts between those)");
    s.type = *type;
    const unsigned n = h.ndims;
    for (unsigned i = 0; i < 3; ++i) s.dims[i] = i < n ? h.dim_size[i] : 1;
    s.frames = n == 4 ? h.dim_size[3] : 1;
    s.set_channels(h.channels);
    s.reset_ranges();
    for (unsigned i = 0; i < std::min(n, 3u); ++i)
        if (!h.spacing.empty()) {
            if (!(h.spacing[i] > 0)) return fail(Errc::corrupt, "MetaImage ElementSpacing " + std::to_string(h.spacing[i]) + " is not positive");
            s.spacing[i] = h.spacing[i];
        }
    if (n == 4 && !h.spacing.empty() && h.spacing[3] > 0) s.frame_duration = h.spacing[3];
    if (!h.matrix.empty()) {
        s.orientation = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        for (unsigned i = 0; i < std::min(n, 3u); ++i)
            for (unsigned j = 0; j < std::min(n, 3u); ++j) s.orientation[3 * i + j] = h.matrix[i * n + j];
        for (int i = 0; i < 3; ++i) {
            double* row = &s.orientation[3 * i];
            // Scaled by its largest entry first: squares of entries near 1e200
            // overflow to inf and the row would normalise to zeros (fuzz_metaimage).
            const double big = std::max({std::fabs(row[0]), std::fabs(row[1]), std::fabs(row[2])});
            if (!std::isfinite(big))
                return fail(Errc::corrupt, "MetaImage TransformMatrix row for axis " + std::to_string(i) +
                                               " is not finite");
            const double len = big > 0 ? big * std::hypot(row[0] / big, row[1] / big, row[2] / big) : 0.0;
            if (!(len > 1e-6)) return fail(Errc::corrupt, "MetaImage TransformMatrix has a zero row for axis " + std::to_string(i));
            for (int j = 0; j < 3; ++j) row[j] /= len;
        }
    }
    std::array<double, 3> origin{0, 0, 0};
    for (unsigned j = 0; j < std::min(n, 3u) && !h.offset.empty(); ++j) origin[j] = h.offset[j];
    for (int j = 0; j < 3; ++j) {
        s.position[j] = origin[j];
        for (int i = 0; i < 3; ++i)
            s.position[j] += s.orientation[3 * i + j] * s.spacing[i] * (static_cast<double>(s.dims[i]) - 1) / 2;
    }
    s.compression = h.compressed ? "zlib" : "none";
    // A code the writer can give back from the orientation makes the frame; others ("??") stay metadata.
    if (is_anatomical_code(h.anatomical_orientation, std::min(n, 3u))) s.frame = Frame::lps;
    else if (!h.anatomical_orientation.empty())
        s.metadata.emplace_back("metaimage:AnatomicalOrientation", h.anatomical_orientation);
    for (const auto& [k, v] : h.other_fields) s.metadata.emplace_back("metaimage:" + k, v);
    return s;
}

}  // namespace volio::metaimage
