// What the rendering commands (thumb, render, compare, validate --against)
// share: reading one time step, choosing the transfer function, the view and
// mode flags, and turning flags into render::Options.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "options.h"
#include "volio/render.h"

namespace volio::cli {

// Frame `frame` of `path` alone, as a one-frame Volume (nothing else is decoded).
// With `notes_for` (the command's name) the reader's notes go to stderr (print_notes).
Result<Volume> load_frame(const std::string& path, const ReadOptions& ro, std::uint64_t frame,
                          std::string_view notes_for = {});

// "A,B" as two finite numbers.
Result<std::pair<double, double>> parse_pair(std::string_view option, std::string_view text);
// "A,B,C..." as exactly `n` finite numbers.
Result<std::vector<double>> parse_list(std::string_view option, std::string_view text, std::size_t n);
// A mode by the name (or alias) the mode table gives it (volio/render_modes.h).
Result<render::Mode> parse_mode(std::string_view text);
std::string_view mode_name(render::Mode m);
// The renderer's channel check (render::check_channel) in the CLI's words:
// "--channel N: the volume has M channel(s)", for `path`.
Status check_channel(const std::string& path, const Spec& spec, std::uint32_t channel);

// The options that choose the transfer function and the view, for every rendering command.
std::vector<OptionSpec> tf_options();
std::vector<OptionSpec> view_options();

// Where the transfer function came from ("tf-file", "preset", "file", "auto",
// "auto-file-empty") and it; `note` says why the file's own was not used.
struct ChosenTf {
    std::string source;
    TransferFunction tf;
    std::string note;
};
// --tf FILE (a .vtf file or a volume file's first TF), --preset NAME (laid over
// the data's range, preset_range), else the file's own TF for `channel` (its first
// when there is one only) unless it classifies nothing, else the histogram's
// (default_transfer_function; source "auto-file-empty" when the file's own
// was passed over, with a note).
Result<ChosenTf> choose_tf(const Args& args, const Volume& v, std::uint32_t channel,
                           const Limits& limits);

// "volio COMMAND: PATH: note: ..." on stderr when `tf` carries a note.
void print_tf_note(std::string_view command, std::string_view path, const ChosenTf& tf);

// Mode, camera (--view AZ,EL[,ROLL], --persp, --scale), --channel and --frame
// from the flags (the channel checked against the volume later: check_channel); size and TF are set by the caller, and so is a default
// view that depends on the volume (thumb's image view, a 2-D input's facing one).
Result<render::Options> view_from(const Args& args, render::Mode default_mode,
                                  double default_az, double default_el);

// The view in the patient's frame (spec/render.md "Default views"): for a 3-D
// volume whose geometry is in a patient frame, unless --view-frame volume, the
// angles of --view AZ,EL[,ROLL] (else `default_az`, `default_el`, 0) turn from
// the patient's front; nullopt where the volume's own axes hold (the caller's
// defaults and --view as view_from() set them).
struct PatientAngles {
    double azimuth_deg = 0, elevation_deg = 0, roll_deg = 0;
};
std::optional<PatientAngles> patient_angles(const Args& args, const Spec& spec, double default_az,
                                            double default_el);
// Points `cam` at the patient from `a` (angles and mirror; scale and perspective kept).
void aim_at_patient(render::Camera& cam, const Spec& spec, const PatientAngles& a);

// The help text listing the presets.
std::string preset_list();

}  // namespace volio::cli
