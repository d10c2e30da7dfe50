// MuJoCo's single-point cylinder-box contact (sim/single_point_contact): the small LCP solver, and
// the Slide puck on its table against numbers measured with MuJoCo (3.5.1 with nativeccd and
// multiccd off, i.e. MuJoCo 2.2's libccd MPR contact; its settled puck equals the 2.2.2 value of
// fetch-tasks.md 5.3 to 4 micrometres).

#include "sim/single_point_contact.h"

#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <random>

#include "sim/free_body_damping.h"
#include "sim/physics_world.h"

namespace nsr::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// solve_small_lcp
// ---------------------------------------------------------------------------------------------

// Projected Gauss-Seidel run to convergence: an independent solution of the same problem.
Eigen::Vector4d projected_gauss_seidel(const Eigen::Matrix4d& M, const Eigen::Vector4d& c) {
  Eigen::Vector4d f = Eigen::Vector4d::Zero();
  for (int iteration = 0; iteration < 20000; ++iteration)
    for (int i = 0; i < 4; ++i) f[i] = std::max(0.0, f[i] + (c[i] - M.row(i).dot(f)) / M(i, i));
  return f;
}

TEST(SolveSmallLcp, MatchesProjectedGaussSeidelAndIsComplementary) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  int with_inactive_rows = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix4d B;
    for (int i = 0; i < 16; ++i) B.data()[i] = normal(rng);
    const Eigen::Matrix4d M = B * B.transpose() + 0.5 * Eigen::Matrix4d::Identity();
    Eigen::Vector4d c;
    for (int i = 0; i < 4; ++i) c[i] = normal(rng);
    const Eigen::Vector4d f = solve_small_lcp(M, c);
    const Eigen::Vector4d w = M * f - c;
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(f[i], 0.0) << "trial " << trial;
      EXPECT_GE(w[i], -1e-9) << "trial " << trial;
      EXPECT_NEAR(f[i] * w[i], 0.0, 1e-9) << "trial " << trial;
      if (f[i] == 0.0) ++with_inactive_rows;
    }
    EXPECT_LT((f - projected_gauss_seidel(M, c)).norm(), 1e-6) << "trial " << trial;
  }
  EXPECT_GT(with_inactive_rows, 100);  // the trials exercise inactive rows, not just M f = c
}

TEST(SolveSmallLcp, NothingPushesWhenEveryRowSeparates) {
  const Eigen::Matrix4d M = Eigen::Matrix4d::Identity() * 2.0;
  EXPECT_EQ(solve_small_lcp(M, Eigen::Vector4d(-1, -2, -0.5, -3)), Eigen::Vector4d::Zero());
}

// ---------------------------------------------------------------------------------------------
// The Slide puck on its table
// ---------------------------------------------------------------------------------------------

// The Slide scene without the robot: floor, the long table (friction 0.1) and the 2 kg puck with
// its free-joint damping and MuJoCo's contact with the table.
struct PuckOnTable {
  PhysicsWorld world;
  BodyHandle table;
  BodyHandle puck;
  std::unique_ptr<FreeBodyDamping> damping;
  std::unique_ptr<SinglePointContact> contact;

  explicit PuckOnTable(const Eigen::Vector3d& p_WPuck) {
    world.add_ground_plane(0.0);
    SurfaceProperties table_surface;
    table_surface.sliding_friction = 0.1;
    table = world.add_static_box({1.32441906, 0.75018422, 0.2}, {0.625, 0.45, 0.2}, table_surface);
    Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
    X_WP.translation() = p_WPuck;
    SurfaceProperties puck_surface;
    puck_surface.sliding_friction = 0.1;
    puck = world.add_free_cylinder(X_WP, 0.025, 0.02, 2.0, puck_surface);
    damping = std::make_unique<FreeBodyDamping>(world, world.rigid_body(puck), 0.01);
    SinglePointContactGeometry geometry;
    geometry.box_half_extents_m = {0.625, 0.45, 0.2};
    SinglePointContactParameters parameters;
    parameters.friction = 0.1;
    parameters.cylinder_damping = 0.01;
    contact = std::make_unique<SinglePointContact>(world, world.rigid_body(puck),
                                                   world.rigid_body(table), geometry, parameters);
  }
  ~PuckOnTable() {
    contact.reset();
    damping.reset();
  }
  Eigen::Isometry3d pose() const { return world.body_pose(puck); }
  // Angle between the puck's axis and the vertical (rad).
  double tilt() const { return std::acos(std::min(1.0, pose().linear()(2, 2))); }
};

