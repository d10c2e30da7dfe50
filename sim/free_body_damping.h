#pragma once
// MuJoCo's damping of a free joint (the object's "damping 0.01"), integrated implicitly as
// MuJoCo's Euler integrator does.
//
// The damping is small for translation (b/m = 0.005 /s for the 2 kg object) but not for rotation:
// b/I is 12 /s for the cube and 17 /s for the puck, so a spinning or rocking object loses 2-3 %
// of its angular velocity per substep. MuJoCo's Euler step: the damping force -b v is a passive
// force of the substep, seen by the constraint solve as gravity is (its free velocity
// v + dt M^-1 (f_gravity - b v); its reference accelerations from the undamped v); the
// substep's whole velocity change, damping, gravity and contacts, then goes through M + dt b,
// not M (MujocoContactSolver::set_free_body_damping).

#include "sim/physics_world.h"

class btRigidBody;

namespace nsr::sim {

// Damps one free rigid body in every substep, with the same coefficient on its six dofs (N s/m
// for translation, N m s/rad for rotation about its principal axes).
class FreeBodyDamping : public PhysicsWorld::SubstepListener {
 public:
  // `body` must belong to `world`; both must outlive this listener, which registers itself.
  FreeBodyDamping(PhysicsWorld& world, btRigidBody& body, double damping);
  ~FreeBodyDamping() override;
  FreeBodyDamping(const FreeBodyDamping&) = delete;
  FreeBodyDamping& operator=(const FreeBodyDamping&) = delete;

  // Applies the damping force -b v and torque -b w for the substep (Bullet clears them after it).
  void before_substep(double dt_s) override;

 private:
  PhysicsWorld& world_;
  btRigidBody& body_;
  double damping_;
};

}  // namespace nsr::sim
