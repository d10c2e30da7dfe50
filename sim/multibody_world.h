#pragma once
// Bullet's multibody dynamics world without the multibodies' predicted poses, and with MuJoCo's
// free motion for the multibodies whose joint-space inertia the project forms.
//
// Before every substep btMultiBodyDynamicsWorld predicts where each multibody's links will be at
// its end (predictMultiBodyTransforms: a second pass of the position integration and of every
// link collider's pose), for continuous collision detection only: the predicted ("interpolation")
// poses of link colliders are read by time-of-impact queries, which the project's worlds never
// make (discrete dispatch, no CCD), and by nothing else. That pass was 2-3 % of a Fetch step.
// Rigid bodies keep their prediction (Bullet's predictive contacts read it).
//
// A multibody given to add_free_motion skips Bullet's articulated-body pass at the start of each
// substep (solveExternalForces: gravity, the joint torques and the velocity terms through
// Featherstone's algorithm, 13-19 % of a Fetch step): its MujocoJointInertia, which forms M for
// the solve anyway, advances its velocities by (M + A)^-1 (tau - c) itself (the recursive
// Newton-Euler bias; MuJoCo's free acceleration, with the armature). Only for a multibody none of
// whose rows reads the articulated-body pass's caches: only the robot's own rows
// (RobotRowConstraint) and MuJoCo's contacts on it (PhysicsWorld::add_free_motion checks).

#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <vector>

namespace nsr::sim {

class MujocoJointInertia;

class MultiBodyWorld : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;

  // The rigid bodies' prediction only (btDiscreteDynamicsWorld's).
  void predictUnconstraintMotion(btScalar timeStep) override;
  // Bullet's pass for the other multibodies, then each free motion's step.
  void solveExternalForces(btContactSolverInfo& solverInfo) override;

  // Steps the free motion of `inertia`'s multibody (not owned; in this world) by `inertia`.
  void add_free_motion(MujocoJointInertia* inertia);
  void remove_free_motion(const MujocoJointInertia* inertia);

 private:
  std::vector<MujocoJointInertia*> free_motions_;
  btAlignedObjectArray<btMultiBody*> all_multibodies_;  // scratch: m_multiBodies during the pass
};

}  // namespace nsr::sim
