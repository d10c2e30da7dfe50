// MuJoCo's soft pyramidal contacts in the Fetch scenes, held to numbers measured with MuJoCo
// 2.2.2 on the Gymnasium-Robotics scenes: the contacts after the Push setup, the fingers' press
// and relaxation, and a cube's friction.

#include "sim/mujoco_contact_solver.h"

#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <memory>
#include <random>
#include <vector>

#include "sim/fetch_env.h"
#include "sim/physics_world.h"

namespace nsr::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// MuJoCo's distance
// ---------------------------------------------------------------------------------------------

TEST(MujocoContactDistance, BoxesReportHalfTheirDepthLessTheMargin) {
  ContactGeom finger;  // a robot box, grown by its 1 mm margin
  finger.material.margin_m = 0.001;
  finger.box = true;
  ContactGeom table;
  table.box = true;
  // Fingertip 4.9 mm into the table: Bullet measures the grown box, -5.9 mm; MuJoCo's box-box
  // collider reports -2.45 mm, and its law sees r = -2.45 - 1 mm.
  const MujocoContactDistance boxes = mujoco_contact_distance(-0.0059, finger, table);
  EXPECT_TRUE(boxes.active);
  EXPECT_NEAR(boxes.r, -0.00345, 1e-12);
  // A plane (the floor) reports the whole depth.
  ContactGeom plane;
  EXPECT_NEAR(mujoco_contact_distance(-0.0059, finger, plane).r, -0.0059, 1e-12);
  // Within the margin a contact exists without touching; beyond it there is none.
  EXPECT_TRUE(mujoco_contact_distance(-0.0005, finger, plane).active);
  EXPECT_FALSE(mujoco_contact_distance(0.0001, finger, plane).active);
  // Two unmargined boxes (the cube on the table): half the depth.
  ContactGeom cube;
  cube.box = true;
  EXPECT_NEAR(mujoco_contact_distance(-0.0003, cube, table).r, -0.00015, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// The Push scene after setup
// ---------------------------------------------------------------------------------------------

struct SetupContacts {
  int finger_table = 0, cube_table = 0, other = 0;
  double finger_r_min = 1, finger_r_max = -1, cube_r_min = 1, cube_r_max = -1;
  double finger_force_N = 0.0;
};

SetupContacts contacts_of(FetchEnv& env) {
  const MujocoContactSolver& solver = env.world().contact_solver();
  const btCollisionObject* cube = &env.world().rigid_body(BodyHandle{2});
  const btCollisionObject* table = &env.world().rigid_body(BodyHandle{1});
  SetupContacts out;
  for (int i = 0; i < solver.mujoco_contact_count(); ++i) {
    const MujocoContactSolver::ContactReport c = solver.contact_report(i);
    const bool with_table = c.object_a == table || c.object_b == table;
    const bool with_cube = c.object_a == cube || c.object_b == cube;
    if (with_table && with_cube) {
      ++out.cube_table;
      out.cube_r_min = std::min(out.cube_r_min, c.r);
      out.cube_r_max = std::max(out.cube_r_max, c.r);
    } else if (with_table) {
      ++out.finger_table;
      out.finger_r_min = std::min(out.finger_r_min, c.r);
      out.finger_r_max = std::max(out.finger_r_max, c.r);
      out.finger_force_N += c.normal_force_N;
    } else {
      ++out.other;
    }
  }
  return out;
}

// MuJoCo's plane-mesh contacts (mjc_PlaneConvex): the deepest vertex, then up to two more
// within the margin and at least 0.3 x the bounding radius from the first.
TEST(MujocoContacts, PlaneMeshPointsAreMujocos) {
  // A 0.2 m cube's 8 corners (bounding radius 0.173 m), resting on the plane z = 0.
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i)
    corners.emplace_back(i & 1 ? 0.1 : -0.1, i & 2 ? 0.1 : -0.1, i & 4 ? 0.1 : -0.1);
  Eigen::Isometry3d X_WH = Eigen::Isometry3d::Identity();
  X_WH.translation() = Eigen::Vector3d(0.5, 0.2, 0.1 - 0.0004);  // 0.4 mm into the plane
  const Eigen::Vector3d p_WP(0, 0, 0), n_W(0, 0, 1);
  std::vector<PlaneMeshPoint> points;
  plane_mesh_points(corners, X_WH, p_WP, n_W, 0.001, points);
  ASSERT_EQ(points.size(), 3u);  // of the 4 bottom corners, MuJoCo's maxplanemesh
  for (const PlaneMeshPoint& p : points) {
    EXPECT_NEAR(p.distance_m, -0.0004, 1e-12);
    EXPECT_NEAR(p.p_WV.z(), -0.0004, 1e-12);
    EXPECT_NEAR(p.p_HV.z(), -0.1, 1e-12);
  }
  // Lifted 0.5 mm above the plane: within the margin still; 1.5 mm: no contact.
  X_WH.translation().z() = 0.1 + 0.0005;
  plane_mesh_points(corners, X_WH, p_WP, n_W, 0.001, points);
  EXPECT_EQ(points.size(), 3u);
  X_WH.translation().z() = 0.1 + 0.0015;
  plane_mesh_points(corners, X_WH, p_WP, n_W, 0.001, points);
  EXPECT_TRUE(points.empty());
  // Tilted about x by 0.1 rad: one edge's corners are lowest, the other bottom corners 2 cm up.
  X_WH.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_WH.translation().z() = 0.1 * (std::sin(0.1) + std::cos(0.1)) - 0.0002;
  plane_mesh_points(corners, X_WH, p_WP, n_W, 0.001, points);
  const double lowest = (X_WH * Eigen::Vector3d(0.1, -0.1, -0.1)).z();
  EXPECT_NEAR(lowest, -0.0002, 1e-12);
  ASSERT_EQ(points.size(), 2u);  // the two corners of the lowest edge, 0.2 m apart
  EXPECT_NEAR(points[0].distance_m, lowest, 1e-12);
  EXPECT_NEAR(points[1].distance_m, lowest, 1e-12);
  // Two vertices closer than 0.3 x the radius to the deepest are not added.
  std::vector<Eigen::Vector3d> close = {{0, 0, -0.1}, {0.01, 0, -0.1}, {0.2, 0, -0.1}, {0, 0, 0.1}};
  X_WH = Eigen::Isometry3d::Identity();
  X_WH.translation().z() = 0.1;
  plane_mesh_points(close, X_WH, p_WP, n_W, 0.001, points);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_NEAR(points[1].p_HV.x(), 0.2, 1e-12);
}

TEST(MujocoContacts, PushSetupPressesTheFingersIntoTheTableAsMujoco) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPush");
  const SetupContacts c = contacts_of(*env);
  std::cout << "after setup: " << c.finger_table << " finger-table contacts, r " << c.finger_r_min
            << " .. " << c.finger_r_max << " (MuJoCo -0.00345), " << c.finger_force_N
            << " N in all; " << c.cube_table << " cube-table contacts, r " << c.cube_r_min << " .. "
            << c.cube_r_max << " (MuJoCo -0.00015); grip z " << env->initial_gripper_position().z()
            << " (MuJoCo 0.413618)\n";
  // MuJoCo: 8 finger-table contacts at distance -0.00243 .. -0.00245 (r = -0.00345 with the
  // margin), 4 box-table at -0.00015, and 3 base-floor contacts (its plane-mesh collision makes
  // at most 3, as plane_mesh_points does here).
  EXPECT_EQ(c.finger_table, 8);
  EXPECT_EQ(c.cube_table, 4);
  EXPECT_EQ(c.other, 3);
  EXPECT_NEAR(c.finger_r_min, -0.00345, 0.0005);
  EXPECT_NEAR(c.finger_r_max, -0.00345, 0.0005);
  EXPECT_NEAR(c.cube_r_min, -0.00015, 0.00005);
  EXPECT_NEAR(c.cube_r_max, -0.00015, 0.00005);
  // The weld presses with about 86 kN (MuJoCo's weld force after setup).
  EXPECT_NEAR(c.finger_force_N, 86000.0, 10000.0);
  // MuJoCo: grip z 0.413618 after setup; released by zero actions (the weld re-anchored at the
  // pressed gripper) the fingers rise out of the table to 0.416591, 0.418461, 0.419438 and 0.419515
  // after 1-4 steps (a MuJoCo 2.2.2 trace of four zero actions on the Gymnasium-Robotics Push
  // scene).
  EXPECT_NEAR(env->initial_gripper_position().z(), 0.413618, 0.001);
  env->reset(std::uint64_t{0});
  const double mujoco_z[] = {0.416591, 0.418461, 0.419438, 0.419515};
  for (double z : mujoco_z) {
    env->step(Eigen::Vector4d::Zero());
    const double relaxed_z = env->robot().p_WGrip().z();
    std::cout << "grip z after a zero step " << relaxed_z << " (MuJoCo " << z << ")\n";
    EXPECT_NEAR(relaxed_z, z, 0.0005);
  }
}

