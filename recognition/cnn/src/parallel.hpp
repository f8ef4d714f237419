// A fixed set of worker threads that run "for each task index" loops. Tasks
// are taken dynamically, so which thread runs a task varies; callers make
// results independent of that by writing each task's result to its own slot.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace afeis::cnn::detail {

class ThreadPool {
 public:
  // `threads` workers in all, the calling thread included (1 = no extra thread).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  // Runs fn(task, worker) for task in [0, tasks), worker in [0, threads());
  // returns when all are done.
  void run(size_t tasks, const std::function<void(size_t task, int worker)>& fn);

 private:
  void work(int worker);
  void drain(int worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(size_t, int)>* fn_ = nullptr;
  size_t tasks_ = 0;
  std::atomic<size_t> next_{0};
  int busy_ = 0;
  unsigned generation_ = 0;
  bool stop_ = false;
};

// Thread count for a request: 0 = hardware concurrency (at least 1).
int resolve_threads(int requested);

}  // namespace afeis::cnn::detail
