#include "sim/fetch_env.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace nsr::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// The scene of the tasks (Gymnasium-Robotics' Fetch scenes: shared.xml, robot.xml, the task XMLs)
// ---------------------------------------------------------------------------------------------

constexpr double kTimestep_s = 0.002;
constexpr double kEnvDt_s = FetchRobot::kSubstepsPerEnvStep * kTimestep_s;  // 0.04
constexpr double kObjectMass_kg = 2.0;
constexpr double kCubeHalfSize_m = 0.025;
constexpr double kPuckRadius_m = 0.025;
constexpr double kPuckHalfHeight_m = 0.02;
constexpr double kObjectJointDamping = 0.01;  // the free joint's (N s/m, N m s/rad)
constexpr double kMinObjectGripDistance_m = 0.1;
constexpr double kMaxGoalHeightAboveTable_m = 0.45;
// Vectors in error messages: "1, 2, 3".
const Eigen::IOFormat kOneLine(Eigen::StreamPrecision, Eigen::DontAlignCols, ", ", ", ");
const Eigen::Vector4d kTableColour{0.93, 0.93, 0.93, 1.0};
const Eigen::Vector4d kFloorColour{0.2, 0.2, 0.2, 1.0};
const Eigen::Vector4d kObjectColour{0.2, 0.2, 0.2, 1.0};
const Eigen::Vector4d kGoalColour{1.0, 0.0, 0.0, 1.0};

// The table: Reach/Push/PickAndPlace box, or Slide's long low-friction table.
struct TableGeometry {
  Eigen::Vector3d centre;
  Eigen::Vector3d half_extents;
  double friction;
};
TableGeometry table_of(FetchTaskKind kind) {
  if (kind == FetchTaskKind::kSlide)
    return {{1.32441906, 0.75018422, 0.2}, {0.625, 0.45, 0.2}, 0.1};
  return {{1.3, 0.75, 0.2}, {0.25, 0.35, 0.2}, 1.0};
}

// The floor's visual extent (MuJoCo planes collide everywhere; their size only shows).
struct FloorGeometry {
  Eigen::Vector2d centre;
  Eigen::Vector2d half_size;
};
FloorGeometry floor_of(FetchTaskKind kind) {
  if (kind == FetchTaskKind::kSlide) return {{1.0, 0.75}, {1.05, 0.7}};
  return {{0.8, 0.75}, {0.85, 0.7}};
}

// Start pose of the object before the setup: the MJCF's initial_qpos, half-sunk into the table
// (the cube 2.5 cm, the puck 1 cm). MuJoCo's soft contacts push it out during the setup, and
// ours do the same: it leaves the setup in MuJoCo's state (the puck rocking on its rim as
// MuJoCo's, which decides how it creeps in every episode).
Eigen::Isometry3d object_start_pose(FetchTaskKind kind) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = kind == FetchTaskKind::kSlide ? Eigen::Vector3d(1.7, 1.1, 0.41)
                                                  : Eigen::Vector3d(1.25, 0.53, 0.4);
  return X;
}

