// A small fixed pool of worker threads for the training step's independent tasks (e.g. the
// UAVs' network updates in parallel). Tasks of one Run() call must not share mutable state,
// so results are identical whatever the thread count; Run() returns when all are done.
// With one thread everything runs inline on the caller.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace sert {

class ThreadPool {
 public:
  // `threads` workers in total, the calling thread included (1 = inline).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs fn(0) ... fn(count - 1), spread over the threads; blocks until all finished.
  // An exception thrown by a task is rethrown here (the first one).
  void Run(int count, const std::function<void(int)>& fn);

 private:
  void WorkerLoop();
  void Drain();

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(int)>* fn_ = nullptr;
  int count_ = 0;
  int next_ = 0;
  int finished_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace sert
