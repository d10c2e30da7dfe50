#include "sim/vector_env.h"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace nsr::sim {

VectorEnv::VectorEnv(const std::string& id, int num_envs, int num_threads, std::uint64_t base_seed)
    : base_seed_(base_seed) {
  if (num_envs < 1) {
    throw std::invalid_argument("VectorEnv: num_envs must be at least 1 (got " +
                                std::to_string(num_envs) + ")");
  }
  if (num_threads < 1) {
    throw std::invalid_argument("VectorEnv: num_threads must be at least 1 (got " +
                                std::to_string(num_threads) + ")");
  }
  envs_.reserve(num_envs);
  for (int i = 0; i < num_envs; ++i) envs_.push_back(make_fetch_env(id));
  needs_seed_.assign(num_envs, 1);

  num_threads_ = std::min(num_threads, num_envs);
  partition_.resize(num_threads_ + 1);
  for (int t = 0; t <= num_threads_; ++t) partition_[t] = t * num_envs / num_threads_;
  errors_.resize(num_threads_);

  workers_.reserve(num_threads_ - 1);
  try {
    for (int t = 1; t < num_threads_; ++t) workers_.emplace_back([this, t] { worker_loop(t); });
  } catch (...) {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    start_cv_.notify_all();
    for (std::thread& w : workers_) w.join();
    throw;
  }
}

VectorEnv::~VectorEnv() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (std::thread& w : workers_) w.join();
}

// ------------------------------------------------------------------------------------------
// Public API
// ------------------------------------------------------------------------------------------

void VectorEnv::reset(std::optional<std::uint64_t> base_seed) {
  if (base_seed) {
    base_seed_ = *base_seed;
    needs_seed_.assign(envs_.size(), 1);
  }
  run_job(Job::kReset);
}

const rl::GoalObservation& VectorEnv::reset_env(int i) {
  reset_one(check_index(i));
  return envs_[i]->observation();
}

void VectorEnv::step(const Eigen::MatrixXd& actions) { step_envs(actions, nullptr); }

void VectorEnv::step(const Eigen::MatrixXd& actions, const std::vector<char>& reset_instead) {
  if (static_cast<int>(reset_instead.size()) != num_envs()) {
    throw std::invalid_argument("VectorEnv::step: reset_instead has " +
                                std::to_string(reset_instead.size()) + " entries, expected " +
                                std::to_string(num_envs()));
  }
  step_envs(actions, &reset_instead);
}

void VectorEnv::step_envs(const Eigen::MatrixXd& actions, const std::vector<char>* reset_instead) {
  const int action_size = spec().action_size;
  if (actions.rows() != action_size || actions.cols() != num_envs()) {
    throw std::invalid_argument("VectorEnv::step: actions are " + std::to_string(actions.rows()) +
                                " x " + std::to_string(actions.cols()) + ", expected " +
                                std::to_string(action_size) + " x " + std::to_string(num_envs()));
  }
  // Every stepped env's action is checked before any env moves (FetchEnv::step would refuse it
  // too, but only after the envs before it had stepped).
  for (int i = 0; i < num_envs(); ++i) {
    if ((reset_instead && (*reset_instead)[i]) || actions.col(i).allFinite()) continue;
    int k = 0;
    while (std::isfinite(actions(k, i))) ++k;
    std::ostringstream text;
    text << "VectorEnv::step: action of env " << i << " has a non-finite value (component " << k
         << " is " << actions(k, i) << ")";
    throw std::invalid_argument(text.str());
  }
  // Read by the workers during the job only.
  actions_ = &actions;
  reset_instead_ = reset_instead;
  run_job(Job::kStep);
}

FetchEnv& VectorEnv::env(int i) { return *envs_[check_index(i)]; }

const FetchEnv& VectorEnv::env(int i) const { return *envs_[check_index(i)]; }

// ------------------------------------------------------------------------------------------
// Work
// ------------------------------------------------------------------------------------------

int VectorEnv::check_index(int i) const {
  if (i < 0 || i >= num_envs()) {
    throw std::out_of_range("VectorEnv: env index " + std::to_string(i) + " not in [0, " +
                            std::to_string(num_envs()) + ")");
  }
  return i;
}

void VectorEnv::reset_one(int i) {
  FetchEnv& env = *envs_[i];
  std::optional<std::uint64_t> seed;
  if (needs_seed_[i]) {
    seed = base_seed_ + static_cast<std::uint64_t>(i);
    needs_seed_[i] = 0;
  }
  env.reset(seed);
}

void VectorEnv::run_part(int thread, Job job) {
  try {
    for (int i = partition_[thread]; i < partition_[thread + 1]; ++i) {
      if (job == Job::kReset) {
        reset_one(i);
      } else if (job == Job::kStep) {
        if (reset_instead_ != nullptr && (*reset_instead_)[i])
          reset_one(i);
        else
          envs_[i]->step(actions_->col(i));
      }
    }
  } catch (...) {
    errors_[thread] = std::current_exception();
  }
}

namespace {

// Polls done() until it is true or `microseconds` have passed; returns done()'s last value.
// The clock is read, and the CPU offered to other threads, every 64 polls. No PAUSE instruction:
// under KVM a loop of them makes the hypervisor deschedule the spinning virtual CPU (pause-loop
// exiting), which is what the spin is there to avoid.
template <typename Done>
bool spin_until(Done&& done, int microseconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::microseconds(microseconds);
  for (;;) {
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) return done();
    // Hands the CPU to another runnable thread, if any: with more threads than free cores the
    // thread this one waits for may need this very core (returns at once otherwise).
    std::this_thread::yield();
  }
}

}  // namespace

void VectorEnv::run_job(Job job) {
  if (num_threads_ > 1) {
    {
      std::lock_guard lock(mutex_);
      job_ = job;
      pending_.store(num_threads_ - 1, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
    }
    start_cv_.notify_all();
  }
  run_part(0, job);
  if (num_threads_ > 1) {
    const auto all_done = [this] { return pending_.load(std::memory_order_acquire) == 0; };
    if (!spin_until(all_done, kSpinMicroseconds)) {
      std::unique_lock lock(mutex_);
      done_cv_.wait(lock, all_done);
    }
    job_ = Job::kNone;
  }
  for (std::exception_ptr& error : errors_) {
    if (error) {
      std::exception_ptr first = error;
      for (std::exception_ptr& e : errors_) e = nullptr;
      std::rethrow_exception(first);
    }
  }
}

void VectorEnv::worker_loop(int thread) {
  std::uint64_t seen = 0;
  for (;;) {
    // The next job: seen on the spin (the acquire load pairs with run_job's release increment,
    // so job_ and the job's inputs are visible), or else after sleeping for it.
    const auto new_job = [&] { return generation_.load(std::memory_order_acquire) != seen; };
    if (!spin_until(new_job, kSpinMicroseconds)) {
      std::unique_lock lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || new_job(); });
      if (stop_) return;
    }
    seen = generation_.load(std::memory_order_acquire);
    const Job job = job_;
    run_part(thread, job);
    // The last worker done wakes the caller if it sleeps; taking the mutex orders this after
    // the caller's check of pending_ (no lost wake-up).
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard lock(mutex_);
      done_cv_.notify_one();
    }
  }
}

}  // namespace nsr::sim
