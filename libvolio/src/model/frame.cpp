// Anatomical frames: names, and the conversion between patient frames (a sign per world axis).
#include <array>

#include "volio/volume.h"

namespace volio {

namespace {

// The sign of each world axis relative to LPS.
std::array<double, 3> signs_from_lps(Frame f) {
    switch (f) {
        case Frame::ras: return {-1, -1, 1};
        case Frame::las: return {1, -1, 1};
        default: return {1, 1, 1};
    }
}

}  // namespace

const char* frame_name(Frame f) {
    switch (f) {
        case Frame::none: return "none";
        case Frame::lps: return "LPS";
        case Frame::ras: return "RAS";
        case Frame::las: return "LAS";
        case Frame::scanner: return "scanner";
    }
    return "none";
}

std::optional<Frame> parse_frame(std::string_view s) {
    for (Frame f : {Frame::none, Frame::lps, Frame::ras, Frame::las, Frame::scanner})
        if (s == frame_name(f)) return f;
    return std::nullopt;
}

bool is_patient(Frame f) { return f == Frame::lps || f == Frame::ras || f == Frame::las; }

void convert_frame(Spec& s, Frame to) {
    if (!is_patient(s.frame) || !is_patient(to) || s.frame == to) return;
    const auto a = signs_from_lps(s.frame), b = signs_from_lps(to);
    for (int j = 0; j < 3; ++j) {
        const double f = a[j] * b[j];
        // + 0.0: a zero stays +0, not -0 (written as "-0" otherwise).
        s.position[j] = f * s.position[j] + 0.0;
        for (int i = 0; i < 3; ++i) s.orientation[3 * i + j] = f * s.orientation[3 * i + j] + 0.0;
    }
    s.frame = to;
}

}  // namespace volio
