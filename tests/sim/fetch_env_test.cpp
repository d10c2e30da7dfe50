// Tests of the four Fetch tasks as goal environments (sim/fetch_env, sim/fetch_task) against the
// Gymnasium-Robotics semantics (the task registry and parameters, step, observation, reward,
// setup, reset and goal sampling of its fetch_env.py and task files) and the numbers measured with
// MuJoCo 2.2.2 on the Gymnasium-Robotics Fetch scenes (the state after setup, sampling bounds,
// responses and scripted policies).

#include "sim/fetch_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/fetch_task.h"
#include "sim/physics_world.h"

namespace nsr::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// Constants of the benchmark (Gymnasium-Robotics' task files and scene XMLs; the state after the
// setup measured with MuJoCo 2.2.2 on the Gymnasium-Robotics Fetch scenes)
// ---------------------------------------------------------------------------------------------

constexpr double kDt = 0.04;                    // 20 substeps x 0.002 s
constexpr double kHeightOffsetBox = 0.424700;   // settled cube centre
constexpr double kHeightOffsetPuck = 0.414019;  // settled puck centre
constexpr double kMaxAirHeight = 0.45;          // PickAndPlace air goals: + U(0, 0.45)
constexpr double kTableTop = 0.40;

const std::vector<std::string> kTasks = {"FetchReach", "FetchPush", "FetchPickAndPlace",
                                         "FetchSlide"};
const std::vector<std::string> kObjectTasks = {"FetchPush", "FetchPickAndPlace", "FetchSlide"};

// initial_gripper_xpos after the setup, measured with MuJoCo 2.2.2 on the Gymnasium-Robotics
// Fetch scenes (v4 envs).
Eigen::Vector3d reference_initial_grip(const std::string& task) {
  if (task == "FetchReach") return {1.341855, 0.749101, 0.534707};
  if (task == "FetchPush") return {1.348206, 0.748949, 0.413618};
  if (task == "FetchPickAndPlace") return {1.341955, 0.749100, 0.534707};
  return {0.996120, 0.748906, 0.412666};  // FetchSlide
}

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

Eigen::Vector4d random_action(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  return {uniform(rng), uniform(rng), uniform(rng), uniform(rng)};
}

bool bit_equal(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && (a.array() == b.array()).all();
}

// The observation's named fields (the layout of Gymnasium-Robotics' FetchEnv, object tasks).
struct ObjectObs {
  explicit ObjectObs(const Eigen::VectorXd& o)
      : grip_pos(o.segment<3>(0)),
        object_pos(o.segment<3>(3)),
        object_rel_pos(o.segment<3>(6)),
        gripper_state(o.segment<2>(9)),
        object_rot(o.segment<3>(11)),
        object_velp(o.segment<3>(14)),
        object_velr(o.segment<3>(17)),
        grip_velp(o.segment<3>(20)),
        gripper_vel(o.segment<2>(23)) {}
  Eigen::Vector3d grip_pos, object_pos, object_rel_pos;
  Eigen::Vector2d gripper_state;
  Eigen::Vector3d object_rot, object_velp, object_velr, grip_velp;
  Eigen::Vector2d gripper_vel;
};

// FetchEnv has no accessor for the object's BodyHandle (reported as a gap). Its handle is found
// as the world body whose pose is bit-identical to X_WObject(), so the exact velocity checks can
// still be made; nullopt when no body matches.
std::optional<BodyHandle> find_object_handle(FetchEnv& env) {
  const Eigen::Isometry3d X = env.X_WObject();
  for (int i = 0; i < 16; ++i) {
    try {
      const Eigen::Isometry3d Xi = env.world().body_pose(BodyHandle{i});
      if ((Xi.matrix().array() == X.matrix().array()).all()) return BodyHandle{i};
    } catch (const std::out_of_range&) {
      break;
    }
  }
  return std::nullopt;
}

Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

// mat2euler of Gymnasium-Robotics' utils/rotations.py written out, independently of sim/.
Eigen::Vector3d mat2euler_formula(const Eigen::Matrix3d& R) {
  const double cy = std::hypot(R(2, 2), R(1, 2));
  if (cy > 1e-4)
    return {-std::atan2(R(1, 2), R(2, 2)), -std::atan2(-R(0, 2), cy),
            -std::atan2(R(0, 1), R(0, 0))};
  return {0.0, -std::atan2(-R(0, 2), cy), -std::atan2(-R(1, 0), R(1, 1))};
}

// Distance of the gripper's x axis from world -z (0 when pointing straight down).
double pointing_down_error(const FetchEnv& env) {
  const Eigen::Vector3d x_axis = env.robot().X_WGripper().linear().col(0);
  return (x_axis - Eigen::Vector3d(0, 0, -1)).norm();
}

// One recorded episode: every observation, reward and flag.
struct Episode {
  std::vector<Eigen::VectorXd> obs, achieved, desired;
  std::vector<double> reward, success;
};

Episode run_episode(FetchEnv& env, std::optional<std::uint64_t> seed, std::uint64_t action_seed,
                    int steps = 50, const ResetOverrides& overrides = {}) {
  Episode e;
  const rl::GoalObservation& o = env.reset(seed, overrides);
  e.obs.push_back(o.observation);
  e.achieved.push_back(o.achieved_goal);
  e.desired.push_back(o.desired_goal);
  std::mt19937_64 rng(action_seed);
  for (int t = 0; t < steps; ++t) {
    const Eigen::VectorXd a = random_action(rng);
    const rl::StepResult& r = env.step(a);
    e.obs.push_back(r.observation.observation);
    e.achieved.push_back(r.observation.achieved_goal);
    e.desired.push_back(r.observation.desired_goal);
    e.reward.push_back(r.reward);
    e.success.push_back(r.is_success);
  }
  return e;
}

// Bit-identical episodes; on a difference, one failure naming the first row and the largest
// difference.
void expect_identical(const Episode& a, const Episode& b, const std::string& what) {
  ASSERT_EQ(a.obs.size(), b.obs.size()) << what;
  int first = -1;
  double largest = 0.0;
  for (size_t t = 0; t < a.obs.size(); ++t) {
    const bool same = bit_equal(a.obs[t], b.obs[t]) && bit_equal(a.achieved[t], b.achieved[t]) &&
                      bit_equal(a.desired[t], b.desired[t]);
    if (!same && first < 0) first = int(t);
    if (a.obs[t].size() == b.obs[t].size())
      largest = std::max(largest, (a.obs[t] - b.obs[t]).cwiseAbs().maxCoeff());
  }
  EXPECT_EQ(first, -1) << what << ": observations differ from row " << first
                       << " on (largest difference " << largest << ")";
  EXPECT_EQ(a.reward, b.reward) << what;
  EXPECT_EQ(a.success, b.success) << what;
}

// P-control of the grip point towards `target` (a = 6 (target - grip), the demo script's gain)
// with finger action a3, until within `tolerance` or `max_steps` ran out. Returns the steps.
int drive_to(FetchEnv& env, const Eigen::Vector3d& target, double a3, double tolerance,
             int max_steps) {
  for (int t = 0; t < max_steps; ++t) {
    const Eigen::Vector3d grip = env.robot().p_WGrip();
    if ((target - grip).norm() < tolerance) return t;
    const Eigen::Vector3d a = (6.0 * (target - grip)).cwiseMax(-1.0).cwiseMin(1.0);
    env.step(Eigen::Vector4d(a.x(), a.y(), a.z(), a3));
  }
  return max_steps;
}

