#pragma once
// N Fetch environments of one task id, reset and stepped together, optionally on several
// threads. Each environment is independent (its own world and random stream), so the results
// are bit-identical whatever the number of threads.

#include <Eigen/Core>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "rl/goal_env.h"
#include "sim/fetch_env.h"

namespace nsr::sim {

class VectorEnv {
 public:
  // Builds num_envs environments of `id` (one after the other, on the calling thread) and a
  // pool of num_threads - 1 worker threads; the calling thread is the first worker, so
  // num_threads == 1 runs everything inline without threads. num_threads is capped at
  // num_envs. Environment i is seeded with base_seed + i at its first reset. Throws
  // std::invalid_argument for an unknown id, num_envs < 1 or num_threads < 1.
  VectorEnv(const std::string& id, int num_envs, int num_threads = 1, std::uint64_t base_seed = 0);
  ~VectorEnv();
  VectorEnv(const VectorEnv&) = delete;
  VectorEnv& operator=(const VectorEnv&) = delete;

  // Resets every environment. With a seed, environment i restarts its random stream from
  // seed + i (the new base seed); without one, the first reset uses base_seed + i and later
  // ones continue each environment's own stream.
  void reset(std::optional<std::uint64_t> base_seed = std::nullopt);
  // Resets environment i alone (continuing its stream, or from base_seed + i if it was never
  // reset since the last seeding).
  const rl::GoalObservation& reset_env(int i);
  // Steps every environment: column i of `actions` (action_size x num_envs) is env i's action.
  // Throws std::invalid_argument (one line) on a wrong shape or a non-finite action, before any
  // env moves. Allocates nothing.
  void step(const Eigen::MatrixXd& actions);
  // The same, except that every environment i with reset_instead[i] != 0 is reset (continuing
  // its stream, as reset_env) instead of stepped, its action unused: Gymnasium's next-step
  // autoreset of the environments whose episode ended at the previous step. Throws
  // std::invalid_argument unless reset_instead has num_envs entries. Allocates nothing.
  void step(const Eigen::MatrixXd& actions, const std::vector<char>& reset_instead);

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int num_threads() const { return num_threads_; }
  const rl::GoalEnvSpec& spec() const { return envs_.front()->spec(); }
  // The current observation and the last step's result of environment i.
  const rl::GoalObservation& observation(int i) const { return env(i).observation(); }
  const rl::StepResult& result(int i) const { return env(i).result(); }
  FetchEnv& env(int i);
  const FetchEnv& env(int i) const;

 private:
  enum class Job { kNone, kReset, kStep };

  // Both step()s: checks the actions, then steps (or resets, where reset_instead says) every env.
  void step_envs(const Eigen::MatrixXd& actions, const std::vector<char>* reset_instead);
  void run_job(Job job);               // on all threads; returns when every part is done
  void run_part(int thread, Job job);  // the envs of one thread's static partition
  void worker_loop(int thread);
  void reset_one(int i);
  int check_index(int i) const;

  std::vector<std::unique_ptr<FetchEnv>> envs_;
  std::vector<char> needs_seed_;  // reset env i with base_seed_ + i next time
  std::uint64_t base_seed_ = 0;
  int num_threads_ = 1;
  std::vector<int> partition_;  // thread t owns envs [partition_[t], partition_[t+1])

  // The job in flight (read by the workers between the start and the end of a job).
  const Eigen::MatrixXd* actions_ = nullptr;
  const std::vector<char>* reset_instead_ = nullptr;  // or nullptr: step every env
  std::vector<std::exception_ptr> errors_;            // per thread

  // The pool: workers wait for a new generation, run their part, and count down `pending_`.
  // Both waits (a worker's for the next job, the caller's for the workers) first spin for up to
  // kSpinMicroseconds on the atomics, then sleep on the condition variables: a step is a few
  // hundred microseconds, and waking a sleeping thread costs tens of them on a VM.
  static constexpr int kSpinMicroseconds = 100;
  std::vector<std::thread> workers_;
  std::mutex mutex_;  // guards the sleeping side of both waits and stop_
  std::condition_variable start_cv_;
  std::condition_variable done_cv_;
  std::atomic<std::uint64_t> generation_ = 0;  // incremented (under mutex_) per job
  Job job_ = Job::kNone;                       // written before generation_ is incremented
  std::atomic<int> pending_ = 0;               // workers still running the job
  bool stop_ = false;
};

}  // namespace nsr::sim
