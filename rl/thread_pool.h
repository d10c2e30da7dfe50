#pragma once
// A fixed set of threads that run one task on every thread and wait for all of them: the
// learner splits a batch's columns over them. The experiment chooses the thread count; with 1
// everything runs on the caller's thread. Running a task allocates nothing.

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace nsr::rl {

// `size()` threads, the caller's included.
class ThreadPool {
 public:
  // Starts `threads - 1` helper threads (threads >= 1).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Threads taking part in `run`, the caller's included.
  int size() const { return int(helpers_.size()) + 1; }

  // Calls task(i) for i = 0 .. size() - 1, i = 0 on the calling thread, and returns when all
  // calls have; the first exception thrown by a call is rethrown here.
  template <typename Task>
  void run(Task&& task) {
    using TaskType = std::remove_reference_t<Task>;
    run_erased([](void* context, int index) { (*static_cast<TaskType*>(context))(index); },
               const_cast<void*>(static_cast<const void*>(&task)));
  }

 private:
  // `run` without the task's type.
  void run_erased(void (*invoke)(void*, int), void* context);
  // A helper thread's loop.
  void helper_loop(int index);

  std::vector<std::thread> helpers_;      // threads 1 .. size() - 1
  std::mutex mutex_;                      // guards everything below
  std::condition_variable start_;         // a new task, or stop
  std::condition_variable finished_;      // a helper finished its call
  std::uint64_t generation_ = 0;          // incremented per task
  int pending_ = 0;                       // helpers still running the task
  bool stopping_ = false;                 // the destructor asks the helpers to end
  void (*invoke_)(void*, int) = nullptr;  // the task
  void* context_ = nullptr;
  std::exception_ptr error_;  // the first exception of a helper
};

}  // namespace nsr::rl
