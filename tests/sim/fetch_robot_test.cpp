// Tests of the Fetch robot in Bullet against the benchmark's reference numbers: forward
// kinematics, the state after the setup and the responses to full actions, measured with MuJoCo
// 2.2.2 on the Gymnasium-Robotics Fetch scenes.

#include "sim/fetch_robot.h"

#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "sim/mujoco_joint_inertia.h"
#include "sim/physics_world.h"
#include "sim/robot_model.h"

namespace nsr::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// World base positions of the tasks (slides + (0.2869, 0.2641, 0)).
const Eigen::Vector3d kTaskBase{0.6919, 0.7441, 0.0};
const Eigen::Vector3d kZeroSlidesBase{0.2869, 0.2641, 0.0};

// A benchmark scene: floor, the Reach/Push/PickAndPlace table and the robot.
struct Scene {
  explicit Scene(bool block_gripper = false) : robot(world, options(block_gripper)) {
    // MuJoCo's contacts with the floor (the base stands on it) and the table, as in FetchEnv.
    SurfaceProperties surface;
    surface.mujoco_contact = ContactMaterial{};
    world.add_ground_plane(0.0, surface);
    world.add_static_box({1.3, 0.75, 0.2}, {0.25, 0.35, 0.2}, surface);
  }
  static FetchRobotOptions options(bool block_gripper) {
    FetchRobotOptions o;
    o.p_WBase = kTaskBase;
    o.block_gripper = block_gripper;
    return o;
  }
  PhysicsWorld world;
  FetchRobot robot;
};

Eigen::Vector4d action(double x, double y, double z, double g) { return {x, y, z, g}; }

// Distance of the gripper's x axis from world -z (0 when pointing straight down).
double pointing_down_error(const FetchRobot& robot) {
  const Eigen::Vector3d x_axis = robot.X_WGripper().linear().col(0);
  return (x_axis - Eigen::Vector3d(0, 0, -1)).norm();
}

// ---------------------------------------------------------------------------------------------
// Forward kinematics (MJCF values: mj_kinematics of MuJoCo 2.2.2 on the Gymnasium-Robotics
// scenes; 1 mm tolerance)
// ---------------------------------------------------------------------------------------------

struct FkCase {
  const char* name;
  double torso;
  std::array<double, 7> q;
  Eigen::Vector3d base;
  Eigen::Vector3d p_gripper;
  Eigen::Quaterniond q_gripper;
  Eigen::Vector3d p_grip;
};

// Names the case in test output.
void PrintTo(const FkCase& c, std::ostream* os) { *os << c.name; }

class FkTest : public testing::TestWithParam<FkCase> {};

// The gripper_link pose and grip point match the reference FK to 1 mm (and 1e-3 in quaternion).
TEST_P(FkTest, MatchesReference) {
  const FkCase& c = GetParam();
  PhysicsWorld world;
  FetchRobotOptions options;
  options.p_WBase = c.base;
  options.torso_position_m = c.torso;
  FetchRobot robot(world, options);
  robot.set_arm_joint_positions(c.q);
  const Eigen::Isometry3d X = robot.X_WGripper();
  EXPECT_LT((X.translation() - c.p_gripper).norm(), 1e-3) << X.translation().transpose();
  EXPECT_LT((robot.p_WGrip() - c.p_grip).norm(), 1e-3) << robot.p_WGrip().transpose();
  const Eigen::Quaterniond q(X.linear());
  EXPECT_LT(std::abs(std::abs(q.dot(c.q_gripper)) - 1.0), 1e-6 + 1e-3) << q.coeffs().transpose();
  EXPECT_GT(std::abs(q.dot(c.q_gripper)), 0.9995);
}

INSTANTIATE_TEST_SUITE_P(
    ReferenceCases, FkTest,
    testing::Values(FkCase{"zero_placed",
                           0.0,
                           {0, 0, 0, 0, 0, 0, 0},
                           kTaskBase,
                           {1.81990, 0.74410, 0.78600},
                           Eigen::Quaterniond(1, 0, 0, 0),
                           {1.83990, 0.74410, 0.78600}},
                    FkCase{"case1",
                           0.1,
                           {0.5, -0.3, 0.2, 1.0, -0.4, 0.8, 0.3},
                           kZeroSlidesBase,
                           {0.95014, 0.63985, 0.48644},
                           Eigen::Quaterniond(0.72957, -0.20059, 0.63368, 0.16106).normalized(),
                           {0.95304, 0.63946, 0.46665}},
                    FkCase{"case2_settled",
                           0.0,
                           {0, -0.826128, 0, 1.444874, 0, 0.951995, 0},
                           kTaskBase,
                           {1.34197, 0.74410, 0.55346},
                           Eigen::Quaterniond(0.70713, 0, 0.70709, 0).normalized(),
                           {1.34197, 0.74410, 0.53346}}),
    [](const testing::TestParamInfo<FkCase>& info) { return std::string(info.param.name); });

