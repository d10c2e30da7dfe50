#pragma once
// The goal-conditioned environment interface that the learning code programs against
// (Gymnasium-Robotics' GoalEnv): observation, achieved goal and desired goal; sparse or dense
// rewards recomputable for any goal, which hindsight relabelling needs. Eigen only: no Bullet.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

namespace nsr::rl {

// Sizes and limits of an environment, fixed at construction.
struct GoalEnvSpec {
  std::string id;             // e.g. "FetchPush"
  int observation_size = 0;   // 10 (Reach) or 25
  int goal_size = 0;          // 3
  int action_size = 0;        // 4, each in [-1, 1]
  int max_episode_steps = 0;  // 50: `truncated` is set at this step
};

// What the agent sees: the observation and the two goals.
struct GoalObservation {
  Eigen::VectorXd observation;
  Eigen::VectorXd achieved_goal;
  Eigen::VectorXd desired_goal;
};

// The result of one step, as Gymnasium's (obs, reward, terminated, truncated, info).
struct StepResult {
  GoalObservation observation;
  double reward = 0.0;
  bool terminated = false;  // never set by the Fetch tasks (no termination on success)
  bool truncated = false;   // the time limit was reached
  double is_success = 0.0;  // 1 when ||achieved - desired|| < threshold, else 0
};

// A goal-conditioned environment. Results are returned by reference to buffers owned by the
// environment (sized at construction, so stepping allocates nothing); they stay valid until the
// next reset or step.
class GoalEnv {
 public:
  virtual ~GoalEnv() = default;

  // Sizes of observation, goal and action.
  virtual const GoalEnvSpec& spec() const = 0;
  // Starts an episode. With a seed the environment's random stream restarts from it; without
  // one it continues.
  virtual const GoalObservation& reset(std::optional<std::uint64_t> seed = std::nullopt) = 0;
  // Applies one action (clipped to [-1, 1]); throws std::invalid_argument on a wrong size.
  virtual const StepResult& step(const Eigen::Ref<const Eigen::VectorXd>& action) = 0;
  // Rewards of a batch: column i of `achieved` and `desired` is one pair of goals
  // (goal_size x N); writes N rewards. Equal to the per-step reward for the same goals.
  virtual void compute_reward(const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                              const Eigen::Ref<const Eigen::MatrixXd>& desired,
                              Eigen::Ref<Eigen::VectorXd> rewards) const = 0;
};

}  // namespace nsr::rl
