// Virvo's "automatic format detection" for headerless files: only the byte
// count is known, so try the shapes volumes usually have. In order of trust:
//   a cube (n^3 voxels) of 1, 2, 4 or 3 bytes per voxel (uint8, uint16,
//   float32, RGB uint8); then square slices of a power-of-two side (32 ..
//   4096), then square slices of a common scanner matrix (192, 240, 320, 384,
//   448, 576, 640, 768), the largest side first. Ties go to the smaller voxel.
#include <algorithm>
#include <cmath>

#include "formats/raw/raw.h"

namespace volio::raw {

namespace {

struct VoxelKind {
    std::uint64_t bytes;
    SampleType type;
    std::uint64_t channels;
    double trust;  // how often a file of this voxel size is this kind
};

constexpr VoxelKind kKinds[] = {
    {1, SampleType::u8, 1, 1.0},
    {2, SampleType::u16, 1, 0.8},
    {4, SampleType::f32, 1, 0.7},
    {3, SampleType::u8, 3, 0.6},
};

constexpr std::uint64_t kScannerSides[] = {768, 640, 576, 448, 384, 320, 240, 192};

std::uint64_t cube_root(std::uint64_t n) {
    auto c = static_cast<std::uint64_t>(std::llround(std::cbrt(static_cast<double>(n))));
    for (std::uint64_t k = c > 0 ? c - 1 : 0; k <= c + 1; ++k)
        if (k * k * k == n) return k;
    return 0;
}

struct Candidate {
    Layout layout;
    double score;
    std::string why;
};

}  // namespace

const char* confidence_word(double c) { return c >= 0.8 ? "high" : c >= 0.5 ? "medium" : "low"; }

Result<Guess> guess_layout(std::uint64_t size, const std::string& file) {
    std::vector<Candidate> found;
    for (const VoxelKind& k : kKinds) {
        if (size == 0 || size % k.bytes) continue;
        const std::uint64_t n = size / k.bytes;
        auto add = [&](std::uint64_t w, std::uint64_t h, std::uint64_t d, double base, std::string why) {
            Layout l;
            l.dims = {w, h, d};
            l.type = k.type;
            l.channels = k.channels;
            found.push_back({l, base * k.trust, std::move(why) + " of " + std::to_string(k.bytes) + "-byte voxels"});
        };
        if (std::uint64_t c = n <= (std::uint64_t{1} << 60) ? cube_root(n) : 0; c >= 2)
            add(c, c, c, 0.9, "a cube of " + std::to_string(c) + "^3");
        for (std::uint64_t side = 4096; side >= 32; side /= 2)
            if (n % (side * side) == 0) {
                add(side, side, n / (side * side), 0.6,
                    std::to_string(n / (side * side)) + " square slices of " + std::to_string(side) + "^2");
                break;
            }
        for (std::uint64_t side : kScannerSides)
            if (n % (side * side) == 0) {
                add(side, side, n / (side * side), 0.45,
                    std::to_string(n / (side * side)) + " scanner slices of " + std::to_string(side) + "^2");
                break;
            }
    }
    if (found.empty())
        return make_error(Errc::unknown_format, file, std::nullopt,
                          "cannot guess the layout of a headerless file of " + std::to_string(size) +
                              " bytes (no cube, no square slices fit); state it with --raw "
                              "WxHxD[xT]:TYPE[:cN][:big|little][:skipN]");
    std::stable_sort(found.begin(), found.end(),
                     [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
    // One layout found by two shapes is one candidate (its best score).
    std::vector<Candidate> distinct;
    for (auto& c : found)
        if (std::none_of(distinct.begin(), distinct.end(),
                         [&](const Candidate& d) { return d.layout.text() == c.layout.text(); }))
            distinct.push_back(std::move(c));
    found = std::move(distinct);
    Guess g;
    g.layout = found[0].layout;
    g.why = found[0].why;
    g.confidence = found[0].score;
    // A runner-up nearly as likely makes the guess less sure (the slack keeps
    // exact ties, 0.6 x 0.8 against 0.8 x 0.6, ties in floating point too).
    if (found.size() > 1 && found[1].score >= 0.8 * found[0].score - 1e-9) g.confidence *= 0.75;
    for (std::size_t i = 1; i < found.size() && g.others.size() < 3; ++i)
        g.others.push_back(found[i].layout.text());
    return g;
}

}  // namespace volio::raw