TEST(MujocoContacts, FingersSlideOnTheTableUnderTheSetupPull) {
  // Pulled towards a target 6 cm into the table and beyond where they land, the fingers slide
  // on (MuJoCo: from x 1.366 to 1.348 over the last 160 substeps of the setup) instead of
  // sticking 6 cm short as rigid Coulomb friction made them.
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPush");
  EXPECT_NEAR(env->initial_gripper_position().x(), 1.348206, 0.007);
  EXPECT_NEAR(env->initial_gripper_position().y(), 0.748949, 0.002);
}

TEST(MujocoContacts, CubeSlidesToRestWithItsFriction) {
  // A cube launched along the table at 0.5 m/s slides to rest under mu = 1: about
  // v^2 / (2 mu g) = 1.3 cm, and stays there (the soft contact's creep is well below 1 mm/s).
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPush");
  ResetOverrides overrides;
  overrides.object_xy = Eigen::Vector2d(1.3, 0.9);
  env->reset(std::uint64_t{0}, overrides);
  btRigidBody& cube = env->world().rigid_body(BodyHandle{2});
  const double x0 = cube.getWorldTransform().getOrigin().x();
  cube.setLinearVelocity(btVector3(0.5, 0, 0));
  env->world().step(250);  // 0.5 s
  const double x1 = cube.getWorldTransform().getOrigin().x();
  env->world().step(500);  // 1 s more
  const double x2 = cube.getWorldTransform().getOrigin().x();
  std::cout << "cube slid " << 1000 * (x1 - x0) << " mm, then " << 1000 * (x2 - x1)
            << " mm in 1 s\n";
  EXPECT_NEAR(x1 - x0, 0.5 * 0.5 / (2 * 9.81), 0.004);
  EXPECT_LT(std::abs(x2 - x1), 0.001);
  EXPECT_NEAR(cube.getWorldTransform().getOrigin().z(), 0.4247, 0.0003);
}

