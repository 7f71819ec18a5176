// The ILC player's default trigger under robot sensing (scenario/trigger.hpp) on the closed loop:
// the robot standing under CF-CIC with the sensor model, the estimator and the actuator model in
// the loop, the player fed the estimate's CoM rate as on the robot. Both sides of the rule's claim:
// it stays silent on the estimate's noise while the robot stands, and it fires early in the push
// (the window the trainer learned starts at the push; every sample the trigger comes later is a
// sample of it lost). The hand-over is the ILC trainer's (ilc/trial_spec.hpp): settled under the
// oracle PD, CF-CIC for `warmup`, then the trial; the robot is still swaying at about 10 mm/s
// (truth and estimate alike) right after it, which is what the threshold must clear.
#include "bruce/ilc/player.hpp"
#include "bruce/ilc/trial_spec.hpp"
#include "bruce/scenario/controllers.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/trigger.hpp"
#include "fixtures.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <memory>
#include <string>

using namespace bruce;

namespace {

// The trainer's settled state (the oracle PD, TrialSpec::settle), the same for every seed.
const model::Snapshot& settledUnderPd() {
  static const model::Snapshot snap = [] {
    test::StandingRobot robot{true};
    scenario::clearPush(*robot.plant);
    return robot.settleUnderPd(ilc::TrialSpec{}.settle);
  }();
  return snap;
}

// The robot of the default run under CF-CIC with robot sensing (seed `seed`), taking over from the
// settled PD as the trainer does and running TrialSpec::warmup.
struct SensedCic : test::SensedStandingRobot {
  explicit SensedCic(unsigned long seed) : SensedStandingRobot(seed) {
    takeOver("cic", settledUnderPd(), ilc::TrialSpec{}.warmup);
  }
  // Runs `seconds` feeding each tick's estimated trigger quantity to every player given.
  void run(double seconds, std::initializer_list<ilc::CompensationPlayer*> players) {
    const scenario::RobotSensingController* loop = sensed->robot();
    robot.sim->runUntil(robot.sim->time() + seconds, [&](const Observation&, const Eigen::VectorXd&) {
      const double q = ilc::CompensationPlayer::triggerQuantity(loop->estimate());
      for (ilc::CompensationPlayer* p : players) p->step(q);
    });
  }
};

ilc::CompensationPlayer playerWith(const ilc::TriggerRule& rule) {
  return ilc::CompensationPlayer(Eigen::MatrixXd::Ones(50, 3), rule, 0);
}

}  // namespace

TEST(RobotTrigger, DefaultsDifferOnlyUnderRobotSensing) {
  const ilc::TriggerRule o = scenario::defaultTrigger(false), r = scenario::defaultTrigger(true);
  const ilc::TriggerRule d;
  EXPECT_EQ(o.threshold, d.threshold);
  EXPECT_EQ(o.debounce, d.debounce);
  EXPECT_GT(r.threshold, o.threshold);
  EXPECT_GE(r.debounce, 2);
  EXPECT_EQ(r.holdoff, d.holdoff);
  EXPECT_EQ(r.rearm_quiet, d.rearm_quiet);
}

// Three seeds, 1 s standing each after the hand-over (twice the longest wait before a random-time
// push of `bruce evaluate`, 0.55 s): the robot rule never fires. Then the default push (0.2 N s,
// 8 ms): it fires within the push, at most 8 samples after the first tick that sees it
// (docs/sensing.md measured 5-6), so the compensation starts while the push still acts.
TEST(RobotTrigger, SilentStandingAndFiresWithinThePush) {
  const ilc::TriggerRule rule = scenario::defaultTrigger(true);
  for (unsigned long seed : {1ul, 2ul, 3ul}) {
    SensedCic s(seed);
    ilc::CompensationPlayer player = playerWith(rule);
    s.run(1.0, {&player});
    EXPECT_EQ(player.triggers(), 0) << "seed " << seed << ": fired standing at step "
                                    << player.lastTriggerTick();
    EXPECT_EQ(player.state(), ilc::CompensationPlayer::State::Armed) << "seed " << seed;

    model::PushParams push = s.robot.cfg.push;
    push.enabled = true;
    push.count = 1;
    push.start = s.robot.sim->time() + 0.0105;  // mid-tick: the push begins inside a step
    s.robot.plant->setPush(push);
    s.robot.sim->restartIntegrator();
    // step() indices count from 0: the tick 11 ms from here (the first whose observation sees the
    // push acting) is step index ticks() + 10.
    const long k0 = player.ticks() + 10;
    s.run(0.3, {&player});
    ASSERT_EQ(player.triggers(), 1) << "seed " << seed;
    const long delay = player.lastTriggerTick() - k0;
    EXPECT_GE(delay, 0) << "seed " << seed << ": fired before the push";
    EXPECT_LE(delay, 8) << "seed " << seed << ": fired " << delay << " samples after the push began";
    std::cout << "seed " << seed << ": trigger " << delay << " samples after the push began\n";
  }
}
