// PSC law (control/psc.hpp) against the simulator's exact dynamics, without integrating:
// at random states, the derivative of the audit's V along the plant's own right-hand side
// (Plant::rhs with the controller's torque) plus W is zero; dead zone, minimum-norm
// allocation and saturation are reported, never silent; compute() allocates nothing.
#include "alloc_counter.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/scenario/audit.hpp"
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
  model::PlantParams params;
  std::unique_ptr<model::Plant> plant;
  Eigen::VectorXd y0;
  explicit Fixture(bool limits) {
    params = model::loadPlantParams(test::plantYaml());
    if (!limits)
      for (auto& j : params.joints) j.torque_limit = 0;
    plant = std::make_unique<model::Plant>(test::urdf(), params);
    scenario::placeStanding(*plant, cfg);
    y0 = plant->state();
  }
  /// Standing pose with random speeds (u, theta_dot) and spring deflections.
  Eigen::VectorXd randomState(std::mt19937& rng, double speed) {
    return test::randomSpeeds(*plant, y0, rng, speed);
  }
};

/// d/ds V(y + s ydot) at s = 0 (five-point stencil), V at the mode p_vn = 1.
double directionalDerivative(model::Plant& plant, scenario::LyapunovAudit& audit, const Eigen::VectorXd& y,
                             const Eigen::VectorXd& ydot, double h) {
  auto V = [&](double s) {
    plant.setState(y + s * ydot);
    return audit.evaluate().V(true);
  };
  const double d = (8.0 * (V(h) - V(-h)) - (V(2 * h) - V(-2 * h))) / (12.0 * h);
  plant.setState(y);
  return d;
}

/// The PSC without cap and without the sampled-data limit (the identity V_dot = -W holds only
/// without saturation) on `act`, reset at the plant's state, and the audit of its design.
struct UncappedPsc {
  control::PscController psc;
  Observation obs;
  std::unique_ptr<scenario::LyapunovAudit> audit;
  Eigen::VectorXd tau, ydot;
  UncappedPsc(model::Plant& plant, const control::PscActuators& act)
      : psc(act, options()),
        obs(plant.makeObservation()),
        tau(plant.numActuators()),
        ydot(plant.stateSize()) {
    plant.observe(obs);
    plant.observeDynamics(obs);
    psc.reset(obs);
    audit = std::make_unique<scenario::LyapunovAudit>(plant, test::auditDesign(psc));
  }
  static control::PscOptions options() {
    control::PscOptions o;
    o.max_psc_torque = 0;
    o.max_psc_gain = 0;
    return o;
  }
};

}  // namespace

TEST(PscLaw, ExactModelGivesVdotPlusWZero) {
  Fixture fx(false);
  model::Plant& plant = *fx.plant;
  std::mt19937 rng(20261212);
  UncappedPsc u(plant, test::pscActuators(fx.params));
  control::PscController& psc = u.psc;
  Observation& obs = u.obs;
  scenario::LyapunovAudit& audit = *u.audit;
  Eigen::VectorXd &tau = u.tau, &ydot = u.ydot;
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd y = fx.randomState(rng, 0.3);
    plant.setState(y);
    plant.observe(obs);
    plant.observeDynamics(obs);
    psc.compute(obs, tau);
    const control::PscStep& st = psc.lastStep();
    ASSERT_FALSE(st.dead_zone);
    ASSERT_FALSE(st.saturated);
    plant.setMotorTorques(tau);
    ASSERT_EQ(plant.rhs(plant.time(), y.data(), ydot.data()), 0);
    plant.setState(y);
    const double W = audit.evaluate().W(true);
    // h: the stencil's rounding error grows as 1/h (2e-8 relative at h = 1e-7, 3e-10 at 1e-5),
    // its truncation error as h^4; at 3e-5 both are near 4e-11 of the scale.
    const double vdot = directionalDerivative(plant, audit, y, ydot, 3e-5);
    // Scale: the largest power that the law cancels or that the plant dissipates.
    const double scale = std::abs(st.p_slip) + std::abs(st.p_spring) + std::abs(st.p_nominal) +
                         std::abs(st.p_dcm) + std::abs(st.p_cd) + std::abs(st.p_dj) + W;
    ASSERT_GT(scale, 1e-3);
    const double rel = std::abs(vdot + W) / scale;
    worst = std::max(worst, rel);
    EXPECT_LT(rel, 1e-9) << "trial " << trial << ": V_dot " << vdot << " W " << W << " scale " << scale;
  }
  std::printf("PSC exact model: worst |V_dot + W| / scale = %.2e over 20 random states\n", worst);
}

