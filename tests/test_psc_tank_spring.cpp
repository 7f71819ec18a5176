// The tank with the spring energy in its storage (control::PscOptions::tank_spring_storage; docs/psc.md
// section 11). The standard tank books a step's spring exchange with the controller's K, so an error in
// that K is charged by the audit as unexplained residual although the law put nothing in; with the springs'
// energy in the storage the booking is the motors' measured work and holds no model K. On the settled
// standing robot with the default push, the controller's K off by -20 % and +25 %: the standard tank has
// windows with no flag above the tolerance (the negative control: the audit sees the K error), the spring
// storage none, and its running residual stays below the trial tolerance. And what the standard tank
// charges is exactly the controller's error in the spring energy: on these runs the law never brakes, the
// controller's K enters only its booking, so the trajectory is the same for every K (the plant's energy H
// bit-identical) and the running residual differs from the exact-K one by -(1 - s) (U(t) - U(0)), U the
// springs' true energy (the difference of the two storages' V on the exact model, the audit's rows).
#include "bruce/control/psc.hpp"
#include "bruce/scenario/audit.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/psc_run.hpp"
#include "fixtures.hpp"
#include "psc_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace bruce;

namespace {

struct Standing {
  test::StandingRobot robot;
  model::Plant* plant = robot.plant.get();
  const scenario::SimConfig& cfg = robot.cfg;
  const model::Snapshot& snap = robot.settleUnderPd(1.0);
  scenario::AuditedPscRun run(double k_scale, bool spring_storage, double duration = 0.6) {
    scenario::AuditedPscSpec spec;
    spec.keep_rows = true;
    spec.options = cfg.controller.psc.options;
    spec.options.formulation = control::PscFormulation::Tank;
    spec.options.tank_spring_storage = spring_storage;
    spec.push = scenario::SimConfig::defaultPush();
    spec.push.enabled = true;
    spec.push.start = snap.t + 0.05;
    spec.actuators = test::pscActuators(plant->params());
    spec.actuators.stiffness *= k_scale;
    spec.integrator = cfg.integrator;
    spec.control_dt = cfg.control_dt;
    spec.t_end = snap.t + duration;
    scenario::AuditedPscRun r = scenario::runAuditedPsc(*plant, snap, spec);
    EXPECT_TRUE(r.failure.empty()) << r.failure;
    return r;
  }
};

}  // namespace

TEST(PscTankSpring, StiffnessErrorIsNotChargedWhenTheSpringsAreInTheStorage) {
  Standing st;
  for (double k : {0.8, 1.25}) {
    const scenario::AuditSummary plain = st.run(k, false).summary;
    const scenario::AuditSummary spring = st.run(k, true).summary;
    std::printf(
        "K x %.2f: tank %ld windows (%ld no flag), max R_model %.3g J; spring storage %ld (%ld), %.3g J; "
        "tolerance %.3g J\n",
        k, plain.violations, plain.violations_unflagged, plain.max_R_model, spring.violations,
        spring.violations_unflagged, spring.max_R_model, spring.tol_step_J);
    EXPECT_GT(plain.violations_unflagged, 0) << "the negative control: the standard tank charges the K error";
    EXPECT_EQ(spring.violations_unflagged, 0) << spring.verdict;
    EXPECT_LT(spring.max_R_model, spring.tol_trial_J) << spring.verdict;
    EXPECT_GT(spring.tank_min, 0.0);
  }
}

TEST(PscTankSpring, WhatTheStandardTankChargesIsTheSpringEnergyError) {
  Standing st;
  const scenario::AuditedPscRun exact = st.run(1.0, false);
  const scenario::AuditedPscRun spring = st.run(1.0, true);
  ASSERT_EQ(exact.rows.size(), spring.rows.size());
  ASSERT_GT(exact.rows.size(), 500u);
  // U(t): V with the springs minus V without them, on the same trajectory.
  std::vector<double> U(exact.rows.size());
  double u_range = 0;
  for (std::size_t i = 0; i < U.size(); ++i) {
    ASSERT_EQ(exact.rows[i].H, spring.rows[i].H) << "the exact-model trajectories differ at row " << i;
    U[i] = spring.rows[i].V - exact.rows[i].V;
    u_range = std::max(u_range, std::abs(U[i] - U[0]));
  }
  EXPECT_GT(u_range, 1e-3);  // the springs' energy moves by mJ: the check is not vacuous
  for (double s : {0.8, 1.25}) {
    const scenario::AuditedPscRun off = st.run(s, false);
    ASSERT_EQ(off.rows.size(), exact.rows.size());
    double worst = 0;
    for (std::size_t i = 0; i + 1 < U.size(); ++i) {
      ASSERT_EQ(off.rows[i].H, exact.rows[i].H) << "K x " << s << " changed the trajectory at row " << i;
      // R_model of row i sums rho over steps 0 .. i, i.e. up to the state of row i + 1.
      const double predicted = -(1.0 - s) * (U[i + 1] - U[0]);
      worst = std::max(worst, std::abs((off.rows[i].R_model - exact.rows[i].R_model) - predicted));
    }
    std::printf("K x %.2f: |R_model - R_model(exact) + (1 - s) dU| <= %.3g J (U moves by %.3g J)\n", s, worst,
                u_range);
    EXPECT_LT(worst, 1e-9 * (1.0 + u_range));  // rounding of sums over ~600 steps of mJ terms
  }
}

// The formulation's names (the configuration's controller.psc.formulation and `verify --formulation`
// read them through one function): each of pscFormulationName's names sets its formulation and leaves
// the storage flag as it was, "tank_spring" sets the tank and the flag, any other name changes nothing.
TEST(PscFormulationNames, EachNameSetsItsFormulationAndNothingElse) {
  for (const control::PscFormulation f :
       {control::PscFormulation::MinNorm, control::PscFormulation::Headroom, control::PscFormulation::Tank}) {
    for (const bool storage : {false, true}) {
      control::PscOptions o;
      o.formulation = f == control::PscFormulation::Tank ? control::PscFormulation::MinNorm
                                                         : control::PscFormulation::Tank;
      o.tank_spring_storage = storage;
      ASSERT_TRUE(control::setPscFormulation(o, control::pscFormulationName(f)));
      EXPECT_EQ(o.formulation, f);
      EXPECT_EQ(o.tank_spring_storage, storage);
    }
  }
  control::PscOptions o;
  ASSERT_TRUE(control::setPscFormulation(o, "tank_spring"));
  EXPECT_EQ(o.formulation, control::PscFormulation::Tank);
  EXPECT_TRUE(o.tank_spring_storage);
  control::PscOptions bad;
  bad.formulation = control::PscFormulation::Headroom;
  EXPECT_FALSE(control::setPscFormulation(bad, "Tank"));
  EXPECT_EQ(bad.formulation, control::PscFormulation::Headroom);
  EXPECT_FALSE(bad.tank_spring_storage);
  const std::vector<std::string> names = control::pscFormulationNames();
  EXPECT_EQ(names.size(), 4u);
  for (const std::string& n : names) EXPECT_TRUE(control::setPscFormulation(bad, n)) << n;
}
