#include "thread_pool.h"

#include <algorithm>
#include <chrono>
#include <memory>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace volio::render {

namespace {

// A frame of a small volume is two runs (composite, warp) of 0.1 ms each and
// the next frame follows at once: waking a sleeping thread costs tens of
// microseconds on a virtual machine, so a thread that ran out of work spins
// this long before it sleeps (as OpenMP's and TBB's workers do).
constexpr auto spin_time = std::chrono::microseconds(200);

inline void cpu_relax() {
#if defined(__SSE2__)
    _mm_pause();
#endif
}

// Spins until `ready()` or spin_time has passed; true when ready.
template <class Ready>
bool spin_until(Ready&& ready) {
    const auto end = std::chrono::steady_clock::now() + spin_time;
    for (;;) {
        for (int i = 0; i < 64; ++i) {
            if (ready()) return true;
            cpu_relax();
        }
        if (std::chrono::steady_clock::now() >= end) return ready();
    }
}

}  // namespace

int resolve_threads(int requested) {
    if (requested > 0) return std::min(requested, 256);
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

ThreadPool& ThreadPool::shared(int threads) {
    static std::mutex mu;
    static std::vector<std::unique_ptr<ThreadPool>> pools;
    std::lock_guard lock(mu);
    for (auto& p : pools)
        if (p->size() == threads) return *p;
    pools.push_back(std::make_unique<ThreadPool>(threads));
    return *pools.back();
}

ThreadPool::ThreadPool(int threads) {
    for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { work(w); });
}

ThreadPool::~ThreadPool() {
    {
        std::lock_guard lock(mu_);
        stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
}

void ThreadPool::drain(std::uint32_t generation, const std::function<void(int, int)>& job, int tasks, int worker) {
    for (;;) {
        std::uint64_t t = ticket_.load(std::memory_order_relaxed);
        do {
            if (static_cast<std::uint32_t>(t >> 32) != generation || static_cast<int>(t & 0xffffffffu) >= tasks)
                return;
        } while (!ticket_.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel));
        job(static_cast<int>(t & 0xffffffffu), worker);
        if (completed_.fetch_add(1, std::memory_order_acq_rel) + 1 == tasks) {
            std::lock_guard lock(mu_);  // the caller checks under the lock: no lost wake-up
            done_.notify_all();
        }
    }
}

void ThreadPool::work(int worker) {
    std::uint32_t seen = 0;
    for (;;) {
        const std::function<void(int, int)>* job;
        int tasks;
        spin_until([&] { return generation_.load(std::memory_order_acquire) != seen; });
        {
            std::unique_lock lock(mu_);
            wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
            if (stop_) return;
            seen = generation_;
            job = job_;
            tasks = tasks_;
        }
        // job stays valid while a task of this generation is unclaimed or running.
        drain(seen, *job, tasks, worker);
    }
}

void ThreadPool::run(int tasks, const std::function<void(int, int)>& job) {
    if (tasks <= 0) return;
    if (workers_.empty() || tasks == 1) {
        for (int t = 0; t < tasks; ++t) job(t, 0);
        return;
    }
    std::lock_guard turn(run_mu_);
    std::uint32_t generation;
    {
        std::lock_guard lock(mu_);
        generation = ++generation_;
        job_ = &job;
        tasks_ = tasks;
        completed_.store(0, std::memory_order_relaxed);
        ticket_.store(static_cast<std::uint64_t>(generation) << 32, std::memory_order_release);
    }
    wake_.notify_all();
    drain(generation, job, tasks, 0);
    if (spin_until([&] { return completed_.load(std::memory_order_acquire) == tasks; })) return;
    std::unique_lock lock(mu_);
    done_.wait(lock, [&] { return completed_.load(std::memory_order_acquire) == tasks; });
}

}  // namespace volio::render