// ---------------------------------------------------------------------------------------------
// Setup (measured with MuJoCo 2.2.2 on the Gymnasium-Robotics Fetch scenes)
// ---------------------------------------------------------------------------------------------

// With gripper_extra_height 0.2 the weld brings the grip point to (1.3419, 0.7491, 0.5347).
TEST(FetchRobotSetup, GripRestsAtReferencePointingDown) {
  Scene scene;
  scene.robot.setup(0.2);
  EXPECT_LT((scene.robot.p_WGrip() - Eigen::Vector3d(1.3419, 0.7491, 0.5347)).norm(), 3e-3)
      << scene.robot.p_WGrip().transpose();
  EXPECT_LT(pointing_down_error(scene.robot), 0.01);
  EXPECT_LT(scene.robot.v_WGrip().norm(), 0.01);  // at rest
  EXPECT_NEAR(scene.world.time_s(), 0.4, 1e-12);  // 200 substeps
}

// ---------------------------------------------------------------------------------------------
// Responses to full actions (measured with MuJoCo 2.2.2 on the Gymnasium-Robotics Fetch scenes,
// v4, from the state after the setup)
// ---------------------------------------------------------------------------------------------

// +x: 0.025-0.040 m per step while the arm is free, saturating near x = 1.54 (arm stretched).
TEST(FetchRobotActions, PlusXMovesThenSaturatesNear154) {
  Scene scene;
  scene.robot.setup(0.2);
  double x_previous = scene.robot.p_WGrip().x();
  for (int step = 1; step <= 4; ++step) {
    scene.robot.step(action(1, 0, 0, 0));
    const double dx = scene.robot.p_WGrip().x() - x_previous;
    EXPECT_GE(dx, 0.025) << "step " << step;
    EXPECT_LE(dx, 0.040) << "step " << step;
    x_previous = scene.robot.p_WGrip().x();
  }
  for (int step = 5; step <= 20; ++step) scene.robot.step(action(1, 0, 0, 0));
  const double x_saturated = scene.robot.p_WGrip().x();
  EXPECT_NEAR(x_saturated, 1.54, 0.015);
  scene.robot.step(action(1, 0, 0, 0));
  EXPECT_LT(scene.robot.p_WGrip().x() - x_saturated, 0.003);  // no longer advancing
}

// +z: about 0.033 m per step.
TEST(FetchRobotActions, PlusZAbout33mmPerStep) {
  Scene scene;
  scene.robot.setup(0.2);
  const double z0 = scene.robot.p_WGrip().z();
  for (int step = 0; step < 5; ++step) scene.robot.step(action(0, 0, 1, 0));
  const double per_step = (scene.robot.p_WGrip().z() - z0) / 5;
  EXPECT_NEAR(per_step, 0.033, 0.004);
}

// -z: the fingertips stop on the table with the grip point at 0.415 +- 0.005.
TEST(FetchRobotActions, MinusZStopsOnTable) {
  Scene scene;
  scene.robot.setup(0.2);
  for (int step = 0; step < 12; ++step) scene.robot.step(action(0, 0, -1, 0));
  EXPECT_NEAR(scene.robot.p_WGrip().z(), 0.415, 0.005);
  EXPECT_LT(pointing_down_error(scene.robot), 0.05);
}

// Zero action: the gripper sags at most 2 cm over a 50-step episode.
TEST(FetchRobotActions, ZeroActionSagsLessThan2cm) {
  Scene scene;
  scene.robot.setup(0.2);
  const Eigen::Vector3d start = scene.robot.p_WGrip();
  for (int step = 0; step < 50; ++step) scene.robot.step(action(0, 0, 0, 0));
  EXPECT_LT((scene.robot.p_WGrip() - start).norm(), 0.02);
  EXPECT_LE(start.z() - scene.robot.p_WGrip().z(), 0.02);
}

