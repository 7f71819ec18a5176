// bruce evaluate's trials in parallel (ilc::evaluatePushes on Trainer::trialsWith): every push
// evaluation, with its three trials (baseline, time-indexed, triggered with a stateful player and
// seeded trigger noise), must be bit for bit the one the serial path gives (one trial after
// another on the main rig, evaluatePush per push), whatever the thread count, under both sensing
// modes.
#include "bruce/ilc/evaluate.hpp"
#include "bruce/ilc/trainer.hpp"
#include "bruce/scenario/config.hpp"
#include "ilc_fixtures.hpp"
#include "test_support.hpp"
#include "trial_record_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace bruce;
using bruce::test::expectSameRecord;

namespace {

ilc::TrainerOptions shortOptions(int threads) {
  ilc::TrainerOptions o;
  o.trial = test::shortTrial();
  o.iterations = 0;
  o.estimate = false;
  o.threads = threads;
  return o;
}

/// A compensation that acts (a smooth f_x pulse) and a trigger that fires on the push.
ilc::CompensationExport exportFor(int N) {
  ilc::CompensationExport c;
  c.u = Eigen::MatrixXd::Zero(N, 3);
  for (int k = 0; k < N; ++k) c.u(k, 0) = -3.0 * std::sin(M_PI * k / N) * std::sin(M_PI * k / N);
  c.trigger.threshold = 0.006;
  c.trigger.debounce = 1;
  c.window_start_relative_to_trigger = -2e-3;
  return c;
}

void expectSameEvaluation(const ilc::PushEvaluation& a, const ilc::PushEvaluation& b,
                          const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.push_delay, b.push_delay);
  EXPECT_EQ(a.improvement_time, b.improvement_time);
  EXPECT_EQ(a.improvement_triggered, b.improvement_triggered);
  EXPECT_EQ(a.baseline.com_peak, b.baseline.com_peak);
  // NaN (not settled within the short tail) on both sides is the same result.
  EXPECT_TRUE(a.baseline.settling == b.baseline.settling ||
              (std::isnan(a.baseline.settling) && std::isnan(b.baseline.settling)));
  EXPECT_EQ(a.time_indexed.com_peak, b.time_indexed.com_peak);
  EXPECT_EQ(a.triggered.com_peak, b.triggered.com_peak);
  EXPECT_EQ(a.quiet_max, b.quiet_max);
  EXPECT_EQ(a.fired, b.fired);
  EXPECT_EQ(a.trigger_sample, b.trigger_sample);
  EXPECT_EQ(a.triggers, b.triggers);
  expectSameRecord(a.baseline_trial, b.baseline_trial, "baseline");
  expectSameRecord(a.time_trial, b.time_trial, "time-indexed");
  expectSameRecord(a.triggered_trial, b.triggered_trial, "triggered");
}

}  // namespace

TEST(IlcEvaluateParallel, PushEvaluationsAreBitIdenticalToSerial) {
  for (const char* sensing : {"oracle", "robot"}) {
    scenario::SimConfig cfg =
        scenario::loadSimConfig(std::string(BRUCE_SOURCE_DIR) + "/data/configs/stand_push.yaml");
    cfg.sensing.mode = sensing;
    ilc::Trainer serial(cfg, shortOptions(1)), parallel(cfg, shortOptions(3));
    const ilc::CompensationExport c = exportFor(serial.windowSamples());
    // The pushes of an evaluation: at the training's time, and two at other times (one off the
    // tick grid) with trigger noise from their own seeds.
    const std::vector<ilc::PushRequest> pushes{
        {serial.prePush(), {}}, {0.1234, ilc::TriggerNoise{0.002, 11}}, {0.05, ilc::TriggerNoise{0.004, 12}}};
    const std::vector<ilc::PushEvaluation> s = ilc::evaluatePushes(serial, c, pushes);
    const std::vector<ilc::PushEvaluation> p = ilc::evaluatePushes(parallel, c, pushes);
    // Other order, other rigs: each evaluation is a function of its own push alone.
    const std::vector<ilc::PushEvaluation> r = ilc::evaluatePushes(parallel, c, {pushes[2], pushes[0]});
    ASSERT_EQ(s.size(), pushes.size());
    ASSERT_EQ(p.size(), pushes.size());
    ASSERT_EQ(r.size(), 2u);
    for (std::size_t k = 0; k < pushes.size(); ++k) {
      const std::string what = std::string(sensing) + " push " + std::to_string(k);
      expectSameEvaluation(s[k], p[k], what + " parallel");
      // The single-push function (the serial path of before) gives the same.
      expectSameEvaluation(s[k], ilc::evaluatePush(serial, c, pushes[k].push_delay, pushes[k].noise),
                           what + " evaluatePush");
    }
    expectSameEvaluation(s[2], r[0], std::string(sensing) + " reordered 2");
    expectSameEvaluation(s[0], r[1], std::string(sensing) + " reordered 0");
    // Not vacuous: the compensation and the trigger act, and the pushes differ.
    EXPECT_NE(s[0].time_indexed.com_peak, s[0].baseline.com_peak);
    EXPECT_TRUE(s[0].fired);
    EXPECT_NE(s[1].baseline_trial.push_tick, s[0].baseline_trial.push_tick);
  }
}

// `bruce pipeline --impulse-pushes` settles one trainer and changes its push per row
// (Trainer::setPushForce) instead of building a trainer per push: the push is not part of the settled
// state, so a trainer that ran another push first and was then given this push's force evaluates it
// bit for bit as a trainer built with that force in its config.
TEST(IlcEvaluateParallel, ATrainerGivenAnotherPushEvaluatesItAsOneBuiltForIt) {
  scenario::SimConfig cfg =
      scenario::loadSimConfig(std::string(BRUCE_SOURCE_DIR) + "/data/configs/stand_push.yaml");
  cfg.sensing.mode = "robot";
  const Eigen::Vector3d other = 0.55 * cfg.push.force_W;  // 0.11 N s instead of 0.2
  scenario::SimConfig cfg_other = cfg;
  cfg_other.push.force_W = other;
  ilc::Trainer reused(cfg, shortOptions(2)), built(cfg_other, shortOptions(2));
  const ilc::CompensationExport c = exportFor(reused.windowSamples());
  const ilc::PushEvaluation first = ilc::evaluatePush(reused, c, 0.0731);  // the config's push first
  reused.setPushForce(other);
  EXPECT_EQ(reused.pushForce(), built.pushForce());
  const ilc::PushEvaluation a = ilc::evaluatePush(reused, c, 0.1234);
  const ilc::PushEvaluation b = ilc::evaluatePush(built, c, 0.1234);
  expectSameEvaluation(a, b, "reused trainer against one built for the push");
  // Not vacuous: the two pushes differ in what they do to the robot.
  EXPECT_GT(first.baseline.com_peak, 1.5 * a.baseline.com_peak);
}
