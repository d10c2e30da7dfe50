// MuJoCo's general convex collision (sim/mujoco_convex_collision): the support points and the
// round-wall normal, and the Slide puck on its table, whose one MPR contact the contact solver
// makes itself (MujocoContactSolver::add_convex_contacts), against numbers measured with MuJoCo
// (3.5.1 with nativeccd and multiccd off, i.e. MuJoCo 2.2's libccd MPR contact; its settled puck
// equals the settled height measured with MuJoCo 2.2.2 on the Gymnasium-Robotics Slide scene to
// 4 micrometres).

#include "sim/mujoco_convex_collision.h"

#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <optional>

#include "sim/bullet_conversions.h"
#include "sim/free_body_damping.h"
#include "sim/mujoco_contact_solver.h"
#include "sim/physics_world.h"

namespace nsr::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// Support points and normals
// ---------------------------------------------------------------------------------------------

MujocoConvexGeom cylinder_at(const Eigen::Vector3d& p_WG) {
  MujocoConvexGeom geom;
  geom.kind = MujocoConvexGeom::Kind::kCylinder;
  geom.p_WG = p_WG;
  geom.size = {0.025, 0.02, 0.0};
  return geom;
}

MujocoConvexGeom box_at(const Eigen::Vector3d& p_WG, const Eigen::Vector3d& half_extents) {
  MujocoConvexGeom geom;
  geom.kind = MujocoConvexGeom::Kind::kBox;
  geom.p_WG = p_WG;
  geom.size = half_extents;
  return geom;
}

// mjccd_support: a box's corner along d (its face centre where a component of d is 0, as
// mju_sign gives it), a cylinder's rim point, each pushed out by half the margin along d.
TEST(MujocoSupportPoint, BoxCornerCylinderRimAndHalfTheMargin) {
  const MujocoConvexGeom box = box_at({1, 2, 3}, {0.1, 0.2, 0.3});
  EXPECT_LT((mujoco_support_point(box, {1, -1, 1}, 0.0) - Eigen::Vector3d(1.1, 1.8, 3.3)).norm(),
            1e-15);
  EXPECT_LT((mujoco_support_point(box, {0, 0, -1}, 0.0) - Eigen::Vector3d(1, 2, 2.7)).norm(),
            1e-15);
  EXPECT_LT((mujoco_support_point(box, {0, 0, -1}, 0.002) - Eigen::Vector3d(1, 2, 2.699)).norm(),
            1e-15);
  const MujocoConvexGeom cylinder = cylinder_at({0, 0, 0});
  const Eigen::Vector3d d = Eigen::Vector3d(3, 4, -1);
  EXPECT_LT((mujoco_support_point(cylinder, d, 0.0) - Eigen::Vector3d(0.015, 0.02, -0.02)).norm(),
            1e-15);
  EXPECT_LT((mujoco_support_point(cylinder, {0, 0, 1}, 0.0) - Eigen::Vector3d(0, 0, 0.02)).norm(),
            1e-15);
}

// mjc_fixNormal: on a cylinder's round wall the normal is radial through the point; near a flat
// end, or much closer to it than to the round wall, MPR's normal stands.
TEST(MujocoRoundWallNormal, RadialOnTheWallNoneNearTheEnds) {
  const MujocoConvexGeom cylinder = cylinder_at({1, 1, 1});
  const std::optional<Eigen::Vector3d> wall =
      mujoco_round_wall_normal(cylinder, Eigen::Vector3d(1.024, 1.007, 1.0));
  ASSERT_TRUE(wall.has_value());
  EXPECT_LT((*wall - Eigen::Vector3d(24, 7, 0).normalized()).norm(), 1e-12);
  EXPECT_FALSE(mujoco_round_wall_normal(cylinder, Eigen::Vector3d(1.0, 1.0, 0.9805)).has_value());
  // 2 mm from the bottom but 10 mm inside the rim: the flat end is the nearer wall.
  EXPECT_FALSE(mujoco_round_wall_normal(cylinder, Eigen::Vector3d(1.015, 1.0, 0.982)).has_value());
  EXPECT_FALSE(
      mujoco_round_wall_normal(box_at({0, 0, 0}, {1, 1, 1}), Eigen::Vector3d(1, 0, 0)).has_value());
}

