#pragma once
// The ILC player's default trigger rule for a run's sensing (docs/sensing.md, "The ILC trigger
// under robot sensing"; the rule itself: ilc/player.hpp).
//   oracle sensing: ilc::TriggerRule's defaults, |c_dot_xy| > 6 mm/s for one sample, on the
//                   simulator's exact CoM rate;
//   robot sensing:  |c_dot_xy| > 15 mm/s for two samples, on the state estimator's CoM rate. The
//                   threshold clears the estimate's noise peaks standing (about 10 mm/s over half a
//                   second) with a margin of 1.5; the default push (0.2 N s in 8 ms on 4.45 kg,
//                   about 45 mm/s at its end) crosses it within a few samples; the second sample
//                   rejects a one-sample spike. tests/test_robot_trigger.cpp checks both sides on
//                   the closed loop.
// `bruce train` and `bruce pipeline` export this rule unless --trigger-threshold / --debounce
// override it.
#include "bruce/ilc/player.hpp"

namespace bruce::scenario {

ilc::TriggerRule defaultTrigger(bool robot_sensing);

}  // namespace bruce::scenario