// PickAndPlace with the cube 10 cm in +x from the initial grip point, grasped: open and move
// above it, descend, close with a3 = -0.005. Returns false (with a failure) if a phase fails.
bool grasp_cube(FetchEnv& env) {
  Eigen::Vector2d object_xy = env.initial_gripper_position().head<2>() + Eigen::Vector2d(0.1, 0);
  ResetOverrides overrides;
  overrides.object_xy = object_xy;
  overrides.goal = Eigen::Vector3d(1.3, 0.9, 0.7);
  env.reset(std::uint64_t{3}, overrides);
  const Eigen::Vector3d object = env.X_WObject().translation();
  EXPECT_NEAR((object.head<2>() - object_xy).norm(), 0.0, 1e-12) << "object_xy override ignored";

  const int approach = drive_to(env, object + Eigen::Vector3d(0, 0, 0.05), +1.0, 0.005, 40);
  EXPECT_LT(approach, 40) << "approach above the cube did not converge";
  const int descend = drive_to(env, env.X_WObject().translation(), +1.0, 0.005, 40);
  EXPECT_LT(descend, 40) << "descent to the cube did not converge; grip "
                         << env.robot().p_WGrip().transpose() << ", cube "
                         << env.X_WObject().translation().transpose();
  for (int t = 0; t < 10; ++t) {
    const Eigen::Vector3d rel = env.X_WObject().translation() - env.robot().p_WGrip();
    const Eigen::Vector3d a = (6.0 * rel).cwiseMax(-1.0).cwiseMin(1.0);
    env.step(Eigen::Vector4d(a.x(), a.y(), a.z(), -0.005));
  }
  // Closed on a 5 cm cube: each finger at about 0.024 (half the cube minus half the 1.8 mm gap).
  const Eigen::Vector2d fingers = env.robot().finger_positions();
  EXPECT_GT(fingers.minCoeff(), 0.015) << "fingers " << fingers.transpose();
  EXPECT_LT(fingers.maxCoeff(), 0.035) << "fingers " << fingers.transpose();
  return approach < 40 && descend < 40 && fingers.minCoeff() > 0.015;
}

// ---------------------------------------------------------------------------------------------
// Registry and spec (Gymnasium-Robotics' __init__.py registrations, task files, fetch_env.py)
// ---------------------------------------------------------------------------------------------

TEST(FetchEnvSpec, SizesOfEveryIdIncludingDense) {
  const std::vector<std::string> ids = FetchTaskConfig::ids();
  for (const std::string& task : kTasks) {
    EXPECT_NE(std::find(ids.begin(), ids.end(), task), ids.end()) << task;
    EXPECT_NE(std::find(ids.begin(), ids.end(), task + "Dense"), ids.end()) << task;
  }
  for (const std::string& id : ids) {
    SCOPED_TRACE(id);
    std::unique_ptr<FetchEnv> env = make_fetch_env(id);
    const rl::GoalEnvSpec& spec = env->spec();
    const bool reach = id.rfind("FetchReach", 0) == 0;
    EXPECT_EQ(spec.id, id);
    EXPECT_EQ(spec.observation_size, reach ? 10 : 25);
    EXPECT_EQ(spec.goal_size, 3);
    EXPECT_EQ(spec.action_size, 4);
    EXPECT_EQ(spec.max_episode_steps, 50);
    EXPECT_EQ(env->config().dense_reward, id.size() > 5 && id.substr(id.size() - 5) == "Dense");
    const rl::GoalObservation& o = env->reset(std::uint64_t{0});
    EXPECT_EQ(o.observation.size(), spec.observation_size);
    EXPECT_EQ(o.achieved_goal.size(), 3);
    EXPECT_EQ(o.desired_goal.size(), 3);
  }
}

TEST(FetchEnvSpec, TaskParameters) {
  const FetchTaskConfig reach = FetchTaskConfig::from_id("FetchReach");
  const FetchTaskConfig push = FetchTaskConfig::from_id("FetchPush");
  const FetchTaskConfig pick = FetchTaskConfig::from_id("FetchPickAndPlace");
  const FetchTaskConfig slide = FetchTaskConfig::from_id("FetchSlide");
  EXPECT_FALSE(reach.has_object);
  EXPECT_TRUE(push.has_object && pick.has_object && slide.has_object);
  EXPECT_TRUE(reach.block_gripper && push.block_gripper && slide.block_gripper);
  EXPECT_FALSE(pick.block_gripper);
  EXPECT_DOUBLE_EQ(reach.gripper_extra_height_m, 0.2);
  EXPECT_DOUBLE_EQ(push.gripper_extra_height_m, 0.0);
  EXPECT_DOUBLE_EQ(pick.gripper_extra_height_m, 0.2);
  EXPECT_DOUBLE_EQ(slide.gripper_extra_height_m, -0.02);
  EXPECT_TRUE(pick.target_in_the_air);
  EXPECT_FALSE(push.target_in_the_air || slide.target_in_the_air);
  EXPECT_EQ(slide.target_offset, Eigen::Vector3d(0.4, 0, 0));
  EXPECT_DOUBLE_EQ(slide.object_range_m, 0.1);
  EXPECT_DOUBLE_EQ(slide.target_range_m, 0.3);
  for (const FetchTaskConfig* c : {&reach, &push, &pick, &slide}) {
    EXPECT_DOUBLE_EQ(c->distance_threshold_m, 0.05) << c->id;
    EXPECT_EQ(c->max_episode_steps, 50) << c->id;
  }
  for (const FetchTaskConfig* c : {&push, &pick}) {
    EXPECT_DOUBLE_EQ(c->object_range_m, 0.15) << c->id;
    EXPECT_DOUBLE_EQ(c->target_range_m, 0.15) << c->id;
  }
  EXPECT_DOUBLE_EQ(reach.target_range_m, 0.15);
}

