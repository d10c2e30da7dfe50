#include "rl/episode_buffer.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace nsr::rl {
namespace {

constexpr char kMagic[8] = {'N', 'S', 'R', 'E', 'P', 'B', 'F', '1'};

// Raw binary writing and reading of plain values and arrays.
template <typename T>
void write_value(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
void write_array(std::ostream& out, const T* data, std::size_t count) {
  out.write(reinterpret_cast<const char*>(data), std::streamsize(count * sizeof(T)));
}

template <typename T>
T read_value(std::istream& in) {
  T value{};
  in.read(reinterpret_cast<char*>(&value), sizeof(T));
  return value;
}

template <typename T>
void read_array(std::istream& in, T* data, std::size_t count) {
  in.read(reinterpret_cast<char*>(data), std::streamsize(count * sizeof(T)));
}

std::string policy_name(OverwritePolicy policy) {
  return policy == OverwritePolicy::kFifo ? "fifo" : "random-overwrite";
}

// Throws the message of a checkpoint field that differs from this buffer's.
void check_field(const char* what, std::int64_t saved, std::int64_t mine) {
  if (saved != mine)
    throw std::runtime_error(std::string("episode buffer checkpoint: saved ") + what + " " +
                             std::to_string(saved) + " differs from this buffer's " +
                             std::to_string(mine));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Episode
// ---------------------------------------------------------------------------------------------

Episode::Episode(int observation_size, int goal_size, int action_size, int steps_per_episode)
    : observations(Matrix::Zero(observation_size, steps_per_episode + 1)),
      achieved_goals(Matrix::Zero(goal_size, steps_per_episode + 1)),
      desired_goal(Vector::Zero(goal_size)),
      actions(Matrix::Zero(action_size, steps_per_episode)) {}

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

EpisodeBuffer::EpisodeBuffer(int observation_size, int goal_size, int action_size,
                             int steps_per_episode, std::int64_t capacity_transitions,
                             OverwritePolicy policy)
    : observation_size_(observation_size),
      goal_size_(goal_size),
      action_size_(action_size),
      steps_(steps_per_episode),
      capacity_(0),
      policy_(policy) {
  if (observation_size < 1 || goal_size < 1 || action_size < 1 || steps_per_episode < 1)
    throw std::invalid_argument(
        "EpisodeBuffer: observation, goal and action sizes and steps per episode must be "
        "positive, got " +
        std::to_string(observation_size) + ", " + std::to_string(goal_size) + ", " +
        std::to_string(action_size) + ", " + std::to_string(steps_per_episode));
  const std::int64_t episodes = capacity_transitions / steps_per_episode;
  if (episodes < 1)
    throw std::invalid_argument(
        "EpisodeBuffer: capacity of " + std::to_string(capacity_transitions) +
        " transitions holds no episode of " + std::to_string(steps_per_episode) + " steps");
  if (episodes > std::int64_t(1) << 30)
    throw std::invalid_argument("EpisodeBuffer: capacity of " + std::to_string(episodes) +
                                " episodes is too large");
  capacity_ = int(episodes);
  observation_stride_ = std::size_t(observation_size) * std::size_t(steps_ + 1);
  goal_stride_ = std::size_t(goal_size) * std::size_t(steps_ + 1);
  action_stride_ = std::size_t(action_size) * std::size_t(steps_);
  const auto capacity = std::size_t(capacity_);
  // Uninitialised: only stored episodes are ever read, and untouched pages cost no memory.
  observations_ = std::make_unique_for_overwrite<float[]>(capacity * observation_stride_);
  achieved_goals_ = std::make_unique_for_overwrite<float[]>(capacity * goal_stride_);
  desired_goals_ = std::make_unique_for_overwrite<float[]>(capacity * std::size_t(goal_size));
  actions_ = std::make_unique_for_overwrite<float[]>(capacity * action_stride_);
  store_order_ = std::make_unique<int[]>(capacity);  // zeroed
}

// ---------------------------------------------------------------------------------------------
// Storing
// ---------------------------------------------------------------------------------------------

int EpisodeBuffer::store(const Episode& episode, Random* rng) {
  const auto expect = [](const char* what, Eigen::Index rows, Eigen::Index cols, int want_rows,
                         int want_cols) {
    if (rows != want_rows || cols != want_cols)
      throw std::invalid_argument(std::string("EpisodeBuffer::store: ") + what + " is " +
                                  std::to_string(rows) + " x " + std::to_string(cols) +
                                  ", expected " + std::to_string(want_rows) + " x " +
                                  std::to_string(want_cols));
  };
  expect("observations", episode.observations.rows(), episode.observations.cols(),
         observation_size_, steps_ + 1);
  expect("achieved_goals", episode.achieved_goals.rows(), episode.achieved_goals.cols(), goal_size_,
         steps_ + 1);
  expect("desired_goal", episode.desired_goal.rows(), episode.desired_goal.cols(), goal_size_, 1);
  expect("actions", episode.actions.rows(), episode.actions.cols(), action_size_, steps_);
  return store(episode.observations.data(), episode.achieved_goals.data(),
               episode.desired_goal.data(), episode.actions.data(), rng);
}

int EpisodeBuffer::store(const float* observations, const float* achieved_goals,
                         const float* desired_goal, const float* actions, Random* rng) {
  if (!observations || !achieved_goals || !desired_goal || !actions)
    throw std::invalid_argument("EpisodeBuffer::store: null data pointer");
  const int slot = choose_slot(rng);
  const auto e = std::size_t(slot);
  std::copy_n(observations, observation_stride_, observations_.get() + e * observation_stride_);
  std::copy_n(achieved_goals, goal_stride_, achieved_goals_.get() + e * goal_stride_);
  std::copy_n(desired_goal, goal_size_, desired_goals_.get() + e * std::size_t(goal_size_));
  std::copy_n(actions, action_stride_, actions_.get() + e * action_stride_);
  store_order_[std::size_t(stores_total_ % capacity_)] = slot;
  ++stores_total_;
  if (size_ < capacity_) ++size_;
  return slot;
}

int EpisodeBuffer::choose_slot(Random* rng) {
  if (size_ < capacity_) return size_;  // both policies fill slots in order until full
  if (policy_ == OverwritePolicy::kRandomOverwrite) {
    if (!rng)
      throw std::invalid_argument(
          "EpisodeBuffer::store: a full random-overwrite buffer needs a random stream");
    return rng->uniform_int(capacity_);
  }
  const int slot = next_fifo_slot_;
  next_fifo_slot_ = (next_fifo_slot_ + 1) % capacity_;
  return slot;
}

void EpisodeBuffer::clear() {
  size_ = 0;
  next_fifo_slot_ = 0;
  stores_total_ = 0;
}

int EpisodeBuffer::recent_slot(int i) const {
  const std::int64_t available = std::min<std::int64_t>(stores_total_, capacity_);
  if (i < 0 || i >= available)
    throw std::out_of_range("EpisodeBuffer::recent_slot: " + std::to_string(i) +
                            " is not below the " + std::to_string(available) +
                            " recent stores held");
  return store_order_[std::size_t((stores_total_ - 1 - i) % capacity_)];
}

// ---------------------------------------------------------------------------------------------
// Stored data
// ---------------------------------------------------------------------------------------------

int EpisodeBuffer::check_episode(int e) const {
  if (e < 0 || e >= size_)
    throw std::out_of_range("EpisodeBuffer: episode " + std::to_string(e) + " is not below the " +
                            std::to_string(size_) + " stored");
  return e;
}

int EpisodeBuffer::check_step(int t, int last) const {
  if (t < 0 || t > last)
    throw std::out_of_range("EpisodeBuffer: step " + std::to_string(t) + " is outside 0.." +
                            std::to_string(last));
  return t;
}

EpisodeBuffer::ConstVectorMap EpisodeBuffer::observation(int e, int t) const {
  const std::size_t offset = std::size_t(check_episode(e)) * observation_stride_ +
                             std::size_t(check_step(t, steps_)) * std::size_t(observation_size_);
  return ConstVectorMap(observations_.get() + offset, observation_size_);
}

EpisodeBuffer::ConstVectorMap EpisodeBuffer::achieved_goal(int e, int t) const {
  const std::size_t offset = std::size_t(check_episode(e)) * goal_stride_ +
                             std::size_t(check_step(t, steps_)) * std::size_t(goal_size_);
  return ConstVectorMap(achieved_goals_.get() + offset, goal_size_);
}

EpisodeBuffer::ConstVectorMap EpisodeBuffer::desired_goal(int e) const {
  const std::size_t offset = std::size_t(check_episode(e)) * std::size_t(goal_size_);
  return ConstVectorMap(desired_goals_.get() + offset, goal_size_);
}

EpisodeBuffer::ConstVectorMap EpisodeBuffer::action(int e, int t) const {
  const std::size_t offset = std::size_t(check_episode(e)) * action_stride_ +
                             std::size_t(check_step(t, steps_ - 1)) * std::size_t(action_size_);
  return ConstVectorMap(actions_.get() + offset, action_size_);
}

EpisodeBuffer::ConstMatrixMap EpisodeBuffer::observations(int e) const {
  return ConstMatrixMap(observations_.get() + std::size_t(check_episode(e)) * observation_stride_,
                        observation_size_, steps_ + 1);
}

EpisodeBuffer::ConstMatrixMap EpisodeBuffer::achieved_goals(int e) const {
  return ConstMatrixMap(achieved_goals_.get() + std::size_t(check_episode(e)) * goal_stride_,
                        goal_size_, steps_ + 1);
}

EpisodeBuffer::ConstMatrixMap EpisodeBuffer::actions(int e) const {
  return ConstMatrixMap(actions_.get() + std::size_t(check_episode(e)) * action_stride_,
                        action_size_, steps_);
}

void EpisodeBuffer::copy_episode(int e, Episode& out) const {
  out.observations = observations(e);
  out.achieved_goals = achieved_goals(e);
  out.desired_goal = desired_goal(e);
  out.actions = actions(e);
}

// ---------------------------------------------------------------------------------------------
// Memory
// ---------------------------------------------------------------------------------------------

std::size_t EpisodeBuffer::raw_bytes() const {
  const auto floats_per_episode =
      observation_stride_ + goal_stride_ + std::size_t(goal_size_) + action_stride_;
  return std::size_t(capacity_) * floats_per_episode * sizeof(float);
}

std::size_t EpisodeBuffer::memory_bytes() const {
  return raw_bytes() + std::size_t(capacity_) * sizeof(int);
}

// ---------------------------------------------------------------------------------------------
// Checkpoints
// ---------------------------------------------------------------------------------------------

void EpisodeBuffer::save(std::ostream& out) const {
  out.write(kMagic, sizeof(kMagic));
  write_value(out, std::int32_t(observation_size_));
  write_value(out, std::int32_t(goal_size_));
  write_value(out, std::int32_t(action_size_));
  write_value(out, std::int32_t(steps_));
  write_value(out, std::int32_t(capacity_));
  write_value(out, std::int32_t(policy_));
  write_value(out, std::int32_t(size_));
  write_value(out, std::int32_t(next_fifo_slot_));
  write_value(out, std::int64_t(stores_total_));
  write_array(out, store_order_.get(), std::size_t(capacity_));
  const auto held = std::size_t(size_);
  write_array(out, observations_.get(), held * observation_stride_);
  write_array(out, achieved_goals_.get(), held * goal_stride_);
  write_array(out, desired_goals_.get(), held * std::size_t(goal_size_));
  write_array(out, actions_.get(), held * action_stride_);
  if (!out) throw std::runtime_error("episode buffer checkpoint: write failed");
}

void EpisodeBuffer::load(std::istream& in) {
  const auto truncated = [] {
    return std::runtime_error("episode buffer checkpoint: record is truncated");
  };
  char magic[sizeof(kMagic)] = {};
  in.read(magic, sizeof(magic));
  if (!in) throw truncated();
  if (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0)
    throw std::runtime_error("episode buffer checkpoint: not an episode buffer record");
  std::int32_t header[6];
  for (auto& field : header) field = read_value<std::int32_t>(in);
  const auto size = read_value<std::int32_t>(in);
  const auto next_fifo_slot = read_value<std::int32_t>(in);
  const auto stores_total = read_value<std::int64_t>(in);
  if (!in) throw truncated();
  check_field("observation size", header[0], observation_size_);
  check_field("goal size", header[1], goal_size_);
  check_field("action size", header[2], action_size_);
  check_field("steps per episode", header[3], steps_);
  check_field("capacity (episodes)", header[4], capacity_);
  if (header[5] != std::int32_t(policy_))
    throw std::runtime_error("episode buffer checkpoint: saved overwrite policy " +
                             policy_name(OverwritePolicy(header[5])) +
                             " differs from this buffer's " + policy_name(policy_));
  if (size < 0 || size > capacity_ || next_fifo_slot < 0 || next_fifo_slot >= capacity_ ||
      stores_total < size)
    throw std::runtime_error("episode buffer checkpoint: inconsistent bookkeeping");

  // From here on the data arrays are overwritten; a failure leaves the buffer empty.
  clear();
  const auto held = std::size_t(size);
  read_array(in, store_order_.get(), std::size_t(capacity_));
  read_array(in, observations_.get(), held * observation_stride_);
  read_array(in, achieved_goals_.get(), held * goal_stride_);
  read_array(in, desired_goals_.get(), held * std::size_t(goal_size_));
  read_array(in, actions_.get(), held * action_stride_);
  if (!in) throw truncated();
  for (int k = 0; k < capacity_; ++k) {
    if (store_order_[std::size_t(k)] < 0 || store_order_[std::size_t(k)] >= capacity_) {
      std::fill_n(store_order_.get(), capacity_, 0);
      throw std::runtime_error("episode buffer checkpoint: inconsistent store order");
    }
  }
  size_ = size;
  next_fifo_slot_ = next_fifo_slot;
  stores_total_ = stores_total;
}

}  // namespace nsr::rl
