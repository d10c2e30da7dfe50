// MuJoCo's implicit free-joint damping (sim/free_body_damping).

#include "sim/free_body_damping.h"

#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <gtest/gtest.h>

#include <cmath>

#include "sim/physics_world.h"

namespace nsr::sim {
namespace {

// A free box (principal inertia about its own axes) in zero gravity, damped with b: every
// substep multiplies each velocity component by M / (M + dt b), as MuJoCo's implicit Euler does.
TEST(FreeBodyDamping, ScalesEachDofByMassOverMassPlusStepDamping) {
  WorldSettings settings;
  settings.gravity_W.setZero();
  PhysicsWorld world(settings);
  const Eigen::Vector3d half(0.05, 0.02, 0.01);
  const double mass = 2.0, damping = 0.01, dt = settings.timestep_s;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const BodyHandle box = world.add_free_box(X_WB, half, mass);
  btRigidBody& body = world.rigid_body(box);
  FreeBodyDamping free_damping(world, body, damping);

  // Spin about the body's x axis only (a principal axis: no precession) and move along world y.
  const Eigen::Vector3d axis_W = X_WB.linear().col(0);
  body.setAngularVelocity(btVector3(axis_W.x(), axis_W.y(), axis_W.z()) * 3.0);
  body.setLinearVelocity(btVector3(0.0, 1.0, 0.0));
  const int steps = 100;
  world.step(steps);

  const double I_xx = mass / 12.0 * (4 * half.y() * half.y() + 4 * half.z() * half.z());
  const double angular = 3.0 * std::pow(I_xx / (I_xx + dt * damping), steps);
  const double linear = std::pow(mass / (mass + dt * damping), steps);
  const Eigen::Vector3d w = world.body_angular_velocity(box);
  const Eigen::Vector3d axis_now = world.body_pose(box).linear().col(0);
  EXPECT_NEAR(w.norm(), angular, 1e-9 * angular);
  EXPECT_NEAR(w.normalized().dot(axis_now), 1.0, 1e-9);
  EXPECT_NEAR(world.body_linear_velocity(box).y(), linear, 1e-12);
  // b / I_xx = 0.01 / 8.3e-5 = 120 /s: the spin is strongly damped, the motion hardly at all.
  EXPECT_LT(angular, 0.3);
  EXPECT_GT(linear, 0.999);
}

}  // namespace
}  // namespace nsr::sim
