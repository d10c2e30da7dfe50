#pragma once
// The narrowphase of the project's worlds: Bullet's dispatcher with two savings that leave every
// contact as it was.
//
// - A MuJoCo plane (the floor) against a convex mesh or a compound of them (the robot's base):
//   MujocoContactSolver makes MuJoCo's plane-mesh contacts of such a pair itself, so Bullet's
//   narrowphase of it is not run; the pair only keeps an empty manifold, which brings it to the
//   solver.
// - A pair that is apart (most of the robot's self-collision pairs, the arm above the table): its
//   distance d is measured once (GJK over the two colliders' convex parts), and until the two
//   colliders have moved by more than d less Bullet's contact-breaking threshold (any point of
//   either shape: |dp| + |R - R0|_F x its angular motion disc), Bullet's narrowphase could add no
//   point to the pair's manifolds, which are empty: it is not run. A pair that comes within the
//   threshold runs Bullet's narrowphase as before.
// In the Fetch tasks 85-98 % of the narrowphase calls are skipped (a Reach step takes 27 % less
// time); the results are the same bit for bit (tests/sim/collision_dispatcher_test).

#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>

namespace nsr::sim {

class MujocoContactSolver;

class CollisionDispatcher : public btCollisionDispatcher {
 public:
  explicit CollisionDispatcher(btCollisionConfiguration* configuration);

  // The solver whose contact bodies say which pairs it makes the contacts of itself (MuJoCo's
  // plane-mesh and convex pairs; not owned; until it is set, every pair is Bullet's).
  void set_contact_solver(const MujocoContactSolver* solver) { solver_ = solver; }

  // ------------------------------------------------------------------ counts, for tests
  // Narrowphase calls of apart pairs that were skipped, and that ran (since construction).
  long skipped_pair_count() const { return skipped_; }
  long processed_pair_count() const { return processed_; }
  // Turns the skipping of apart pairs off (on by default), to compare against Bullet's own.
  void set_skip_apart_pairs(bool skip) { skip_apart_pairs_ = skip; }

 private:
  class ApartPairAlgorithm;
  class OwnContactsPairAlgorithm;

  // Bullet's defaultNearCallback with the pair's algorithm wrapped (see above).
  static void near_callback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher,
                            const btDispatcherInfo& info);

  const MujocoContactSolver* solver_ = nullptr;
  bool skip_apart_pairs_ = true;
  long skipped_ = 0;
  long processed_ = 0;
};

}  // namespace nsr::sim
