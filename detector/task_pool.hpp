#pragma once
// Fork-join inside one call: run(f) calls f(0), ..., f(threads - 1) at once, f(0) on
// the caller's thread, and returns when all have returned. The helper threads live
// as long as the pool, so a call costs two wake-ups, not thread starts (the map's
// insertion uses it 5-10 times per simulated second). Callers split work so that the
// result does not depend on which thread did which part.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace explore {

class TaskPool {
 public:
  explicit TaskPool(int threads);  // threads >= 1; 1 runs everything on the caller's thread
  ~TaskPool();
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  int threads() const { return int(helpers_.size()) + 1; }
  // f(k) for every k in [0, threads()); rethrows the first exception any of them threw.
  void run(const std::function<void(int)>& f);

 private:
  void helper(int k);

  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* job_ = nullptr;
  unsigned long generation_ = 0;  // one per run()
  int running_ = 0;               // helpers still inside the current job
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> helpers_;
};

}  // namespace explore
