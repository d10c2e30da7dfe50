#pragma once
// The base of the project's constraints that act within one robot (the weld, the soft joint
// limits, the joint drives): a Bullet multibody constraint whose body A and body B are both the
// robot (B's Jacobian stays all zero), solved in the robot's island.

#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

#include "sim/island_id.h"
#include "sim/robot_model.h"

namespace nsr::sim {

class RobotRowConstraint : public btMultiBodyConstraint {
 public:
  // The robot's island (Bullet's own choice, the fixed base's -1, would never be solved).
  int getIslandIdA() const override { return multibody_island_id(*m_bodyA, m_linkA); }
  int getIslandIdB() const override { return getIslandIdA(); }
  void debugDraw(class btIDebugDraw*) override {}

 protected:
  // `rows` rows on the robot, attached to Bullet link `link` (which only names the island).
  RobotRowConstraint(RobotModel& robot, int link, int rows, btTypedMultiBodyConstraintType type)
      : btMultiBodyConstraint(&robot.multibody(), &robot.multibody(), link, -1, rows, false, type) {
  }
};

}  // namespace nsr::sim