TEST(PscLaw, WrongStiffnessBreaksTheIdentity) {
  // The same identity with the controller's K 20 % high: the residual is the mismatch power
  // 0.2 (q_dot - theta_dot)^T K (theta - q), not rounding.
  Fixture fx(false);
  model::Plant& plant = *fx.plant;
  std::mt19937 rng(7);
  control::PscActuators act = test::pscActuators(fx.params);
  act.stiffness *= 1.2;
  UncappedPsc u(plant, act);
  control::PscController& psc = u.psc;
  Observation& obs = u.obs;
  scenario::LyapunovAudit& audit = *u.audit;
  Eigen::VectorXd &tau = u.tau, &ydot = u.ydot;
  const Eigen::VectorXd y = fx.randomState(rng, 0.3);
  plant.setState(y);
  plant.observe(obs);
  plant.observeDynamics(obs);
  psc.compute(obs, tau);
  plant.setMotorTorques(tau);
  ASSERT_EQ(plant.rhs(plant.time(), y.data(), ydot.data()), 0);
  plant.setState(y);
  const double W = audit.evaluate().W(true);
  const double vdot = directionalDerivative(plant, audit, y, ydot, 1e-6);
  const double expected = -psc.lastStep().p_spring / 1.2 * 0.2;  // true - modelled spring power
  EXPECT_NEAR(vdot + W, expected, 1e-6 * std::abs(expected) + 1e-9);
  EXPECT_GT(std::abs(expected), 1e-4);
}

TEST(PscLaw, DeadZoneAllocationAndSaturationAreReported) {
  Fixture fx(true);
  model::Plant& plant = *fx.plant;
  control::PscOptions opt;
  control::PscController psc(test::pscActuators(fx.params), opt);
  Observation obs = plant.makeObservation();
  plant.observe(obs);
  plant.observeDynamics(obs);
  psc.reset(obs);
  Eigen::VectorXd tau(plant.numActuators());
  // At rest: theta_dot = 0 -> dead zone, no PSC torque, p_vn = 0.
  psc.compute(obs, tau);
  EXPECT_TRUE(psc.lastStep().dead_zone);
  EXPECT_FALSE(psc.lastStep().p_vn);
  EXPECT_EQ(psc.lastStep().power_delivered, psc.lastStep().power_saturation);
  // Moving motors, small demand: minimum-norm allocation delivers exactly tau_f.
  std::mt19937 rng(3);
  const Eigen::VectorXd y = fx.randomState(rng, 0.3);
  plant.setState(y);
  plant.observe(obs);
  plant.observeDynamics(obs);
  psc.compute(obs, tau);
  const control::PscStep s1 = psc.lastStep();
  EXPECT_FALSE(s1.dead_zone);
  EXPECT_TRUE(s1.p_vn_switched);
  if (!s1.saturated) {
    EXPECT_NEAR(s1.power_delivered, s1.tau_f, 1e-12 * (1 + std::abs(s1.tau_f)));
  }
  // tau - tau_unclipped is zero unless flagged.
  EXPECT_EQ((tau - psc.unclippedTorque()).cwiseAbs().maxCoeff() > 0,
            s1.saturated && s1.power_saturation != 0);
  // A tiny cap: saturation is flagged and the delivered power differs from the demand.
  control::PscOptions tight = opt;
  tight.max_psc_torque = 1e-3;
  control::PscController capped(test::pscActuators(fx.params), tight);
  capped.reset(obs);
  capped.compute(obs, tau);
  EXPECT_TRUE(capped.lastStep().saturated);
  EXPECT_GT(std::abs(capped.lastStep().power_delivered - capped.lastStep().tau_f), 1e-6);
  EXPECT_GT(capped.counters().saturated, 0);
}

TEST(PscLaw, StepAllocatesNothing) {
  if (!test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  Fixture fx(true);
  model::Plant& plant = *fx.plant;
  control::PscController psc(test::pscActuators(fx.params));
  Observation obs = plant.makeObservation();
  std::mt19937 rng(11);
  plant.setState(fx.randomState(rng, 0.3));
  plant.observe(obs);
  plant.observeDynamics(obs);
  psc.reset(obs);
  Eigen::VectorXd tau(plant.numActuators());
  psc.compute(obs, tau);  // warm
  const long before = test::allocations();
  for (int i = 0; i < 1000; ++i) {
    obs.t += 1e-3;
    obs.motor_vel *= (i % 2 ? -1.0 : 1.0);
    if (i % 100 == 0) obs.motor_vel.setZero();  // the dead-zone branch too
    psc.compute(obs, tau);
  }
  EXPECT_EQ(test::allocations() - before, 0);
  EXPECT_TRUE(tau.allFinite());
}

TEST(PscLaw, SnapshotStateRoundTrips) {
  Fixture fx(true);
  model::Plant& plant = *fx.plant;
  control::PscController a(test::pscActuators(fx.params)), b(test::pscActuators(fx.params));
  Observation obs = plant.makeObservation();
  plant.observe(obs);
  plant.observeDynamics(obs);
  a.reset(obs);
  Eigen::VectorXd ta(plant.numActuators()), tb(plant.numActuators());
  for (int i = 0; i < 5; ++i) {
    obs.t += 1e-3;
    a.compute(obs, ta);
  }
  b.reset(obs);
  b.restoreState(a.saveState());
  obs.t += 1e-3;
  obs.com_W.x() += 1e-3;
  a.compute(obs, ta);
  b.compute(obs, tb);
  EXPECT_EQ((ta - tb).cwiseAbs().maxCoeff(), 0.0);
}
