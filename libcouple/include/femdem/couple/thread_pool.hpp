#pragma once
// A small persistent std::thread pool for the per-Gauss-point loop. parallel_for(n, body) runs
// body(i) once for every i in [0, n); the items are independent, so the results never depend on
// the thread count or on the order in which the workers take them. The first exception (lowest
// index) is rethrown on the calling thread after every item has finished.
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace femdem::couple {

class ThreadPool {
 public:
  /// threads <= 0: std::thread::hardware_concurrency() (at least 1). One thread means the
  /// caller runs every item itself (no worker threads are started).
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return threads_; }
  void parallel_for(std::size_t n, const std::function<void(std::size_t)>& body);

 private:
  void worker_loop();
  void run_items();

  int threads_ = 1;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(std::size_t)>* body_ = nullptr;
  std::size_t n_ = 0, next_ = 0, finished_ = 0;
  std::size_t generation_ = 0;
  int busy_ = 0;
  bool stop_ = false;
  std::size_t error_index_ = 0;
  std::exception_ptr error_;
};

}  // namespace femdem::couple
