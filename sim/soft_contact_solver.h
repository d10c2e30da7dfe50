#pragma once
// Bullet's multibody solver with MuJoCo's soft contacts for the robot.
//
// MuJoCo's contacts are soft constraints: a penetration is pushed out with the reference
// acceleration a_ref = -b v - k d r and every contact row (normal and friction) has the
// regulariser R = (1 - d) / d * A, so a pressed contact yields a little and a stuck one creeps.
// That creep matters to the benchmark: in Push and Slide the setup drives the fingers into the
// table far from their target and they slide there; with Bullet's hard, perfectly sticking
// friction they stay where they first touched. This solver re-poses the rows of every contact
// that involves a multibody (the robot) as MuJoCo's soft rows; contacts between rigid bodies
// (object and table) stay Bullet's.

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>

#include "sim/soft_constraint.h"

namespace nsr::sim {

// The multibody constraint solver, with soft robot contacts.
class SoftContactSolver : public btMultiBodyConstraintSolver {
 public:
  // `parameters`: solref/solimp of the robot's contacts (MuJoCo mixes the robot's (0.01, 1;
  // 0.99, 0.99, 0.01) with the defaults (0.02, 1; 0.9, 0.95, 0.001) into (0.015, 1; 0.945,
  // 0.97, 0.0055)).
  explicit SoftContactSolver(const SoftConstraintParameters& parameters)
      : parameters_(parameters) {}

 protected:
  // Bullet's conversion, then the robot's contact rows made soft.
  void convertContacts(btPersistentManifold** manifolds, int manifold_count,
                       const btContactSolverInfo& info) override;

 private:
  SoftConstraintParameters parameters_;
};

}  // namespace nsr::sim
