#include "sim/free_body_damping.h"

#include <BulletDynamics/Dynamics/btRigidBody.h>

#include "sim/mujoco_contact_solver.h"

namespace nsr::sim {

FreeBodyDamping::FreeBodyDamping(PhysicsWorld& world, btRigidBody& body, double damping)
    : world_(world), body_(body), damping_(damping) {
  world_.add_substep_listener(this);
  world_.contact_solver().set_free_body_damping(&body_, damping_);
}

FreeBodyDamping::~FreeBodyDamping() {
  world_.contact_solver().forget_free_body_damping(&body_);
  world_.remove_substep_listener(this);
}

void FreeBodyDamping::before_substep(double /*dt_s*/) {
  if (body_.getInvMass() <= 0 || damping_ <= 0) return;
  // The same coefficient on every dof: -b w about the principal axes is -b w in world.
  body_.applyCentralForce(-damping_ * body_.getLinearVelocity());
  body_.applyTorque(-damping_ * body_.getAngularVelocity());
}

}  // namespace nsr::sim
