#include "sim/scripted_policy.h"

#include <memory>
#include <stdexcept>

#include "sim/pick_and_place_policy.h"
#include "sim/push_policy.h"
#include "sim/reach_policy.h"

namespace nsr::sim {

std::unique_ptr<ScriptedPolicy> make_scripted_policy(FetchTaskKind kind) {
  switch (kind) {
    case FetchTaskKind::kReach:
      return std::make_unique<ReachPolicy>();
    case FetchTaskKind::kPush:
      return std::make_unique<PushPolicy>();
    case FetchTaskKind::kPickAndPlace:
      return std::make_unique<PickAndPlacePolicy>();
    case FetchTaskKind::kSlide:
      return std::make_unique<PushPolicy>(slide_push_params());
  }
  throw std::invalid_argument("make_scripted_policy: unknown task kind");
}

}  // namespace nsr::sim