// A finger-sized box pressed on a puck's side: one contact, MuJoCo's distance (margin less depth)
// and the normal radial through the point, from the cylinder (geom 1) to the box.
TEST(MujocoConvexContact, BoxAgainstACylindersSideHasTheRadialNormal) {
  const MujocoConvexGeom puck = cylinder_at({0, 0, 0});
  const MujocoConvexGeom finger =
      box_at({-0.025 - 0.0385 + 0.002, 0.004, 0.0}, {0.0385, 0.007, 0.0135});
  const std::optional<MujocoConvexContact> contact = mujoco_convex_contact(puck, finger, 0.001);
  ASSERT_TRUE(contact.has_value());
  EXPECT_LT(contact->distance_m, 0.001);
  EXPECT_GT(contact->distance_m, 0.001 - 0.004);
  EXPECT_LT(contact->normal_W.x(), -0.99);
  const Eigen::Vector3d radial =
      Eigen::Vector3d(contact->p_WC.x(), contact->p_WC.y(), 0).normalized();
  EXPECT_LT((contact->normal_W - radial).norm(), 1e-12);
  // Apart by more than the margin: none.
  EXPECT_FALSE(mujoco_convex_contact(puck, box_at({-0.1, 0, 0}, {0.0385, 0.007, 0.0135}), 0.001)
                   .has_value());
}

// ---------------------------------------------------------------------------------------------
// The Slide puck on its table
// ---------------------------------------------------------------------------------------------

// The Slide scene without the robot: floor, the long table (friction 0.1) and the 2 kg puck with
// its free-joint damping, every contact MuJoCo's (the puck-table one by MPR).
struct PuckOnTable {
  PhysicsWorld world;
  BodyHandle table;
  BodyHandle puck;
  std::unique_ptr<FreeBodyDamping> damping;

  explicit PuckOnTable(const Eigen::Vector3d& p_WPuck) {
    SurfaceProperties floor_surface;
    floor_surface.mujoco_contact = ContactMaterial{};
    world.add_ground_plane(0.0, floor_surface);
    SurfaceProperties surface;
    surface.sliding_friction = 0.1;
    surface.mujoco_contact = ContactMaterial{};
    surface.mujoco_contact->friction[0] = 0.1;
    table = world.add_static_box({1.32441906, 0.75018422, 0.2}, {0.625, 0.45, 0.2}, surface);
    Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
    X_WP.translation() = p_WPuck;
    puck = world.add_free_cylinder(X_WP, 0.025, 0.02, 2.0, surface);
    damping = std::make_unique<FreeBodyDamping>(world, world.rigid_body(puck), 0.01);
  }
  Eigen::Isometry3d pose() const { return world.body_pose(puck); }
  // Angle between the puck's axis and the vertical (rad).
  double tilt() const { return std::acos(std::min(1.0, pose().linear()(2, 2))); }
  // The last substep's contacts of the puck with the table.
  int table_contacts() {
    const MujocoContactSolver& solver = world.contact_solver();
    int count = 0;
    for (int c = 0; c < solver.mujoco_contact_count(); ++c) {
      const MujocoContactSolver::ContactReport report = solver.contact_report(c);
      const btCollisionObject* puck_object = &world.rigid_body(puck);
      const btCollisionObject* table_object = &world.rigid_body(table);
      if ((report.object_a == puck_object && report.object_b == table_object) ||
          (report.object_a == table_object && report.object_b == puck_object))
        ++count;
    }
    return count;
  }
  MujocoContactSolver::ContactReport table_contact() {
    const MujocoContactSolver& solver = world.contact_solver();
    for (int c = 0; c < solver.mujoco_contact_count(); ++c) {
      const MujocoContactSolver::ContactReport report = solver.contact_report(c);
      if (report.object_a == &world.rigid_body(puck) || report.object_b == &world.rigid_body(puck))
        return report;
    }
    ADD_FAILURE() << "no contact";
    return {};
  }
};

