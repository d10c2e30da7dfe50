#pragma once
// MuJoCo's soft joint limits: a unilateral soft-constraint row per limited joint whose position
// is past a limit, with MuJoCo's solreflimit/solimplimit dynamics.
//
// MuJoCo lets a joint pass its limit by as much as the soft constraint yields: under the weld's
// pull the benchmark's shoulder_lift goes to -1.263 rad, 4 cm-rad past its -1.221 limit (measured
// with MuJoCo 2.2.2 on the Gymnasium-Robotics Fetch scene, the reach_random_301 trace). A hard
// limit stops it there, and the gripper 1.5 cm from MuJoCo's. Each row here is MuJoCo's
// (engine_core_constraint.c, mj_instantiateLimit and mj_makeImpedance): violation r = q - lower
// (or upper - q), active while r < 0, impulse f >= 0 of
//   (A + R) f = v + dt a_ref - J v_free,   a_ref = -b v - k d r,   R = (1 - d)/d w,
// with v the joint velocity along the limit at the start of the substep and w MuJoCo's
// dof_invweight0 (given, or (M^-1)_ii in the first substep's configuration).

#include <vector>

#include "sim/physics_world.h"
#include "sim/robot_row_constraint.h"
#include "sim/soft_constraint.h"

namespace nsr::sim {

class RobotModel;

// The soft limits of a set of joints of one robot.
class SoftJointLimitConstraint : public RobotRowConstraint, public PhysicsWorld::SubstepListener {
 public:
  // `joints` index RobotModel::joints() and must have limits; `robot` must outlive the constraint
  // (which listens to its world's substeps). Every joint gets `parameters` (solreflimit,
  // solimplimit). `inverse_weights`: MuJoCo's dof_invweight0 per joint, where known (a value
  // <= 0, or an empty vector, has it computed from the model in the first substep).
  SoftJointLimitConstraint(RobotModel& robot, std::vector<int> joints,
                           const SoftConstraintParameters& parameters,
                           std::vector<double> inverse_weights = {});
  ~SoftJointLimitConstraint() override;
  SoftJointLimitConstraint(const SoftJointLimitConstraint&) = delete;
  SoftJointLimitConstraint& operator=(const SoftJointLimitConstraint&) = delete;

  // ------------------------------------------------------------------ SubstepListener
  // Remembers the joints' velocities at the start of the substep.
  void before_substep(double dt_s) override;

  // ------------------------------------------------------------------ btMultiBodyConstraint
  void finalizeMultiDof() override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;

 private:
  RobotModel& robot_;
  std::vector<int> joints_;
  SoftConstraintParameters parameters_;
  std::vector<double> start_velocities_;  // per joint, at the start of the substep
  std::vector<double> inverse_weights_;   // per joint, MuJoCo's dof_invweight0 (0: not yet)
};

}  // namespace nsr::sim
