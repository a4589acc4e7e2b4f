// The mode table (volio/render_modes.h) and the checks every mode shares.
#include "modes.h"

#include <cmath>
#include <string>

#include "reference/reference.h"
#include "shearwarp/shearwarp_ortho.h"
#include "shearwarp/shearwarp_persp.h"
#include "texture/texture_mode.h"

namespace volio::render {

namespace {

Result<Image> draw_shearwarp(const Volume& v, const Options& o, SliceStacks& st) {
    if (o.camera.distance) return render_shearwarp_perspective(v, o, st);
    return render_shearwarp_orthographic(o, st);
}

Result<WarpSetup> composite_shearwarp(const Volume& v, const Options& o, SliceStacks& st, const SectionOf& section) {
    if (o.camera.distance) return composite_shearwarp_perspective(v, o, st, section);
    return composite_shearwarp_orthographic(o, st, section);
}

Result<Image> draw_reference(const Volume&, const Options& o, SliceStacks& st) {
    return render_reference(st.values(), st.fine_table(), o, st.pool(), false, st.take_image(0));
}

Result<Image> draw_reference_mip(const Volume&, const Options& o, SliceStacks& st) {
    return render_reference(st.values(), st.fine_table(), o, st.pool(), true, st.take_image(0));
}

// One entry per mode: adding a mode is its folder and a line here.
const ModeEntry kModes[] = {
    {{.mode = Mode::shearwarp,
      .name = "shearwarp",
      .needs = {.classified_stacks = true},
      .exact = Mode::reference,
      .options = {.quality = true, .ert = true, .skipping = true, .memory_budget = true, .gl_warp = true},
      .remote = true},
     draw_shearwarp, composite_shearwarp},
    {{.mode = Mode::preintegrated,
      .name = "preint",
      .alias = "preintegrated",
      .note = "pre-integrated",
      .needs = {.scalar_stacks = true, .preint_table = true},
      .exact = Mode::reference,
      .options = {.quality = true, .ert = true, .preint = true, .memory_budget = true, .gl_warp = true},
      .remote = true},
     draw_shearwarp, composite_shearwarp},
    {{.mode = Mode::mip,
      .name = "mip",
      .needs = {.scalar_stacks = true, .classify_table = true},
      .exact = Mode::reference_mip,
      .options = {.quality = true, .memory_budget = true, .gl_warp = true},
      .remote = true},
     draw_shearwarp, composite_shearwarp},
    {{.mode = Mode::reference,
      .name = "reference",
      .note = "exact, slow",
      .needs = {.fine_table = true},
      .options = {.reference_step = true}},
     draw_reference},
    {{.mode = Mode::reference_mip,
      .name = "reference-mip",
      .needs = {.fine_table = true},
      .options = {.reference_step = true}},
     draw_reference_mip},
    {{.mode = Mode::texture,
      .name = "texture",
      .note = "OpenGL slices",
      .needs = {.classify_table = true, .gl_context = true},
      .exact = Mode::reference,
      .options = {.quality = true, .texture = true}},
     draw_texture},
    {{.mode = Mode::texture_preint,
      .name = "texture-preint",
      .needs = {.preint_table = true, .classify_table = true, .gl_context = true},
      .exact = Mode::reference,
      .options = {.quality = true, .preint = true, .texture = true}},
     draw_texture_preint},
    {{.mode = Mode::texture_mip,
      .name = "texture-mip",
      .needs = {.fine_table = true, .gl_context = true},
      .exact = Mode::reference_mip,
      .options = {.quality = true, .texture = true}},
     draw_texture_mip},
};

Error usage(std::string msg) { return make_error(Errc::usage, "", std::nullopt, std::move(msg)); }

bool finite(double v) { return std::isfinite(v); }

}  // namespace

const ModeEntry* mode_entry(Mode m) {
    for (const ModeEntry& e : kModes)
        if (e.info.mode == m) return &e;
    return nullptr;
}

std::span<const ModeInfo> modes() {
    static const auto infos = [] {
        std::array<ModeInfo, std::size(kModes)> a;
        for (std::size_t i = 0; i < a.size(); ++i) a[i] = kModes[i].info;
        return a;
    }();
    return infos;
}

const ModeInfo& mode_info(Mode m) {
    const ModeEntry* e = mode_entry(m);
    return e ? e->info : kModes[0].info;  // every Mode has an entry (render_modes_test)
}

const ModeInfo* find_mode(std::string_view name) {
    for (const ModeEntry& e : kModes)
        if (e.info.name == name || (!e.info.alias.empty() && e.info.alias == name)) return &e.info;
    return nullptr;
}

std::string mode_list() {
    std::string s;
    const std::size_t n = std::size(kModes);
    for (std::size_t i = 0; i < n; ++i) {
        const ModeInfo& m = kModes[i].info;
        if (i > 0) s += i + 1 == n ? " or " : ", ";
        s += m.name;
        if (!m.note.empty()) s += " (" + std::string(m.note) + ")";
    }
    return s;
}

Status check_channel(const Spec& spec, unsigned channel) {
    if (channel >= spec.channel_count())
        return usage("channel " + std::to_string(channel) + ": the volume has " +
                     std::to_string(spec.channel_count()) + " channel(s)");
    return Status::success();
}

Status check_options(const Spec& spec, const Options& o) {
    if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384)
        return usage("image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                     " is not in 1..16384");
    const Camera& cam = o.camera;
    if (!finite(cam.azimuth_deg) || !finite(cam.elevation_deg) || !finite(cam.roll_deg) || !finite(cam.scale) ||
        cam.scale < 0)
        return usage("the view needs finite angles and a scale >= 0");
    if (cam.distance && (!finite(*cam.distance) || !finite(cam.fov_deg) || cam.fov_deg <= 0 || cam.fov_deg >= 180))
        return usage("perspective needs a finite eye distance and a field of view in (0, 180) degrees");
    if (o.clip) {
        const auto& n = o.clip->normal;
        if (!finite(n[0]) || !finite(n[1]) || !finite(n[2]) || !finite(o.clip->offset) ||
            n[0] * n[0] + n[1] * n[1] + n[2] * n[2] == 0)
            return usage("the clip plane needs a finite, non-zero normal and a finite offset");
    }
    if (o.probe)
        for (int a = 0; a < 3; ++a)
            if (!finite(o.probe->min[a]) || !finite(o.probe->max[a])) return usage("the probe box must be finite");
    if (Status s = check_channel(spec, o.channel); !s) return s;
    const ModeEntry* e = mode_entry(o.mode);
    if (!e) return usage("unknown render mode");
    if (cam.distance ? !e->info.perspective : !e->info.orthographic)
        return usage("mode " + std::string(e->info.name) + " draws no " +
                     (cam.distance ? "perspective" : "orthographic") + " projection");
    return Status::success();
}

}  // namespace volio::render
