// The parts both shear-warps share: slice compositing, opacity correction,
// the pre-integration table, the warp, the thread pool.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "shearwarp/shearwarp_common.h"

namespace {

using namespace volio;
using namespace volio::render;

TEST(RenderParts, OpacityCorrectionRatio) {
    OpacityCorrection c;
    c.set(3.0);
    for (float a : {0.0f, 0.01f, 0.3f, 0.77f, 1.0f}) {
        const double want = a > 0 ? (1 - std::pow(1 - a, 3.0)) / a : 3.0;
        EXPECT_NEAR(c.ratio(a), want, 2e-4) << a;
    }
    c.set(1.0);
    EXPECT_FLOAT_EQ(c.ratio(0.4f), 1.0f);
}

TEST(RenderParts, CompositeSliceRowIsBilinearAndFrontToBack) {
    ClassifiedStack s;
    s.na = 3;
    s.nb = 2;
    s.nc = 1;
    // Row 0: alpha 0, 0.5, 1 (grey = alpha, premultiplied); row 1: all alpha 0.
    const float row0[3] = {0.0f, 0.5f, 1.0f};
    s.rgba.reset(static_cast<std::uint16_t*>(allocate_huge(3 * 2 * 4 * sizeof(std::uint16_t))));
    std::fill_n(s.rgba.get(), 3 * 2 * 4, std::uint16_t{0});
    for (int a = 0; a < 3; ++a)
        for (int e = 0; e < 4; ++e) s.rgba[4 * a + e] = static_cast<std::uint16_t>(std::lround(row0[a] * 65535));
    OpacityCorrection none;
    none.set(1.0);
    std::vector<float> I(5 * 4, 0.0f);
    I[4 * 4 + 3] = 0.995f;  // pixel 4 is already opaque: early ray termination
    composite_slice_row(s, 0, 0.25, 0.0, 0.5, 0, 4, none, 0.99f, I.data());
    // Pixel x samples a = x / 2, b = 0.25 -> 0.75 * row0(a).
    const float want[4] = {0.0f, 0.75f * 0.25f, 0.75f * 0.5f, 0.75f * 0.75f};
    for (int x = 0; x < 4; ++x) {
        EXPECT_NEAR(I[4 * x + 3], want[x], 1e-4) << x;
        EXPECT_NEAR(I[4 * x + 0], want[x], 1e-4) << x;
    }
    EXPECT_FLOAT_EQ(I[4 * 4 + 3], 0.995f);
    EXPECT_EQ(I[4 * 4 + 0], 0.0f);
    // A second slice behind: pixel 3 gets (1 - A) of it.
    const float before = I[4 * 3 + 3];
    composite_slice_row(s, 0, 0.0, 2.0, 0.0, 3, 3, none, 0.99f, I.data());
    EXPECT_NEAR(I[4 * 3 + 3], before + (1 - before) * 1.0f, 1e-4);
}

TEST(RenderParts, PreintegrationTableIsExactForAConstantOpacity) {
    TransferFunction tf;
    Ramp r;
    r.pos = 0.5f;
    r.width = 0.0f;
    r.opacity = 0.2f;  // 0 below t = 0.5, 0.2 above
    tf.widgets = {{"step", r}};
    PreintTable t = make_preint_table(tf, 0, 1, 64);
    t.for_length(2.5);
    // Both ends above the step: alpha = 1 - 0.8^2.5 for any pair.
    EXPECT_NEAR(t.entry(40, 60)[3], 1 - std::pow(0.8, 2.5), 1e-5);
    EXPECT_NEAR(t.entry(63, 63)[3], 1 - std::pow(0.8, 2.5), 1e-5);
    EXPECT_EQ(t.entry(10, 20)[3], 0.0f);
    // From t = 0 to t = 1 the segment spends half its length above the step.
    EXPECT_NEAR(t.entry(0, 63)[3], 1 - std::pow(0.8, 1.25), 2e-3);
    EXPECT_FALSE(t.any_visible(0.1f, 0.4f));
    EXPECT_TRUE(t.any_visible(0.1f, 0.6f));
}

TEST(RenderParts, WarpIsBilinear) {
    Intermediate im;
    im.reset(2, 1);
    im.rgba = {0, 0, 0, 0, 1, 1, 1, 1};
    Image out;
    out.width = 3;
    out.height = 1;
    out.rgba.assign(12, -1.0f);
    ThreadPool pool(2);
    // out(c, 0) = im(c / 2, 0)
    warp(im, {0.5, 0, 0, 0, 0, 0, 0, 0, 1}, out, pool);
    EXPECT_FLOAT_EQ(out.pixel(0, 0)[3], 0.0f);
    EXPECT_FLOAT_EQ(out.pixel(1, 0)[3], 0.5f);
    EXPECT_FLOAT_EQ(out.pixel(2, 0)[3], 1.0f);
}

TEST(RenderParts, ThreadPoolRunsEveryTaskOnce) {
    ThreadPool pool(3);
    std::vector<std::atomic<int>> hits(1000);
    for (int round = 0; round < 5; ++round) pool.run(1000, [&](int t, int w) {
        EXPECT_LT(w, pool.size());
        ++hits[t];
    });
    for (auto& h : hits) EXPECT_EQ(h.load(), 5);
}

// Back-to-back runs with fewer tasks than threads: a worker that wakes after
// its run has ended must not run (or count) a task of the next one.
TEST(RenderParts, ThreadPoolLateWorkersRunNothingTwice) {
    ThreadPool pool(4);
    for (int round = 0; round < 2000; ++round) {
        const int tasks = 2 + round % 3;
        std::vector<std::atomic<int>> hits(tasks);
        pool.run(tasks, [&](int t, int) { ++hits[t]; });
        for (auto& h : hits) ASSERT_EQ(h.load(), 1) << "round " << round;
    }
}

// Image memory: grown (and faulted in) only when it does not fit, else reused.
TEST(RenderParts, ResizePrefaultedReusesMemoryThatFits) {
    std::vector<float> v;
    resize_prefaulted(v, 300000);  // 1.2 MB: faulted in by one call
    ASSERT_EQ(v.size(), 300000u);
    std::fill(v.begin(), v.end(), 2.0f);
    const float* before = v.data();
    resize_prefaulted(v, 1000);
    EXPECT_EQ(v.size(), 1000u);
    EXPECT_EQ(v.data(), before);
    resize_prefaulted(v, 300000);
    EXPECT_EQ(v.data(), before);
    EXPECT_EQ(v[0], 2.0f);  // the memory is handed back as it was
    resize_prefaulted(v, 600000);
    EXPECT_EQ(v.size(), 600000u);
    prefault(v.data() + 1, 4097);  // unaligned and short: a no-op
    v[599999] = 1.0f;
    EXPECT_EQ(v[599999], 1.0f);
}

// The process's pool serves renderers on several threads: their runs take
// turns, each task of each run runs once, with its own worker numbers.
TEST(RenderParts, SharedThreadPoolTakesRunsFromSeveralThreads) {
    ThreadPool& pool = ThreadPool::shared(2);
    EXPECT_EQ(&pool, &ThreadPool::shared(2));
    EXPECT_EQ(ThreadPool::shared(3).size(), 3);
    std::atomic<int> bad{0};
    auto caller = [&] {
        for (int round = 0; round < 300; ++round) {
            const int tasks = 1 + round % 7;
            std::vector<std::atomic<int>> hits(tasks);
            std::vector<std::atomic<int>> busy(pool.size());
            pool.run(tasks, [&](int t, int w) {
                if (busy[w]++ != 0) ++bad;  // two tasks of one run on one worker number at once
                ++hits[t];
                --busy[w];
            });
            for (auto& h : hits)
                if (h.load() != 1) ++bad;
        }
    };
    std::thread a(caller), b(caller);
    caller();
    a.join();
    b.join();
    EXPECT_EQ(bad.load(), 0);
}

}  // namespace
