#include "bruce/scenario/trigger.hpp"

namespace bruce::scenario {

ilc::TriggerRule defaultTrigger(bool robot_sensing) {
  ilc::TriggerRule t;
  if (robot_sensing) {
    t.threshold = 0.015;
    t.debounce = 2;
  }
  return t;
}

}  // namespace bruce::scenario