TEST(FetchEnvSpec, UnknownIdThrowsNamingIt) {
  for (const std::string id :
       {"FetchPull", "FetchReach-v4", "Dense", "", "fetchpush", "FetchPushDenseDense"}) {
    try {
      make_fetch_env(id);
      ADD_FAILURE() << "no exception for '" << id << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + id + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(FetchEnvSpec, TruncatedExactlyAtStep50NeverTerminated) {
  for (const std::string& task : kTasks) {
    SCOPED_TRACE(task);
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    std::mt19937_64 rng(5);
    for (int episode = 0; episode < 2; ++episode) {
      env->reset(episode == 0 ? std::optional<std::uint64_t>(1) : std::nullopt);
      EXPECT_EQ(env->elapsed_steps(), 0);
      for (int t = 1; t <= 50; ++t) {
        const rl::StepResult& r = env->step(random_action(rng));
        EXPECT_EQ(env->elapsed_steps(), t);
        EXPECT_FALSE(r.terminated) << "step " << t;
        EXPECT_EQ(r.truncated, t == 50) << "step " << t;
      }
    }
  }
}

TEST(FetchEnvSpec, WrongActionSizeThrows) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPush");
  env->reset(std::uint64_t{0});
  EXPECT_THROW(env->step(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(env->step(Eigen::VectorXd::Zero(5)), std::invalid_argument);
  EXPECT_NO_THROW(env->step(Eigen::VectorXd::Zero(4)));
}

// ---------------------------------------------------------------------------------------------
// mat2euler (Gymnasium-Robotics' utils/rotations.py)
// ---------------------------------------------------------------------------------------------

TEST(Mat2Euler, KnownRotations) {
  EXPECT_LT(mat2euler(Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_NEAR((mat2euler(rot_x(0.3)) - Eigen::Vector3d(0.3, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((mat2euler(rot_y(-0.4)) - Eigen::Vector3d(0, -0.4, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((mat2euler(rot_z(1.2)) - Eigen::Vector3d(0, 0, 1.2)).norm(), 0, 1e-12);
  // 'xyz' relative-frame angles: R = Rx(x) Ry(y) Rz(z) gives (x, y, z) for |y| < pi/2.
  const std::array<Eigen::Vector3d, 4> cases = {
      Eigen::Vector3d(0.3, -0.2, 0.1), Eigen::Vector3d(-2.5, 1.3, 3.0),
      Eigen::Vector3d(0.0053, 0.0001, -0.0188), Eigen::Vector3d(1.0, -1.5, -2.0)};
  for (const Eigen::Vector3d& e : cases) {
    const Eigen::Matrix3d R = rot_x(e.x()) * rot_y(e.y()) * rot_z(e.z());
    EXPECT_NEAR((mat2euler(R) - e).norm(), 0, 1e-9) << e.transpose();
    EXPECT_NEAR((mat2euler(R) - mat2euler_formula(R)).norm(), 0, 1e-12) << e.transpose();
  }
  // A random rotation against the formula.
  const Eigen::Matrix3d R = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.2).normalized().matrix();
  EXPECT_NEAR((mat2euler(R) - mat2euler_formula(R)).norm(), 0, 1e-12);
}

TEST(Mat2Euler, GimbalLockBranch) {
  // y = +-pi/2: cy = 0, so x = 0 and the whole rotation about the locked axis goes into z.
  // Rx(x) Ry(pi/2) Rz(z) = Ry(pi/2) Rz(x + z); Rx(x) Ry(-pi/2) Rz(z) = Ry(-pi/2) Rz(z - x).
  const double x = 0.3, z = 0.2;
  const Eigen::Matrix3d up = rot_x(x) * rot_y(M_PI / 2) * rot_z(z);
  const Eigen::Matrix3d down = rot_x(x) * rot_y(-M_PI / 2) * rot_z(z);
  const Eigen::Vector3d e_up = mat2euler(up);
  const Eigen::Vector3d e_down = mat2euler(down);
  EXPECT_EQ(e_up.x(), 0.0);
  EXPECT_NEAR(e_up.y(), M_PI / 2, 1e-7);
  EXPECT_NEAR(e_up.z(), x + z, 1e-9);
  EXPECT_EQ(e_down.x(), 0.0);
  EXPECT_NEAR(e_down.y(), -M_PI / 2, 1e-7);
  EXPECT_NEAR(e_down.z(), z - x, 1e-9);
  EXPECT_NEAR((e_up - mat2euler_formula(up)).norm(), 0, 1e-12);
  EXPECT_NEAR((e_down - mat2euler_formula(down)).norm(), 0, 1e-12);
  // The angles rebuild the rotation.
  const Eigen::Matrix3d rebuilt = rot_x(e_up.x()) * rot_y(e_up.y()) * rot_z(e_up.z());
  EXPECT_NEAR((rebuilt - up).norm(), 0, 1e-6);
  // Just inside the threshold (cy < 1e-4) the lock branch is taken too.
  const Eigen::Matrix3d near_lock = rot_x(x) * rot_y(M_PI / 2 - 5e-5) * rot_z(z);
  EXPECT_EQ(mat2euler(near_lock).x(), 0.0);
  EXPECT_NEAR((mat2euler(near_lock) - mat2euler_formula(near_lock)).norm(), 0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Observation (Gymnasium-Robotics' FetchEnv, generate_mujoco_observations in fetch_env.py)
// ---------------------------------------------------------------------------------------------

// Every field of the 25-D observation is the quantity it names, after reset and after steps.
TEST(FetchEnvObservation, ObjectTaskFieldsAreTheNamedQuantities) {
  for (const std::string& task : kObjectTasks) {
    SCOPED_TRACE(task);
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    env->reset(std::uint64_t{11});
    const std::optional<BodyHandle> object = find_object_handle(*env);
    EXPECT_TRUE(object.has_value()) << "no world body matches X_WObject()";
    // PickAndPlace's positions are the benchmark's stale ones: the kinematics at the start of the
    // step's last substep (after a reset, the current ones).
    struct LastSubstepStart : PhysicsWorld::SubstepListener {
      FetchEnv* env = nullptr;
      Eigen::Vector3d p_WGrip, p_WO;
      Eigen::Matrix3d R_WO;
      void before_substep(double) override {
        p_WGrip = env->robot().p_WGrip();
        p_WO = env->X_WObject().translation();
        R_WO = env->X_WObject().linear();
      }
    } last_substep_start;
    last_substep_start.env = env.get();
    env->world().add_substep_listener(&last_substep_start);
    const bool stale = !env->config().block_gripper;
    std::mt19937_64 rng(12);
    for (int t = 0; t <= 30; ++t) {
      if (t > 0) env->step(random_action(rng));
      const rl::GoalObservation& go = env->observation();
      ASSERT_EQ(go.observation.size(), 25);
      const ObjectObs o(go.observation);
      const FetchRobot& robot = env->robot();
      Eigen::Isometry3d X_WO = env->X_WObject();
      const Eigen::Vector3d p_WGrip = stale && t > 0 ? last_substep_start.p_WGrip : robot.p_WGrip();
      if (stale && t > 0) {
        X_WO.translation() = last_substep_start.p_WO;
        X_WO.linear() = last_substep_start.R_WO;
        EXPECT_LT((p_WGrip - robot.p_WGrip()).norm(), 0.005) << t;  // one substep behind
      }
      const double eps = 1e-12;
      EXPECT_NEAR((o.grip_pos - p_WGrip).norm(), 0, eps) << t;
      EXPECT_NEAR((o.object_pos - X_WO.translation()).norm(), 0, eps) << t;
      EXPECT_NEAR((o.object_rel_pos - (o.object_pos - o.grip_pos)).norm(), 0, eps) << t;
      EXPECT_NEAR((o.gripper_state - robot.finger_positions()).norm(), 0, eps) << t;
      EXPECT_NEAR((o.object_rot - mat2euler(X_WO.linear())).norm(), 0, eps) << t;
      EXPECT_NEAR((o.object_rot - mat2euler_formula(X_WO.linear())).norm(), 0, 1e-12) << t;
      EXPECT_NEAR((o.grip_velp - robot.v_WGrip() * kDt).norm(), 0, eps) << t;
      EXPECT_NEAR((o.gripper_vel - robot.finger_velocities() * kDt).norm(), 0, eps) << t;
      if (object) {
        const Eigen::Vector3d v = env->world().body_linear_velocity(*object);
        const Eigen::Vector3d w = env->world().body_angular_velocity(*object);
        EXPECT_NEAR((o.object_velp - (v * kDt - o.grip_velp)).norm(), 0, eps) << t;
        EXPECT_NEAR((o.object_velr - w * kDt).norm(), 0, eps) << t;
      }
      EXPECT_TRUE(bit_equal(go.achieved_goal, o.object_pos)) << t;
      EXPECT_TRUE(bit_equal(go.desired_goal, env->goal())) << t;
      if (t > 0 && env->config().block_gripper) {
        // Blocked tasks: the fingers are 0 from the first step on; their velocities are not
        // zeroed (the benchmark's step callback resets the positions only).
        EXPECT_NEAR(o.gripper_state.norm(), 0, 1e-9) << t;
      }
    }
    env->world().remove_substep_listener(&last_substep_start);
  }
}

// A reset restores the post-setup state: the robot's part of the observation is the one right
// after construction, bit for bit; the object is at its settled height, moving as after the setup.
TEST(FetchEnvObservation, ResetRestoresThePostSetupState) {
  for (const std::string& task : kTasks) {
    SCOPED_TRACE(task);
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    const Eigen::VectorXd after_setup = env->observation().observation;
    const Eigen::Isometry3d X_setup = env->X_WObject();
    std::mt19937_64 rng(1);
    env->reset(std::uint64_t{1});
    for (int t = 0; t < 20; ++t) env->step(random_action(rng));
    const Eigen::VectorXd obs = env->reset().observation;
    EXPECT_NEAR((obs.head<3>() - after_setup.head<3>()).norm(), 0, 1e-12);
    if (task == "FetchReach") {
      EXPECT_TRUE(bit_equal(obs, after_setup));
      continue;
    }
    const ObjectObs o(obs), s(after_setup);
    EXPECT_TRUE(bit_equal(o.grip_pos, s.grip_pos));
    EXPECT_TRUE(bit_equal(o.gripper_state, s.gripper_state));
    EXPECT_TRUE(bit_equal(o.grip_velp, s.grip_velp));
    EXPECT_TRUE(bit_equal(o.gripper_vel, s.gripper_vel));
    // The object: only x and y change; it moves as at the end of the setup (MuJoCo restores the
    // post-setup qvel: the Slide puck still rocks).
    EXPECT_EQ(o.object_pos.z(), X_setup.translation().z());
    EXPECT_TRUE(bit_equal(o.object_rot, s.object_rot));
    EXPECT_TRUE(bit_equal(o.object_velp, s.object_velp));
    EXPECT_TRUE(bit_equal(o.object_velr, s.object_velr));
    // The post-setup robot is nearly at rest (MuJoCo restores its post-setup qvel too). In Push
    // and Slide the fingers still slide on the table at the end of the setup, as MuJoCo's do
    // (2.5 cm/s there; 4-5 cm/s here).
    const bool pressed = task == "FetchPush" || task == "FetchSlide";
    EXPECT_LT(o.grip_velp.norm(), pressed ? 3e-3 : 1e-3)
        << "grip moves " << o.grip_velp.norm() / kDt << " m/s";
  }
}

TEST(FetchEnvObservation, ReachLayout) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchReach");
  env->reset(std::uint64_t{4});
  std::mt19937_64 rng(4);
  for (int t = 0; t <= 20; ++t) {
    if (t > 0) env->step(random_action(rng));
    const rl::GoalObservation& go = env->observation();
    ASSERT_EQ(go.observation.size(), 10);
    const FetchRobot& robot = env->robot();
    EXPECT_NEAR((go.observation.segment<3>(0) - robot.p_WGrip()).norm(), 0, 1e-12) << t;
    EXPECT_NEAR((go.observation.segment<2>(3) - robot.finger_positions()).norm(), 0, 1e-12) << t;
    EXPECT_NEAR((go.observation.segment<3>(5) - robot.v_WGrip() * kDt).norm(), 0, 1e-12) << t;
    EXPECT_NEAR((go.observation.segment<2>(8) - robot.finger_velocities() * kDt).norm(), 0, 1e-12)
        << t;
    EXPECT_TRUE(bit_equal(go.achieved_goal, go.observation.segment<3>(0))) << t;
    EXPECT_TRUE(bit_equal(go.desired_goal, env->goal())) << t;
  }
}

// The velocities are the derivatives of the positions: checked substep by substep (Bullet's
// semi-implicit Euler moves each body by its new velocity times 0.002 s), within 20 %.
//
// Per env step the comparison does not hold: every step re-anchors the weld 0.05 a ahead and the
// critically damped pull (omega = 1 / (0.95 * 0.02 s)) decelerates within the step, so the
// velocity at the end of a step is below the step's mean. For a steady command the periodic
// solution of the weld law gives v(T) T / displacement = 0.70 (0.72 measured); MuJoCo's
// observation has the same property. Checked as a ratio in [0.6, 0.8].
struct VelocitySample {
  Eigen::Vector3d p, v;  // position, velocity (per second)
  Eigen::Matrix3d R;     // object rotation (identity for the grip)
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
};

// Runs one env step substep by substep, as FetchRobot::step does, sampling `sample` before the
// first substep and after each.
template <typename Sample>
std::vector<VelocitySample> step_by_substeps(FetchEnv& env, const Eigen::Vector4d& action,
                                             Sample sample) {
  std::vector<VelocitySample> out{sample()};
  env.robot().set_action(action);
  for (int k = 0; k < FetchRobot::kSubstepsPerEnvStep; ++k) {
    env.world().step(1);
    out.push_back(sample());
  }
  return out;
}

void expect_substep_derivatives(const std::vector<VelocitySample>& s, const std::string& what,
                                bool rotation = false) {
  constexpr double h = 0.002;
  for (size_t k = 1; k < s.size(); ++k) {
    const Eigen::Vector3d dp = s[k].p - s[k - 1].p;
    if (dp.norm() > 1e-4) {  // moving: more than 0.05 m/s
      EXPECT_LT((s[k].v * h - dp).norm(), 0.2 * dp.norm())
          << what << " substep " << k << ": displacement " << dp.transpose() << ", v h "
          << (s[k].v * h).transpose();
    }
    if (rotation) {
      const Eigen::AngleAxisd turn(s[k].R * s[k - 1].R.transpose());
      const Eigen::Vector3d dtheta = turn.angle() * turn.axis();
      EXPECT_LT((s[k].w * h - dtheta).norm(), 0.2 * dtheta.norm() + 2e-5)
          << what << " substep " << k << ": rotation " << dtheta.transpose() << ", w h "
          << (s[k].w * h).transpose();
    }
  }
}

TEST(FetchEnvObservation, GripVelocityIsTheDerivativeOfItsPosition) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchReach");
  env->reset(std::uint64_t{0});
  auto sample = [&] {
    return VelocitySample{env->robot().p_WGrip(), env->robot().v_WGrip(),
                          Eigen::Matrix3d::Identity()};
  };
  Eigen::VectorXd prev = env->observation().observation;
  int checked = 0;
  for (int t = 0; t < 12; ++t) {
    // A smooth path: +y, then +z, then -x (no saturation, no contact).
    const Eigen::Vector4d a = t < 4   ? Eigen::Vector4d(0, 0.6, 0, 0)
                              : t < 8 ? Eigen::Vector4d(0, 0, 0.6, 0)
                                      : Eigen::Vector4d(-0.6, 0, 0, 0);
    expect_substep_derivatives(step_by_substeps(*env, a, sample), "step " + std::to_string(t));
    // The end-of-step velocity against the step's displacement (what the observation holds).
    const Eigen::Vector3d grip = env->robot().p_WGrip();
    const Eigen::Vector3d velp = env->robot().v_WGrip() * kDt;
    const Eigen::Vector3d displacement = grip - prev.head<3>();
    if (t % 4 != 0) {  // steady: not the first step of a new direction
      const double ratio = velp.dot(displacement) / displacement.squaredNorm();
      EXPECT_GT(ratio, 0.6) << "step " << t + 1;
      EXPECT_LT(ratio, 0.8) << "step " << t + 1;
      ++checked;
    }
    prev.head<3>() = grip;
  }
  EXPECT_EQ(checked, 9);
  // And through env.step(): grip_velp is v_WGrip times dt at the step's end.
  const Eigen::VectorXd obs = env->step(Eigen::Vector4d(0, -0.6, 0, 0)).observation.observation;
  EXPECT_NEAR((obs.segment<3>(5) - env->robot().v_WGrip() * kDt).norm(), 0, 1e-15);
}

// The object's velocities while the gripper carries it (a smooth motion), substep by substep.
// Needs the object's BodyHandle, found by its pose (FetchEnv has no accessor).
TEST(FetchEnvObservation, ObjectVelocityIsTheDerivativeOfItsPose) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPickAndPlace");
  ASSERT_TRUE(grasp_cube(*env));
  const std::optional<BodyHandle> object = find_object_handle(*env);
  ASSERT_TRUE(object.has_value()) << "no world body matches X_WObject()";
  auto sample = [&] {
    const Eigen::Isometry3d X = env->X_WObject();
    return VelocitySample{X.translation(), env->world().body_linear_velocity(*object), X.linear(),
                          env->world().body_angular_velocity(*object)};
  };
  for (int t = 0; t < 10; ++t) {
    const Eigen::Vector4d a =
        t < 5 ? Eigen::Vector4d(0, 0, 0.5, -0.005) : Eigen::Vector4d(0, 0.4, 0.2, -0.005);
    expect_substep_derivatives(step_by_substeps(*env, a, sample), "step " + std::to_string(t),
                               true);
  }
  // Through env.step(): velp relative to the grip, velr, both times dt.
  const ObjectObs o(env->step(Eigen::Vector4d(0, 0.4, 0, -0.005)).observation.observation);
  EXPECT_NEAR(
      (o.object_velp + o.grip_velp - env->world().body_linear_velocity(*object) * kDt).norm(), 0,
      1e-15);
  EXPECT_NEAR((o.object_velr - env->world().body_angular_velocity(*object) * kDt).norm(), 0, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Rewards (Gymnasium-Robotics' fetch_env.py, compute_reward)
// ---------------------------------------------------------------------------------------------

TEST(FetchEnvReward, BatchEqualsPerSampleSparseAndDense) {
  for (const std::string id : {"FetchPush", "FetchPushDense", "FetchReach", "FetchSlideDense"}) {
    SCOPED_TRACE(id);
    std::unique_ptr<FetchEnv> env = make_fetch_env(id);
    const bool dense = env->config().dense_reward;
    const int n = 500;
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-0.08, 0.08);
    Eigen::MatrixXd achieved(3, n), desired(3, n);
    for (int i = 0; i < n; ++i) {
      achieved.col(i) = Eigen::Vector3d(1.3 + u(rng), 0.75 + u(rng), 0.45 + u(rng));
      desired.col(i) = achieved.col(i) + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.5;
    }
    Eigen::VectorXd rewards(n);
    env->compute_reward(achieved, desired, rewards);
    int successes = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d a = achieved.col(i), d = desired.col(i);
      const double dist = (a - d).norm();
      EXPECT_EQ(rewards(i), env->compute_reward(a, d)) << i;
      EXPECT_EQ(rewards(i), dense ? -dist : (dist > 0.05 ? -1.0 : 0.0)) << i;
      EXPECT_EQ(env->is_success(a, d), dist < 0.05 ? 1.0 : 0.0) << i;
      successes += dist < 0.05;
    }
    EXPECT_GT(successes, 50);  // both branches are exercised
    EXPECT_LT(successes, n - 50);
    // An empty batch is fine.
    Eigen::VectorXd none(0);
    EXPECT_NO_THROW(env->compute_reward(Eigen::MatrixXd(3, 0), Eigen::MatrixXd(3, 0), none));
  }
}

TEST(FetchEnvReward, StepRewardIsComputeRewardOfItsGoals) {
  for (const std::string id : {"FetchPush", "FetchReachDense"}) {
    std::unique_ptr<FetchEnv> env = make_fetch_env(id);
    env->reset(std::uint64_t{2});
    std::mt19937_64 rng(2);
    for (int t = 0; t < 20; ++t) {
      const rl::StepResult& r = env->step(random_action(rng));
      const Eigen::Vector3d a = r.observation.achieved_goal, d = r.observation.desired_goal;
      EXPECT_EQ(r.reward, env->compute_reward(a, d)) << id << " step " << t;
      EXPECT_EQ(r.is_success, env->is_success(a, d)) << id << " step " << t;
    }
  }
}

TEST(FetchEnvReward, ExactlyAtThresholdRewardZeroButNoSuccess) {
  const Eigen::Vector3d a(0, 0, 0), d(0.05, 0, 0);
  ASSERT_EQ((a - d).norm(), 0.05);
  std::unique_ptr<FetchEnv> sparse = make_fetch_env("FetchPush");
  std::unique_ptr<FetchEnv> dense = make_fetch_env("FetchPushDense");
  EXPECT_EQ(sparse->compute_reward(a, d), 0.0);
  EXPECT_EQ(sparse->is_success(a, d), 0.0);
  EXPECT_EQ(dense->compute_reward(a, d), -0.05);
  EXPECT_EQ(dense->is_success(a, d), 0.0);
  Eigen::VectorXd r(1);
  sparse->compute_reward(Eigen::MatrixXd(a), Eigen::MatrixXd(d), r);
  EXPECT_EQ(r(0), 0.0);
  // Just beyond: -1.
  const Eigen::Vector3d beyond(std::nextafter(0.05, 1.0), 0, 0);
  EXPECT_EQ(sparse->compute_reward(a, beyond), -1.0);
  // Just inside: success.
  const Eigen::Vector3d inside(std::nextafter(0.05, 0.0), 0, 0);
  EXPECT_EQ(sparse->is_success(a, inside), 1.0);
  EXPECT_EQ(sparse->compute_reward(a, inside), 0.0);
}

TEST(FetchEnvReward, WrongShapesThrow) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchReach");
  Eigen::VectorXd r4(4), r3(3);
  const Eigen::MatrixXd g34 = Eigen::MatrixXd::Zero(3, 4);
  EXPECT_NO_THROW(env->compute_reward(g34, g34, r4));
  EXPECT_THROW(env->compute_reward(Eigen::MatrixXd::Zero(2, 4), g34, r4), std::invalid_argument);
  EXPECT_THROW(env->compute_reward(g34, Eigen::MatrixXd::Zero(4, 4), r4), std::invalid_argument);
  EXPECT_THROW(env->compute_reward(g34, Eigen::MatrixXd::Zero(3, 3), r4), std::invalid_argument);
  EXPECT_THROW(env->compute_reward(g34, g34, r3), std::invalid_argument);
  EXPECT_THROW(env->compute_reward(Eigen::MatrixXd::Zero(4, 3), Eigen::MatrixXd::Zero(4, 3), r3),
               std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Reset and goal sampling statistics (Gymnasium-Robotics' fetch_env.py rules, _reset_sim and
// _sample_goal, with the initial gripper positions measured with MuJoCo 2.2.2)
// ---------------------------------------------------------------------------------------------

struct ResetSamples {
  std::vector<Eigen::Vector3d> object, goal;
};

ResetSamples sample_resets(FetchEnv& env, int n) {
  ResetSamples s;
  for (int i = 0; i < n; ++i) {
    const rl::GoalObservation& o =
        env.reset(i == 0 ? std::optional<std::uint64_t>(123) : std::nullopt);
    s.goal.push_back(o.desired_goal);
    if (env.config().has_object) s.object.push_back(env.X_WObject().translation());
    EXPECT_EQ(env.elapsed_steps(), 0);
  }
  return s;
}

TEST(FetchEnvReset, ObjectAndGoalStatistics) {
  const int n = 1000;
  for (const std::string& task : kObjectTasks) {
    SCOPED_TRACE(task);
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    const FetchTaskConfig& c = env->config();
    const Eigen::Vector3d g0 = env->initial_gripper_position();
    const double h = env->height_offset();
    const double time_before = env->world().time_s();
    const ResetSamples s = sample_resets(*env, n);
    EXPECT_EQ(env->world().time_s(), time_before) << "a reset took physics steps";

    const double ro = c.object_range_m, tr = c.target_range_m;
    std::array<int, 4> quadrants{};
    int air = 0;
    Eigen::Vector2d obj_min = Eigen::Vector2d::Constant(1e9), obj_max = -obj_min;
    Eigen::Vector2d goal_min = obj_min, goal_max = -obj_min;
    double air_max = 0.0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d d = s.object[i].head<2>() - g0.head<2>();
      EXPECT_GE(d.norm(), 0.1) << "reset " << i;
      EXPECT_LE(d.cwiseAbs().maxCoeff(), ro) << "reset " << i;
      EXPECT_EQ(s.object[i].z(), h) << "reset " << i << ": object z must keep the settled height";
      quadrants[(d.x() > 0 ? 1 : 0) + (d.y() > 0 ? 2 : 0)]++;
      obj_min = obj_min.cwiseMin(d);
      obj_max = obj_max.cwiseMax(d);

      const Eigen::Vector3d goal = s.goal[i] - g0 - c.target_offset;
      EXPECT_LE(goal.head<2>().cwiseAbs().maxCoeff(), tr) << "reset " << i;
      goal_min = goal_min.cwiseMin(goal.head<2>());
      goal_max = goal_max.cwiseMax(goal.head<2>());
      if (c.target_in_the_air && s.goal[i].z() > h) {
        ++air;
        EXPECT_LE(s.goal[i].z(), h + kMaxAirHeight) << "reset " << i;
        air_max = std::max(air_max, s.goal[i].z() - h);
      } else {
        EXPECT_EQ(s.goal[i].z(), h) << "reset " << i;
      }
    }
    // The ranges are covered, not only respected.
    EXPECT_LT(obj_min.maxCoeff(), -0.9 * ro);
    EXPECT_GT(obj_max.minCoeff(), 0.9 * ro);
    EXPECT_LT(goal_min.maxCoeff(), -0.9 * tr);
    EXPECT_GT(goal_max.minCoeff(), 0.9 * tr);
    // Symmetric in the four quadrants (25 % each).
    for (int q = 0; q < 4; ++q) EXPECT_GT(quadrants[q], 0.2 * n) << "quadrant " << q;
    if (c.target_in_the_air) {
      EXPECT_NEAR(double(air) / n, 0.5, 0.05) << air << " air goals of " << n;
      EXPECT_GT(air_max, 0.9 * kMaxAirHeight);
    } else {
      EXPECT_EQ(air, 0);
    }
    if (task == "FetchSlide") {
      // r_o = 0.1 = the exclusion radius: only the four corners of the square (outside the
      // inscribed disc) remain; each holds about a quarter (checked above).
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d d = (s.object[i].head<2>() - g0.head<2>()).cwiseAbs();
        EXPECT_GT(d.minCoeff(), 0.0) << "reset " << i;
        EXPECT_GE(std::hypot(d.x(), d.y()), 0.1) << "reset " << i;
        EXPECT_LE(d.maxCoeff(), 0.1) << "reset " << i;
      }
    }
    // Objects and goals lie over the table (the table tops of the task XMLs).
    const Eigen::Vector4d table = task == "FetchSlide"
                                      ? Eigen::Vector4d(0.6994, 1.9494, 0.3002, 1.2002)
                                      : Eigen::Vector4d(1.05, 1.55, 0.40, 1.10);
    for (int i = 0; i < n; ++i) {
      for (const Eigen::Vector3d* p : {&s.object[i], &s.goal[i]}) {
        EXPECT_TRUE(p->x() > table(0) && p->x() < table(1) && p->y() > table(2) &&
                    p->y() < table(3))
            << "reset " << i << ": " << p->transpose() << " off the table";
      }
    }
  }
}

TEST(FetchEnvReset, ReachGoalsInsideTheCube) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchReach");
  const Eigen::Vector3d g0 = env->initial_gripper_position();
  const ResetSamples s = sample_resets(*env, 1000);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (size_t i = 0; i < s.goal.size(); ++i) {
    const Eigen::Vector3d d = s.goal[i] - g0;
    EXPECT_LE(d.cwiseAbs().maxCoeff(), 0.15) << "reset " << i;
    lo = lo.cwiseMin(d);
    hi = hi.cwiseMax(d);
  }
  EXPECT_LT(lo.maxCoeff(), -0.14);
  EXPECT_GT(hi.minCoeff(), 0.14);
}

// The gripper_xy override starts the episode with the grip at the requested xy, pointing down,
// at the normal start height; the object and goal are those of the same seed without it, and
// the sampling centre stays. The same overrides and seed give the same episode whatever came
// before, and the next plain reset is bit-identical to a fresh env's.
TEST(FetchEnvReset, GripperXyOverrideStartsThereAndLeavesNoTrace) {
  for (const std::string& task : kTasks) {
    SCOPED_TRACE(task);
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    const Eigen::Vector3d p_WGrip0 = env->initial_gripper_position();
    const Eigen::Vector3d p_WStart = env->observation().observation.head<3>();  // after setup
    for (const Eigen::Vector2d& offset : {Eigen::Vector2d(0.0061, -0.0002),  // MuJoCo's Push start
                                          Eigen::Vector2d(0.08, -0.06)}) {
      const Eigen::Vector2d p_WRequest = p_WGrip0.head<2>() + offset;
      ResetOverrides overrides;
      overrides.gripper_xy = p_WRequest;
      env->reset(std::uint64_t{5}, overrides);
      const Eigen::Vector3d p_WGrip = env->robot().p_WGrip();
      // The benchmark's straight pull: where the target is below the table (Push, Slide) the
      // fingers land on it and slide on, ending 1-1.5 cm short of the requested xy.
      const bool pressed = task == "FetchPush" || task == "FetchSlide";
      EXPECT_LT((p_WGrip.head<2>() - p_WRequest).norm(), pressed ? 0.016 : 0.001)
          << p_WGrip.transpose();
      EXPECT_NEAR(p_WGrip.z(), p_WGrip0.z(), 0.001);
      EXPECT_LT(pointing_down_error(*env), 0.01);
      EXPECT_TRUE(bit_equal(env->observation().observation.head<3>(), p_WGrip));
      EXPECT_EQ(env->elapsed_steps(), 0);
      EXPECT_TRUE(bit_equal(env->initial_gripper_position(), p_WGrip0));
      const Eigen::Vector3d goal = env->goal();
      const Eigen::Vector3d object = env->X_WObject().translation();
      // The same draws as a plain reset with the same seed.
      env->reset(std::uint64_t{5});
      EXPECT_TRUE(bit_equal(env->goal(), goal));
      EXPECT_TRUE(bit_equal(env->X_WObject().translation(), object));
    }

    ResetOverrides overrides;
    overrides.gripper_xy = p_WGrip0.head<2>() + Eigen::Vector2d(-0.05, 0.07);
    const Episode first = run_episode(*env, 9, 200, 50, overrides);
    run_episode(*env, 10, 201, 20);
    expect_identical(first, run_episode(*env, 9, 200, 50, overrides), "override again");
    std::unique_ptr<FetchEnv> fresh = make_fetch_env(task);
    expect_identical(first, run_episode(*fresh, 9, 200, 50, overrides), "override, fresh env");
    // After an override episode a plain reset is the normal post-setup start, to the last bit.
    run_episode(*env, 9, 200, 50, overrides);
    const Episode plain = run_episode(*env, 7, 100);
    EXPECT_TRUE(bit_equal(plain.obs[0].head<3>(), p_WStart));
    std::unique_ptr<FetchEnv> other = make_fetch_env(task);
    expect_identical(plain, run_episode(*other, 7, 100), "plain reset after an override");
  }
}

// ---------------------------------------------------------------------------------------------
// Determinism
// ---------------------------------------------------------------------------------------------

TEST(FetchEnvDeterminism, SameSeedSameEpisodeWhateverCameBefore) {
  for (const std::string& task : kTasks) {
    SCOPED_TRACE(task);
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    const Episode first = run_episode(*env, 7, 100);
    // Other episodes in between: another seed, unseeded resets, different actions.
    run_episode(*env, 8, 101);
    run_episode(*env, std::nullopt, 102, 30);
    run_episode(*env, std::nullopt, 103, 17);
    const Episode again = run_episode(*env, 7, 100);
    expect_identical(first, again, "same env after other episodes");
    // A fresh environment gives the same episode.
    std::unique_ptr<FetchEnv> fresh = make_fetch_env(task);
    expect_identical(first, run_episode(*fresh, 7, 100), "fresh env");
  }
}

TEST(FetchEnvDeterminism, DifferentSeedsDifferentStarts) {
  for (const std::string& task : kTasks) {
    SCOPED_TRACE(task);
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    const Eigen::Vector3d goal1 = env->reset(std::uint64_t{1}).desired_goal;
    const Eigen::Vector3d object1 = env->X_WObject().translation();
    const Eigen::Vector3d goal2 = env->reset(std::uint64_t{2}).desired_goal;
    const Eigen::Vector3d object2 = env->X_WObject().translation();
    EXPECT_GT((goal1 - goal2).norm(), 1e-6);
    if (env->config().has_object) {
      EXPECT_GT((object1 - object2).norm(), 1e-6);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// State after setup (measured with MuJoCo 2.2.2 on the Gymnasium-Robotics Fetch scenes)
// ---------------------------------------------------------------------------------------------

TEST(FetchEnvSetup, SettledCubeHeight) {
  for (const std::string task : {"FetchPush", "FetchPickAndPlace"}) {
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    std::cout << std::fixed << std::setprecision(6) << task << " height_offset "
              << env->height_offset() << " (MuJoCo " << kHeightOffsetBox << ")\n"
              << std::defaultfloat << std::setprecision(6);
    EXPECT_NEAR(env->height_offset(), kHeightOffsetBox, 0.002) << task;
    env->reset(std::uint64_t{0});
    EXPECT_EQ(env->X_WObject().translation().z(), env->height_offset()) << task;
    // The cube sits flat.
    EXPECT_LT(mat2euler(env->X_WObject().linear()).norm(), 0.01) << task;
  }
}

// The puck settles 6 mm sunk into the table as MuJoCo's (0.414019): MuJoCo's single-point
// cylinder-box contact (sim/mujoco_convex_collision) carries it only that deep. It stays nearly
// upright, and a zero-action episode keeps it at that height.
TEST(FetchEnvSetup, SettledPuckHeight) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchSlide");
  const double h = env->height_offset();
  std::cout << std::fixed << std::setprecision(6) << "FetchSlide height_offset " << h << " (MuJoCo "
            << kHeightOffsetPuck << ", " << (h - kHeightOffsetPuck) * 1000 << " mm)\n"
            << std::defaultfloat << std::setprecision(6);
  EXPECT_NEAR(h, kHeightOffsetPuck, 0.002);
  EXPECT_LT(h, kTableTop + 0.02 - 0.004);  // sunk, not resting on its geometry (0.42)
  const Eigen::Vector3d z_axis = env->X_WObject().linear().col(2);
  EXPECT_GT(z_axis.z(), std::cos(0.01));  // upright within 10 mrad
  env->reset(std::uint64_t{3});
  const Eigen::Vector3d p_start = env->X_WObject().translation();
  for (int t = 0; t < 50; ++t) {
    env->step(Eigen::Vector4d::Zero());
    EXPECT_NEAR(env->X_WObject().translation().z(), kHeightOffsetPuck, 0.002) << "step " << t;
  }
  // It rocks on its rim and creeps, as MuJoCo's does (2 mm in 2 s there), but stays put.
  EXPECT_LT((env->X_WObject().translation() - p_start).head<2>().norm(), 0.015);
}

TEST(FetchEnvSetup, InitialGripperPositions) {
  for (const std::string& task : kTasks) {
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    const Eigen::Vector3d p = env->initial_gripper_position();
    const Eigen::Vector3d ref = reference_initial_grip(task);
    const Eigen::Vector3d diff = p - ref;
    std::cout << std::fixed << std::setprecision(6) << task << " initial_gripper_xpos "
              << p.transpose() << ", MuJoCo " << ref.transpose() << std::setprecision(2)
              << ", diff (mm) " << (1000 * diff).transpose() << ", |diff| " << 1000 * diff.norm()
              << " mm\n"
              << std::defaultfloat << std::setprecision(6);
    // The benchmark's own straight setup pull, with the MJCF's rounded joint origins. Reach and
    // PickAndPlace end in free space within 1 um of MuJoCo's; Push and Slide land on the table
    // on the way and slide on, ending 0.02 mm from it (docs/physics.md).
    const double tolerance = 0.0001;
    EXPECT_LT(diff.norm(), tolerance) << task;
    // initial_gripper_xpos is read at the start of the setup's last substep, as the benchmark
    // reads it; an episode starts where that substep ends (MuJoCo: Reach at rest, Slide's grip
    // still moving 0.06 mm per substep).
    const Eigen::Vector3d p_start = env->reset(std::uint64_t{0}).observation.head<3>();
    EXPECT_NEAR((p_start - env->robot().p_WGrip()).norm(), 0, 1e-12) << task;
    EXPECT_LT((p_start - p).norm(), 0.0001) << task;
  }
}

// The blocked fingers are the MJCF's slides: the setup pull's contacts open the left one a little
// against its damping, and the first observation carries it, as MuJoCo's does (Push
// (r, l) = (-0.000002, 0.001252), Slide (-0.000002, 0.001472), measured with MuJoCo 2.2.2 on the
// Gymnasium-Robotics Fetch scenes). A step puts them back at 0.
TEST(FetchEnvSetup, BlockedFingersEndTheSetupAsMujocos) {
  const std::vector<std::pair<std::string, Eigen::Vector2d>> cases = {
      {"FetchPush", {-0.000002, 0.001252}}, {"FetchSlide", {-0.000002, 0.001472}}};
  for (const auto& [task, mujoco] : cases) {
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    const rl::GoalObservation& go = env->reset(std::uint64_t{0});
    const Eigen::Vector2d gripper_state = go.observation.segment<2>(9);
    EXPECT_NEAR((gripper_state - mujoco).norm(), 0, 2e-6)
        << task << " " << gripper_state.transpose();
    env->step(Eigen::Vector4d::Zero());
    EXPECT_EQ(env->observation().observation.segment<2>(9).norm(), 0.0) << task;
  }
}

// The object starts half-sunk as the MJCF puts it and the soft contacts push it out during the
// setup, with MuJoCo's free-joint damping; it leaves the setup in MuJoCo's state (MuJoCo 2.2.2
// on the Gymnasium-Robotics scene, measured through a small MuJoCo harness outside this
// repository: qpos and qvel of object0:joint after _env_setup).
// The cube is still rising; the puck rocks on its rim about x and creeps, and every episode
// starts so (a reset restores this velocity).
TEST(FetchEnvSetup, ObjectEndsTheSetupInMujocosState) {
  struct Case {
    std::string task;
    Eigen::Vector3d p_WO;
    Eigen::Quaterniond q_WO;  // w, x, y, z
    Eigen::Vector3d v_WO;     // m/s
    Eigen::Vector3d w_O;      // rad/s, in the object's frame (MuJoCo's free joint)
  };
  const std::vector<Case> cases = {{"FetchPush",
                                    {1.24999978, 0.529999858, 0.424702091},
                                    {1, 0, 0, 0},
                                    {0, 0, 0.00117069414},
                                    {0, 0, 0}},
                                   {"FetchSlide",
                                    {1.6997864, 1.10016693, 0.414022562},
                                    {0.999952171, -0.0026652862, 3.71954817e-05, -0.00941010552},
                                    {-0.00106784872, -0.000132245595, 0.00180903835},
                                    {0.46626656, -0.00220303617, -0.120761197}}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.task);
    std::unique_ptr<FetchEnv> env = make_fetch_env(c.task);
    const Eigen::Isometry3d X_WO = env->X_WObject();
    EXPECT_LT((X_WO.translation() - c.p_WO).norm(), 2e-6) << X_WO.translation().transpose();
    EXPECT_LT(Eigen::Quaterniond(X_WO.linear()).angularDistance(c.q_WO.normalized()), 2e-4);
    // The observation carries the velocities times dt (world frame).
    const Eigen::VectorXd& o = env->observation().observation;
    const Eigen::Vector3d v_WO = o.segment<3>(14) / 0.04 + o.segment<3>(20) / 0.04;  // + grip's
    const Eigen::Vector3d w_WO = o.segment<3>(17) / 0.04;
    EXPECT_LT((v_WO - c.v_WO).norm(), 2e-5) << v_WO.transpose();
    EXPECT_LT((w_WO - c.q_WO.normalized() * c.w_O).norm(), 0.01) << w_WO.transpose();
  }
}

// ---------------------------------------------------------------------------------------------
// Faults: bad actions and a diverged simulation
// ---------------------------------------------------------------------------------------------

// A message on one line that contains `part`.
void expect_one_line(const std::exception& e, const std::string& part) {
  const std::string message = e.what();
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find(part), std::string::npos) << message;
}

// A non-finite action is refused before anything moves.
TEST(FetchEnvFaults, NonFiniteActionThrowsOneLineAndChangesNothing) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPush");
  env->reset(std::uint64_t{0});
  const Eigen::VectorXd before = env->observation().observation;
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    try {
      env->step(Eigen::Vector4d(0.1, bad, 0.0, 0.0));
      ADD_FAILURE() << "no exception for " << bad;
    } catch (const std::invalid_argument& e) {
      expect_one_line(e, "FetchPush: action (0.1, ");
      expect_one_line(e, "non-finite");
    }
  }
  EXPECT_EQ(env->elapsed_steps(), 0);
  EXPECT_TRUE(bit_equal(env->robot().p_WGrip(), before.head<3>()));
}

// A physics state that turns non-finite or explodes is an error naming the body, not an
// observation; the env refuses to step on until a reset, after which its episodes are a fresh
// env's, bit for bit (no trace of the bad state is left in the solver's warm starts).
TEST(FetchEnvFaults, DivergedStateIsReportedNamingTheBodyAndAResetRecovers) {
  struct Fault {
    std::string what;        // what the error names
    bool fresh_after_reset;  // the next episode is a fresh env's, bit for bit
    std::function<void(FetchEnv&)> inject;
  };
  const std::vector<Fault> faults = {
      {"object0", true,
       [](FetchEnv& env) {
         env.world().set_body_velocity(env.object_body(), Eigen::Vector3d(0, 2e3, 0),
                                       Eigen::Vector3d::Zero());
       }},
      {"object0", true,
       [](FetchEnv& env) {
         env.world().set_body_velocity(env.object_body(), Eigen::Vector3d::Zero(),
                                       Eigen::Vector3d(0, 0, 5e3));
       }},
      // A NaN joint velocity spreads to every joint within the step: the first one is named.
      // After the reset the episode runs, but not bit for bit as a fresh env's.
      {"joint base_slide_x at -nan", false, [](FetchEnv& env) {
         RobotModel& model = env.robot().model();
         model.set_joint_velocity(model.joint_index("elbow_flex_joint"), std::nan(""));
       }}};
  std::mt19937_64 rng(3);
  std::vector<Eigen::Vector4d> actions;
  for (int t = 0; t < 20; ++t) actions.push_back(random_action(rng));
  const auto episode = [&](FetchEnv& env) {
    std::vector<Eigen::VectorXd> observations{env.reset(std::uint64_t{8}).observation};
    for (const Eigen::Vector4d& a : actions)
      observations.push_back(env.step(a).observation.observation);
    return observations;
  };
  std::unique_ptr<FetchEnv> fresh = make_fetch_env("FetchPush");
  const std::vector<Eigen::VectorXd> expected = episode(*fresh);
  for (const Fault& fault : faults) {
    SCOPED_TRACE(fault.what);
    std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPush");
    env->reset(std::uint64_t{1});
    env->step(Eigen::Vector4d(0.2, 0, 0, 0));
    fault.inject(*env);
    try {
      env->step(Eigen::Vector4d::Zero());
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      expect_one_line(e, "FetchPush: the simulation diverged at step 2: " + fault.what);
    }
    try {
      env->step(Eigen::Vector4d::Zero());
      ADD_FAILURE() << "stepped on after the divergence";
    } catch (const std::runtime_error& e) {
      expect_one_line(e, "reset the env first");
    }
    const std::vector<Eigen::VectorXd> after = episode(*env);
    for (std::size_t t = 0; t < after.size(); ++t) {
      ASSERT_TRUE(after[t].allFinite()) << "step " << t;
      if (fault.fresh_after_reset) {
        EXPECT_TRUE(bit_equal(after[t], expected[t])) << "step " << t;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Grasping (PickAndPlace)
// ---------------------------------------------------------------------------------------------

// A cube grasped with a3 = -0.005, lifted 20 cm and held for 50 steps stays in the grip.
TEST(FetchEnvGrasp, LiftedCubeSlipsLessThan1cmIn50Steps) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPickAndPlace");
  ASSERT_TRUE(grasp_cube(*env));
  const double h = env->height_offset();
  int lift_steps = 0;
  while (env->X_WObject().translation().z() < h + 0.20 && lift_steps < 40) {
    env->step(Eigen::Vector4d(0, 0, 0.5, -0.005));
    ++lift_steps;
  }
  ASSERT_LT(lift_steps, 40) << "cube not lifted 20 cm; it is at z "
                            << env->X_WObject().translation().z() << ", grip "
                            << env->robot().p_WGrip().transpose();
  const Eigen::Vector3d rel_start = env->X_WObject().translation() - env->robot().p_WGrip();
  for (int t = 0; t < 50; ++t) env->step(Eigen::Vector4d(0, 0, 0, -0.005));
  const Eigen::Vector3d rel_end = env->X_WObject().translation() - env->robot().p_WGrip();
  const double slip = (rel_end - rel_start).norm();
  const double height = env->X_WObject().translation().z() - h;
  std::cout << "grasp: lifted in " << lift_steps << " steps; slip over the 50-step hold "
            << slip * 1000 << " mm; cube " << height * 1000 << " mm above its rest; fingers "
            << env->robot().finger_positions().transpose() << "\n";
  EXPECT_LT(slip, 0.01);
  EXPECT_GE(height, 0.18);
}

}  // namespace
}  // namespace nsr::sim
