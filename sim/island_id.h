#pragma once
// The simulation-island id of a multibody link, which Bullet's solver needs from constraints.

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

namespace nsr::sim {

// Island tag of the collider of `link` (or of the first link or the base that has one).
inline int multibody_island_id(const btMultiBody& body, int link) {
  if (link >= 0 && body.getLink(link).m_collider != nullptr)
    return body.getLink(link).m_collider->getIslandTag();
  for (int i = 0; i < body.getNumLinks(); ++i)
    if (body.getLink(i).m_collider != nullptr) return body.getLink(i).m_collider->getIslandTag();
  if (body.getBaseCollider() != nullptr) return body.getBaseCollider()->getIslandTag();
  return -1;
}

}  // namespace nsr::sim
