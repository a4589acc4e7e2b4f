// How a VolumeComparison (volio/compare.h) reads in the CLI: the text lines of
// `validate --against` and `compare`, and their JSON (spec/cli-json.md).
#pragma once

#include <string>

#include "json.h"
#include "volio/compare.h"

namespace volio::cli {

// "  compared: exact, every sample equal (N samples); not held by rvf: spacing ...\n"
// and a "  note: ..." line per note.
std::string comparison_text(const VolumeComparison& c);
// "; first at frame F, voxel (x, y, z): A in the original, B here", or "".
std::string first_difference_text(const VolumeComparison& c);
Json comparison_json(const VolumeComparison& c);
// A number for people: 4 significant digits ("0.001949"); fixed2: "41.60".
std::string sig4(double x);
std::string fixed2(double x);

}  // namespace volio::cli
