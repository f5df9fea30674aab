// A fixed pool of worker threads for independent loop iterations (see task_pool.hpp).

#include "clothsense/core/task_pool.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <string>

#include "clothsense/core/error.hpp"

namespace clothsense::core {

namespace {
thread_local bool t_inside_loop = false;  // this thread is running an iteration of some pool's loop

// Runs body(i) for i in [0, n) on this thread, with the same error rule as the pool: stop at the first throw.
void serial_loop(std::size_t n, const std::function<void(std::size_t)>& body,
                 const std::function<void(std::size_t)>& on_done) {
  for (std::size_t i = 0; i < n; ++i) {
    body(i);
    if (on_done) on_done(i + 1);
  }
}
}  // namespace

struct TaskPool::Job {
  std::size_t n = 0;
  const std::function<void(std::size_t)>* body = nullptr;
  const std::function<void(std::size_t)>* on_done = nullptr;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards done, error and on_done calls
  std::size_t done = 0;
  std::size_t error_index = std::numeric_limits<std::size_t>::max();
  std::exception_ptr error;
};

TaskPool::TaskPool(int threads) : threads_(threads) {
  if (threads < 1 || threads > 256)
    throw Error("TaskPool", "threads must be in [1, 256], got " + std::to_string(threads));
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this] { work(); });
}

TaskPool::~TaskPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void TaskPool::run(Job& job) {
  const bool was_inside = t_inside_loop;
  t_inside_loop = true;
  for (;;) {
    if (job.failed.load()) break;
    const std::size_t i = job.next.fetch_add(1);
    if (i >= job.n) break;
    // An exception from the body or from on_done (a progress callback may throw to interrupt) stops the loop; it
    // never leaves a worker thread.
    try {
      (*job.body)(i);
      std::lock_guard<std::mutex> lock(job.mutex);
      ++job.done;
      if (*job.on_done) (*job.on_done)(job.done);
    } catch (...) {
      std::lock_guard<std::mutex> lock(job.mutex);
      job.failed = true;
      if (i < job.error_index) {
        job.error_index = i;
        job.error = std::current_exception();
      }
    }
  }
  t_inside_loop = was_inside;
}

void TaskPool::work() {
  std::size_t seen = 0;
  for (;;) {
    Job* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || (job_ != nullptr && generation_ != seen); });
      if (stop_) return;
      seen = generation_;
      job = job_;
      ++busy_workers_;
    }
    run(*job);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --busy_workers_;
    }
    finished_.notify_all();
  }
}

void TaskPool::for_each(std::size_t n, const std::function<void(std::size_t)>& body,
                        const std::function<void(std::size_t)>& on_done) {
  if (n == 0) return;
  bool shared = false;  // this call runs on the workers too
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Nested in an iteration, concurrent with another loop, or nothing to share: this thread alone.
    if (!t_inside_loop && !running_ && !workers_.empty() && n > 1) shared = running_ = true;
  }
  if (!shared) {
    serial_loop(n, body, on_done);
    return;
  }
  Job job;
  job.n = n;
  job.body = &body;
  job.on_done = &on_done;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &job;
    ++generation_;
  }
  wake_.notify_all();
  run(job);
  {
    std::unique_lock<std::mutex> lock(mutex_);
    job_ = nullptr;  // no worker joins this loop any more
    finished_.wait(lock, [&] { return busy_workers_ == 0; });
    running_ = false;
  }
  if (job.error) std::rethrow_exception(job.error);
}

void parallel_for(TaskPool* pool, std::size_t n, const std::function<void(std::size_t)>& body,
                  const std::function<void(std::size_t)>& on_done) {
  if (pool) {
    pool->for_each(n, body, on_done);
    return;
  }
  serial_loop(n, body, on_done);
}

int hardware_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

}  // namespace clothsense::core