SceneVisual box_visual(std::string name, const Eigen::Vector3d& centre,
                       const Eigen::Vector3d& half_extents, const Eigen::Vector4d& rgba) {
  SceneVisual visual;
  visual.name = std::move(name);
  visual.kind = SceneVisual::Kind::kBox;
  visual.half_extents = half_extents;
  visual.X_WV.translation() = centre;
  visual.rgba = rgba;
  return visual;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Rotations
// ---------------------------------------------------------------------------------------------

Eigen::Vector3d mat2euler(const Eigen::Matrix3d& R) {
  const double cy = std::sqrt(R(2, 2) * R(2, 2) + R(1, 2) * R(1, 2));
  if (cy > 1e-4)
    return {-std::atan2(R(1, 2), R(2, 2)), -std::atan2(-R(0, 2), cy),
            -std::atan2(R(0, 1), R(0, 0))};
  return {0.0, -std::atan2(-R(0, 2), cy), -std::atan2(-R(1, 0), R(1, 1))};
}

// ---------------------------------------------------------------------------------------------
// Construction: scene and the benchmark's setup
// ---------------------------------------------------------------------------------------------

FetchEnv::FetchEnv(const FetchTaskConfig& config, const std::string& urdf_path) : config_(config) {
  spec_.id = config_.id;
  spec_.observation_size = config_.has_object ? 25 : 10;
  spec_.goal_size = 3;
  spec_.action_size = 4;
  spec_.max_episode_steps = config_.max_episode_steps;
  result_.observation.observation = Eigen::VectorXd::Zero(spec_.observation_size);
  result_.observation.achieved_goal = Eigen::VectorXd::Zero(3);
  result_.observation.desired_goal = Eigen::VectorXd::Zero(3);
  build_scene(urdf_path);

  // _env_setup: the weld pulls the gripper to its start for 200 substeps, the object settles.
  pre_setup_joints_ = robot_->model().joint_state();
  initial_gripper_xpos_ = run_setup();
  initial_joints_ = robot_->model().joint_state();
  if (config_.has_object) {
    initial_object_pose_ = world_->body_pose(object_);
    initial_object_velocity_ = world_->body_linear_velocity(object_);
    initial_object_angular_velocity_ = world_->body_angular_velocity(object_);
    height_offset_ = initial_object_pose_.translation().z();
  }
  goal_ = initial_gripper_xpos_;
  fill_observation();
}

FetchEnv::~FetchEnv() {
  if (stale_) world_->remove_substep_listener(stale_.get());
  object_damping_.reset();
  robot_.reset();
  world_.reset();
}

void FetchEnv::build_scene(const std::string& urdf_path) {
  WorldSettings settings;
  settings.timestep_s = kTimestep_s;
  settings.skip_apart_pairs = config_.skip_apart_pairs;
  settings.newton_solver = config_.newton_solver;
  world_ = std::make_unique<PhysicsWorld>(settings);
  // Every contact is MuJoCo's soft pyramid (sim/mujoco_contact_solver.h); the floor, table and
  // object have MuJoCo's default solref/solimp and their MJCF friction.
  SurfaceProperties floor_surface;
  floor_surface.mujoco_contact = ContactMaterial{};
  world_->add_ground_plane(0.0, floor_surface);
  const TableGeometry table = table_of(config_.kind);
  SurfaceProperties table_surface;
  table_surface.sliding_friction = table.friction;
  table_surface.mujoco_contact = ContactMaterial{};
  table_surface.mujoco_contact->friction[0] = table.friction;
  world_->add_static_box(table.centre, table.half_extents, table_surface);

  if (config_.has_object) {
    SurfaceProperties object_surface;
    object_surface.sliding_friction = config_.kind == FetchTaskKind::kSlide ? 0.1 : 1.0;
    object_surface.mujoco_contact = ContactMaterial{};
    object_surface.mujoco_contact->friction[0] = object_surface.sliding_friction;
    const Eigen::Isometry3d X_WO = object_start_pose(config_.kind);
    object_ = config_.kind == FetchTaskKind::kSlide
                  ? world_->add_free_cylinder(X_WO, kPuckRadius_m, kPuckHalfHeight_m,
                                              kObjectMass_kg, object_surface)
                  : world_->add_free_box(X_WO, Eigen::Vector3d::Constant(kCubeHalfSize_m),
                                         kObjectMass_kg, object_surface);
    object_damping_ = std::make_unique<FreeBodyDamping>(*world_, world_->rigid_body(object_),
                                                        kObjectJointDamping);
    // MuJoCo collides the puck with the table and the fingers as two convex shapes, one MPR
    // contact per pair: the puck rests on one point of its rim, rocking, 6 mm sunk
    // (sim/mujoco_convex_collision.h); the contact solver makes those contacts itself.
  }

  FetchRobotOptions options;
  options.urdf_path = urdf_path;
  options.p_WBase = config_.p_WBase;
  options.block_gripper = config_.block_gripper;
  options.exact_mujoco_joints = config_.exact_mujoco_joints;
  robot_ = std::make_unique<FetchRobot>(*world_, options);
  if (!config_.block_gripper) {
    stale_ = std::make_unique<StaleKinematics>();
    stale_->env = this;
    world_->add_substep_listener(stale_.get());
  }
}

Eigen::Vector3d FetchEnv::run_setup(const std::optional<Eigen::Vector2d>& p_WTarget_xy) {
  return robot_->setup(config_.gripper_extra_height_m, p_WTarget_xy);
}

void FetchEnv::start_gripper_at(const Eigen::Vector2d& p_WGrip_xy) {
  // The pull starts from the benchmark's pre-setup state: the robot as loaded, at rest; the
  // object at rest in its post-setup pose, where the benchmark's setup had it (outside the
  // sampling area; a gripper_xy within 5 cm of it would land on it); no cached contact. The weld
  // holds gripper_link, which shares its xy with the grip site when pointing down, so the grip
  // ends at p_WGrip_xy: within 0.4 mm for any xy within 0.1 m of the normal start.
  robot_->restore(pre_setup_joints_);
  if (config_.has_object) world_->set_body_pose(object_, initial_object_pose_);
  world_->reset_collision_state();
  run_setup(p_WGrip_xy);
  // As a reset after the benchmark's setup: the weld re-anchored where the pull left the
  // gripper, no impulse of the pull carried over.
  robot_->restore(robot_->model().joint_state());
}

// ---------------------------------------------------------------------------------------------
// Reset and goal sampling (Gymnasium-Robotics' fetch_env.py: _reset_sim, _sample_goal)
// ---------------------------------------------------------------------------------------------

const rl::GoalObservation& FetchEnv::reset(std::optional<std::uint64_t> seed) {
  return reset(seed, ResetOverrides{});
}

const rl::GoalObservation& FetchEnv::reset(std::optional<std::uint64_t> seed,
                                           const ResetOverrides& overrides) {
  if (seed) rng_.seed(*seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double low, double high) { return low + (high - low) * unit(rng_); };

  // The robot: the post-setup state, or the setup pull run again towards the override's xy.
  if (overrides.gripper_xy)
    start_gripper_at(*overrides.gripper_xy);
  else
    robot_->restore(initial_joints_);

  // The object: at least 0.1 m from the gripper in xy; only x and y change. The sampling (and the
  // goal's) is centred on initial_gripper_xpos even when gripper_xy moved this episode's start:
  // the override draws the same numbers and so gives the same object and goal as without it.
  const Eigen::Vector2d grip_xy = initial_gripper_xpos_.head<2>();
  if (config_.has_object) {
    Eigen::Vector2d object_xy = grip_xy;
    if (overrides.object_xy) {
      object_xy = *overrides.object_xy;
    } else {
      const double r = config_.object_range_m;
      while ((object_xy - grip_xy).norm() < kMinObjectGripDistance_m)
        object_xy = grip_xy + Eigen::Vector2d(uniform(-r, r), uniform(-r, r));
    }
    Eigen::Isometry3d X_WO = initial_object_pose_;
    X_WO.translation().head<2>() = object_xy;
    world_->set_body_pose(object_, X_WO);
    // The benchmark restores the post-setup qvel with the rest of the state: a puck still
    // rocking at the end of the setup rocks on at the start of every episode.
    world_->set_body_velocity(object_, initial_object_velocity_, initial_object_angular_velocity_);
  }
  world_->reset_collision_state();

  // The goal: around the initial grip point; on the table for object tasks, and for
  // PickAndPlace in the air half of the time.
  const double t = config_.target_range_m;
  Eigen::Vector3d goal =
      initial_gripper_xpos_ + Eigen::Vector3d(uniform(-t, t), uniform(-t, t), uniform(-t, t));
  if (config_.has_object) {
    goal += config_.target_offset;
    goal.z() = height_offset_;
    if (config_.target_in_the_air && unit(rng_) < 0.5)
      goal.z() += uniform(0.0, kMaxGoalHeightAboveTable_m);
  }
  goal_ = overrides.goal ? *overrides.goal : goal;

  elapsed_steps_ = 0;
  diverged_.clear();
  if (stale_) stale_->valid = false;  // the benchmark's reset ends with mj_forward
  fill_observation();
  result_.reward = compute_reward(Eigen::Vector3d(result_.observation.achieved_goal), goal_);
  result_.is_success = is_success(Eigen::Vector3d(result_.observation.achieved_goal), goal_);
  result_.terminated = false;
  result_.truncated = false;
  return result_.observation;
}

// ---------------------------------------------------------------------------------------------
// Step
// ---------------------------------------------------------------------------------------------

const rl::StepResult& FetchEnv::step(const Eigen::Ref<const Eigen::VectorXd>& action) {
  if (action.size() != spec_.action_size)
    throw std::invalid_argument(spec_.id + ": action has " + std::to_string(action.size()) +
                                " components, expected " + std::to_string(spec_.action_size));
  if (!action.allFinite()) {
    int k = 0;
    while (std::isfinite(action(k))) ++k;
    std::ostringstream text;
    text << spec_.id << ": action (" << action.transpose().format(kOneLine)
         << ") has a non-finite value (component " << k << ")";
    throw std::invalid_argument(text.str());
  }
  if (!diverged_.empty())
    throw std::runtime_error(spec_.id + ": stepped after the simulation diverged (" + diverged_ +
                             "); reset the env first");
  // PickAndPlace re-anchors the mocap at the gripper's stale pose (StaleKinematics).
  const bool stale = stale_ && stale_->valid;
  if (stale_) stale_->substeps_left = FetchRobot::kSubstepsPerEnvStep;
  robot_->step(Eigen::Vector4d(action(0), action(1), action(2), action(3)),
               stale ? &stale_->X_WGripper : nullptr);
  if (stale_) stale_->valid = true;
  ++elapsed_steps_;
  check_physics_state();
  fill_observation();
  const Eigen::Vector3d achieved = result_.observation.achieved_goal;
  result_.reward = compute_reward(achieved, goal_);
  result_.is_success = is_success(achieved, goal_);
  result_.terminated = false;
  result_.truncated = elapsed_steps_ >= spec_.max_episode_steps;
  return result_;
}

void FetchEnv::check_physics_state() {
  // Plain comparisons every step (written so that NaN fails them: !(x <= bound)); the message
  // is built only when one fails.
  auto fail = [&](const auto& describe) {
    std::ostringstream what;
    describe(what);
    diverged_ = what.str();
    throw std::runtime_error(spec_.id + ": the simulation diverged at step " +
                             std::to_string(elapsed_steps_) + ": " + diverged_ + "; reset the env");
  };
  // The object first: a fault there reaches the robot within the same step.
  if (config_.has_object) {
    const Eigen::Vector3d p = world_->body_pose(object_).translation();
    const double v = world_->body_linear_velocity(object_).norm();
    const double w = world_->body_angular_velocity(object_).norm();
    if (!p.allFinite() || !(v <= kMaxObjectSpeed_m_s) || !(w <= kMaxObjectAngularSpeed_rad_s))
      fail([&](std::ostream& what) {
        what << "object0 at (" << p.transpose().format(kOneLine) << ") moving at " << v << " m/s, "
             << w << " rad/s (bounds " << kMaxObjectSpeed_m_s << " m/s, "
             << kMaxObjectAngularSpeed_rad_s << " rad/s)";
      });
  }
  const RobotModel& model = robot_->model();
  for (int j = 0; j < static_cast<int>(model.joints().size()); ++j) {
    const double q = model.joint_position(j), qdot = model.joint_velocity(j);
    if (!std::isfinite(q) || !(std::abs(qdot) <= kMaxJointSpeed))
      fail([&](std::ostream& what) {
        what << "joint " << model.joints()[j].name << " at " << q << " moving at " << qdot
             << " (bound " << kMaxJointSpeed << ")";
      });
  }
}

void FetchEnv::StaleKinematics::before_substep(double) {
  if (substeps_left <= 0 || --substeps_left > 0) return;  // the step's last substep only
  X_WGripper = env->robot_->X_WGripper();
  p_WGrip = env->robot_->p_WGrip();
  if (env->config_.has_object) X_WObject = env->world_->body_pose(env->object_);
}

void FetchEnv::fill_observation() {
  Eigen::VectorXd& obs = result_.observation.observation;
  // Positions as the benchmark reads them: PickAndPlace's from the start of the last substep
  // (StaleKinematics); velocities and finger positions are the current ones (qvel, qpos).
  const bool stale = stale_ && stale_->valid;
  const Eigen::Vector3d grip_pos = stale ? stale_->p_WGrip : robot_->p_WGrip();
  const Eigen::Vector3d grip_velp = robot_->v_WGrip() * kEnvDt_s;
  const Eigen::Vector2d gripper_state = robot_->finger_positions();
  const Eigen::Vector2d gripper_vel = robot_->finger_velocities() * kEnvDt_s;
  if (!config_.has_object) {
    // Reach: grip_pos, gripper_state, grip_velp, gripper_vel.
    obs << grip_pos, gripper_state, grip_velp, gripper_vel;
    result_.observation.achieved_goal = grip_pos;
  } else {
    const Eigen::Isometry3d X_WO = stale ? stale_->X_WObject : world_->body_pose(object_);
    const Eigen::Vector3d object_pos = X_WO.translation();
    const Eigen::Vector3d object_rot = mat2euler(X_WO.linear());
    const Eigen::Vector3d object_velp =
        world_->body_linear_velocity(object_) * kEnvDt_s - grip_velp;
    const Eigen::Vector3d object_velr = world_->body_angular_velocity(object_) * kEnvDt_s;
    obs << grip_pos, object_pos, object_pos - grip_pos, gripper_state, object_rot, object_velp,
        object_velr, grip_velp, gripper_vel;
    result_.observation.achieved_goal = object_pos;
  }
  result_.observation.desired_goal = goal_;
}

// ---------------------------------------------------------------------------------------------
// Rewards
// ---------------------------------------------------------------------------------------------

double FetchEnv::compute_reward(const Eigen::Vector3d& achieved,
                                const Eigen::Vector3d& desired) const {
  const double d = (achieved - desired).norm();
  if (config_.dense_reward) return -d;
  return d > config_.distance_threshold_m ? -1.0 : 0.0;
}

double FetchEnv::is_success(const Eigen::Vector3d& achieved, const Eigen::Vector3d& desired) const {
  return (achieved - desired).norm() < config_.distance_threshold_m ? 1.0 : 0.0;
}

void FetchEnv::compute_reward(const Eigen::Ref<const Eigen::MatrixXd>& achieved,
                              const Eigen::Ref<const Eigen::MatrixXd>& desired,
                              Eigen::Ref<Eigen::VectorXd> rewards) const {
  if (achieved.rows() != 3 || desired.rows() != 3 || achieved.cols() != desired.cols() ||
      rewards.size() != achieved.cols())
    throw std::invalid_argument(spec_.id + ": compute_reward expects 3 x N goals and N rewards");
  for (Eigen::Index i = 0; i < achieved.cols(); ++i)
    rewards(i) = compute_reward(Eigen::Vector3d(achieved.col(i)), Eigen::Vector3d(desired.col(i)));
}

// ---------------------------------------------------------------------------------------------
// State access
// ---------------------------------------------------------------------------------------------

Eigen::Isometry3d FetchEnv::X_WObject() const {
  return config_.has_object ? world_->body_pose(object_) : Eigen::Isometry3d::Identity();
}

SceneSnapshot FetchEnv::scene_snapshot() const {
  SceneSnapshot snapshot;
  snapshot.time_s = world_->time_s();
  const RobotModel& model = robot_->model();
  for (const VisualInfo& visual : model.visuals()) {
    SceneVisual out;
    out.name = model.frames()[visual.frame].name;
    out.X_WV = model.X_WF(visual.frame) * visual.X_FV;
    out.rgba = visual.rgba;
    const GeometryInfo& g = visual.geometry;
    switch (g.kind) {
      case GeometryInfo::Kind::kMesh:
        out.kind = SceneVisual::Kind::kMesh;
        out.mesh_path = g.mesh_path;
        out.scale = g.mesh_scale;
        break;
      case GeometryInfo::Kind::kBox:
        out.kind = SceneVisual::Kind::kBox;
        out.half_extents = 0.5 * g.box_size;
        break;
      case GeometryInfo::Kind::kCylinder:
        out.kind = SceneVisual::Kind::kCylinder;
        out.radius = g.radius;
        out.half_length = 0.5 * g.length;
        break;
      case GeometryInfo::Kind::kSphere:
        out.kind = SceneVisual::Kind::kSphere;
        out.radius = g.radius;
        break;
    }
    snapshot.visuals.push_back(out);
  }
  const TableGeometry table = table_of(config_.kind);
  snapshot.visuals.push_back(box_visual("table", table.centre, table.half_extents, kTableColour));
  const FloorGeometry floor = floor_of(config_.kind);
  snapshot.visuals.push_back(
      box_visual("floor", Eigen::Vector3d(floor.centre.x(), floor.centre.y(), -0.001),
                 Eigen::Vector3d(floor.half_size.x(), floor.half_size.y(), 0.001), kFloorColour));
  if (config_.has_object) {
    SceneVisual object;
    object.name = "object";
    object.X_WV = X_WObject();
    object.rgba = kObjectColour;
    if (config_.kind == FetchTaskKind::kSlide) {
      object.kind = SceneVisual::Kind::kCylinder;
      object.radius = kPuckRadius_m;
      object.half_length = kPuckHalfHeight_m;
    } else {
      object.kind = SceneVisual::Kind::kBox;
      object.half_extents = Eigen::Vector3d::Constant(kCubeHalfSize_m);
    }
    snapshot.visuals.push_back(object);
  }
  SceneVisual goal;
  goal.name = "goal";
  goal.kind = SceneVisual::Kind::kSphere;
  goal.radius = 0.02;
  goal.X_WV.translation() = goal_;
  goal.rgba = kGoalColour;
  snapshot.visuals.push_back(goal);
  return snapshot;
}

std::unique_ptr<FetchEnv> make_fetch_env(const std::string& id) {
  return std::make_unique<FetchEnv>(FetchTaskConfig::from_id(id));
}

}  // namespace nsr::sim
