#include "sim/collision_filter.h"

#include <BulletCollision/CollisionDispatch/btCollisionObject.h>

#include <iterator>

namespace nsr::sim {
namespace {

std::pair<const void*, const void*> ordered(const void* a, const void* b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

}  // namespace

void CollisionFilter::exclude(const btCollisionObject* a, const btCollisionObject* b) {
  excluded_.insert(ordered(a, b));
}

void CollisionFilter::forget(const btCollisionObject* object) {
  for (auto it = excluded_.begin(); it != excluded_.end();)
    it = (it->first == object || it->second == object) ? excluded_.erase(it) : std::next(it);
}

bool CollisionFilter::is_excluded(const btCollisionObject* a, const btCollisionObject* b) const {
  return !excluded_.empty() && excluded_.count(ordered(a, b)) > 0;
}

bool CollisionFilter::needBroadphaseCollision(btBroadphaseProxy* proxy0,
                                              btBroadphaseProxy* proxy1) const {
  const bool groups_match = (proxy0->m_collisionFilterGroup & proxy1->m_collisionFilterMask) != 0 &&
                            (proxy1->m_collisionFilterGroup & proxy0->m_collisionFilterMask) != 0;
  if (!groups_match) return false;
  return !is_excluded(static_cast<const btCollisionObject*>(proxy0->m_clientObject),
                      static_cast<const btCollisionObject*>(proxy1->m_clientObject));
}

}  // namespace nsr::sim
