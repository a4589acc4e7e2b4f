// The render modes as one table (render/src/modes.cpp): what each is called on
// the command line, what it builds before its first frame, which projections it
// draws, the exact reference its images approximate and the options it reads.
// The Renderer dispatches through it; the CLI's --mode list, its help and its
// checks come from it. Adding a mode: spec/render.md "Adding a mode".
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "volio/error.h"
#include "volio/render.h"
#include "volio/volume.h"

namespace volio::render {

// What a mode builds (and the Renderer keeps) or needs before it draws.
struct ModeNeeds {
    bool classified_stacks = false;  // pre-classified RGBA slice stacks, one per principal axis
    bool scalar_stacks = false;      // the scalar per voxel in slice-stack order
    bool preint_table = false;       // the pre-integration table
    bool classify_table = false;     // the transfer function at 4096 entries
    bool fine_table = false;         // ... at 65537 entries (exact integration)
    bool gl_context = false;         // an OpenGL context (the GL plugin: the texture modes)
};

// The Options fields a mode reads beyond those every mode reads (camera, size,
// frame, channel, tf, clip, probe, threads).
struct ModeOptions {
    bool quality = false;         // Options::quality
    bool ert = false;             // Options::ert_threshold
    bool skipping = false;        // Options::empty_space_skipping
    bool preint = false;          // Options::preint_bilinear, preint_table_size
    bool reference_step = false;  // Options::reference_step
    bool memory_budget = false;   // Options::memory_budget (slice stacks kept between frames)
    bool texture = false;         // Options::texture_brick, texture_budget
    bool gl_warp = false;         // Options::gl_warp
};

struct ModeInfo {
    Mode mode = Mode::shearwarp;
    std::string_view name{};   // as the CLI spells it: --mode NAME
    std::string_view alias{};  // another spelling the CLI accepts ("": none)
    std::string_view note{};   // what the --mode list says of it in parentheses ("": nothing)
    ModeNeeds needs{};
    bool orthographic = true, perspective = true;  // the projections it draws
    std::optional<Mode> exact{};  // the exact mode whose images it approximates (none: it is exact)
    ModeOptions options{};
    // Drawn by volio-render-server (spec/remote.md): the mode composites an
    // intermediate image that a client warps.
    bool remote = false;
};

// Every mode, in the order the CLI lists them.
std::span<const ModeInfo> modes();
const ModeInfo& mode_info(Mode m);
// The mode of a name or alias as the CLI spells it; null when none has it.
const ModeInfo* find_mode(std::string_view name);
// The --mode list: "shearwarp, preint (pre-integrated), mip, reference (exact,
// slow) or reference-mip", the names and notes of the table.
std::string mode_list();

// The checks of Options against a volume, made once for every mode (the
// Renderer makes them first; the CLI before it reads on): image size, the
// camera, the clip plane, the probe, the channel, and that the mode draws the
// options' projection. Errors are usage errors.
Status check_options(const Spec& spec, const Options& o);
// The channel check alone: `channel` is one of the spec's channels.
Status check_channel(const Spec& spec, unsigned channel);

// Whether OpenGL rendering (the texture modes, --warp gl) can be used here:
// the GL plugin loads and makes a context. `description` is the renderer and
// its OpenGL version, or why not. Loads the plugin the first time.
struct GlAvailability {
    bool available = false;
    std::string description;
};
GlAvailability gl_availability();

}  // namespace volio::render
