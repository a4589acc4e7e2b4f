// Header -> volume model: the sample type, which Nrrd axis is x, y, z, the
// channels or the time steps (from `kinds`), and the geometry (spacing = norm
// of the space direction, orientation = its unit vector, position = centre).
#include <cmath>
#include <string_view>

#include "formats/nrrd/nrrd.h"
#include "io/text_header.h"

namespace volio::nrrd {

namespace {

std::string collapse_spaces(std::string_view s) {
    std::string out;
    for (char c : s) {
        if (c == ' ' || c == '\t') {
            if (!out.empty() && out.back() != ' ') out += ' ';
        } else {
            out += c;
        }
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
}

// Teem's type names and aliases (nrrdType airEnum); `why` names what the model lacks.
std::optional<SampleType> sample_type_of(const std::string& text, std::string& why) {
    static const std::pair<const char*, SampleType> names[] = {
        {"signed char", SampleType::i8}, {"int8", SampleType::i8}, {"int8_t", SampleType::i8},
        {"uchar", SampleType::u8}, {"unsigned char", SampleType::u8}, {"uint8", SampleType::u8},
        {"uint8_t", SampleType::u8}, {"short", SampleType::i16}, {"short int", SampleType::i16},
        {"signed short", SampleType::i16}, {"signed short int", SampleType::i16},
        {"int16", SampleType::i16}, {"int16_t", SampleType::i16}, {"ushort", SampleType::u16},
        {"unsigned short", SampleType::u16}, {"unsigned short int", SampleType::u16},
        {"uint16", SampleType::u16}, {"uint16_t", SampleType::u16}, {"int", SampleType::i32},
        {"signed int", SampleType::i32}, {"int32", SampleType::i32}, {"int32_t", SampleType::i32},
        {"uint", SampleType::u32}, {"unsigned int", SampleType::u32}, {"uint32", SampleType::u32},
        {"uint32_t", SampleType::u32}, {"float", SampleType::f32}, {"double", SampleType::f64}};
    static const char* wide[] = {"longlong", "long long", "long long int", "signed long long",
                                 "signed long long int", "int64", "int64_t", "ulonglong",
                                 "unsigned long long", "unsigned long long int", "uint64", "uint64_t"};
    const std::string t = collapse_spaces(text);
    for (const auto& [n, st] : names)
        if (t == n) return st;
    for (const char* n : wide)
        if (t == n) {
            why = "Nrrd type '" + text + "' is a 64-bit integer, which the volume model cannot hold "
                  "(it holds 8, 16 and 32-bit integers, float32 and float64)";
            return std::nullopt;
        }
    if (t == "block")
        why = "Nrrd type 'block' (opaque blocks) has no sample type in the volume model";
    else
        why = "Nrrd type '" + text + "' is not a type teem knows";
    return std::nullopt;
}

bool is_unknown_kind(const std::string& k) { return k.empty() || k == "???" || k == "none"; }
bool is_spatial_kind(const std::string& k) { return k == "domain" || k == "space" || is_unknown_kind(k); }
bool is_channel_kind(const std::string& k) { return !is_spatial_kind(k) && k != "time"; }

double norm(const std::array<double, 3>& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

}  // namespace

Frame frame_of_space(const std::string& space) {
    const std::string n = lower(space);
    if (n == "left-posterior-superior" || n == "lps") return Frame::lps;
    if (n == "right-anterior-superior" || n == "ras") return Frame::ras;
    if (n == "left-anterior-superior" || n == "las") return Frame::las;
    if (n == "scanner-xyz") return Frame::scanner;
    return Frame::none;
}

const char* space_of_frame(Frame f) {
    switch (f) {
        case Frame::lps: return "left-posterior-superior";
        case Frame::ras: return "right-anterior-superior";
        case Frame::las: return "left-anterior-superior";
        case Frame::scanner: return "scanner-xyz";
        case Frame::none: break;
    }
    return nullptr;
}

Result<std::pair<Spec, Layout>> to_spec(const Header& h, const std::string& file) {
    auto fail = [&](Errc c, std::string msg) -> Error { return make_error(c, file, 0, std::move(msg)); };
    Spec s;
    std::string why;
    auto type = sample_type_of(h.type_text, why);
    if (!type) return fail(collapse_spaces(h.type_text) == "block" || why.find("64-bit") != std::string::npos
                               ? Errc::unsupported
                               : Errc::corrupt,
                           why);
    s.type = *type;

    const int n = static_cast<int>(h.dimension);
    auto kind = [&](int a) -> std::string { return h.kinds.empty() ? std::string() : h.kinds[a]; };
    auto has_direction = [&](int a) { return !h.space_directions.empty() && h.space_directions[a].has_value(); };

    Layout L;
    // Channels first (interleaved, teem's usual RGB layout): a non-spatial kind,
    // or, without kinds, a 'none' direction on axis 0 while later axes have one.
    if (n >= 2) {
        bool later_direction = false;
        for (int a = 1; a < n; ++a) later_direction |= has_direction(a);
        if (is_channel_kind(kind(0)) ||
            (h.kinds.empty() && !h.space_directions.empty() && !has_direction(0) && later_direction))
            L.channel_axis = 0;
    }
    std::vector<int> rest;
    for (int a = (L.channel_axis == 0 ? 1 : 0); a < n; ++a) rest.push_back(a);
    if (rest.size() >= 2) {
        const int last = rest.back();
        if (kind(last) == "time" || (rest.size() == 4 && !is_channel_kind(kind(last)))) {
            L.frame_axis = last;
            rest.pop_back();
        }
    }
    if (rest.size() >= 2 && L.channel_axis == Layout::none && is_channel_kind(kind(rest.back()))) {
        if (L.frame_axis != Layout::none)
            return fail(Errc::unsupported, "Nrrd axis " + std::to_string(rest.back()) + " (kind " + kind(rest.back()) +
                                               ") holds channels slower than space but faster than time; "
                                               "volio maps such channels only without a time axis");
        L.channel_axis = rest.back();
        rest.pop_back();
    }
    if (rest.size() > 3)
        return fail(Errc::unsupported, "Nrrd dimension " + std::to_string(n) +
                                           ": volio maps at most channels, x, y, z and time (kinds: '" +
                                           [&] {
                                               std::string k;
                                               for (auto& x : h.kinds) k += (k.empty() ? "" : " ") + x;
                                               return k;
                                           }() + "')");
    for (std::size_t i = 0; i < rest.size(); ++i) {
        if (is_channel_kind(kind(rest[i])) || kind(rest[i]) == "time")
            return fail(Errc::unsupported, "Nrrd axis " + std::to_string(rest[i]) + " has kind '" + kind(rest[i]) +
                                               "' between the spatial axes; volio cannot map it");
        L.spatial[i] = rest[i];
    }

    for (int i = 0; i < 3; ++i) s.dims[i] = L.spatial[i] == Layout::none ? 1 : h.sizes[L.spatial[i]];
    s.frames = L.frame_axis == Layout::none ? 1 : h.sizes[L.frame_axis];
    const std::uint64_t channels = L.channel_axis == Layout::none ? 1 : h.sizes[L.channel_axis];
    // Checked before set_channels() allocates one entry per channel; the gate checks the limit.
    if (channels > 65536)
        return fail(Errc::limit_exceeded, "Nrrd header declares " + std::to_string(channels) + " channels");
    s.set_channels(static_cast<std::uint32_t>(channels));
    s.reset_ranges();

    // Geometry. Rows of `orientation` are the unit directions of x, y and z.
    std::array<std::array<double, 3>, 3> dir{};  // full direction vectors (length = spacing)
    bool have_dir[3] = {false, false, false};
    for (int i = 0; i < 3; ++i) {
        const int a = L.spatial[i];
        dir[i] = {0, 0, 0};
        dir[i][i] = 1.0;
        if (a == Layout::none) continue;
        if (has_direction(a)) {
            const auto& v = *h.space_directions[a];
            const double len = norm(v);
            if (!(len > 0) || !std::isfinite(len))
                return fail(Errc::corrupt, "Nrrd axis " + std::to_string(a) + " has a space direction of length " +
                                               std::to_string(len));
            dir[i] = v;
            have_dir[i] = true;
        } else if (!h.spacings.empty() && std::isfinite(h.spacings[a]) && h.spacings[a] != 0) {
            dir[i][i] = h.spacings[a];  // negative: the axis runs backwards
        }
    }
    // A 2-D space: z is the normal of the x/y plane.
    if (have_dir[0] && have_dir[1] && !have_dir[2]) {
        const auto& x = dir[0];
        const auto& y = dir[1];
        std::array<double, 3> zc{x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
        const double len = norm(zc);
        if (len > 0) dir[2] = {zc[0] / len, zc[1] / len, zc[2] / len};
    }
    for (int i = 0; i < 3; ++i) {
        const double len = norm(dir[i]);
        s.spacing[i] = len;
        for (int j = 0; j < 3; ++j) s.orientation[3 * i + j] = dir[i][j] / len;
    }
    // `space origin` is the centre of the first sample; the model keeps the centre of the volume.
    if (h.space_origin) {
        for (int j = 0; j < 3; ++j) {
            double p = (*h.space_origin)[j];
            for (int i = 0; i < 3; ++i) p += dir[i][j] * (static_cast<double>(s.dims[i]) - 1) / 2;
            s.position[j] = p;
        }
    }
    if (L.frame_axis != Layout::none && !h.spacings.empty() && std::isfinite(h.spacings[L.frame_axis]) &&
        h.spacings[L.frame_axis] > 0)
        s.frame_duration = h.spacings[L.frame_axis];

    s.compression = h.encoding == Encoding::raw ? "none" : h.encoding == Encoding::ascii ? "text" : encoding_name(h.encoding);
    // A space naming a frame becomes the frame; the others (3D-right-handed ...) stay metadata.
    s.frame = frame_of_space(h.space);
    if (!h.space.empty() && s.frame == Frame::none) s.metadata.emplace_back("nrrd:space", h.space);
    if (L.channel_axis != Layout::none && !kind(L.channel_axis).empty())
        s.metadata.emplace_back("nrrd:channel kind", h.kinds[L.channel_axis]);
    if (!h.data_file_text.empty()) s.metadata.emplace_back("nrrd:data file", h.data_file_text);
    for (const auto& [f, v] : h.other_fields) s.metadata.emplace_back("nrrd:" + f, v);
    for (const auto& c : h.comments) s.metadata.emplace_back("nrrd:comment", c);
    for (const auto& kv : h.key_values) s.metadata.push_back(kv);
    return std::pair<Spec, Layout>{std::move(s), L};
}

}  // namespace volio::nrrd
