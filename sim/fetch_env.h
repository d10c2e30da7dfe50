#pragma once
// A Fetch task (Reach, Push, PickAndPlace, Slide) as a goal environment with the
// Gymnasium-Robotics semantics: scene, setup, reset and goal sampling, observation, rewards.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>

#include "rl/goal_env.h"
#include "sim/fetch_robot.h"
#include "sim/fetch_task.h"
#include "sim/free_body_damping.h"
#include "sim/physics_world.h"
#include "sim/robot_model.h"
#include "sim/scene_snapshot.h"

namespace nsr::sim {

// Overrides of what reset() would sample (the rollout command's --object-xy, --goal and
// --gripper-xy). Absent overrides change nothing.
struct ResetOverrides {
  // The object's xy (m) instead of the sampled one; it keeps its settled height and orientation.
  std::optional<Eigen::Vector2d> object_xy;
  // The goal (m) instead of the sampled one.
  std::optional<Eigen::Vector3d> goal;
  // Start the episode with the grip site at this xy (m), e.g. where another simulator's setup
  // left it: the benchmark's setup pull is run again from the pre-setup joint state towards this
  // xy (z as the benchmark's own setup). Only the start of this
  // episode changes: the object and the goal are sampled as without it (same draws, centred on
  // initial_gripper_position()), and the next reset without it starts from the normal setup.
  std::optional<Eigen::Vector2d> gripper_xy;
};

// One Fetch task in its own world.
class FetchEnv : public rl::GoalEnv {
 public:
  // Bounds of a sound physics state (step): about ten times the fastest motion seen under
  // random and scripted actions (joints 9 rad/s, the object 3.8 m/s and 41 rad/s).
  static constexpr double kMaxJointSpeed = 100.0;  // rad/s or m/s
  static constexpr double kMaxObjectSpeed_m_s = 50.0;
  static constexpr double kMaxObjectAngularSpeed_rad_s = 1000.0;

  // Builds the scene and runs the benchmark's setup (200 substeps). Throws on a bad URDF.
  explicit FetchEnv(const FetchTaskConfig& config,
                    const std::string& urdf_path = FetchRobotOptions::default_fetch_urdf_path());
  ~FetchEnv() override;

  // ------------------------------------------------------------------ rl::GoalEnv
  const rl::GoalEnvSpec& spec() const override { return spec_; }
  const rl::GoalObservation& reset(std::optional<std::uint64_t> seed = std::nullopt) override;
  // One env step. Throws std::invalid_argument (one line) for a wrong size or a non-finite
  // action, and std::runtime_error naming the body when the physics state after the step is
  // not finite or moves faster than kMaxJointSpeed / kMaxObjectSpeed_m_s /
  // kMaxObjectAngularSpeed_rad_s (a diverged simulation): no observation of it is returned, and
  // every step throws until the next reset, which makes the env usable again.
  const rl::StepResult& step(const Eigen::Ref<const Eigen::VectorXd>& action) override;
  void compute_reward(const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                      const Eigen::Ref<const Eigen::MatrixXd>& desired,
                      Eigen::Ref<Eigen::VectorXd> rewards) const override;

  // reset() with the sampled object xy and/or goal replaced, and/or the grip started at another
  // xy (see ResetOverrides). The object keeps its settled height and orientation; an override is
  // used as given (no distance rule). Deterministic: the same seed and overrides give the same
  // episode to the last bit, whatever came before.
  const rl::GoalObservation& reset(std::optional<std::uint64_t> seed,
                                   const ResetOverrides& overrides);

  // ------------------------------------------------------------------ task quantities
  // Reward and success for one pair of goals.
  double compute_reward(const Eigen::Vector3d& achieved, const Eigen::Vector3d& desired) const;
  double is_success(const Eigen::Vector3d& achieved, const Eigen::Vector3d& desired) const;
  // The grip position after setup (the centre of all sampling; a gripper_xy override leaves it
  // unchanged) and the settled object height.
  const Eigen::Vector3d& initial_gripper_position() const { return initial_gripper_xpos_; }
  double height_offset() const { return height_offset_; }
  const Eigen::Vector3d& goal() const { return goal_; }
  // Steps since the last reset.
  int elapsed_steps() const { return elapsed_steps_; }
  const FetchTaskConfig& config() const { return config_; }

