// A fixed set of worker threads that run `tasks` numbered jobs; the caller
// works too. One pool per thread count for the whole process (shared()), so a
// turntable starts no threads and the workers that spin after one renderer's
// run are the ones that take the next renderer's.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace volio::render {

class ThreadPool {
public:
    explicit ThreadPool(int threads);  // threads >= 1, counting the caller
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    // The process's pool of `threads` threads (resolve_threads() first); it
    // lives until the process ends.
    static ThreadPool& shared(int threads);

    int size() const { return static_cast<int>(workers_.size()) + 1; }
    // Calls job(task, worker) for task in [0, tasks), worker in [0, size()).
    // Returns once every task has run: it never waits for a worker that has
    // not woken up yet (on a loaded machine that can take a time slice of
    // several milliseconds), the caller runs what is left itself. Runs from
    // several threads take turns; a job must not call run() itself.
    void run(int tasks, const std::function<void(int, int)>& job);

private:
    void work(int worker);
    void drain(std::uint32_t generation, const std::function<void(int, int)>& job, int tasks, int worker);

    std::vector<std::thread> workers_;
    std::mutex run_mu_;  // one run at a time
    std::mutex mu_;
    std::condition_variable wake_, done_;
    const std::function<void(int, int)>* job_ = nullptr;
    int tasks_ = 0;
    // (generation << 32) | next task: a worker that wakes after its run ended
    // cannot claim a task of the next run with the old job.
    std::atomic<std::uint64_t> ticket_{0};
    std::atomic<int> completed_{0};
    // Written under mu_, read without it by workers spinning before they sleep.
    std::atomic<std::uint32_t> generation_{0};
    bool stop_ = false;
};

int resolve_threads(int requested);  // 0 -> hardware concurrency

}  // namespace volio::render
