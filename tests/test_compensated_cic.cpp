// CF-IL-CIC as `bruce push --compensation` runs it (scenario/compensated_cic.hpp): the player in
// front of CF-CIC must leave CF-CIC as it is. With a series of zeros the composite is CF-CIC, so
// it must ask the simulation for what CF-CIC asks (the observation's dynamics: CF-CIC's link-bias
// rows) and give CF-CIC's torques bit for bit over a stretch of standing that includes the
// hand-over transient and a push. The reference is a bare CicController in the same loop, code
// the composite does not share. Before the composite forwarded needsDynamics(), its CF-CIC ran
// the bare (14) without the legs' gravity (docs/cic.md): a hand-over transient five times
// larger and a CoM that settles elsewhere, the drift RESULTS.md reports for the repeated impacts.
#include "bruce/control/cic.hpp"
#include "bruce/scenario/compensated_cic.hpp"
#include "fixtures.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace {

/// CoM x per tick over `duration` [s] from the PD-settled hand-over state, under `ctrl`, with
/// the configured push 0.3 s after the hand-over.
std::vector<double> comTrace(bruce::Controller& ctrl, double duration) {
  bruce::test::StandingRobot r(true);
  const bruce::model::Snapshot snap = r.settleUnderPd(1.0);
  bruce::model::PushParams push = r.cfg.push;
  push.enabled = true;
  push.start = snap.t + 0.3;
  push.count = 1;
  r.plant->setPush(push);
  bruce::model::Simulation sim(*r.plant, r.cfg.integrator, r.cfg.control_dt);
  sim.setController(&ctrl);
  bruce::model::Snapshot s = snap;
  s.controller_state.clear();  // as bruce push: the controller starts fresh at the hand-over
  sim.restore(s);
  std::vector<double> x;
  while (sim.time() < snap.t + duration - 1e-9) {
    sim.step();
    x.push_back(sim.observation().com_W.x());
  }
  return x;
}

}  // namespace

TEST(CompensatedCic, AsksForTheDynamicsCfCicNeeds) {
  const bruce::control::CicOptions with_bias;  // compensate_link_bias: the default
  bruce::control::CicOptions bare;
  bare.compensate_link_bias = false;
  const Eigen::MatrixXd u = Eigen::MatrixXd::Zero(10, 3);
  const bruce::ilc::TriggerRule rule;
  EXPECT_TRUE(bruce::scenario::CompensatedCic(with_bias, u, rule, 0).needsDynamics());
  EXPECT_FALSE(bruce::scenario::CompensatedCic(bare, u, rule, 0).needsDynamics());
}

// 0.6 s: the hand-over transient's first half (its CoM-rate peak is at about 0.3 s) and 0.3 s
// after a 0.2 N s push; the player (armed from the start) fires on the transient or the push and
// plays its zeros.
TEST(CompensatedCic, ZeroSeriesIsCfCicBitForBit) {
  bruce::control::CicController cic;
  const std::vector<double> ref = comTrace(cic, 0.6);
  bruce::scenario::CompensatedCic ilc(bruce::control::CicOptions{}, Eigen::MatrixXd::Zero(1500, 3),
                                      bruce::ilc::TriggerRule{}, -2);
  const std::vector<double> got = comTrace(ilc, 0.6);
  ASSERT_EQ(got.size(), ref.size());
  ASSERT_GT(ilc.player().triggers(), 0) << "the push must start a window (the test plays it)";
  for (std::size_t k = 0; k < ref.size(); ++k) ASSERT_EQ(got[k], ref[k]) << "tick " << k;
}
