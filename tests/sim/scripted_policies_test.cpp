// The scripted policies solve the Fetch tasks in this simulator and random actions do not
// (measured with MuJoCo 2.2.2 on the Gymnasium-Robotics Fetch scenes, v4 reset and goal rules,
// success at step 50: MuJoCo gives Reach 100 %, PickAndPlace 95.5 % with the OpenAI script;
// random actions 0.7-4 % at the final step).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "sim/fetch_env.h"
#include "sim/pick_and_place_policy.h"
#include "sim/push_policy.h"
#include "sim/reach_policy.h"
#include "sim/scripted_policy.h"

namespace nsr::sim {
namespace {

// What one episode ended with, for the failure report.
struct Episode {
  std::uint64_t seed = 0;
  bool success = false;
  double final_distance = 0.0;     // |achieved - desired| at step 50
  double start_distance = 0.0;     // at the reset
  double goal_height = 0.0;        // goal z - initial achieved z
  double max_object_lift = 0.0;    // highest object z above its start
  double final_grip_object = 0.0;  // |grip - object| at the end (object tasks)
  std::string note;                // policy state at the end
};

struct Evaluation {
  int episodes = 0;
  int successes = 0;
  std::vector<Episode> failures;
  double rate() const { return episodes ? static_cast<double>(successes) / episodes : 0.0; }
  std::string report() const {
    std::ostringstream s;
    s << successes << "/" << episodes << " final-step successes; failures:";
    for (const Episode& e : failures) {
      s << "\n  seed " << e.seed << ": final distance " << e.final_distance << " (start "
        << e.start_distance << ", goal height " << e.goal_height << ", max object lift "
        << e.max_object_lift << ", final |grip-object| " << e.final_grip_object << ")"
        << (e.note.empty() ? "" : ", ") << e.note;
    }
    return s.str();
  }
};

std::string note_of(const ScriptedPolicy* policy) {
  if (const auto* p = dynamic_cast<const PickAndPlacePolicy*>(policy)) {
    static const char* kNames[] = {"approach", "grasp", "carry", "hold"};
    return std::string("ended in phase ") + kNames[static_cast<int>(p->phase())];
  }
  if (const auto* p = dynamic_cast<const PushPolicy*>(policy)) {
    return p->pushing() ? "ended pushing" : "ended repositioning/holding";
  }
  return "";
}

// Runs episodes with seeds 0..n-1; `policy` null means uniform random actions.
Evaluation evaluate(const std::string& id, ScriptedPolicy* policy, int episodes) {
  auto env = make_fetch_env(id);
  const bool has_object = env->config().has_object;
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Evaluation result;
  for (int k = 0; k < episodes; ++k) {
    Episode e;
    e.seed = static_cast<std::uint64_t>(k);
    const rl::GoalObservation* obs = &env->reset(e.seed);
    if (policy) policy->reset();
    e.start_distance = (obs->achieved_goal - obs->desired_goal).norm();
    e.goal_height = obs->desired_goal(2) - obs->achieved_goal(2);
    const double z0 = obs->achieved_goal(2);
    const rl::StepResult* r = nullptr;
    for (int t = 0; t < env->spec().max_episode_steps; ++t) {
      Eigen::Vector4d a;
      if (policy) {
        a = policy->act(*obs);
        EXPECT_LE(a.cwiseAbs().maxCoeff(), 1.0);
      } else {
        for (int i = 0; i < 4; ++i) a(i) = uniform(rng);
      }
      r = &env->step(a);
      obs = &r->observation;
      e.max_object_lift = std::max(e.max_object_lift, obs->achieved_goal(2) - z0);
    }
    EXPECT_TRUE(r->truncated);
    e.success = r->is_success > 0.5;
    e.final_distance = (obs->achieved_goal - obs->desired_goal).norm();
    if (has_object) e.final_grip_object = obs->observation.segment<3>(6).norm();
    e.note = note_of(policy);
    ++result.episodes;
    if (e.success) {
      ++result.successes;
    } else {
      result.failures.push_back(e);
    }
  }
  std::printf("[ rate     ] %s %s: %.1f %% over %d episodes\n", id.c_str(),
              policy ? "scripted" : "random", 100.0 * result.rate(), result.episodes);
  return result;
}

// ---------------------------------------------------------------------------------------------
// Scripted policies
// ---------------------------------------------------------------------------------------------

TEST(ScriptedPoliciesTest, ReachPolicySolvesFetchReach) {
  ReachPolicy policy;
  const Evaluation e = evaluate("FetchReach", &policy, 200);
  EXPECT_GE(e.rate(), 0.99) << e.report();
}

TEST(ScriptedPoliciesTest, PickAndPlaceScriptSolvesFetchPickAndPlace) {
  PickAndPlacePolicy policy;
  const Evaluation e = evaluate("FetchPickAndPlace", &policy, 200);
  EXPECT_GE(e.rate(), 0.90) << e.report();
}

TEST(ScriptedPoliciesTest, PushPolicySolvesFetchPush) {
  PushPolicy policy;
  const Evaluation e = evaluate("FetchPush", &policy, 200);
  // Every one of seeds 0-199 (the project's target for the scripted Push policy), the far
  // corners included.
  EXPECT_GE(e.rate(), 1.0) << e.report();
}

TEST(ScriptedPoliciesTest, SlidePolicyBeatsRandomOnFetchSlide) {
  auto policy = make_scripted_policy(FetchTaskKind::kSlide);
  const Evaluation e = evaluate("FetchSlide", policy.get(), 200);
  // 61 % over seeds 0-199 (the project's target for the scripted Slide policy is 60 %); the chaotic
  // creep after the slide spreads the ends, so a change of rounding moves it by a few points.
  EXPECT_GE(e.rate(), 0.55) << e.report();
}

// ---------------------------------------------------------------------------------------------
// Random actions
// ---------------------------------------------------------------------------------------------

class RandomActionsTest : public ::testing::TestWithParam<const char*> {};

TEST_P(RandomActionsTest, RarelySucceed) {
  const Evaluation e = evaluate(GetParam(), nullptr, 100);
  EXPECT_LT(e.rate(), 0.10) << e.report();
}

INSTANTIATE_TEST_SUITE_P(AllTasks, RandomActionsTest,
                         ::testing::Values("FetchReach", "FetchPush", "FetchPickAndPlace",
                                           "FetchSlide"));

// ---------------------------------------------------------------------------------------------
// Policy logic on hand-made observations
// ---------------------------------------------------------------------------------------------

rl::GoalObservation object_observation(const Eigen::Vector3d& grip, const Eigen::Vector3d& object,
                                       const Eigen::Vector3d& goal) {
  rl::GoalObservation o;
  o.observation = Eigen::VectorXd::Zero(25);
  o.observation.segment<3>(0) = grip;
  o.observation.segment<3>(3) = object;
  o.observation.segment<3>(6) = object - grip;
  o.achieved_goal = object;
  o.desired_goal = goal;
  return o;
}

TEST(ScriptedPoliciesTest, ReachPolicyIsClippedProportionalControl) {
  ReachPolicy policy;
  rl::GoalObservation o;
  o.observation = Eigen::VectorXd::Zero(10);
  o.observation.head<3>() << 1.0, 0.5, 0.5;
  o.desired_goal = Eigen::Vector3d(1.02, 0.3, 0.5);
  o.achieved_goal = o.observation.head<3>();
  const Eigen::Vector4d a = policy.act(o);
  EXPECT_NEAR(a(0), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(a(1), -1.0);
  EXPECT_NEAR(a(2), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(a(3), 0.0);
}

TEST(ScriptedPoliciesTest, PickAndPlacePhasesAdvanceAndNeverGoBack) {
  PickAndPlacePolicy policy;
  const Eigen::Vector3d object(1.3, 0.7, 0.425), goal(1.2, 0.8, 0.6);
  // Far above: approach with the fingers opening.
  Eigen::Vector4d a =
      policy.act(object_observation(object + Eigen::Vector3d(0.1, 0, 0.2), object, goal));
  EXPECT_EQ(policy.phase(), PickAndPlacePolicy::Phase::kApproach);
  EXPECT_DOUBLE_EQ(a(3), 0.05);
  EXPECT_NEAR(a(0), -0.6, 1e-12);
  EXPECT_DOUBLE_EQ(a(2), -1.0);
  // 3 cm above the object: grasp (same step), moving down.
  a = policy.act(object_observation(object + Eigen::Vector3d(0, 0, 0.031), object, goal));
  EXPECT_EQ(policy.phase(), PickAndPlacePolicy::Phase::kGrasp);
  EXPECT_DOUBLE_EQ(a(3), -0.005);
  EXPECT_NEAR(a(2), -6 * 0.031, 1e-12);
  // Far again: stays in grasp.
  policy.act(object_observation(object + Eigen::Vector3d(0, 0, 0.2), object, goal));
  EXPECT_EQ(policy.phase(), PickAndPlacePolicy::Phase::kGrasp);
  // At the object: carry towards the goal.
  a = policy.act(object_observation(object, object, goal));
  EXPECT_EQ(policy.phase(), PickAndPlacePolicy::Phase::kCarry);
  EXPECT_NEAR(a(0), -0.6, 1e-12);
  EXPECT_NEAR(a(1), 0.6, 1e-12);
  EXPECT_NEAR(a(2), 1.0, 1e-12);
  // Object at the goal: hold.
  a = policy.act(object_observation(goal, goal, goal));
  EXPECT_EQ(policy.phase(), PickAndPlacePolicy::Phase::kHold);
  EXPECT_TRUE(a.head<3>().isZero());
  EXPECT_DOUBLE_EQ(a(3), -0.005);
  policy.act(object_observation(object, object, goal));
  EXPECT_EQ(policy.phase(), PickAndPlacePolicy::Phase::kHold);
  policy.reset();
  EXPECT_EQ(policy.phase(), PickAndPlacePolicy::Phase::kApproach);
}

TEST(ScriptedPoliciesTest, PushPolicyPushesFromBehindTowardsTheGoal) {
  PushPolicy policy;
  const Eigen::Vector3d object(1.3, 0.75, 0.4247), goal(1.3, 0.95, 0.4247);
  // Gripper at the staging point behind the object (the -y side): pushes along +y.
  const PushPolicy::Params& params = policy.params();
  const double standoff =
      params.object_half_size_m + params.finger_half_y_m + params.standoff_margin_m;
  const Eigen::Vector3d staging(1.3, 0.75 - standoff, 0.4247 + params.push_height_m);
  Eigen::Vector4d a = policy.act(object_observation(staging, object, goal));
  EXPECT_TRUE(policy.pushing());
  EXPECT_GT(a(1), 0.5);
  EXPECT_NEAR(a(0), 0.0, 1e-9);
  // Gripper low on the goal side: must not push through the object, so it rises first.
  policy.reset();
  a = policy.act(object_observation(Eigen::Vector3d(1.3, 0.85, 0.4136), object, goal));
  EXPECT_FALSE(policy.pushing());
  EXPECT_GT(a(2), 0.5);
  // Object at the goal: hold still.
  policy.reset();
  a = policy.act(object_observation(staging, goal, goal));
  EXPECT_TRUE(a.isZero());
}

TEST(ScriptedPoliciesTest, ObjectRotationInvertsTheObservationsEulerAngles) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()) *
                             Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  EXPECT_TRUE(PushPolicy::object_rotation(mat2euler(R)).isApprox(R, 1e-12));
  // A cube turned by 45 degrees about z reaches out sqrt(2) half-sizes along x.
  PushPolicy policy;
  const Eigen::Matrix3d yaw45 =
      Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(policy.object_extent(yaw45, Eigen::Vector2d::UnitX()), 0.025 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(policy.object_extent(Eigen::Matrix3d::Identity(), Eigen::Vector2d::UnitY()), 0.025,
              1e-12);
}

TEST(ScriptedPoliciesTest, FactoryGivesOnePolicyPerTask) {
  EXPECT_NE(dynamic_cast<ReachPolicy*>(make_scripted_policy(FetchTaskKind::kReach).get()), nullptr);
  EXPECT_NE(dynamic_cast<PushPolicy*>(make_scripted_policy(FetchTaskKind::kPush).get()), nullptr);
  EXPECT_NE(
      dynamic_cast<PickAndPlacePolicy*>(make_scripted_policy(FetchTaskKind::kPickAndPlace).get()),
      nullptr);
  EXPECT_NE(dynamic_cast<PushPolicy*>(make_scripted_policy(FetchTaskKind::kSlide).get()), nullptr);
}

}  // namespace
}  // namespace nsr::sim
