#include "femdem/couple/thread_pool.hpp"

#include <algorithm>

namespace femdem::couple {

ThreadPool::ThreadPool(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::thread::hardware_concurrency());
  threads_ = std::max(1, threads);
  for (int t = 1; t < threads_; ++t) workers_.emplace_back([this] { worker_loop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::run_items() {
  // Called with mutex_ held; takes items one at a time (dynamic balance: REV costs differ).
  std::unique_lock<std::mutex> lock(mutex_, std::adopt_lock);
  while (next_ < n_) {
    const std::size_t i = next_++;
    lock.unlock();
    std::exception_ptr failure;
    try {
      (*body_)(i);
    } catch (...) {
      failure = std::current_exception();
    }
    lock.lock();
    if (failure && (!error_ || i < error_index_)) {
      error_ = failure;
      error_index_ = i;
    }
    ++finished_;
  }
  lock.release();
}

void ThreadPool::worker_loop() {
  std::size_t seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    ++busy_;
    lock.release();  // run_items adopts the held mutex and returns with it held
    run_items();
    lock = std::unique_lock<std::mutex>(mutex_, std::adopt_lock);
    --busy_;
    if (finished_ == n_ && busy_ == 0) done_cv_.notify_all();
  }
}

void ThreadPool::parallel_for(std::size_t n, const std::function<void(std::size_t)>& body) {
  if (n == 0) return;
  if (workers_.empty()) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  body_ = &body;
  n_ = n;
  next_ = 0;
  finished_ = 0;
  error_ = nullptr;
  ++generation_;
  start_cv_.notify_all();
  lock.release();
  run_items();
  lock = std::unique_lock<std::mutex>(mutex_, std::adopt_lock);
  done_cv_.wait(lock, [&] { return finished_ == n_ && busy_ == 0; });
  body_ = nullptr;
  std::exception_ptr error = error_;
  error_ = nullptr;
  lock.unlock();
  if (error) std::rethrow_exception(error);
}

}  // namespace femdem::couple
