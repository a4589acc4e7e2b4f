// The preview renderer: one entry point for every mode (spec/render.md fixes the
// conventions, so any mode's image can be compared with any other's).
//
// A Renderer is made once per volume and kept: it caches what a mode builds the
// first time it needs it (classified slice stacks per principal axis, min-max
// blocks, the pre-integration table), so a turntable pays for that once.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "volio/error.h"
#include "volio/tf.h"
#include "volio/volume.h"

namespace volio::render {

enum class Mode {
    reference,      // exact, slow: float64 post-classified trilinear ray integration
    shearwarp,      // pre-classified shear-warp (orthographic or perspective)
    preintegrated,  // shear-warp over slabs with a pre-integration table
    mip,            // maximum-intensity projection (shear-warp over the scalar stacks)
    reference_mip,  // maximum-intensity projection by exact ray marching (MIP's yardstick)
    texture,         // view-aligned slices through a 3-D texture, post-classified (OpenGL: the GL plugin)
    texture_preint,  // the same with pre-integrated slabs
    texture_mip,     // the same, maximum-intensity projection by max blending
};

struct Camera {
    double azimuth_deg = 0;    // about +y
    double elevation_deg = 0;  // towards +y
    // Turns the picture clockwise by this angle: the image axes rotate about the
    // view direction (spec/render.md §1: r' = cos ρ r + sin ρ u, u' = cos ρ u − sin ρ r).
    double roll_deg = 0;
    // Orthographic half-height in world units (mm); 0 = half the box diagonal.
    double scale = 0;
    // Perspective when set: eye distance from the origin (mm) and vertical field of view.
    std::optional<double> distance;
    double fov_deg = 30;
    // The finished image flipped left to right: how a volume whose axes are
    // left-handed in patient space is seen unmirrored (patient_view sets it).
    bool mirror = false;
};

// The camera's axes in world coordinates (spec/render.md §1).
struct CameraAxes {
    std::array<double, 3> d{};      // origin -> eye, unit
    std::array<double, 3> right{};  // image right
    std::array<double, 3> up{};     // image up
};
CameraAxes camera_axes(const Camera& camera);
// The angles (azimuth, elevation, roll) of the camera with these axes: `d` and
// `right` orthonormal, up = d x right.
Camera camera_with_axes(const std::array<double, 3>& d, const std::array<double, 3>& right);

// The axis (0 = x, 1 = y, 2 = z) of a 2-D volume's single voxel: the one axis of
// one voxel while the other two have more. None for a volume, a line or a point.
std::optional<int> flat_axis(const std::array<std::uint64_t, 3>& dims);

// Default views (spec/render.md "Default views").
// `render`'s: azimuth = elevation = 0 (down -z, +x right, +y up); a 2-D volume
// flat along x or y is seen along that axis instead: (90, 0) or (0, 90).
Camera facing_view(const std::array<std::uint64_t, 3>& dims);
// An image viewer's (thumb's): the volume's row 0 at the top, column 0 at the
// left, slice 0 in front (a 2-D volume: seen along its flat axis, its other two
// axes as columns and rows in file order), turned `az_deg` about the image's
// vertical and tilted `el_deg` towards its top. Seen face-on (az = el = 0), a
// 2-D volume's scale fits it to a `width` x `height` image; else scale 0.
Camera image_view(const Spec& spec, double az_deg, double el_deg, int width, int height);
// The patient's (spec/render.md "Default views"), for a volume whose position and
// orientation are in a patient frame: the eye anterior of the patient, superior
// up, the patient's left on the image's right; turned `az_deg` about the
// superior axis (90: seen from the patient's left), tilted `el_deg` towards it,
// rolled `roll_deg` (as Camera::roll_deg). Nullopt without a patient frame or
// with a degenerate orientation.
std::optional<Camera> patient_view(const Spec& spec, double az_deg, double el_deg, double roll_deg = 0);

struct ClipPlane {
    std::array<double, 3> normal{0, 0, 1};  // world units; the side the normal points to is cut
    double offset = 0;                      // plane: dot(normal, x) = offset
    bool opaque = false;                    // draw the cut face opaque instead of removing
};

struct Probe {  // the detail probe: only this axis-aligned box (world units) is drawn
    std::array<double, 3> min{}, max{};
};

// What one orthographic shear-warp frame touched (Options::stats): the work
// empty-space skipping, early ray termination and the clip plane / probe saved.
// Samples are (intermediate pixel, slice) pairs, one voxel's worth of data each at
// quality 1 (pre-integrated: slabs; MIP: every slice sample); `samples_in_box`
// counts those whose ray crosses the box, what no skipping at all would take.
// Perspective frames, the references and 2-D volumes leave the counts at 0.
struct RenderStats {
    std::uint64_t samples = 0, samples_in_box = 0;
    std::uint64_t pixels = 0;         // intermediate image pixels (W x H)
    std::uint64_t pixels_lit = 0;     // of them with opacity > 0 after compositing
    std::uint64_t pixels_opaque = 0;  // of them terminated early (opacity >= ert_threshold)
    std::uint64_t slices = 0;         // texture modes: the view-aligned slices of the frame
    std::uint64_t bricks = 0;         // texture modes: the bricks the volume is drawn in
};

struct Options {
    Mode mode = Mode::shearwarp;
    Camera camera;
    int width = 256, height = 256;
    std::uint64_t frame = 0;
    unsigned channel = 0;      // the channel the transfer function classifies
    TransferFunction tf;       // in the channel's mapped units (volio/tf.h)
    double ert_threshold = 0.99;        // early ray termination; 1 = off
    bool empty_space_skipping = true;
    std::optional<ClipPlane> clip;
    std::optional<Probe> probe;
    // Intermediate-image pixels per voxel (and sub-slabs per slab for preintegrated),
    // 0.25..16; 0 = the mode's default: 1.5 for orthographic preintegrated, 1 otherwise.
    double quality = 0;
    bool preint_bilinear = true;  // pre-integration table lookup: bilinear, else nearest
    int threads = 0;           // 0 = all cores
    // Reference integrator: step along each ray, in units of the smallest spacing
    // (spec/render.md: 1/32 keeps every pixel within 1e-4 of the step halved;
    // steps are cut further where the scalar changes fast).
    double reference_step = 1.0 / 32;
    int preint_table_size = 128;  // entries per axis of the pre-integration table
    // The length (mm) the transfer function's opacity is per; 0 = the volume's
    // smallest spacing d0 (spec/render.md). A preview of a subsampled volume
    // gives the source's d0, so that it is as opaque as the source would be.
    double opacity_unit = 0;
    // Bytes the renderer may keep in slice stacks between frames (one per
    // principal axis a view has needed; spec/render.md "Slice stacks"); 0 = no
    // limit. Past it the least recently used stacks are freed; the stack a
    // frame needs is built even when it alone exceeds the budget.
    std::uint64_t memory_budget = 0;
    RenderStats* stats = nullptr;  // when set, filled by the frame (zeroed first)
    // The texture modes (spec/render.md "Texture modes"): the largest brick side
    // in voxels (0: GL_MAX_3D_TEXTURE_SIZE; at least 2) and the bytes of 3-D
    // texture kept between frames (0: 1 GiB); a volume over the budget is drawn
    // brick by brick, each uploaded when drawn.
    int texture_brick = 0;
    std::uint64_t texture_budget = 0;
    // The shear-warp modes: the 2-D warp drawn by OpenGL as one textured quad
    // (the GL plugin) instead of on the CPU.
    bool gl_warp = false;
};

// Premultiplied float RGBA, row 0 at the top, over a black background.
struct Image {
    int width = 0, height = 0;
    std::vector<float> rgba;  // width * height * 4
    float* pixel(int c, int r) { return rgba.data() + (static_cast<std::size_t>(r) * width + c) * 4; }
    const float* pixel(int c, int r) const {
        return rgba.data() + (static_cast<std::size_t>(r) * width + c) * 4;
    }
};

class Renderer {
public:
    // Keeps a reference to `volume`, which must outlive the renderer.
    explicit Renderer(const Volume& volume);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    Result<Image> render(const Options& options);
    // The same into `out`, reusing its memory: a turntable then allocates and
    // faults in no new image per frame. On failure `out` is empty.
    Status render(const Options& options, Image& out);
    // The memory the renderer keeps in slice stacks now (what memory_budget bounds).
    std::size_t stack_bytes() const;

private:
    struct Cache;
    const Volume& volume_;
    std::unique_ptr<Cache> cache_;
};

// Image error measures over all four channels of every pixel.
double rmse(const Image& a, const Image& b);
double psnr(const Image& a, const Image& b);  // peak 1.0; infinity when identical

// What an image shows, by the luminance Y = 0.2126 R + 0.7152 G + 0.0722 B of
// each premultiplied pixel (its colour over black). A pixel is lit when its Y
// is at least kLitStep above the darkest pixel's.
inline constexpr double kLitStep = 4.0 / 255;
struct ImageContent {
    double min_luminance = 0, max_luminance = 0;
    double lit_fraction = 0;  // of all pixels
};
ImageContent image_content(const Image& img);
// An image shows something when at least kMinLit of its pixels are lit (a blank
// or uniform image shows nothing): what an image comparison needs of its reference.
inline constexpr double kMinLit = 0.01;
inline bool shows_something(const ImageContent& c) { return c.lit_fraction >= kMinLit; }

}  // namespace volio::render
