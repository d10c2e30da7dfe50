#include "sim/vector_env.h"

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

void VectorEnv::run_job(Job job) {
  if (num_threads_ > 1) {
    {
      std::lock_guard lock(mutex_);
      job_ = job;
      pending_ = num_threads_ - 1;
      ++generation_;
    }
    start_cv_.notify_all();
  }
  run_part(0, job);
  if (num_threads_ > 1) {
    std::unique_lock lock(mutex_);
    done_cv_.wait(lock, [this] { return pending_ == 0; });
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
    Job job;
    {
      std::unique_lock lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
    }
    run_part(thread, job);
    {
      std::lock_guard lock(mutex_);
      if (--pending_ == 0) done_cv_.notify_one();
    }
  }
}

}  // namespace nsr::sim
