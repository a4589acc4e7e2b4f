// A fixed set of worker threads that run `tasks` numbered jobs; the caller
// works too. One pool per Renderer, so a turntable starts no threads.
#pragma once

#include <atomic>
#include <condition_variable>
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

    int size() const { return static_cast<int>(workers_.size()) + 1; }
    // Calls job(task, worker) for task in [0, tasks), worker in [0, size()).
    void run(int tasks, const std::function<void(int, int)>& job);

private:
    void work(int worker);
    void drain(int worker);

    std::vector<std::thread> workers_;
    std::mutex mu_;
    std::condition_variable wake_, done_;
    const std::function<void(int, int)>* job_ = nullptr;
    int tasks_ = 0;
    std::atomic<int> next_{0};
    int busy_ = 0;
    unsigned generation_ = 0;
    bool stop_ = false;
};

int resolve_threads(int requested);  // 0 -> hardware concurrency

}  // namespace volio::render
