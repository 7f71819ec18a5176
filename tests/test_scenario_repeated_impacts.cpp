// CF-IL-CIC under repeated impacts (`bruce push --pushes N --interval T --compensation`, the
// paper's pendulum experiment): the trigger-activated player in front of CF-CIC
// (scenario/compensated_cic.hpp) re-arms after each window, so every impact that comes after it
// re-armed gets its own window, started by the trigger within a few ticks of the push; one that
// comes while the window still plays (or in the holdoff) gets none. Closed-form expectations from
// the player's state machine (ilc/player.hpp): a window of N samples, then `holdoff` samples of
// silence, then re-armed on the first quiet sample; with N = 1500 and holdoff 500 the player is
// ready again 2.0 s (plus the trigger delay and a tick) after a push.
// The plant is the nominal one under the oracle (the player reads the truth's |c_dot_xy|); the
// compensation is a synthetic series (a small force against the push), not a trained export:
// what is tested is the re-arming, not the learning.
#include "bruce/scenario/compensated_cic.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/run.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace {

struct Windows {
  std::vector<double> starts;  ///< [s] after the first push
  bool fell = false;
};

Windows run(int pushes, double interval) {
  bruce::scenario::SimConfig cfg = bruce::scenario::loadSimConfig(bruce::test::standConfig());
  auto plant = bruce::scenario::makePlant(cfg);
  const bruce::model::Snapshot snap = bruce::scenario::settledSnapshot(*plant, cfg, 8.0);
  bruce::model::PushParams push = cfg.push;
  push.enabled = true;
  push.start = snap.t + 1.0;  // as bruce push: settle 8 s, take over 1 s before
  push.count = pushes;
  push.interval = interval;
  plant->setPush(push);
  const int n = 1500;
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(n, 3);
  u.col(0).head(300).setConstant(-0.5);  // [N] against the +x push, first 0.3 s
  bruce::ilc::TriggerRule rule;          // oracle default: 6 mm/s, 1 sample, holdoff 500
  bruce::scenario::CompensatedCic ctrl(bruce::control::CicOptions{}, u, rule, -3, 0.95);  // as bruce push
  bruce::model::Simulation sim(*plant, cfg.integrator, cfg.control_dt);
  sim.setController(&ctrl);
  bruce::model::Snapshot s = snap;
  s.controller_state.clear();
  sim.restore(s);
  Windows w;
  long seen = 0;
  const double t_end = push.start + (pushes - 1) * interval + 1.0;
  w.fell =
      !bruce::scenario::runUntilFall(sim, t_end, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
         if (ctrl.player().triggers() > seen) {
           seen = ctrl.player().triggers();
           w.starts.push_back(o.t - push.start);
         }
       }).empty();
  return w;
}

}  // namespace

// Pushes 2.1 s apart: the player is ready again before each (2.0 s + a few ticks), so every push
// gets a window, each started 1-10 ticks after its push (the push of 0.2 N s crosses 6 mm/s in a
// few ms; 10 ms bounds it with margin), and none before the first push (the settled robot moves
// at under 4 mm/s, RESULTS.md).
TEST(RepeatedImpacts, PlayerReArmsForEveryImpact) {
  const int pushes = 4;
  const double interval = 2.1;
  const Windows w = run(pushes, interval);
  EXPECT_FALSE(w.fell);
  ASSERT_EQ(w.starts.size(), static_cast<std::size_t>(pushes));
  for (int k = 0; k < pushes; ++k) {
    const double after = w.starts[static_cast<std::size_t>(k)] - k * interval;
    EXPECT_GT(after, 0.0) << "push " << k;
    EXPECT_LT(after, 0.010) << "push " << k;
  }
}

// Pushes 1.5 s apart: the second comes as the first window ends (1.5 s after the push), then the
// holdoff keeps the player silent for 0.5 s: no window starts between 1.5 s and 2.0 s, so the
// second push gets none. (When the player re-arms after that depends on how the robot moves then,
// so only the silent interval is asserted.)
TEST(RepeatedImpacts, ImpactDuringTheWindowGetsNone) {
  const Windows w = run(3, 1.5);
  EXPECT_FALSE(w.fell);
  ASSERT_GE(w.starts.size(), 1u);
  EXPECT_GT(w.starts[0], 0.0);
  EXPECT_LT(w.starts[0], 0.010);
  for (std::size_t k = 1; k < w.starts.size(); ++k) {
    EXPECT_FALSE(w.starts[k] >= 1.5 && w.starts[k] < 2.0) << "window " << k << " at " << w.starts[k] << " s";
  }
}
