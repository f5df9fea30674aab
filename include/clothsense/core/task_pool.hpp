#pragma once
/// \file task_pool.hpp
/// A fixed set of worker threads for loops whose iterations are independent (episodes, articles, views,
/// dataset units). The library creates no threads of its own for such loops: a caller that wants both cores
/// passes a pool in (ExperimentContext::pool, DatasetOptions::pool); without one every loop runs on the
/// calling thread.
///
/// Results do not depend on the number of threads: each iteration takes its own seed from its index (never
/// from a shared generator), writes only its own slot or files, and the caller combines the slots in index
/// order afterwards.

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace clothsense::core {

class TaskPool {
 public:
  /// `threads` ≥ 1 threads in all, the calling thread included (threads - 1 workers are started).
  /// Throws clothsense::Error for threads < 1 or more than 256.
  explicit TaskPool(int threads);
  ~TaskPool();
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  int threads() const { return threads_; }

  /// Runs body(i) for every i in [0, n) exactly once, on the workers and the calling thread, and returns when
  /// all have finished. `on_done(count)` (may be empty) is called after each iteration with the number finished
  /// so far, one call at a time, for progress. If iterations (or on_done) throw, the ones not yet started are
  /// skipped and the exception of the lowest index that threw is rethrown once the running ones have finished.
  /// Called from inside a body (a nested loop) or while another loop runs, it runs serially on the calling
  /// thread, so a nested loop cannot deadlock.
  void for_each(std::size_t n, const std::function<void(std::size_t)>& body,
                const std::function<void(std::size_t)>& on_done = {});

 private:
  struct Job;
  void work();
  void run(Job& job);

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  Job* job_ = nullptr;         ///< the loop being run, null between loops
  std::size_t generation_ = 0; ///< counts loops, so a worker joins each loop once
  int busy_workers_ = 0;       ///< workers inside the current loop
  bool stop_ = false;
  bool running_ = false;       ///< a loop is running (nested and concurrent calls run serially)
};

/// pool->for_each(n, body, on_done) with a pool, a plain loop on the calling thread without one.
void parallel_for(TaskPool* pool, std::size_t n, const std::function<void(std::size_t)>& body,
                  const std::function<void(std::size_t)>& on_done = {});

/// The number of hardware threads (at least 1): the default of `--threads`.
int hardware_threads();

}  // namespace clothsense::core