// The slide.xml start (1.7, 1.1, 0.41), 1 cm into the table: MuJoCo's first substep.
TEST(PuckOnTable, FirstSubstepEqualsMuJoCos) {
  PuckOnTable scene({1.7, 1.1, 0.41});
  scene.world.step(1);
  // MPR's contact: MuJoCo dist -0.010000 at (1.6922, 1.0910, 0.3909), one point, not the centre.
  ASSERT_EQ(scene.table_contacts(), 1);
  const MujocoContactSolver::ContactReport contact = scene.table_contact();
  EXPECT_NEAR(contact.r, -0.010000, 1e-6);
  EXPECT_LT((to_eigen(contact.p_WC) - Eigen::Vector3d(1.6922, 1.0910, 0.3909)).norm(), 1e-4);
  // The state after it: MuJoCo qpos (1.700004, 1.100007, 0.410065, quat 0.999998 -0.001352
  // 0.001233 -0.000032), qvel (0.0018 0.0034 0.0323 | -1.3516 1.2331 -0.0318).
  const Eigen::Isometry3d X = scene.pose();
  EXPECT_LT((X.translation() - Eigen::Vector3d(1.700004, 1.100007, 0.410065)).norm(), 2e-6);
  const Eigen::Quaterniond q(X.linear());
  EXPECT_LT(
      (q.coeffs() - Eigen::Quaterniond(0.999998, -0.001352, 0.001233, -0.000032).coeffs()).norm(),
      3e-6);
  const Eigen::Vector3d v = scene.world.body_linear_velocity(scene.puck);
  const Eigen::Vector3d w = scene.world.body_angular_velocity(scene.puck);
  EXPECT_LT((v - Eigen::Vector3d(0.0018, 0.0034, 0.0323)).norm(), 1.5e-4) << v.transpose();
  EXPECT_LT((w - Eigen::Vector3d(-1.3516, 1.2331, -0.0318)).norm(), 0.01 * 1.83) << w.transpose();
}

// Measured with MuJoCo 2.2.2 on the Gymnasium-Robotics Slide scene: after the benchmark's 200 setup
// substeps MuJoCo's puck sits at z 0.414019, xy (1.699789, 1.100167), nearly upright; it keeps
// rocking on its rim at that height.
TEST(PuckOnTable, SettlesAtMuJoCosHeightAndStaysThere) {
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
    EXPECT_EQ(scene.table_contacts(), 1) << i;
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
TEST(PuckOnTable, LaunchedPuckSlidesAsMuJoCos) {
  PuckOnTable scene({1.0, 0.75, 0.41});
  scene.world.step(400);
  const Eigen::Vector3d start = scene.pose().translation();
  scene.world.set_body_velocity(scene.puck, Eigen::Vector3d(1.0, 0.0, 0.0),
                                scene.world.body_angular_velocity(scene.puck));
  scene.world.step(400);
  const Eigen::Vector3d p = scene.pose().translation();
  const Eigen::Vector3d v = scene.world.body_linear_velocity(scene.puck);
  std::cout << "launched puck after 400 substeps: x " << p.x() << " (MuJoCo 1.4822), v " << v.x()
            << " (MuJoCo 0.213)\n";
  EXPECT_NEAR(p.x() - start.x(), 1.4822 - 1.0, 0.005);
  EXPECT_NEAR(p.y(), start.y(), 0.002);  // straight
  EXPECT_NEAR(v.x(), 0.213, 0.01);
}

TEST(PuckOnTable, NoContactAboveTheTableOrPastItsEdge) {
  PuckOnTable above({1.3, 0.75, 0.5});
  above.world.step(10);
  EXPECT_EQ(above.table_contacts(), 0);
  EXPECT_LT(above.world.body_linear_velocity(above.puck).z(), -0.19);  // falling freely

  // Past the table's end (x > 1.9494) the puck falls to the floor.
  PuckOnTable past({2.0, 0.75, 0.42});
  past.world.step(500);
  EXPECT_EQ(past.table_contacts(), 0);
  EXPECT_LT(past.pose().translation().z(), 0.1);
}

TEST(PuckOnTable, SameStartGivesTheSameMotionBitForBit) {
  PuckOnTable a({1.7, 1.1, 0.41});
  PuckOnTable b({1.7, 1.1, 0.41});
  a.world.step(300);
  b.world.step(300);
  EXPECT_EQ(a.pose().matrix(), b.pose().matrix());
  EXPECT_EQ(a.world.body_angular_velocity(a.puck), b.world.body_angular_velocity(b.puck));
}

}  // namespace
}  // namespace nsr::sim
