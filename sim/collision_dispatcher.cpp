#include "sim/collision_dispatcher.h"

#include <BulletCollision/BroadphaseCollision/btCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>

#include "sim/mujoco_contact_solver.h"

namespace nsr::sim {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Two convex parts whose bounding spheres are this far apart are not measured by GJK: the
// spheres' gap is distance bound enough.
constexpr double kFarApart_m = 0.05;
// A pair found closer than its threshold is measured again only after this many substeps (its
// narrowphase runs meanwhile), so that a pair in touch does not pay for a distance every substep.
constexpr int kNearPairCooldownSubsteps = 8;

// The convex parts of a collider: each convex shape and its pose in the world (one for a convex
// shape, one per child of a compound of convex shapes); false for anything else.
template <typename Visit>
bool for_each_convex_part(const btCollisionObject& object, Visit&& visit) {
  const btCollisionShape* shape = object.getCollisionShape();
  const btTransform& X_WO = object.getWorldTransform();
  if (shape->isConvex()) {
    visit(*static_cast<const btConvexShape*>(shape), X_WO);
    return true;
  }
  if (!shape->isCompound()) return false;
  const auto& compound = *static_cast<const btCompoundShape*>(shape);
  for (int i = 0; i < compound.getNumChildShapes(); ++i)
    if (!compound.getChildShape(i)->isConvex()) return false;
  for (int i = 0; i < compound.getNumChildShapes(); ++i)
    visit(*static_cast<const btConvexShape*>(compound.getChildShape(i)),
          X_WO * compound.getChildTransform(i));
  return true;
}

// The largest contact-breaking threshold Bullet may give a manifold of a collider's pairs (its
// shape's and its parts', relative to their size as the dispatcher's default flag has it).
double largest_breaking_threshold(const btCollisionObject& object) {
  double threshold =
      object.getCollisionShape()->getContactBreakingThreshold(gContactBreakingThreshold);
  for_each_convex_part(object, [&](const btConvexShape& part, const btTransform&) {
    threshold =
        std::max(threshold, double(part.getContactBreakingThreshold(gContactBreakingThreshold)));
  });
  return threshold;
}

// GJK's distance between two convex shapes grown by their margins (Bullet's narrowphase measure),
// or -infinity where they overlap or GJK reports nothing.
double grown_distance(const btConvexShape& a, const btTransform& X_WA, const btConvexShape& b,
                      const btTransform& X_WB) {
  struct DistanceResult : btDiscreteCollisionDetectorInterface::Result {
    double distance = -kInfinity;
    void setShapeIdentifiersA(int, int) override {}
    void setShapeIdentifiersB(int, int) override {}
    void addContactPoint(const btVector3&, const btVector3&, btScalar depth) override {
      distance = depth;
    }
  };
  btVoronoiSimplexSolver simplex;
  btGjkPairDetector gjk(&a, &b, &simplex, nullptr);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = X_WA;
  input.m_transformB = X_WB;
  input.m_maximumDistanceSquared = BT_LARGE_FLOAT;
  DistanceResult result;
  gjk.getClosestPoints(input, result, nullptr);
  return result.distance > 0 ? result.distance : -kInfinity;
}

// A lower bound of the distance between two colliders (their shapes grown by their margins):
// the least over their convex parts' pairs of the parts' bounding-sphere gap where that is large,
// else of GJK's distance. -infinity where any two parts overlap or a shape is not convex.
double separation_lower_bound(const btCollisionObject& a, const btCollisionObject& b) {
  double separation = kInfinity;
  bool convex = for_each_convex_part(a, [&](const btConvexShape& part_a, const btTransform& X_WA) {
    if (separation == -kInfinity) return;
    btVector3 center_a;
    btScalar radius_a;
    part_a.getBoundingSphere(center_a, radius_a);
    const btVector3 p_WA = X_WA * center_a;
    const bool convex_b =
        for_each_convex_part(b, [&](const btConvexShape& part_b, const btTransform& X_WB) {
          if (separation == -kInfinity) return;
          btVector3 center_b;
          btScalar radius_b;
          part_b.getBoundingSphere(center_b, radius_b);
          const double sphere_gap = (X_WB * center_b - p_WA).length() - radius_a - radius_b;
          const double distance =
              sphere_gap > kFarApart_m ? sphere_gap : grown_distance(part_a, X_WA, part_b, X_WB);
          separation = std::min(separation, distance);
        });
    if (!convex_b) separation = -kInfinity;
  });
  return convex ? separation : -kInfinity;
}

// The farthest any point of a collider's shape has moved from pose X0 to X: the origin's
// displacement plus |(R - R0) r| <= |R - R0|_F |r| for the points r of the shape, |r| at most its
// angular motion disc.
double largest_displacement(const btCollisionObject& object, const btTransform& X0,
                            double angular_motion_disc) {
  const btTransform& X = object.getWorldTransform();
  double rotation_change2 = 0.0;
  for (int i = 0; i < 3; ++i) rotation_change2 += (X.getBasis()[i] - X0.getBasis()[i]).length2();
  return (X.getOrigin() - X0.getOrigin()).length() +
         std::sqrt(rotation_change2) * angular_motion_disc;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// A pair's algorithm: Bullet's, run only while the pair may be in touch
// ---------------------------------------------------------------------------------------------

class CollisionDispatcher::ApartPairAlgorithm : public btCollisionAlgorithm {
 public:
  // Wraps Bullet's algorithm `inner` of the pair (owned: destroyed with this).
  ApartPairAlgorithm(CollisionDispatcher& dispatcher, btCollisionAlgorithm* inner)
      : btCollisionAlgorithm(btCollisionAlgorithmConstructionInfo(&dispatcher, 0)),
        dispatcher_(dispatcher),
        inner_(inner) {}
  ~ApartPairAlgorithm() override {
    inner_->~btCollisionAlgorithm();
    m_dispatcher->freeCollisionAlgorithm(inner_);
  }

  void processCollision(const btCollisionObjectWrapper* wrap_a,
                        const btCollisionObjectWrapper* wrap_b, const btDispatcherInfo& info,
                        btManifoldResult* result) override {
    const btCollisionObject& a = *wrap_a->getCollisionObject();
    const btCollisionObject& b = *wrap_b->getCollisionObject();
    if (apart_ && dispatcher_.skip_apart_pairs_ &&
        largest_displacement(a, X0_a_, disc_a_) + largest_displacement(b, X0_b_, disc_b_) <
            horizon_m_) {
      ++dispatcher_.skipped_;
      return;  // still apart: Bullet's narrowphase would add nothing
    }
    ++dispatcher_.processed_;
    apart_ = false;
    inner_->processCollision(wrap_a, wrap_b, info, result);
    if (!dispatcher_.skip_apart_pairs_) return;
    if (cooldown_ > 0) {
      --cooldown_;
      return;
    }
    // Only a pair with empty manifolds may be skipped (a skip keeps them as they are).
    manifolds_.resize(0);
    inner_->getAllContactManifolds(manifolds_);
    for (int i = 0; i < manifolds_.size(); ++i)
      if (manifolds_[i]->getNumContacts() > 0) return;
    // Apart by d: skip until the two have moved d less the largest threshold at which Bullet
    // would add a point (with a margin for GJK's tolerance).
    const double threshold = std::min(largest_breaking_threshold(a), largest_breaking_threshold(b));
    const double d = separation_lower_bound(a, b);
    horizon_m_ = d - threshold - 1e-4 - 0.01 * std::max(d, 0.0);
    if (!(horizon_m_ > 0)) {
      cooldown_ = kNearPairCooldownSubsteps;
      return;
    }
    apart_ = true;
    X0_a_ = a.getWorldTransform();
    X0_b_ = b.getWorldTransform();
    // (Bullet computes a shape's disc from its bounding box each time it is asked.)
    disc_a_ = a.getCollisionShape()->getAngularMotionDisc();
    disc_b_ = b.getCollisionShape()->getAngularMotionDisc();
  }

  btScalar calculateTimeOfImpact(btCollisionObject* a, btCollisionObject* b,
                                 const btDispatcherInfo& info, btManifoldResult* result) override {
    return inner_->calculateTimeOfImpact(a, b, info, result);
  }

  void getAllContactManifolds(btManifoldArray& manifolds) override {
    inner_->getAllContactManifolds(manifolds);
  }

 private:
  CollisionDispatcher& dispatcher_;
  btCollisionAlgorithm* inner_;
  bool apart_ = false;       // skipping, while the two stay within horizon_m_ of X0_a_/X0_b_
  double horizon_m_ = 0.0;   // how far they may move in all before they may touch
  int cooldown_ = 0;         // substeps before the next measurement of a near pair
  btTransform X0_a_, X0_b_;  // the two colliders' poses when the distance was measured
  double disc_a_ = 0.0;      // and their shapes' angular motion discs (bounding radii)
  double disc_b_ = 0.0;
  btManifoldArray manifolds_;  // scratch
};

// ---------------------------------------------------------------------------------------------
// The algorithm of a pair whose contacts the solver makes itself: one empty manifold
// ---------------------------------------------------------------------------------------------

class CollisionDispatcher::OwnContactsPairAlgorithm : public btCollisionAlgorithm {
 public:
  OwnContactsPairAlgorithm(CollisionDispatcher& dispatcher, const btCollisionObject* a,
                           const btCollisionObject* b)
      : btCollisionAlgorithm(btCollisionAlgorithmConstructionInfo(&dispatcher, 0)),
        manifold_(dispatcher.getNewManifold(a, b)) {}
  ~OwnContactsPairAlgorithm() override { m_dispatcher->releaseManifold(manifold_); }

  // The solver makes the pair's contacts (MujocoContactSolver::add_plane_mesh_contacts,
  // add_convex_contacts).
  void processCollision(const btCollisionObjectWrapper*, const btCollisionObjectWrapper*,
                        const btDispatcherInfo&, btManifoldResult*) override {}
  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return 1.0;
  }
  void getAllContactManifolds(btManifoldArray& manifolds) override {
    manifolds.push_back(manifold_);
  }

 private:
  btPersistentManifold* manifold_;
};

// ---------------------------------------------------------------------------------------------
// The dispatcher
// ---------------------------------------------------------------------------------------------

CollisionDispatcher::CollisionDispatcher(btCollisionConfiguration* configuration)
    : btCollisionDispatcher(configuration) {
  setNearCallback(&CollisionDispatcher::near_callback);
}

void CollisionDispatcher::near_callback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher,
                                        const btDispatcherInfo& info) {
  auto& self = static_cast<CollisionDispatcher&>(dispatcher);
  auto* a = static_cast<btCollisionObject*>(pair.m_pProxy0->m_clientObject);
  auto* b = static_cast<btCollisionObject*>(pair.m_pProxy1->m_clientObject);
  if (!self.needsCollision(a, b)) return;
  btCollisionObjectWrapper wrap_a(nullptr, a->getCollisionShape(), a, a->getWorldTransform(), -1,
                                  -1);
  btCollisionObjectWrapper wrap_b(nullptr, b->getCollisionShape(), b, b->getWorldTransform(), -1,
                                  -1);
  // The pair's algorithm stays with the pair; Bullet destroys it with the pair and frees its
  // memory with freeCollisionAlgorithm, which takes what is not from its pool for
  // btAlignedAlloc's (the pool's blocks are sized for Bullet's own algorithms and its allocate
  // does not check the size in a release build).
  if (pair.m_algorithm == nullptr) {
    if (self.solver_ != nullptr && self.solver_->makes_own_contacts(a, b)) {
      void* memory = btAlignedAlloc(sizeof(OwnContactsPairAlgorithm), 16);
      pair.m_algorithm = new (memory) OwnContactsPairAlgorithm(self, a, b);
    } else if (btCollisionAlgorithm* inner =
                   self.findAlgorithm(&wrap_a, &wrap_b, nullptr, BT_CONTACT_POINT_ALGORITHMS)) {
      void* memory = btAlignedAlloc(sizeof(ApartPairAlgorithm), 16);
      pair.m_algorithm = new (memory) ApartPairAlgorithm(self, inner);
    }
  }
  if (pair.m_algorithm == nullptr) return;
  btManifoldResult result(&wrap_a, &wrap_b);
  if (info.m_dispatchFunc == btDispatcherInfo::DISPATCH_DISCRETE) {
    pair.m_algorithm->processCollision(&wrap_a, &wrap_b, info, &result);
  } else {
    const btScalar toi = pair.m_algorithm->calculateTimeOfImpact(a, b, info, &result);
    if (info.m_timeOfImpact > toi) info.m_timeOfImpact = toi;
  }
}

}  // namespace nsr::sim
