// The PD-held robot stands and recovers the paper's push (scenario-size but cheap: ~2 s).
#include "bruce/control/joint_pd.hpp"
#include "bruce/scenario/config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

using namespace bruce::model;
using namespace bruce::scenario;

namespace {
struct Standing {
  SimConfig cfg = loadSimConfig(bruce::test::standConfig());
  std::unique_ptr<Plant> plant;
  std::unique_ptr<Simulation> sim;
  bruce::control::JointPd pd;
  explicit Standing(bool push) {
    cfg.push.enabled = push;
    plant = makePlant(cfg);
    placeStanding(*plant, cfg);
    sim = std::make_unique<Simulation>(*plant, cfg.integrator);
    sim->setController(&pd);
    sim->settle(cfg.settle, cfg.settle_damping);
  }
};
double tilt(const bruce::Observation& o) { return std::acos(std::min(1.0, o.base_R_W(2, 2))); }
}  // namespace

TEST(Standing, PdHoldsTheRobotTenSeconds) {
  Standing s(false);
  const Eigen::Vector3d c0 = s.sim->observation().com_W;
  double drift = 0, min_fz = 1e9;
  s.sim->runUntil(s.sim->time() + 10.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
    drift = std::max(drift, (o.com_W - c0).norm());
    for (const auto& f : o.contact_force_W) min_fz = std::min(min_fz, f.z());
  });
  EXPECT_LT(drift, 1e-3);
  EXPECT_GT(min_fz, 1.0);  // all four points stay loaded
}

TEST(Standing, PdRecoversTheDefaultPush) {
  Standing s(true);
  const Eigen::Vector3d c0 = s.sim->observation().com_W;
  const auto& push = s.plant->push();
  EXPECT_NEAR(push.impulse().norm(), 0.2, 1e-12);  // 25 N for 8 ms
  double peak = 0, worst_tilt = 0;
  s.sim->runUntil(push.start + 4.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
    peak = std::max(peak, (o.com_W - c0).head<2>().norm());
    worst_tilt = std::max(worst_tilt, tilt(o));
  });
  // Order of magnitude (THEORY.md 6): a 0.2 N s push on ~4.5 kg moves the CoM by mm, not cm.
  EXPECT_GT(peak, 1e-3);
  EXPECT_LT(peak, 3e-2);
  EXPECT_LT(worst_tilt, 0.2);
  // Did not fall and came back near where it stood (the PD sway is lightly damped).
  const bruce::Observation& end = s.sim->observation();
  EXPECT_GT(end.com_W.z(), c0.z() - 0.01);
  EXPECT_LT((end.com_W - c0).head<2>().norm(), 0.5 * peak);
}

TEST(Standing, HalfSinePushCarriesTheSameImpulse) {
  PushParams p;
  p.enabled = true;
  p.start = 1.0;
  p.duration = 0.008;
  p.force_W = Eigen::Vector3d(25, 0, 0);
  p.shape = PushParams::Shape::HalfSine;
  double impulse = 0;
  const int n = 80000;
  for (int i = 0; i < n; ++i) impulse += p.forceAt(p.start + (i + 0.5) * p.duration / n).x() * p.duration / n;
  EXPECT_NEAR(impulse, 0.2, 1e-8);
  EXPECT_EQ(p.forceAt(0.999).norm(), 0.0);
  EXPECT_EQ(p.forceAt(1.0081).norm(), 0.0);
}

TEST(Standing, RepeatedPushesArePulsesAtTheInterval) {
  PushParams p;
  p.enabled = true;
  p.start = 1.0;
  p.duration = 0.008;
  p.count = 3;
  p.interval = 0.5;
  EXPECT_EQ(p.forceAt(1.004).x(), 25.0);
  EXPECT_EQ(p.forceAt(1.2).x(), 0.0);
  EXPECT_EQ(p.forceAt(1.504).x(), 25.0);
  EXPECT_EQ(p.forceAt(2.004).x(), 25.0);
  EXPECT_EQ(p.forceAt(2.504).x(), 0.0);  // only three
  EXPECT_DOUBLE_EQ(p.pulseStart(1.7), 1.5);
  EXPECT_DOUBLE_EQ(p.pulseStart(9.0), 2.0);
}
