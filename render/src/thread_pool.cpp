#include "thread_pool.h"

#include <algorithm>

namespace volio::render {

int resolve_threads(int requested) {
    if (requested > 0) return std::min(requested, 256);
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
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

void ThreadPool::drain(int worker) {
    for (int t; (t = next_.fetch_add(1)) < tasks_;) (*job_)(t, worker);
}

void ThreadPool::work(int worker) {
    unsigned seen = 0;
    for (;;) {
        {
            std::unique_lock lock(mu_);
            wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
            if (stop_) return;
            seen = generation_;
        }
        drain(worker);
        {
            std::lock_guard lock(mu_);
            if (--busy_ == 0) done_.notify_all();
        }
    }
}

void ThreadPool::run(int tasks, const std::function<void(int, int)>& job) {
    if (tasks <= 0) return;
    if (workers_.empty() || tasks == 1) {
        for (int t = 0; t < tasks; ++t) job(t, 0);
        return;
    }
    {
        std::lock_guard lock(mu_);
        job_ = &job;
        tasks_ = tasks;
        next_ = 0;
        busy_ = static_cast<int>(workers_.size());
        ++generation_;
    }
    wake_.notify_all();
    drain(0);
    std::unique_lock lock(mu_);
    done_.wait(lock, [&] { return busy_ == 0; });
    job_ = nullptr;
}

}  // namespace volio::render
