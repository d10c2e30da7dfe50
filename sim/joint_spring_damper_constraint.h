#pragma once
// Implicit joint springs and dampers as soft Bullet constraint rows: viscous joint damping, a
// spring towards a rest position, and position servos (MuJoCo's position actuators).
//
// Explicit damping c*qdot is unstable when c*dt/I > 2 (light links, no armature); posed as a
// soft row the same force law is integrated implicitly and is stable for any gains:
//   F = kp (q* - q - dt qdot') - kd qdot'   (qdot' = velocity at the end of the substep).

#include <vector>

#include "sim/robot_row_constraint.h"

namespace nsr::sim {

class RobotModel;

// One driven joint: stiffness towards a target plus damping.
struct JointDrive {
  int joint = -1;                // index into RobotModel::joints()
  double stiffness = 0.0;        // N m/rad or N/m (0: pure damping)
  double damping = 0.0;          // N m s/rad or N s/m
  double target_position = 0.0;  // rad or m
  // The drive never pushes the joint past these in one substep: a target beyond a joint limit
  // would otherwise fight the (hard) limit constraint, which the iterative solver resolves badly.
  double lower_limit = -1e30;
  double upper_limit = 1e30;
};

// A set of implicit joint drives of one robot, solved with its contacts and constraints.
class JointSpringDamperConstraint : public RobotRowConstraint {
 public:
  // `robot` must outlive the constraint; the drives' joints must belong to it.
  JointSpringDamperConstraint(RobotModel& robot, std::vector<JointDrive> drives);

  // Access to the drives (targets change every env step; gains may be tuned).
  JointDrive& drive(int i) { return drives_[i]; }
  const JointDrive& drive(int i) const { return drives_[i]; }
  int drive_count() const { return static_cast<int>(drives_.size()); }

  // ------------------------------------------------------------------ btMultiBodyConstraint
  void finalizeMultiDof() override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;

 private:
  RobotModel& robot_;
  std::vector<JointDrive> drives_;
  std::vector<int> velocity_indices_;  // per drive, into the multibody velocity vector
};

}  // namespace nsr::sim