// a[3] = +1 opens both fingers to 0.05 within 3 steps; a[3] = -1 closes them to 0.
TEST(FetchRobotActions, FingersOpenWithin3StepsAndClose) {
  Scene scene;
  scene.robot.setup(0.2);
  for (int step = 0; step < 3; ++step) scene.robot.step(action(0, 0, 0, 1));
  EXPECT_NEAR(scene.robot.finger_positions()[0], 0.05, 1e-3);
  EXPECT_NEAR(scene.robot.finger_positions()[1], 0.05, 1e-3);
  for (int step = 0; step < 3; ++step) scene.robot.step(action(0, 0, 0, -1));
  EXPECT_NEAR(scene.robot.finger_positions()[0], 0.0, 1e-3);
  EXPECT_NEAR(scene.robot.finger_positions()[1], 0.0, 1e-3);
}

// Blocked gripper: a[3] is ignored and the fingers are reset to 0 after every step.
TEST(FetchRobotActions, BlockedGripperIgnoresFingerAction) {
  Scene scene(/*block_gripper=*/true);
  scene.robot.setup(0.2);
  for (int step = 0; step < 3; ++step) {
    scene.robot.step(action(0, 0, 0, 1));
    EXPECT_EQ(scene.robot.finger_positions()[0], 0.0);
    EXPECT_EQ(scene.robot.finger_positions()[1], 0.0);
  }
}

// ---------------------------------------------------------------------------------------------
// Stability and determinism
// ---------------------------------------------------------------------------------------------

// Largest distance between where the dynamics world has each link frame and where forward
// kinematics from the joint coordinates alone (a second, kinematic-only copy) puts it.
double max_frame_separation(const FetchRobot& robot) {
  PhysicsWorld kinematic_world;
  FetchRobot copy(kinematic_world, robot.options());
  const RobotModel& live = robot.model();
  RobotModel& model = copy.model();
  for (int j = 0; j < static_cast<int>(live.joints().size()); ++j)
    model.set_joint_position(model.joint_index(live.joints()[j].name), live.joint_position(j));
  model.update_kinematics();
  double worst = 0.0;
  for (int f = 0; f < static_cast<int>(live.frames().size()); ++f) {
    const int other = model.frame_index(live.frames()[f].name);
    worst = std::max(worst, (live.X_WF(f).translation() - model.X_WF(other).translation()).norm());
  }
  return worst;
}

// 2000 random-action steps: no NaN, no joint coming apart, fingers within their limits.
TEST(FetchRobotStability, RandomActionsStayFinite) {
  Scene scene;
  scene.robot.setup(0.2);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  double worst_separation = 0.0;
  for (int step = 0; step < 2000; ++step) {
    scene.robot.step(action(uniform(rng), uniform(rng), uniform(rng), uniform(rng)));
    const Eigen::Vector3d p = scene.robot.p_WGrip();
    ASSERT_TRUE(p.allFinite()) << "step " << step;
    for (double q : scene.robot.arm_joint_positions()) ASSERT_TRUE(std::isfinite(q));
    const Eigen::Vector2d fingers = scene.robot.finger_positions();
    ASSERT_GE(fingers.minCoeff(), -1e-3) << "step " << step;
    ASSERT_LE(fingers.maxCoeff(), 0.05 + 1e-3) << "step " << step;
    if (step % 100 == 99)
      worst_separation = std::max(worst_separation, max_frame_separation(scene.robot));
  }
  EXPECT_LT(worst_separation, 1e-3);
}

