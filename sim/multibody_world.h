#pragma once
// Bullet's multibody dynamics world without the multibodies' predicted poses.
//
// Before every substep btMultiBodyDynamicsWorld predicts where each multibody's links will be at
// its end (predictMultiBodyTransforms: a second pass of the position integration and of every
// link collider's pose), for continuous collision detection only: the predicted ("interpolation")
// poses of link colliders are read by time-of-impact queries, which the project's worlds never
// make (discrete dispatch, no CCD), and by nothing else. That pass was 2-3 % of a Fetch step.
// Rigid bodies keep their prediction (Bullet's predictive contacts read it).

#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

namespace nsr::sim {

class MultiBodyWorld : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;

  // The rigid bodies' prediction only (btDiscreteDynamicsWorld's).
  void predictUnconstraintMotion(btScalar timeStep) override;
};

}  // namespace nsr::sim
