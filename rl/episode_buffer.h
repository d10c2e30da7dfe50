#pragma once
// The replay buffer of DDPG+HER: whole episodes of a fixed length T, stored in flat float32
// arrays allocated once at construction (storing allocates nothing). Per episode it keeps the
// observations s_0..s_T, the achieved goals ag_0..ag_T, the desired goal g (constant during a
// Fetch episode, so stored once) and the actions a_0..a_{T-1}; HER relabels at sampling time.
// When full, the oldest episode is replaced (FIFO, the NSR reference) or a uniformly random one
// (TianhongDai's buffer).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <memory>
#include <ostream>

#include "rl/random.h"
#include "rl/tensor.h"

namespace nsr::rl {

// ---------------------------------------------------------------------------------------------
// One episode as a rollout fills it
// ---------------------------------------------------------------------------------------------

// An episode of T steps, one column per time step.
struct Episode {
  Matrix observations;    // observation_size x (T + 1): s_0 .. s_T
  Matrix achieved_goals;  // goal_size x (T + 1): ag_0 .. ag_T
  Vector desired_goal;    // goal_size: g
  Matrix actions;         // action_size x T: a_0 .. a_{T-1}

  // An empty episode (no storage).
  Episode() = default;
  // An episode with storage for the given sizes, zero-filled.
  Episode(int observation_size, int goal_size, int action_size, int steps_per_episode);
};

// What replaces a stored episode once the buffer is full.
enum class OverwritePolicy {
  kFifo,             // the oldest stored episode (NSR reference)
  kRandomOverwrite,  // a uniformly random stored episode (TianhongDai)
};

// ---------------------------------------------------------------------------------------------
// The buffer
// ---------------------------------------------------------------------------------------------

class EpisodeBuffer {
 public:
  // Read-only views of stored data.
  using ConstMatrixMap = Eigen::Map<const Matrix>;
  using ConstVectorMap = Eigen::Map<const Vector>;

  // A buffer of capacity_transitions / steps_per_episode episodes (integer division, as the
  // reference's 7e5 // 50). Allocates all storage now. Throws std::invalid_argument for
  // non-positive sizes or a capacity below one episode.
  EpisodeBuffer(int observation_size, int goal_size, int action_size, int steps_per_episode,
                std::int64_t capacity_transitions, OverwritePolicy policy = OverwritePolicy::kFifo);
  EpisodeBuffer(const EpisodeBuffer&) = delete;
  EpisodeBuffer& operator=(const EpisodeBuffer&) = delete;
  EpisodeBuffer(EpisodeBuffer&&) = default;
  EpisodeBuffer& operator=(EpisodeBuffer&&) = default;

  // ------------------------------------------------------------------------ storing
  // Copies an episode into the buffer and returns its slot: the next free slot while not full,
  // then the slot the policy picks. kRandomOverwrite draws uniform_int(capacity) from `rng` once
  // full (rng may be null until then). Throws std::invalid_argument on a wrong shape or a
  // missing rng. Allocates nothing.
  int store(const Episode& episode, Random* rng = nullptr);
  // The same from raw column-major arrays with the layouts of Episode's members:
  // observation_size x (T + 1), goal_size x (T + 1), goal_size, action_size x T.
  int store(const float* observations, const float* achieved_goals, const float* desired_goal,
            const float* actions, Random* rng = nullptr);
  // Forgets every stored episode (the storage stays allocated).
  void clear();

  // ------------------------------------------------------------------------ sizes
  int observation_size() const { return observation_size_; }
  int goal_size() const { return goal_size_; }
  int action_size() const { return action_size_; }
  // T: actions per episode (T + 1 observations).
  int steps_per_episode() const { return steps_; }
  int capacity_episodes() const { return capacity_; }
  OverwritePolicy policy() const { return policy_; }
  // Episodes held; the held ones are slots 0 .. size_episodes() - 1.
  int size_episodes() const { return size_; }
  // Transitions held: size_episodes() * T.
  std::int64_t size_transitions() const { return std::int64_t(size_) * steps_; }
  bool full() const { return size_ == capacity_; }
  // Episodes stored since construction or clear() (including overwritten ones).
  std::int64_t stores_total() const { return stores_total_; }
  // The slot written by the i-th most recent store (i = 0: the last), for i <
  // min(stores_total(), capacity_episodes()). With kRandomOverwrite two recent stores may have
  // hit the same slot, which then holds the later episode only. Throws std::out_of_range.
  int recent_slot(int i) const;

  // ------------------------------------------------------------------------ stored data
  // One vector of episode e (a slot below size_episodes()) at step t (0..T for observations and
  // achieved goals, 0..T-1 for actions). Throws std::out_of_range on a bad index.
  ConstVectorMap observation(int e, int t) const;
  ConstVectorMap achieved_goal(int e, int t) const;
  ConstVectorMap desired_goal(int e) const;
  ConstVectorMap action(int e, int t) const;
  // All steps of episode e, one column per step (shapes as in Episode).
  ConstMatrixMap observations(int e) const;
  ConstMatrixMap achieved_goals(int e) const;
  ConstMatrixMap actions(int e) const;
  // Copies episode e out (into an episode of the right shape; resized if not).
  void copy_episode(int e, Episode& out) const;

  // ------------------------------------------------------------------------ memory
  // Heap bytes this buffer holds (its data arrays and the store-order ring).
  std::size_t memory_bytes() const;
  // Bytes of the float data alone: capacity x ((T+1)(obs + goal) + goal + T action) x 4.
  std::size_t raw_bytes() const;

  // ------------------------------------------------------------------------ checkpoints
  // Writes the sizes, the policy, the bookkeeping and the held episodes as raw binary.
  void save(std::ostream& out) const;
  // Reads what save() wrote into this buffer. Throws std::runtime_error naming what differs if
  // the record was written with other sizes, capacity or policy (the buffer is unchanged then),
  // and if it is truncated (the buffer is left empty then).
  void load(std::istream& in);

 private:
  int check_episode(int e) const;
  int check_step(int t, int last) const;
  int choose_slot(Random* rng);

  int observation_size_;
  int goal_size_;
  int action_size_;
  int steps_;
  int capacity_;
  OverwritePolicy policy_;
  // Floats per episode of each array.
  std::size_t observation_stride_;
  std::size_t goal_stride_;
  std::size_t action_stride_;

  std::unique_ptr<float[]> observations_;    // capacity x (obs x (T + 1))
  std::unique_ptr<float[]> achieved_goals_;  // capacity x (goal x (T + 1))
  std::unique_ptr<float[]> desired_goals_;   // capacity x goal
  std::unique_ptr<float[]> actions_;         // capacity x (action x T)
  std::unique_ptr<int[]> store_order_;       // slot of store k at k % capacity

  int size_ = 0;                   // episodes held
  int next_fifo_slot_ = 0;         // the oldest episode once full (FIFO)
  std::int64_t stores_total_ = 0;  // stores since construction or clear()
};

}  // namespace nsr::rl