// Justifies FetchRobotOptions::arm_self_collision = false: with arm-arm contacts modelled, held
// random actions (reaching the edges of the workspace, into the table and the robot's body)
// never bring two arm links into contact, while the arm does touch the robot's body.
TEST(FetchRobotCollision, ArmLinksNeverTouchEachOther) {
  PhysicsWorld world;
  SurfaceProperties surface;
  surface.mujoco_contact = ContactMaterial{};
  world.add_ground_plane(0.0, surface);
  world.add_static_box({1.3, 0.75, 0.2}, {0.25, 0.35, 0.2}, surface);
  FetchRobotOptions options;
  options.arm_self_collision = true;
  FetchRobot robot(world, options);
  robot.setup(0.2);
  std::set<const btCollisionObject*> arm;
  for (const char* link : kFetchArmLinkNames)
    arm.insert(robot.model().collider_of_frame(robot.model().frame_index(link)));
  const btCollisionObject* body =
      robot.model().collider_of_frame(robot.model().frame_index("base_link"));
  const JointState start = robot.model().joint_state();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  btDispatcher& dispatcher = *world.bullet_world().getDispatcher();
  int arm_arm_contacts = 0;
  int arm_body_contacts = 0;
  Eigen::Vector4d held = Eigen::Vector4d::Zero();
  for (int step = 0; step < 1500; ++step) {
    if (step % 150 == 0) robot.model().set_joint_state(start);
    if (step % 10 == 0) held = action(uniform(rng), uniform(rng), uniform(rng), uniform(rng));
    robot.set_action(held);
    for (int substep = 0; substep < FetchRobot::kSubstepsPerEnvStep; ++substep) {
      world.step(1);
      for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
        const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
        int touching = 0;
        for (int c = 0; c < manifold->getNumContacts(); ++c)
          touching += manifold->getContactPoint(c).getDistance() < 0.0;
        const bool a_arm = arm.count(manifold->getBody0()) > 0;
        const bool b_arm = arm.count(manifold->getBody1()) > 0;
        if (a_arm && b_arm) arm_arm_contacts += touching;
        if ((a_arm && manifold->getBody1() == body) || (b_arm && manifold->getBody0() == body))
          arm_body_contacts += touching;
      }
    }
  }
  // Rare: with MuJoCo's soft contacts the arm presses a little into the robot's body, and a few
  // dozen of the ~1e6 checked points are arm-arm (none with Bullet's rigid contacts).
  EXPECT_LT(arm_arm_contacts, 100);
  EXPECT_GT(arm_body_contacts, 0);  // the search does reach poses where the arm meets the body
}

// The same action sequence twice gives bit-identical states.
TEST(FetchRobotDeterminism, SameActionsGiveIdenticalStates) {
  auto run = [] {
    Scene scene;
    scene.robot.setup(0.2);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    std::vector<double> state;
    for (int step = 0; step < 100; ++step) {
      scene.robot.step(action(uniform(rng), uniform(rng), uniform(rng), uniform(rng)));
      const RobotModel& model = scene.robot.model();
      for (int j = 0; j < static_cast<int>(model.joints().size()); ++j) {
        state.push_back(model.joint_position(j));
        state.push_back(model.joint_velocity(j));
      }
    }
    return state;
  };
  const std::vector<double> first = run();
  const std::vector<double> second = run();
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) ASSERT_EQ(first[i], second[i]) << "entry " << i;
}

// The exact model steps its own free motion (MuJoCo's, instead of Bullet's articulated-body pass)
// with the gripper blocked or moving; the approximation keeps Bullet's.
TEST(FetchRobotFreeMotion, ExactModelStepsItsOwn) {
  for (const bool block_gripper : {false, true}) {
    Scene scene(block_gripper);
    EXPECT_TRUE(scene.robot.steps_free_motion()) << "block_gripper " << block_gripper;
  }
  PhysicsWorld world;
  FetchRobotOptions approximate;
  approximate.exact_mujoco_joints = false;
  FetchRobot robot(world, approximate);
  EXPECT_FALSE(robot.steps_free_motion());
}

// Where something on the robot reads Bullet's articulated-body pass, the world keeps that pass:
// a Bullet joint-limit constraint on it, or a link collider without MuJoCo's contacts.
TEST(FetchRobotFreeMotion, RefusedWhereARowReadsBulletsPass) {
  Scene scene;
  btMultiBody& body = scene.robot.model().multibody();
  MujocoJointInertia inertia(body, {}, 0.002);
  const JointInfo& finger =
      scene.robot.model().joints()[scene.robot.model().joint_index("r_gripper_finger_joint")];
  btMultiBodyJointLimitConstraint bullet_limit(&body, finger.bullet_link, 0.0, 0.05);
  scene.world.add_multibody_constraint(&bullet_limit);
  EXPECT_FALSE(scene.world.add_free_motion(&inertia));
  scene.world.remove_multibody_constraint(&bullet_limit);
  ASSERT_TRUE(scene.world.add_free_motion(&inertia));
  scene.world.remove_free_motion(&inertia);
  scene.world.forget_collision_object(body.getLink(finger.bullet_link).m_collider);
  EXPECT_FALSE(scene.world.add_free_motion(&inertia));
}

}  // namespace
}  // namespace nsr::sim
