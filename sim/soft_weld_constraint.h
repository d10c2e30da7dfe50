#pragma once
// The benchmark's mocap weld: a soft 6-DoF constraint pulling one robot frame onto a target
// pose in world, with MuJoCo's solref/solimp dynamics (critically damped, time constant 0.02 s).

#include <array>

#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <Eigen/Geometry>

#include "sim/physics_world.h"
#include "sim/soft_constraint.h"

namespace nsr::sim {

class RobotModel;

// Weld of frame F of a robot to the target pose X_WT; the target can move every step.
class SoftWeldConstraint : public btMultiBodyConstraint, public PhysicsWorld::SubstepListener {
 public:
  // `robot` and its world must outlive the constraint, which registers itself with the world.
  SoftWeldConstraint(RobotModel& robot, int frame, const SoftConstraintParameters& parameters);
  ~SoftWeldConstraint() override;

  // Where the weld pulls frame F to.
  void set_target(const Eigen::Isometry3d& X_WT) { X_WT_ = X_WT; }
  const Eigen::Isometry3d& target() const { return X_WT_; }
  const SoftConstraintParameters& parameters() const { return parameters_; }

  // ------------------------------------------------------------------ SubstepListener
  // Computes the rows' Jacobians, violations and target velocities for the coming substep.
  void before_substep(double dt_s) override;

  // ------------------------------------------------------------------ btMultiBodyConstraint
  void finalizeMultiDof() override;
  int getIslandIdA() const override;
  int getIslandIdB() const override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;
  void debugDraw(class btIDebugDraw*) override {}

 private:
  RobotModel& robot_;
  int frame_;
  SoftConstraintParameters parameters_;
  Eigen::Isometry3d X_WT_ = Eigen::Isometry3d::Identity();
  std::array<double, 6> target_velocity_{};  // per row: J v + dt a_ref
  std::array<double, 6> impedance_{};        // per row: d
  btAlignedObjectArray<btScalar> scratch_r_;
  btAlignedObjectArray<btVector3> scratch_v_;
  btAlignedObjectArray<btMatrix3x3> scratch_m_;
};

}  // namespace nsr::sim
