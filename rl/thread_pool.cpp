#include "rl/thread_pool.h"

#include <exception>
#include <stdexcept>

namespace nsr::rl {

ThreadPool::ThreadPool(int threads) {
  if (threads < 1) throw std::invalid_argument("ThreadPool: at least one thread is needed");
  for (int i = 1; i < threads; ++i) helpers_.emplace_back([this, i] { helper_loop(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  start_.notify_all();
  for (std::thread& helper : helpers_) helper.join();
}

void ThreadPool::run_erased(void (*invoke)(void*, int), void* context) {
  if (helpers_.empty()) {
    invoke(context, 0);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    invoke_ = invoke;
    context_ = context;
    pending_ = int(helpers_.size());
    error_ = nullptr;
    ++generation_;
  }
  start_.notify_all();
  std::exception_ptr own_error;
  try {
    invoke(context, 0);
  } catch (...) {
    own_error = std::current_exception();
  }
  std::unique_lock lock(mutex_);
  finished_.wait(lock, [this] { return pending_ == 0; });
  if (own_error) std::rethrow_exception(own_error);
  if (error_) std::rethrow_exception(error_);
}

void ThreadPool::helper_loop(int index) {
  std::uint64_t seen = 0;
  for (;;) {
    void (*invoke)(void*, int) = nullptr;
    void* context = nullptr;
    {
      std::unique_lock lock(mutex_);
      start_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      invoke = invoke_;
      context = context_;
    }
    std::exception_ptr error;
    try {
      invoke(context, index);
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      if (error && !error_) error_ = error;
      --pending_;
    }
    finished_.notify_one();
  }
}

}  // namespace nsr::rl