// ---------------------------------------------------------------------------------------------
// The sweep over the rows
// ---------------------------------------------------------------------------------------------

TEST(MujocoContactSolver, SweepIsBulletsBitForBit) {
  // The solver's own sweep (each multibody row over its moving dofs only; the Newton solver off)
  // against Bullet's solveSingleIteration, from the same state on: random actions with the
  // fingers on the table and the object struck, in every task and both arm models.
  for (const bool exact : {true, false}) {
    for (const char* task : {"FetchReach", "FetchPush", "FetchPickAndPlace", "FetchSlide"}) {
      std::vector<double> observations[2];
      for (int run = 0; run < 2; ++run) {
        FetchTaskConfig config = FetchTaskConfig::from_id(task);
        config.exact_mujoco_joints = exact;
        config.newton_solver = false;
        FetchEnv env(config);
        env.world().contact_solver().use_bullet_sweep(run == 1);
        env.reset(std::uint64_t{3});
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> uniform(-1.0, 1.0);
        for (int step = 0; step < 40; ++step) {
          const Eigen::Vector4d action(uniform(rng), uniform(rng), uniform(rng), uniform(rng));
          const Eigen::VectorXd& o = env.step(action).observation.observation;
          observations[run].insert(observations[run].end(), o.data(), o.data() + o.size());
        }
      }
      ASSERT_EQ(observations[0].size(), observations[1].size());
      EXPECT_EQ(std::memcmp(observations[0].data(), observations[1].data(),
                            observations[0].size() * sizeof(double)),
                0)
          << task << (exact ? " (exact)" : " (approximate)");
    }
  }
}

}  // namespace
}  // namespace nsr::sim