// The slide.xml start (1.7, 1.1, 0.41), 1 cm into the table: MuJoCo's first substep.
TEST(SinglePointContact, FirstSubstepEqualsMuJoCos) {
  PuckOnTable scene({1.7, 1.1, 0.41});
  scene.world.step(1);
  // MPR's contact: MuJoCo dist -0.010000 at (1.6922, 1.0910, 0.3909), one point, not the centre.
  ASSERT_TRUE(scene.contact->active());
  EXPECT_NEAR(scene.contact->distance_m(), -0.010000, 1e-6);
  EXPECT_LT((scene.contact->p_WC() - Eigen::Vector3d(1.6922, 1.0910, 0.3909)).norm(), 1e-4);
  EXPECT_LT((scene.contact->normal_W() - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  // The state after it: MuJoCo qpos (1.700004, 1.100007, 0.410065, quat 0.999998 -0.001352
  // 0.001233 -0.000032), qvel (0.0018 0.0034 0.0323 | -1.3516 1.2331 -0.0318).
  const Eigen::Isometry3d X = scene.pose();
  EXPECT_LT((X.translation() - Eigen::Vector3d(1.700004, 1.100007, 0.410065)).norm(), 2e-6);
  const Eigen::Quaterniond q(X.linear());
  EXPECT_LT((q.coeffs() - Eigen::Quaterniond(0.999998, -0.001352, 0.001233, -0.000032).coeffs())
                .norm(),
            3e-6);
  const Eigen::Vector3d v = scene.world.body_linear_velocity(scene.puck);
  const Eigen::Vector3d w = scene.world.body_angular_velocity(scene.puck);
  EXPECT_LT((v - Eigen::Vector3d(0.0018, 0.0034, 0.0323)).norm(), 1.5e-4) << v.transpose();
  EXPECT_LT((w - Eigen::Vector3d(-1.3516, 1.2331, -0.0318)).norm(), 0.01 * 1.83) << w.transpose();
}

// fetch-tasks.md 5.3: after the benchmark's 200 setup substeps MuJoCo's puck sits at z 0.414019,
// xy (1.699789, 1.100167), nearly upright; it keeps rocking on its rim at that height.
TEST(SinglePointContact, PuckSettlesAtMuJoCosHeightAndStaysThere) {
  PuckOnTable scene({1.7, 1.1, 0.41});
  scene.world.step(200);
  const Eigen::Vector3d p = scene.pose().translation();
  std::cout << "puck after 200 substeps: " << p.transpose() << " (MuJoCo 1.699789 1.100167 "
            << "0.414019), tilt " << scene.tilt() << " rad\n";
  EXPECT_NEAR(p.z(), 0.414019, 0.002);
  EXPECT_LT((p.head<2>() - Eigen::Vector2d(1.699789, 1.100167)).norm(), 0.0015);
  EXPECT_LT(scene.tilt(), 0.01);
  // Two more seconds: MuJoCo's stays at 0.414022 and creeps 2 mm, turning about 0.12 rad/s.
  double z_min = p.z(), z_max = p.z();
  for (int i = 0; i < 1000; ++i) {
    scene.world.step(1);
    z_min = std::min(z_min, scene.pose().translation().z());
    z_max = std::max(z_max, scene.pose().translation().z());
  }
  EXPECT_GT(z_min, 0.414019 - 0.002);
  EXPECT_LT(z_max, 0.414019 + 0.002);
  EXPECT_LT((scene.pose().translation().head<2>() - p.head<2>()).norm(), 0.015);
  EXPECT_LT(scene.tilt(), 0.01);
}

// A settled puck launched at 1 m/s along x: MuJoCo's slides straight and, decelerated by friction
// 0.1, is at x 1.4822 (y 0.7524) moving at 0.213 m/s 400 substeps later.
TEST(SinglePointContact, LaunchedPuckSlidesAsMuJoCos) {
  PuckOnTable scene({1.0, 0.75, 0.41});
  scene.world.step(400);
  const Eigen::Vector3d start = scene.pose().translation();
  scene.world.rigid_body(scene.puck).setLinearVelocity(btVector3(1.0, 0.0, 0.0));
  scene.world.step(400);
  const Eigen::Vector3d p = scene.pose().translation();
  const Eigen::Vector3d v = scene.world.body_linear_velocity(scene.puck);
  std::cout << "launched puck after 400 substeps: x " << p.x() << " (MuJoCo 1.4822), v "
            << v.x() << " (MuJoCo 0.213)\n";
  EXPECT_NEAR(p.x() - start.x(), 1.4822 - 1.0, 0.005);
  EXPECT_NEAR(p.y(), start.y(), 0.002);  // straight
  EXPECT_NEAR(v.x(), 0.213, 0.01);
}

TEST(SinglePointContact, NoContactAboveTheTableOrPastItsEdge) {
  PuckOnTable above({1.3, 0.75, 0.5});
  above.world.step(10);
  EXPECT_FALSE(above.contact->active());
  EXPECT_LT(above.world.body_linear_velocity(above.puck).z(), -0.19);  // falling freely

  // Past the table's end (x > 1.9494) the puck falls to the floor.
  PuckOnTable past({2.0, 0.75, 0.42});
  past.world.step(500);
  EXPECT_FALSE(past.contact->active());
  EXPECT_LT(past.pose().translation().z(), 0.1);
}

TEST(SinglePointContact, SameStartGivesTheSameMotionBitForBit) {
  PuckOnTable a({1.7, 1.1, 0.41});
  PuckOnTable b({1.7, 1.1, 0.41});
  a.world.step(300);
  b.world.step(300);
  EXPECT_EQ(a.pose().matrix(), b.pose().matrix());
  EXPECT_EQ(a.world.body_angular_velocity(a.puck), b.world.body_angular_velocity(b.puck));
}

}  // namespace
}  // namespace nsr::sim