  // ------------------------------------------------------------------ state access
  // Object pose in world (identity when the task has no object).
  Eigen::Isometry3d X_WObject() const;
  const FetchRobot& robot() const { return *robot_; }
  FetchRobot& robot() { return *robot_; }
  PhysicsWorld& world() { return *world_; }
  // The object's body in world() (tasks with an object only).
  BodyHandle object_body() const { return object_; }
  // The current observation (also what reset() and step() return).
  const rl::GoalObservation& observation() const { return result_.observation; }
  // The result of the last step, or after a reset the reset state's (reward and success of the
  // initial state, not terminated, not truncated).
  const rl::StepResult& result() const { return result_; }
  // Everything to draw, for the renderer.
  SceneSnapshot scene_snapshot() const;

 private:
  void build_scene(const std::string& urdf_path);
  // The benchmark's setup pull from the current state (200 substeps), towards p_WTarget_xy
  // instead of the benchmark's setup target xy when given (FetchRobot::setup). Returns the
  // benchmark's initial_gripper_xpos (the grip point at the start of the last substep).
  Eigen::Vector3d run_setup(const std::optional<Eigen::Vector2d>& p_WTarget_xy = {});
  // The gripper_xy override: from the pre-setup joint state, runs the setup pull so that the grip
  // ends at p_WGrip_xy, with the object parked at rest in its setup pose meanwhile.
  void start_gripper_at(const Eigen::Vector2d& p_WGrip_xy);
  void fill_observation();
  // Throws std::runtime_error naming the first joint or the object whose state is not finite
  // or past its bound (see step), and marks the env diverged until the next reset.
  void check_physics_state();

  FetchTaskConfig config_;
  rl::GoalEnvSpec spec_;
  std::unique_ptr<PhysicsWorld> world_;
  std::unique_ptr<FetchRobot> robot_;
  BodyHandle object_;
  // The object's velocities after the setup (world; a reset restores them, as the benchmark's
  // restores the post-setup qvel).
  Eigen::Vector3d initial_object_velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d initial_object_angular_velocity_ = Eigen::Vector3d::Zero();
  // The object's free-joint damping (MuJoCo's damping 0.01).
  std::unique_ptr<FreeBodyDamping> object_damping_;
  // PickAndPlace's stale kinematics: the benchmark calls no mj_forward after a step of a task
  // with free fingers, so its observation and the next step's mocap re-anchoring read the
  // kinematics of the start of the step's last substep. Recorded before that substep.
  struct StaleKinematics : PhysicsWorld::SubstepListener {
    FetchEnv* env = nullptr;
    bool valid = false;     // recorded since the last reset (which refreshes the kinematics)
    int substeps_left = 0;  // of the env step under way (FetchEnv::step sets it)
    Eigen::Isometry3d X_WGripper = Eigen::Isometry3d::Identity();
    Eigen::Vector3d p_WGrip = Eigen::Vector3d::Zero();
    Eigen::Isometry3d X_WObject = Eigen::Isometry3d::Identity();
    void before_substep(double dt_s) override;
  };
  std::unique_ptr<StaleKinematics> stale_;  // PickAndPlace only
  std::mt19937_64 rng_;
  // The robot's joint state before setup (as loaded, at rest), where the gripper_xy override's
  // pull starts.
  JointState pre_setup_joints_;
  // The state after setup, restored by every reset.
  JointState initial_joints_;
  Eigen::Isometry3d initial_object_pose_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d initial_gripper_xpos_ = Eigen::Vector3d::Zero();
  double height_offset_ = 0.0;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  int elapsed_steps_ = 0;
  std::string diverged_;  // why the last step failed check_physics_state (empty: it did not)
  rl::StepResult result_;
};

// The environment of a task id (see FetchTaskConfig::from_id).
std::unique_ptr<FetchEnv> make_fetch_env(const std::string& id);

// MuJoCo's rotations.mat2euler: the 'xyz' relative-frame Euler angles of a rotation matrix.
Eigen::Vector3d mat2euler(const Eigen::Matrix3d& R);

}  // namespace nsr::sim
