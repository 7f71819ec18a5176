// The PSC's formulations (control/psc.hpp, docs/psc.md section 7) and the compensation's power:
// - CF-CIC's compensationPower() equals theta_dot^T (tau(f_c) - tau(0)) of two controllers that
//   differ only in f_GD^c (tau is linear in f_GD: an independent check of the closed form);
// - Headroom: the allocation stays inside every motor's box (cap, gain limit, motor limit) and
//   delivers tau_f exactly when it reports no saturation; with no limit binding it is the
//   minimum-norm direction; an unreachable demand is flagged;
// - Tank: T never goes below zero, T_after = T_before - paid + fill - clip <= T_max on every step,
//   paid + unpaid = the booking, an unpaid booking empties the tank and is flagged, and the law both
//   idles (the tank pays) and brakes (it would not);
// - compute() of both and the compensated law allocate nothing.
#include "alloc_counter.hpp"
#include "bruce/control/cic.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/ilc/player.hpp"
#include "bruce/scenario/config.hpp"
#include "psc_support.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

using namespace bruce;

namespace {

struct Fixture {
  scenario::SimConfig cfg = scenario::loadSimConfig(test::standConfig());
  model::PlantParams params = model::loadPlantParams(test::plantYaml());
  std::unique_ptr<model::Plant> plant;
  Eigen::VectorXd y0;
  Observation obs;
  Fixture() {
    plant = std::make_unique<model::Plant>(test::urdf(), params);
    scenario::placeStanding(*plant, cfg);
    y0 = plant->state();
    obs = plant->makeObservation();
    observe();
  }
  void observe() {
    plant->observe(obs);
    plant->observeDynamics(obs);
  }
  /// Standing pose with random joint and motor speeds and spring deflections.
  void randomState(std::mt19937& rng, double speed) {
    plant->setState(test::randomSpeeds(*plant, y0, rng, speed));
    observe();
  }
};

control::PscOptions formulation(control::PscFormulation f) {
  control::PscOptions o;
  o.formulation = f;
  return o;
}

}  // namespace

TEST(PscFormulations, CompensationPowerIsTheTorqueDifferencesPower) {
  Fixture fx;
  std::mt19937 rng(5);
  control::CicController with, without;
  with.reset(fx.obs);
  without.reset(fx.obs);
  Eigen::VectorXd t1(fx.plant->numActuators()), t0(fx.plant->numActuators());
  double worst = 0, scale = 0;
  for (int i = 0; i < 10; ++i) {
    fx.randomState(rng, 0.5);
    fx.obs.t += 1e-3;
    const Eigen::Vector3d f_c(3.0 * (i - 5), 2.0 - i, 0.5 * i);
    with.setCompensation(f_c);
    with.restoreState(without.saveState());  // the same integral state, then the f_c of this tick
    with.setCompensation(f_c);
    with.compute(fx.obs, t1);
    without.compute(fx.obs, t0);
    const double direct = fx.obs.motor_vel.dot(t1 - t0);
    worst = std::max(worst, std::abs(with.compensationPower() - direct));
    scale = std::max(scale, std::abs(direct));
  }
  EXPECT_GT(scale, 1e-3);  // the check is not vacuous
  // Rounding of two full torque computations (|tau| ~ 10 N m, 1e-16 relative) against one product.
  EXPECT_LT(worst, 1e-12 * (1 + scale));
  without.setCompensation(Eigen::Vector3d::Zero());
  without.compute(fx.obs, t0);
  EXPECT_EQ(without.compensationPower(), 0.0);
}

TEST(PscFormulations, HeadroomStaysInItsBoxAndDeliversTheDemand) {
  Fixture fx;
  const control::PscActuators act = test::pscActuators(fx.params);
  std::mt19937 rng(7);
  int delivered_exactly = 0, flagged = 0;
  for (int i = 0; i < 40; ++i) {
    fx.randomState(rng, 0.05 + 0.05 * (i % 8));
    // The default limits (the gain limit binds at most states: flagged) and a generous gain limit
    // (the cap and the motor limits remain: mostly delivered).
    control::PscOptions o = formulation(control::PscFormulation::Headroom);
    if (i % 2) o.max_psc_gain = 50;
    control::PscController psc(act, o);
    psc.reset(fx.obs);
    Eigen::VectorXd tau(fx.plant->numActuators());
    psc.compute(fx.obs, tau);
    const control::PscStep& s = psc.lastStep();
    if (s.dead_zone) continue;
    // tau_psc = tau - tau_cic + K_DM theta_dot; tau_cic from a twin CIC on the same observation.
    control::CicController cic;
    cic.reset(fx.obs);
    Eigen::VectorXd tc(tau.size());
    cic.compute(fx.obs, tc);
    for (Eigen::Index a = 0; a < tau.size(); ++a) {
      const double thd = fx.obs.motor_vel[a];
      const double t_psc = tau[a] - tc[a] + o.k_dm * thd;
      EXPECT_LE(std::abs(t_psc), o.max_psc_torque + 1e-12);
      EXPECT_LE(std::abs(t_psc), o.max_psc_gain * std::abs(thd) + 1e-12);
      if (act.torque_limit[a] > 0) {
        EXPECT_LE(std::abs(tau[a]), act.torque_limit[a] + 1e-12);
      }
    }
    if (!s.saturated) {
      EXPECT_NEAR(s.power_delivered, s.tau_f, 1e-9 * (1 + std::abs(s.tau_f)));
      ++delivered_exactly;
    } else {
      EXPECT_GT(std::abs(s.power_delivered - s.tau_f), 0.0);
      ++flagged;
    }
  }
  EXPECT_GT(delivered_exactly, 0);  // both branches were exercised
  EXPECT_GT(flagged, 0);
}

