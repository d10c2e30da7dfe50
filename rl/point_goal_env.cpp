#include "rl/point_goal_env.h"

#include <stdexcept>
#include <string>

namespace nsr::rl {
namespace {

constexpr int kObservationSize = 6;
constexpr int kGoalSize = 3;
constexpr int kActionSize = 4;

}  // namespace

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

PointGoalEnv::PointGoalEnv(const PointGoalEnvConfig& config, std::uint64_t seed)
    : config_(config), rng_(seed), position_(config.start) {
  if (!(config.step_size_m > 0.0) || !(config.target_range_m > 0.0) ||
      !(config.distance_threshold_m > 0.0) || config.max_episode_steps < 1)
    throw std::invalid_argument(
        "PointGoalEnv: step size, target range, distance threshold and episode steps must be "
        "positive");
  if ((config.start.array() < 0.0).any() || (config.start.array() > 1.0).any())
    throw std::invalid_argument("PointGoalEnv: the start must lie in the unit box");
  spec_.id = "PointReach";
  spec_.observation_size = kObservationSize;
  spec_.goal_size = kGoalSize;
  spec_.action_size = kActionSize;
  spec_.max_episode_steps = config.max_episode_steps;
  result_.observation.observation = Eigen::VectorXd::Zero(kObservationSize);
  result_.observation.achieved_goal = Eigen::VectorXd::Zero(kGoalSize);
  result_.observation.desired_goal = Eigen::VectorXd::Zero(kGoalSize);
  fill_result(Eigen::Vector3d::Zero());
}

// ---------------------------------------------------------------------------------------------
// Reset and step
// ---------------------------------------------------------------------------------------------

const GoalObservation& PointGoalEnv::reset(std::optional<std::uint64_t> seed) {
  if (seed) rng_ = Random(*seed);
  const double r = config_.target_range_m;
  for (int k = 0; k < 3; ++k) goal_(k) = config_.start(k) + rng_.uniform(-r, r);
  position_ = config_.start;
  elapsed_steps_ = 0;
  fill_result(Eigen::Vector3d::Zero());
  result_.truncated = false;
  return result_.observation;
}

const StepResult& PointGoalEnv::step(const Eigen::Ref<const Eigen::VectorXd>& action) {
  if (action.size() != kActionSize)
    throw std::invalid_argument(spec_.id + ": action has " + std::to_string(action.size()) +
                                " components, expected " + std::to_string(kActionSize));
  const Eigen::Vector3d a = action.head<3>().cwiseMax(-1.0).cwiseMin(1.0);
  const Eigen::Vector3d previous = position_;
  position_ = (position_ + config_.step_size_m * a).cwiseMax(0.0).cwiseMin(1.0);
  ++elapsed_steps_;
  fill_result(position_ - previous);
  result_.truncated = elapsed_steps_ >= spec_.max_episode_steps;
  return result_;
}

void PointGoalEnv::fill_result(const Eigen::Vector3d& displacement) {
  result_.observation.observation << position_, displacement;
  result_.observation.achieved_goal = position_;
  result_.observation.desired_goal = goal_;
  result_.reward = compute_reward(position_, goal_);
  result_.is_success = is_success(position_, goal_);
  result_.terminated = false;
}

// ---------------------------------------------------------------------------------------------
// Rewards
// ---------------------------------------------------------------------------------------------

double PointGoalEnv::compute_reward(const Eigen::Vector3d& achieved,
                                    const Eigen::Vector3d& desired) const {
  return (achieved - desired).norm() > config_.distance_threshold_m ? -1.0 : 0.0;
}

double PointGoalEnv::is_success(const Eigen::Vector3d& achieved,
                                const Eigen::Vector3d& desired) const {
  return (achieved - desired).norm() < config_.distance_threshold_m ? 1.0 : 0.0;
}

void PointGoalEnv::compute_reward(const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                                  const Eigen::Ref<const Eigen::MatrixXd>& desired,
                                  Eigen::Ref<Eigen::VectorXd> rewards) const {
  if (achieved.rows() != kGoalSize || desired.rows() != kGoalSize ||
      achieved.cols() != desired.cols() || rewards.size() != achieved.cols())
    throw std::invalid_argument(spec_.id + ": compute_reward expects 3 x N goals and N rewards");
  for (Eigen::Index i = 0; i < achieved.cols(); ++i)
    rewards(i) = compute_reward(Eigen::Vector3d(achieved.col(i)), Eigen::Vector3d(desired.col(i)));
}

}  // namespace nsr::rl
