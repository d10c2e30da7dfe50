#pragma once
// "PointReach": a miniature FetchReach with no physics, for fast tests of the learner. A point
// moves in the unit box [0, 1]^3 by 0.05 m per unit action per step (as the Fetch's mocap
// target), starts at the box centre, and must come within 0.05 of a goal drawn uniformly in a
// cube of half-width 0.15 around the start. Same reward, success and time-limit rules as the
// Fetch tasks, so a learner that solves FetchReach solves this in a fraction of the time.

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "rl/goal_env.h"
#include "rl/random.h"

namespace nsr::rl {

// The point task's parameters (defaults: the FetchReach analogues).
struct PointGoalEnvConfig {
  Eigen::Vector3d start = Eigen::Vector3d::Constant(0.5);  // position after reset
  double step_size_m = 0.05;                               // displacement per unit action per step
  double target_range_m = 0.15;                            // goal = start + U(-range, range)^3
  double distance_threshold_m = 0.05;                      // success when the distance is below it
  int max_episode_steps = 50;                              // truncated at this step
};

// The point task as a goal environment.
class PointGoalEnv : public GoalEnv {
 public:
  // The task with its random stream seeded by `seed` (reset(seed) reseeds it). Throws
  // std::invalid_argument for a non-positive step size, range, threshold or step count, or a
  // start outside the box.
  explicit PointGoalEnv(const PointGoalEnvConfig& config = {}, std::uint64_t seed = 0);

  // ------------------------------------------------------------------ GoalEnv
  // id "PointReach"; observation 6 (position, and velocity * dt, i.e. the last step's
  // displacement, as FetchReach's grip_velp); goal 3; action 4 (the 4th, the gripper, ignored).
  const GoalEnvSpec& spec() const override { return spec_; }
  // Puts the point at the start and draws a new goal (reseeding the stream first when given
  // a seed). Allocates nothing.
  const GoalObservation& reset(std::optional<std::uint64_t> seed = std::nullopt) override;
  // Moves the point by step_size * clip(a[0:3], -1, 1), clipped to the box. Throws
  // std::invalid_argument on a wrong action size. Allocates nothing.
  const StepResult& step(const Eigen::Ref<const Eigen::VectorXd>& action) override;
  // -1 where ||achieved - desired|| > threshold, else 0, per column (3 x N goals, N rewards).
  // Throws std::invalid_argument on wrong shapes.
  void compute_reward(const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                      const Eigen::Ref<const Eigen::MatrixXd>& desired,
                      Eigen::Ref<Eigen::VectorXd> rewards) const override;

  // ------------------------------------------------------------------ task quantities
  // Reward and success for one pair of goals (the same comparisons as FetchEnv: reward -1 for
  // d > threshold, success for d < threshold).
  double compute_reward(const Eigen::Vector3d& achieved, const Eigen::Vector3d& desired) const;
  double is_success(const Eigen::Vector3d& achieved, const Eigen::Vector3d& desired) const;
  const Eigen::Vector3d& position() const { return position_; }
  const Eigen::Vector3d& goal() const { return goal_; }
  int elapsed_steps() const { return elapsed_steps_; }
  const PointGoalEnvConfig& config() const { return config_; }
  // The current observation and the last step's result (after a reset: the reset state's).
  const GoalObservation& observation() const { return result_.observation; }
  const StepResult& result() const { return result_; }

 private:
  void fill_result(const Eigen::Vector3d& displacement);

  PointGoalEnvConfig config_;
  GoalEnvSpec spec_;
  Random rng_;
  Eigen::Vector3d position_;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  int elapsed_steps_ = 0;
  StepResult result_;
};

}  // namespace nsr::rl
