#pragma once
// Explicit joint damping and springs, applied as joint torques before every substep.
//
// Explicit damping c*qdot is stable while c*dt/I < 2 (I: the joint's effective inertia). The
// arm joints carry MuJoCo's armature (>= 1 kg m^2, see UrdfLoadOptions::joint_armature), so
// their damping of 50 gives c*dt/I <= 0.1 and is applied explicitly, which costs no solver rows.
// Joints with little inertia (the fingers) use the implicit JointSpringDamperConstraint instead.

#include <vector>

#include "sim/joint_spring_damper_constraint.h"
#include "sim/physics_world.h"

namespace nsr::sim {

class RobotModel;

// Torques tau = kp (q* - q) - kd qdot on a set of joints, every substep.
class JointDampingForces : public PhysicsWorld::SubstepListener {
 public:
  // Registers with the robot's world; `robot` must outlive this object.
  JointDampingForces(RobotModel& robot, std::vector<JointDrive> drives);
  ~JointDampingForces() override;
  JointDampingForces(const JointDampingForces&) = delete;
  JointDampingForces& operator=(const JointDampingForces&) = delete;

  // Adds the torques for the coming substep.
  void before_substep(double dt_s) override;

 private:
  RobotModel& robot_;
  std::vector<JointDrive> drives_;
};

}  // namespace nsr::sim
