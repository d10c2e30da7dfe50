// reset_with_rejection: the seed goes to the first reset only, resets repeat while the goal is
// within the distance (not beyond it), none repeat without a distance, and a distance no goal
// clears ends in a one-line error after kMaxResetsPerEpisode resets.

#include "rl/reset_with_rejection.h"

#include <gtest/gtest.h>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace nsr::rl {
namespace {

// An env whose successive resets put the desired goal at the given distances from the achieved
// one (the last distance repeats), and which records the seeds it was given.
class ScriptedDistanceEnv : public GoalEnv {
 public:
  explicit ScriptedDistanceEnv(std::vector<double> distances) : distances_(std::move(distances)) {
    spec_.observation_size = 1;
    spec_.goal_size = 1;
    spec_.action_size = 1;
    observation_.observation = Eigen::VectorXd::Zero(1);
    observation_.achieved_goal = Eigen::VectorXd::Zero(1);
    observation_.desired_goal = Eigen::VectorXd::Zero(1);
  }
  const GoalEnvSpec& spec() const override { return spec_; }
  const GoalObservation& reset(std::optional<std::uint64_t> seed) override {
    seeds.push_back(seed);
    const std::size_t i = std::min(seeds.size() - 1, distances_.size() - 1);
    observation_.desired_goal[0] = distances_[i];
    return observation_;
  }
  const StepResult& step(const Eigen::Ref<const Eigen::VectorXd>&) override { return result_; }
  void compute_reward(const Eigen::Ref<const Eigen::MatrixXd>&,
                      const Eigen::Ref<const Eigen::MatrixXd>&,
                      Eigen::Ref<Eigen::VectorXd>) const override {}

  std::vector<std::optional<std::uint64_t>> seeds;  // of every reset, in order

 private:
  std::vector<double> distances_;
  GoalEnvSpec spec_;
  GoalObservation observation_;
  StepResult result_;
};

TEST(ResetWithRejectionTest, ResetsAgainWhileTheGoalIsWithinTheDistance) {
  ScriptedDistanceEnv env({0.01, 0.02, 0.0201, 0.5});
  const GoalObservation& first = reset_with_rejection(env, 7, 0.02);
  EXPECT_DOUBLE_EQ(first.desired_goal[0], 0.0201);  // 0.02 itself is rejected, as <=
  ASSERT_EQ(env.seeds.size(), 3u);
  EXPECT_EQ(env.seeds[0], std::optional<std::uint64_t>(7));  // the seed starts the stream only
  EXPECT_EQ(env.seeds[1], std::nullopt);
  EXPECT_EQ(env.seeds[2], std::nullopt);
}

TEST(ResetWithRejectionTest, NoDistanceNoRejection) {
  ScriptedDistanceEnv env({0.0});
  EXPECT_DOUBLE_EQ(reset_with_rejection(env, std::nullopt, std::nullopt).desired_goal[0], 0.0);
  EXPECT_EQ(env.seeds.size(), 1u);
}

TEST(ResetWithRejectionTest, ADistanceNoGoalClearsIsAnErrorAfterTheBound) {
  ScriptedDistanceEnv env({0.1});
  try {
    reset_with_rejection(env, 3, 1.0);
    FAIL() << "no error";
  } catch (const std::runtime_error& error) {
    const std::string text = error.what();
    EXPECT_EQ(
        text.rfind("reset rejection: 1000 resets in a row started with the goal within 1.0", 0), 0u)
        << text;
    EXPECT_EQ(text.find('\n'), std::string::npos) << text;
  }
  EXPECT_EQ(env.seeds.size(), std::size_t(kMaxResetsPerEpisode));
}

}  // namespace
}  // namespace nsr::rl