TEST(PscFormulations, HeadroomWithoutLimitsIsTheMinimumNormDirection) {
  Fixture fx;
  control::PscActuators act = test::pscActuators(fx.params);
  act.torque_limit.setZero();
  control::PscOptions mn, hr = formulation(control::PscFormulation::Headroom);
  mn.max_psc_torque = hr.max_psc_torque = 0;
  mn.max_psc_gain = hr.max_psc_gain = 0;
  std::mt19937 rng(9);
  for (int i = 0; i < 10; ++i) {
    fx.randomState(rng, 0.3);
    control::PscController a(act, mn), b(act, hr);
    a.reset(fx.obs);
    b.reset(fx.obs);
    Eigen::VectorXd ta(fx.plant->numActuators()), tb(fx.plant->numActuators());
    a.compute(fx.obs, ta);
    b.compute(fx.obs, tb);
    // Bisection on lambda to 64 halvings of the bracket: agreement to 1e-9 N m.
    EXPECT_LT((ta - tb).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_FALSE(b.lastStep().saturated);
  }
}

TEST(PscFormulations, TankNeverGoesNegativeAndFlagsOnlyWhatItCannotPay) {
  Fixture fx;
  const control::PscActuators act = test::pscActuators(fx.params);
  control::PscOptions o = formulation(control::PscFormulation::Tank);
  o.tank_initial = 2e-3;  // small: the tank runs dry within the run, both regimes occur
  o.tank_max = 4e-3;
  control::PscController psc(act, o);
  std::mt19937 rng(13);
  fx.randomState(rng, 0.3);
  psc.reset(fx.obs);
  EXPECT_EQ(psc.tank(), o.tank_initial);
  Eigen::VectorXd tau(fx.plant->numActuators());
  int idle = 0, braked = 0, unpaid = 0, clipped = 0;
  for (int i = 0; i < 300; ++i) {
    fx.randomState(rng, 0.02 + 0.3 * ((i / 30) % 3));
    fx.obs.t = 1e-3 * (i + 1);
    psc.compute(fx.obs, tau);
    const control::PscStep& s = psc.lastStep();
    ASSERT_GE(s.tank_after, 0.0) << i;
    EXPECT_LE(s.tank_after, o.tank_max);
    EXPECT_GE(s.tank_clip, 0.0);
    // The ledger: T_after = T_before - paid + fill - clip, paid + unpaid = the booking.
    EXPECT_NEAR(s.tank_after, s.tank_before - s.tank_paid + s.tank_fill - s.tank_clip, 1e-15);
    EXPECT_NEAR(s.tank_paid + s.tank_unpaid, s.tank_booked, 1e-15);
    EXPECT_GE(s.tank_unpaid, 0.0);
    if (s.tank_unpaid > 0) {
      ++unpaid;
      EXPECT_EQ(s.tank_paid, s.tank_before);  // it paid all it had
      EXPECT_TRUE(s.saturated);
    }
    EXPECT_TRUE(s.p_vn);
    if (s.tank_clip > 0) ++clipped;
    if (s.power_delivered == s.power_saturation) ++idle;
    if (s.power_delivered - s.power_saturation < 0) ++braked;
  }
  EXPECT_GT(idle, 0);
  EXPECT_GT(braked, 0);
  EXPECT_GT(unpaid + clipped, 0);
}

TEST(PscFormulations, StepsAllocateNothing) {
  if (!test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  Fixture fx;
  const control::PscActuators act = test::pscActuators(fx.params);
  std::mt19937 rng(17);
  fx.randomState(rng, 0.3);
  for (const auto f : {control::PscFormulation::Headroom, control::PscFormulation::Tank}) {
    control::PscController psc(act, formulation(f));
    psc.reset(fx.obs);
    const Eigen::MatrixXd u = Eigen::MatrixXd::Constant(50, 3, 2.0);
    ilc::CompensationPlayer player(u, ilc::TriggerRule{}, 0);
    Eigen::VectorXd tau(fx.plant->numActuators());
    Observation obs = fx.obs;
    psc.compute(obs, tau);  // warm
    const long before = test::allocations();
    for (int i = 0; i < 1000; ++i) {
      obs.t += 1e-3;
      obs.motor_vel *= (i % 2 ? -1.0 : 1.0);
      if (i % 100 == 0) {
        obs.motor_vel.setZero();  // the dead-zone branch too
        player.fire();
      }
      psc.cic().setCompensation(player.step(ilc::CompensationPlayer::triggerQuantity(obs)));
      psc.compute(obs, tau);
    }
    EXPECT_EQ(test::allocations() - before, 0) << control::pscFormulationName(f);
    EXPECT_TRUE(tau.allFinite());
  }
}
