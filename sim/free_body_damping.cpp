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

void FreeBodyDamping::before_substep(double dt_s) {
  if (body_.getInvMass() <= 0 || damping_ <= 0) return;
  // Translation: M = m on each world axis.
  const btScalar mass = 1.0 / body_.getInvMass();
  body_.setLinearVelocity(body_.getLinearVelocity() * (mass / (mass + dt_s * damping_)));
  // Rotation: M = I_i about each principal axis (the body frame's axes).
  const btMatrix3x3& R_WB = body_.getWorldTransform().getBasis();
  btVector3 w_B = R_WB.transpose() * body_.getAngularVelocity();
  const btVector3& inverse_inertia = body_.getInvInertiaDiagLocal();
  for (int i = 0; i < 3; ++i) {
    if (inverse_inertia[i] <= 0) continue;
    const btScalar inertia = 1.0 / inverse_inertia[i];
    w_B[i] *= inertia / (inertia + dt_s * damping_);
  }
  body_.setAngularVelocity(R_WB * w_B);
}

}  // namespace nsr::sim
