#include "sim/joint_damping_forces.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <stdexcept>

#include "sim/robot_model.h"

namespace nsr::sim {

JointDampingForces::JointDampingForces(RobotModel& robot, std::vector<JointDrive> drives)
    : robot_(robot), drives_(std::move(drives)) {
  for (const JointDrive& drive : drives_)
    if (drive.stiffness < 0 || drive.damping < 0)
      throw std::invalid_argument("joint damping '" + robot_.joints().at(drive.joint).name +
                                  "': negative stiffness or damping");
  robot_.world().add_substep_listener(this);
}

JointDampingForces::~JointDampingForces() { robot_.world().remove_substep_listener(this); }

void JointDampingForces::before_substep(double) {
  btMultiBody& body = robot_.multibody();
  for (const JointDrive& drive : drives_) {
    const int link = robot_.joints()[drive.joint].bullet_link;
    const double q = body.getJointPos(link);
    const double qdot = body.getJointVel(link);
    body.addJointTorque(link, drive.stiffness * (drive.target_position - q) - drive.damping * qdot);
  }
}

}  // namespace nsr::sim
