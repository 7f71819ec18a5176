// The real-time CompensationPlayer (ilc/player.hpp): trigger timing, playback from the
// trigger-relative window start, holdoff and re-arming, on synthetic series; no allocation in step().
#include "alloc_counter.hpp"
#include "bruce/ilc/player.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

using bruce::ilc::CompensationPlayer;
using bruce::ilc::TriggerRule;

namespace {

/// Series with row k = (k + 1, -(k + 1), 0.5 k): every sample distinct and non-zero.
Eigen::MatrixXd ramp(int n) {
  Eigen::MatrixXd u(n, 3);
  for (int k = 0; k < n; ++k) u.row(k) << k + 1.0, -(k + 1.0), 0.5 * k;
  return u;
}

/// Outputs (x component) of the player for a sequence of trigger quantities.
std::vector<double> play(CompensationPlayer& p, const std::vector<double>& q) {
  std::vector<double> out;
  for (double v : q) out.push_back(p.step(v).x());
  return out;
}

std::vector<double> signal(int n, const std::vector<std::pair<int, int>>& above, double hi = 0.02) {
  std::vector<double> q(static_cast<std::size_t>(n), 0.001);
  for (auto [a, b] : above)
    for (int k = a; k < b && k < n; ++k) q[static_cast<std::size_t>(k)] = hi;
  return q;
}

}  // namespace

TEST(CompensationPlayer, FiresOnTheFirstSampleAboveAndPlaysFromTheWindowStart) {
  const int N = 20, delay = 2;
  CompensationPlayer p(ramp(N), TriggerRule{}, -delay);
  const std::vector<double> out = play(p, signal(60, {{10, 30}}));
  EXPECT_EQ(p.triggers(), 1);
  EXPECT_EQ(p.lastTriggerTick(), 10);
  for (int k = 0; k < 60; ++k) {
    // At the trigger tick (10) the player outputs sample `delay` (the series starts at the push,
    // `delay` samples before the trigger), then one sample per tick up to N - 1, then zero.
    const int i = k - 10 + delay;
    const double expect = (k >= 10 && i < N) ? i + 1.0 : 0.0;
    EXPECT_EQ(out[static_cast<std::size_t>(k)], expect) << "tick " << k;
  }
  EXPECT_EQ(p.state(), CompensationPlayer::State::Holdoff);
}

TEST(CompensationPlayer, ExactlyAtTheThresholdDoesNotFireAndNaNNeither) {
  TriggerRule r;
  r.threshold = 0.006;
  CompensationPlayer p(ramp(5), r, 0);
  std::vector<double> q(50, 0.006);
  q[20] = std::numeric_limits<double>::quiet_NaN();
  play(p, q);
  EXPECT_EQ(p.triggers(), 0);
  p.step(std::nextafter(0.006, 1.0));
  EXPECT_EQ(p.triggers(), 1);
}

TEST(CompensationPlayer, DebounceIgnoresShortSpikesAndDelaysTheTrigger) {
  TriggerRule r;
  r.debounce = 3;
  CompensationPlayer p(ramp(10), r, 0);
  // Spikes of 1 and 2 samples, then a 5-sample excursion starting at 40.
  const std::vector<double> out = play(p, signal(80, {{10, 11}, {20, 22}, {40, 45}}));
  EXPECT_EQ(p.triggers(), 1);
  EXPECT_EQ(p.lastTriggerTick(), 42);  // the third consecutive sample above
  EXPECT_EQ(out[41], 0.0);
  EXPECT_EQ(out[42], 1.0);  // offset 0: sample 0 at the trigger tick
  EXPECT_EQ(out[51], 10.0);
  EXPECT_EQ(out[52], 0.0);
}

