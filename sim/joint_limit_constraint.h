#pragma once
// Bullet's joint-limit constraint with a simulation-island id that works on a fixed base.

#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>

#include "sim/island_id.h"

namespace nsr::sim {

// btMultiBodyJointLimitConstraint takes its island id from the base collider first; the collider
// of a fixed base is static and has no island (-1), so Bullet's island solver never matched the
// constraint to the robot's island and the limit was not enforced. This reports the link's island.
class JointLimitConstraint : public btMultiBodyJointLimitConstraint {
 public:
  // Limits joint `link` of `body` to [lower, upper] (rad or m).
  JointLimitConstraint(btMultiBody* body, int link, btScalar lower, btScalar upper)
      : btMultiBodyJointLimitConstraint(body, link, lower, upper) {}
  int getIslandIdA() const override { return multibody_island_id(*m_bodyA, m_linkA); }
  int getIslandIdB() const override { return getIslandIdA(); }
};

}  // namespace nsr::sim
