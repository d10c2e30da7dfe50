#pragma once
// Broadphase filter of the world: Bullet's group/mask test plus explicit pairs that never collide
// (parent-child links, and the named pairs of a robot description).

#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>

#include <set>
#include <utility>

class btCollisionObject;

namespace nsr::sim {

// Decides which broadphase pairs reach the narrowphase.
class CollisionFilter : public btOverlapFilterCallback {
 public:
  // The pair (a, b) never collides (order does not matter).
  void exclude(const btCollisionObject* a, const btCollisionObject* b);
  // Drops every exclusion involving `object`.
  void forget(const btCollisionObject* object);
  // Whether the pair was excluded.
  bool is_excluded(const btCollisionObject* a, const btCollisionObject* b) const;
  // Bullet's callback: group/mask test, then the exclusions.
  bool needBroadphaseCollision(btBroadphaseProxy* proxy0, btBroadphaseProxy* proxy1) const override;

 private:
  std::set<std::pair<const void*, const void*>> excluded_;  // ordered (smaller, larger) pointers
};

}  // namespace nsr::sim
