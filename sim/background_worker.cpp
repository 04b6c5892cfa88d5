#include "sim/background_worker.hpp"

#include <chrono>
#include <utility>

namespace explore {

namespace {
template <class F>
double timed(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

BackgroundWorker::BackgroundWorker(bool threaded) : threaded_(threaded) {
  if (threaded_) thread_ = std::thread([this] { run(); });
}

BackgroundWorker::~BackgroundWorker() {
  if (!threaded_) return;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    waitIdle(lock);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void BackgroundWorker::submit(std::function<void()> job) {
  if (!threaded_) {
    busy_s_ += timed(job);
    return;
  }
  {
    std::unique_lock<std::mutex> lock(mutex_);
    waitIdle(lock);
    rethrow();
    job_ = std::move(job);
  }
  cv_.notify_all();
}

void BackgroundWorker::wait() {
  if (threaded_) {
    std::unique_lock<std::mutex> lock(mutex_);
    waitIdle(lock);
    rethrow();
  }
}

void BackgroundWorker::waitIdle(std::unique_lock<std::mutex>& lock) {
  cv_.wait(lock, [this] { return !job_; });
}

void BackgroundWorker::rethrow() {
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void BackgroundWorker::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || job_; });
    if (!job_) return;  // stop_, nothing in hand
    std::function<void()> job = job_;
    lock.unlock();
    std::exception_ptr error;
    const double s = timed([&] {
      try {
        job();
      } catch (...) {
        error = std::current_exception();
      }
    });
    lock.lock();
    busy_s_ += s;
    error_ = error;
    job_ = nullptr;  // idle: submit() and wait() go on
    cv_.notify_all();
  }
}

}  // namespace explore
