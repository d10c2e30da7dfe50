#pragma once
// The base of the project's constraints that act within one robot (the weld, the soft joint
// limits, the joint drives): a Bullet multibody constraint whose body A and body B are both the
// robot (B's Jacobian stays all zero), solved in the robot's island.

#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

#include "sim/island_id.h"
#include "sim/robot_model.h"

namespace nsr::sim {

class MujocoJointInertia;

class RobotRowConstraint : public btMultiBodyConstraint {
 public:
  // The robot's island (Bullet's own choice, the fixed base's -1, would never be solved).
  int getIslandIdA() const override { return multibody_island_id(*m_bodyA, m_linkA); }
  int getIslandIdB() const override { return getIslandIdA(); }
  void debugDraw(class btIDebugDraw*) override {}

  // Whether the rows of the last createConstraintRows already carry MuJoCo's joint inertia
  // (sim/mujoco_joint_inertia): the solver must not correct them again.
  bool rows_corrected() const { return joint_inertia_ != nullptr; }

 protected:
  // `rows` rows on the robot, attached to Bullet link `link` (which only names the island).
  RobotRowConstraint(RobotModel& robot, int link, int rows, btTypedMultiBodyConstraintType type)
      : btMultiBodyConstraint(&robot.multibody(), &robot.multibody(), link, -1, rows, false, type),
        world_(robot.world()) {}

  // Fills `row` (just appended by the caller) for the Jacobian `jacobian` (6 + dofs) on the
  // robot, with impulse bounds [lower, upper], as Bullet's fillMultiBodyConstraint does for a
  // row without position error and target velocity 0, but with the solve's M^-1 J^T: MuJoCo's
  // (M + A)^-1 J^T where a joint inertia is active, and no body B (its Jacobian is zero: the solver
  // skips it). Returns the row's velocity J v. Call begin_rows() first in each
  // createConstraintRows.
  double fill_robot_row(btMultiBodySolverConstraint& row, btMultiBodyJacobianData& data,
                        const btScalar* jacobian, double lower, double upper);
  // Starts a createConstraintRows: looks up the robot's active joint inertia.
  void begin_rows();

 private:
  PhysicsWorld& world_;
  // The robot's joint inertia active for this substep's rows (nullptr: none; Bullet's M^-1).
  const MujocoJointInertia* joint_inertia_ = nullptr;
};

}  // namespace nsr::sim
