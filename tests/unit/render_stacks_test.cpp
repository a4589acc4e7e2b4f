// The classified slice stacks: 8-bit data kept as bytes (the volume's own along
// z, permuted copies along x and y) and classified through a per-byte palette,
// against the RGBA stacks of the same data in 16 bits; the memory budget.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "render_test_util.h"

namespace {

using namespace volio;
using namespace volio::render;
using namespace volio::render::test;

// A lumpy body in a box of unequal sides (so that a wrong permutation shows),
// as 8-bit data with `channels` channels (the signal in channel 0, the others a
// ramp) or as 16-bit data of the same values (v * 257: the same t = v / 255).
constexpr std::uint64_t nx = 61, ny = 47, nz = 37;

std::uint8_t value(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
    const double dx = (x - 30.0) / 27, dy = (y - 23.0) / 20, dz = (z - 18.0) / 16;
    const double r2 = dx * dx + dy * dy + dz * dz;
    if (r2 >= 1) return static_cast<std::uint8_t>((x * 7 + y * 3 + z) % 5);  // faint noise in the air
    return static_cast<std::uint8_t>(60 + 150 * (1 - r2) + 30 * std::sin(0.3 * x) * std::cos(0.25 * y + 0.15 * z));
}

Volume lumpy(SampleType type, std::uint32_t channels = 1) {
    Spec s;
    s.dims = {nx, ny, nz};
    s.type = type;
    s.spacing = {1.0, 1.2, 0.9};
    s.set_channels(channels);
    s.reset_ranges();
    Volume v = Volume::allocate(s);
    std::size_t i = 0;
    for (std::uint64_t z = 0; z < nz; ++z)
        for (std::uint64_t y = 0; y < ny; ++y)
            for (std::uint64_t x = 0; x < nx; ++x, ++i) {
                const std::uint8_t b = value(x, y, z);
                if (type == SampleType::u16) {
                    v.samples<std::uint16_t>(0)[i] = static_cast<std::uint16_t>(b * 257);
                } else {
                    auto p = v.samples<std::uint8_t>(0);
                    p[i * channels] = b;
                    for (std::uint32_t c = 1; c < channels; ++c) p[i * channels + c] = static_cast<std::uint8_t>(i % 251);
                }
            }
    return v;
}

TransferFunction body_tf() {
    TransferFunction tf = blob_tf();
    tf.name = "body";
    return tf;
}

// Views whose principal axes are z, x, y and between.
constexpr double views[][2] = {{0, 0}, {90, 0}, {0, 90}, {30, 20}, {60, 10}, {200, -70}, {135, 40}};

TEST(RenderStacks, BytesThroughThePaletteGiveTheRgbaStacksImages) {
    const Volume v8 = lumpy(SampleType::u8), v16 = lumpy(SampleType::u16), v8x2 = lumpy(SampleType::u8, 2);
    Renderer r8(v8), r16(v16), r8x2(v8x2);
    // A ramp (transparent low values, visible high ones: the runs scan skips
    // both 16 bytes at a time) and a narrow peak (transparent at both ends).
    for (const TransferFunction& tf : {body_tf(), marschner_lobb_tf()})
    for (bool persp : {false, true})
        for (const auto& vw : views) {
            Options o = view(Mode::shearwarp, vw[0], vw[1], 40, tf);
            if (persp) o.camera.distance = 60;
            auto a = r8.render(o), b = r16.render(o), c = r8x2.render(o);
            ASSERT_TRUE(a.ok() && b.ok() && c.ok());
            EXPECT_GT(mean_alpha(*a), 0.02) << tf.name << " " << vw[0] << "," << vw[1];
            // 16-bit data is classified into RGBA stacks: the same values as the
            // palette's, up to the 4096-entry table spanning the 16-bit data's own
            // range (field.cpp), which puts its entries between the bytes' values.
            EXPECT_LE(max_abs_diff(*a, *b), 1e-4) << vw[0] << "," << vw[1] << (persp ? " persp" : "");
            // Two channels: the bytes are copied out along z too, the image the same.
            EXPECT_EQ(a->rgba, c->rgba) << vw[0] << "," << vw[1] << (persp ? " persp" : "");
        }
}

TEST(RenderStacks, TheZStackIsTheVolumesOwnBytes) {
    const Volume v = lumpy(SampleType::u8);
    const std::size_t voxels = nx * ny * nz;
    Renderer r(v);
    ASSERT_TRUE(r.render(view(Mode::shearwarp, 0, 0, 32, body_tf())).ok());
    EXPECT_LT(r.stack_bytes(), voxels);  // runs only
    ASSERT_TRUE(r.render(view(Mode::shearwarp, 90, 0, 32, body_tf())).ok());
    EXPECT_GE(r.stack_bytes(), voxels);  // the x stack is a copy
    EXPECT_LT(r.stack_bytes(), 2 * voxels);
    // 16-bit data: eight bytes per voxel per stack.
    const Volume v16 = lumpy(SampleType::u16);
    Renderer r16(v16);
    ASSERT_TRUE(r16.render(view(Mode::shearwarp, 0, 0, 32, body_tf())).ok());
    EXPECT_GE(r16.stack_bytes(), 8 * voxels);
}

TEST(RenderStacks, ANewTransferFunctionReclassifiesTheKeptBytes) {
    const Volume v = lumpy(SampleType::u8);
    const TransferFunction other = marschner_lobb_tf();
    Renderer kept(v);
    for (const auto& vw : views) {
        ASSERT_TRUE(kept.render(view(Mode::shearwarp, vw[0], vw[1], 32, body_tf())).ok());
        auto a = kept.render(view(Mode::shearwarp, vw[0], vw[1], 32, other));
        Renderer fresh(v);
        auto b = fresh.render(view(Mode::shearwarp, vw[0], vw[1], 32, other));
        ASSERT_TRUE(a.ok() && b.ok());
        EXPECT_EQ(a->rgba, b->rgba) << vw[0] << "," << vw[1];
    }
}

TEST(RenderStacks, TheBudgetFreesTheLeastRecentlyUsedStack) {
    const Volume v = lumpy(SampleType::u8);
    const std::size_t voxels = nx * ny * nz;
    Renderer unlimited(v), limited(v);
    // Along x, then y, then x again: with room for about one copy, y's push x's out.
    for (const auto& vw : {std::array<double, 2>{90, 0}, {0, 90}, {90, 0}}) {
        Options o = view(Mode::shearwarp, vw[0], vw[1], 32, body_tf());
        auto a = unlimited.render(o);
        o.memory_budget = voxels + voxels / 2;
        auto b = limited.render(o);
        ASSERT_TRUE(a.ok() && b.ok());
        EXPECT_EQ(a->rgba, b->rgba);
        EXPECT_LE(limited.stack_bytes(), o.memory_budget);
        EXPECT_GE(limited.stack_bytes(), voxels);
    }
    EXPECT_GE(unlimited.stack_bytes(), 2 * voxels);
    // The stack a frame needs is built even past the budget; the others go.
    Options o = view(Mode::preintegrated, 90, 0, 32, body_tf());
    o.memory_budget = 1;
    ASSERT_TRUE(limited.render(o).ok());
    EXPECT_GE(limited.stack_bytes(), 4 * voxels);  // the float scalars along x
    EXPECT_LT(limited.stack_bytes(), 5 * voxels);  // nothing else kept
    auto again = limited.render(view(Mode::preintegrated, 90, 0, 32, body_tf()));
    auto fresh = Renderer(v).render(view(Mode::preintegrated, 90, 0, 32, body_tf()));
    ASSERT_TRUE(again.ok() && fresh.ok());
    EXPECT_EQ(again->rgba, fresh->rgba);
}

}  // namespace
