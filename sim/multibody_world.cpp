#include "sim/multibody_world.h"

namespace nsr::sim {

void MultiBodyWorld::predictUnconstraintMotion(btScalar timeStep) {
  btDiscreteDynamicsWorld::predictUnconstraintMotion(timeStep);
}

}  // namespace nsr::sim