TEST(CompensationPlayer, PositiveOffsetWaitsBeforeTheFirstSample) {
  CompensationPlayer p(ramp(4), TriggerRule{}, 3);
  const std::vector<double> out = play(p, signal(20, {{5, 6}}));
  const std::vector<double> expect = {0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3, 4, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(out, expect);
}

TEST(CompensationPlayer, DoesNotFireWhenStartedInMotionUntilItWasQuiet) {
  CompensationPlayer p(ramp(5), TriggerRule{}, 0);
  // Above from the first sample (a robot already moving): disarmed, no trigger; quiet at 15,
  // above again at 20: fires there.
  std::vector<double> q = signal(40, {{0, 15}, {20, 40}});
  play(p, q);
  EXPECT_EQ(p.triggers(), 1);
  EXPECT_EQ(p.lastTriggerTick(), 20);
}

TEST(CompensationPlayer, HoldoffThenRearmsOnlyAfterAQuietSample) {
  TriggerRule r;
  r.holdoff = 10;
  const int N = 5;
  CompensationPlayer p(ramp(N), r, 0);
  // Trigger at 3; last played sample at 3 + N - 1 = 7; holdoff ticks 8..17; tick 18 is the first
  // that can count as quiet (arms), 19 the first that can fire.
  std::vector<double> q = signal(60, {{3, 19}, {19, 60}});  // above all the time from 3
  play(p, q);
  EXPECT_EQ(p.triggers(), 1) << "continuously above: never quiet, never re-armed";

  CompensationPlayer p2(ramp(N), r, 0);
  std::vector<double> q2 = signal(60, {{3, 18}, {19, 60}});  // quiet exactly at 18
  play(p2, q2);
  EXPECT_EQ(p2.triggers(), 2);
  EXPECT_EQ(p2.lastTriggerTick(), 19);

  CompensationPlayer p3(ramp(N), r, 0);
  std::vector<double> q3 = signal(60, {{3, 17}, {19, 60}});  // quiet at 17 (still in holdoff) and 18
  play(p3, q3);
  EXPECT_EQ(p3.lastTriggerTick(), 19) << "quiet during the holdoff does not arm earlier";
}

TEST(CompensationPlayer, FireReplaysTheSeriesExactlyTimeIndexed) {
  const Eigen::MatrixXd u = Eigen::MatrixXd::Random(50, 3);
  CompensationPlayer p(u, TriggerRule{}, 0);
  for (int k = 0; k < 7; ++k) EXPECT_TRUE(p.step(0.0).isZero());
  p.fire();
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d f = p.step(1.0);  // the quantity does not matter once playing
    EXPECT_EQ(f, u.row(k).transpose()) << k;
  }
  EXPECT_TRUE(p.step(1.0).isZero());
}

TEST(CompensationPlayer, RejectsBadSeriesAndRules) {
  EXPECT_THROW(CompensationPlayer(Eigen::MatrixXd::Zero(0, 3), TriggerRule{}, 0), std::invalid_argument);
  EXPECT_THROW(CompensationPlayer(Eigen::MatrixXd::Zero(4, 2), TriggerRule{}, 0), std::invalid_argument);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(4, 3);
  bad(2, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(CompensationPlayer(bad, TriggerRule{}, 0), std::invalid_argument);
  TriggerRule r;
  r.debounce = 0;
  EXPECT_THROW(CompensationPlayer(ramp(3), r, 0), std::invalid_argument);
}

TEST(CompensationPlayer, StepAllocatesNothing) {
  if (!bruce::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  TriggerRule r;
  r.holdoff = 20;
  CompensationPlayer p(Eigen::MatrixXd::Random(1500, 3), r, -2);
  const std::vector<double> q = signal(20000, {{100, 120}, {4000, 4100}, {9000, 9003}, {15000, 16000}});
  double sink = 0;
  const long a0 = bruce::test::allocations();
  for (double v : q) sink += p.step(v).sum();
  p.fire();
  for (int k = 0; k < 2000; ++k) sink += p.step(0.0).sum();
  const long a1 = bruce::test::allocations();
  EXPECT_EQ(a1 - a0, 0);
  EXPECT_EQ(p.triggers(), 5);  // four excursions (each after a quiet stretch) and the manual fire
  EXPECT_TRUE(std::isfinite(sink));
}
