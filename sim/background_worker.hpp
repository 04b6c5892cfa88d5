#pragma once
// A thread beside the loop for work whose result the loop never reads back
// (snapshots: rendering and PNG encoding), so that the loop does not wait for it.
// Nothing the run computes depends on it: the run's files are the same with or
// without the thread, only the wall time differs.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace explore {

class BackgroundWorker {
 public:
  // threaded = false: each job runs inside submit(), as a plain call would.
  explicit BackgroundWorker(bool threaded);
  ~BackgroundWorker();  // finishes the job in hand; its error, if any, is dropped
  BackgroundWorker(const BackgroundWorker&) = delete;
  BackgroundWorker& operator=(const BackgroundWorker&) = delete;

  // Hands `job` over once the previous job has finished (one job at a time: the
  // loop never runs far ahead of its snapshots, and their memory stays bounded).
  // Rethrows the previous job's exception, if it threw: a failed write reaches the
  // loop one job late, with its own message.
  void submit(std::function<void()> job);
  // Waits for the job in hand; rethrows its exception.
  void wait();
  // Wall seconds spent inside jobs so far (call after wait()).
  double busySeconds() const { return busy_s_; }

 private:
  void run();
  void waitIdle(std::unique_lock<std::mutex>& lock);
  void rethrow();

  const bool threaded_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::function<void()> job_;  // the job handed over and not finished yet
  bool stop_ = false;
  std::exception_ptr error_;
  double busy_s_ = 0;
  std::thread thread_;  // last: started after the members it uses
};

}  // namespace explore
