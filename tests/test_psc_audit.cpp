// The Lyapunov audit (scenario/audit.hpp) on short simulations: a passive system passes, negative
// damping and an injected energy are flagged, the residual shrinks with dt at the expected
// order, a mismatched K shows up as model energy that grows with the mismatch, and the audit's
// dissipation W is the plant's own (its dissipated power and the fall of its energy, neither
// computed by the audit). `bruce verify`: exit codes and no partial output on bad input.
#include "bruce/control/joint_pd.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/model/dissipation.hpp"
#include "bruce/scenario/audit.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/psc_run.hpp"
#include "bruce/scenario/run.hpp"
#include "fixtures.hpp"
#include "psc_support.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>

using namespace bruce;

namespace {

/// tau = c theta_dot on every actuator (c < 0: damping; c > 0: negative damping).
class RateFeedback final : public Controller {
 public:
  explicit RateFeedback(double c) : c_(c) {}
  void reset(const Observation&) override {}
  void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override {
    tau = c_ * obs.motor_vel;
  }
  const char* name() const noexcept override { return "rate"; }

 private:
  double c_;
};

/// The robot hanging from a fixed base (no contacts), motors off their links, joints moving:
/// V is the physical energy (passive mode), W the link, servo and motor damping.
struct Hanging {
  test::HangingRobot robot;
  model::Plant* plant;
  explicit Hanging(double motor_coulomb = 0.0)
      : robot(withMotorCoulomb(motor_coulomb)), plant(robot.plant.get()) {
    // Near the static pose (the rest pose), joints moving and springs deflected.
    Eigen::VectorXd y = plant->state();
    const int nq = plant->nq(), nu = plant->nu();
    for (int i = 0; i < nu; ++i) y[nq + i] = 0.1 * std::sin(1.7 * i);
    for (int e = 0; e < plant->nz() / 2; ++e) y[nq + nu + 2 * e] += (e % 2 ? 0.002 : -0.002);
    plant->setState(y);
  }
  static model::PlantParams withMotorCoulomb(double f_c) {
    model::PlantParams p = model::loadPlantParams(test::plantYaml());
    for (auto& j : p.joints)
      if (j.mode == model::JointMode::Elastic) j.motor_coulomb = f_c;
    return p;
  }
  /// The plant's own account of the last run(), at t_0 .. t_N: its dissipated power
  /// (model/dissipation.hpp) and its physical energy (Plant::totalEnergy, Simbody's).
  struct PlantAccount {
    std::vector<double> t, power, energy;
    std::vector<model::Dissipation> terms;
  } plant_account;
  std::vector<scenario::AuditRow> audit_rows;  ///< the last run()'s audit rows
  /// Audit a run of `duration` under `ctrl` with control period dt.
  scenario::AuditSummary run(Controller& ctrl, double k_dm, double dt, double duration, double inject_at = -1,
                             double inject = 0) {
    model::IntegratorOptions io;
    io.cvode.rtol = 1e-9;
    model::Simulation sim(*plant, io, dt);
    sim.setController(&ctrl);
    sim.start();
    scenario::AuditDesign d;
    d.passive = true;
    d.gains.k_dm = k_dm;
    d.c_z0 = plant->com().z();
    scenario::LyapunovAudit audit(*plant, d);
    audit.begin();
    PlantAccount& pa = plant_account;
    pa = PlantAccount{};
    const auto record = [&] {
      pa.t.push_back(plant->time());
      pa.terms.push_back(model::dissipatedPower(*plant));
      pa.power.push_back(pa.terms.back().total());
      pa.energy.push_back(plant->totalEnergy());
    };
    record();
    const double t_end = sim.time() + duration;
    while (sim.time() < t_end - 1e-9) {
      const double t = sim.time();
      sim.step();
      audit.afterStep({}, (inject_at >= 0 && std::abs(t - inject_at) < 0.5 * dt) ? inject : 0.0);
      record();
    }
    audit_rows = audit.rows();
    return audit.summary();
  }
};

/// Settled standing robot handed over to PSC (controller model scaled), the default push
/// 0.05 s later; `duration` audited.
struct Standing {
  test::StandingRobot robot;
  model::Plant* plant = robot.plant.get();
  const scenario::SimConfig& cfg = robot.cfg;
  const model::Snapshot& snap = robot.settleUnderPd(1.0);
  scenario::AuditSummary run(double k_scale, double dt, double duration, bool with_push = true,
                             double rtol = 1e-8) {
    scenario::AuditedPscSpec spec;
    spec.push = scenario::SimConfig::defaultPush();
    spec.push.enabled = with_push;
    spec.push.start = snap.t + 0.05;
    spec.actuators = test::pscActuators(plant->params());
    spec.actuators.stiffness *= k_scale;
    spec.integrator = cfg.integrator;
    spec.integrator.cvode.rtol = rtol;
    spec.control_dt = dt;  // the snapshot's tick is recounted in this period
    spec.t_end = snap.t + duration;
    const scenario::AuditedPscRun r = scenario::runAuditedPsc(*plant, snap, spec);
    EXPECT_TRUE(r.failure.empty()) << r.failure;
    return r.summary;
  }
};

/// sum |rho| of one run per control period, the periods halving: each ratio of a run's sum to the
/// next one's within [lo, hi] (the order of the residual in dt).
template <class Run>
void expectHalvingRatios(const char* what, std::initializer_list<double> dts, double lo, double hi, Run run) {
  double prev = 0;
  for (double dt : dts) {
    const double sum = run(dt).sum_abs_rho;
    if (prev > 0) {
      const double ratio = prev / sum;
      std::printf("%s dt %.2e: sum|rho| %.3g J, ratio %.2f\n", what, dt, sum, ratio);
      EXPECT_GT(ratio, lo);
      EXPECT_LT(ratio, hi);
    }
    prev = sum;
  }
}

}  // namespace

TEST(PscAudit, PassiveSystemPasses) {
  // Zero motor torque: nothing but the plant's own springs, servos and dampers.
  Hanging h;
  RateFeedback none(0.0);
  const scenario::AuditSummary s = h.run(none, 0.0, 1e-3, 0.5);
  std::printf("passive: worst window %.3g J, max step rho %.3g J\n", s.worst_rho, s.max_step_rho);
  EXPECT_FALSE(s.violated) << s.verdict;
  EXPECT_EQ(s.violations, 0);
  EXPECT_LT(std::abs(s.E_model), 1e-2 * s.E_diss);
  std::printf("passive: %s; E_diss %.4g J, E_model %.3g J\n", s.verdict.c_str(), s.E_diss, s.E_model);
}

TEST(PscAudit, PassiveDissipationMatchesThePlants) {
  // The audit's W (its rows, from the truth parameters) against the plant's own dissipation: the
  // power of the force laws that drive the simulation (model/dissipation.hpp) and the fall of
  // Simbody's physical energy. All four dissipative terms of a hanging robot act: link damping,
  // servo damping, motor viscous and motor Coulomb friction (0.02 N m). Zero torque, so the
  // control period only sets the sampling: 0.1 ms makes the quadrature error small (below).
  Hanging h(0.02);
  RateFeedback none(0.0);
  const double dt = 1e-4;
  const scenario::AuditSummary s = h.run(none, 0.0, dt, 0.3);
  const Hanging::PlantAccount& pa = h.plant_account;
  const std::vector<scenario::AuditRow>& rows = h.audit_rows;
  ASSERT_EQ(rows.size() + 1, pa.t.size());
  ASSERT_GT(s.E_diss, 0);
  // 1. Pointwise: the audit's W at t_k against the plant's dissipated power at t_k, on every row.
  //    The same state, two codes: only rounding separates them.
  double max_p = 0, max_diff = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].t, pa.t[k]);
    max_p = std::max(max_p, pa.power[k]);
    max_diff = std::max(max_diff, std::abs(rows[k].W - pa.power[k]));
  }
  std::printf("passive dissipation: max power %.4g W, max |W - P_plant| %.3g W\n", max_p, max_diff);
  EXPECT_LE(max_diff, 1e-9 * max_p);
  // 2. Integrated over rows 0..n (n even): the trapezoid of the rows' W against the plant's energy
  //    loss H(t_0) - H(t_n), from Simbody's energy, which neither dissipation formula computed.
  //    Quadrature: the trapezoid rule is O(h^2), its error on the plant's power about
  //    (E_h - E_2h) / 3 (Richardson, E_2h on every other sample); allowed three times that.
  //    Integration: CVODE at rtol 1e-9 holds the state to about rtol relative, so H to about
  //    rtol |H| (|H| is mostly m g z, ~40 J, while the loss is ~7 mJ); allowed ten times that.
  const std::size_t n = (rows.size() - 1) / 2 * 2;
  double e_rows = 0, e_h = 0, e_2h = 0;
  model::Dissipation by_term;
  for (std::size_t k = 0; k < n; ++k) {
    const double h_k = rows[k + 1].t - rows[k].t;
    e_rows += 0.5 * (rows[k].W + rows[k + 1].W) * h_k;
    e_h += 0.5 * (pa.power[k] + pa.power[k + 1]) * h_k;
    by_term.link += 0.5 * (pa.terms[k].link + pa.terms[k + 1].link) * h_k;
    by_term.servo += 0.5 * (pa.terms[k].servo + pa.terms[k + 1].servo) * h_k;
    by_term.motor += 0.5 * (pa.terms[k].motor + pa.terms[k + 1].motor) * h_k;
  }
  for (std::size_t k = 0; k < n; k += 2)
    e_2h += 0.5 * (pa.power[k] + pa.power[k + 2]) * (pa.t[k + 2] - pa.t[k]);
  const double loss = pa.energy[0] - pa.energy[n];
  const double quad_err = std::abs(e_h - e_2h) / 3.0;
  const double tol = 3.0 * quad_err + 10.0 * 1e-9 * std::abs(pa.energy[0]);
  std::printf(
      "passive dissipation over %zu steps: audit rows %.7g J, plant power %.7g J (2h: %.7g J, quadrature "
      "error ~%.2g J), plant energy loss %.7g J (H %.4g J), tolerance %.2g J; by term: link %.3g J, servo "
      "%.3g J, motor %.3g J\n",
      n, e_rows, e_h, e_2h, quad_err, loss, pa.energy[0], tol, by_term.link, by_term.servo, by_term.motor);
  EXPECT_NEAR(e_h, loss, tol);     // the plant's dissipated power is its energy's rate of fall
  EXPECT_NEAR(e_rows, loss, tol);  // and the audit's W is the plant's dissipation
}

TEST(PscAudit, PassiveSystemWithCoulombFrictionPasses) {
  // The plant's motor Coulomb friction (plant.yaml motor_coulomb) is dissipation the audit must count
  // in W from the truth parameters: with 0.02 N m on every leg motor the passive run still closes.
  Hanging h(0.02);
  RateFeedback none(0.0);
  const scenario::AuditSummary s = h.run(none, 0.0, 1e-3, 0.5);
  Hanging h0;
  RateFeedback none0(0.0);
  const scenario::AuditSummary s0 = h0.run(none0, 0.0, 1e-3, 0.5);
  std::printf("passive with F_c 0.02: %s; E_diss %.4g J (without F_c %.4g J), E_model %.3g J\n",
              s.verdict.c_str(), s.E_diss, s0.E_diss, s.E_model);
  EXPECT_FALSE(s.violated) << s.verdict;
  EXPECT_LT(std::abs(s.E_model), 1e-2 * s.E_diss);
}

TEST(PscAudit, NegativeDampingIsFlagged) {
  Hanging h;
  RateFeedback pump(+0.05);  // injects 0.05 |theta_dot|^2 W that the claim does not allow
  const scenario::AuditSummary s = h.run(pump, 0.0, 1e-3, 0.5);
  EXPECT_TRUE(s.violated);
  EXPECT_GT(s.violations_unflagged, 0);
  EXPECT_GT(s.E_model, 0);
}

TEST(PscAudit, InjectedViolationFlipsTheVerdict) {
  Hanging a, b;
  RateFeedback d1(0.0), d2(0.0);
  const scenario::AuditSummary clean = a.run(d1, 0.0, 1e-3, 0.2);
  const scenario::AuditSummary dirty = b.run(d2, 0.0, 1e-3, 0.2, 0.1, 1e-4);  // 1e-4 J > 4.5e-6 J per step
  EXPECT_FALSE(clean.violated) << clean.verdict;
  EXPECT_TRUE(dirty.violated);
  // The injected joule stays in the 20 ms window of the step criterion for 20 steps.
  EXPECT_EQ(dirty.violations_unflagged, dirty.window_steps);
  EXPECT_GE(dirty.worst_time, 0.1 - 1e-9);
  EXPECT_LT(dirty.worst_time, 0.1 + 0.02);
}

TEST(PscAudit, PassiveResidualIsSecondOrderInDt) {
  // Zero torque: the only error is the trapezoid rule on W, O(dt^3) per step, so the sum of
  // |rho| over a fixed time is O(dt^2): halving dt divides it by about 4.
  expectHalvingRatios("passive", {5e-4, 2.5e-4, 1.25e-4}, 3.0, 5.5, [](double dt) {
    Hanging h;
    RateFeedback none(0.0);
    return h.run(none, 0.0, dt, 0.2);
  });
}

TEST(PscAudit, PscResidualIsFirstOrderInDt) {
  // PSC cancels powers at the tick; the torque is then held while the cancelled powers drift:
  // rho_k = O(dt^2) per step, the sum over a fixed time O(dt): halving dt halves it.
  Standing st;
  // No push: while it acts the controller's DCM rate misses b F / m, a model error that does
  // not shrink with dt. The hand-over from the PD's stance to the CIC reference is the motion.
  expectHalvingRatios("PSC", {1e-3, 5e-4, 2.5e-4}, 1.5, 3.0,
                      [&st](double dt) { return st.run(1.0, dt, 0.25, false); });
}

TEST(PscAudit, StiffnessMismatchGrowsModelEnergy) {
  Standing st;
  double prev = -1;
  for (double k : {1.0, 1.1, 1.2, 1.5}) {
    const scenario::AuditSummary s = st.run(k, 1e-3, 0.25);
    std::printf("K x %.1f: sum|rho| %.4g J, E_model %.4g J, %s\n", k, s.sum_abs_rho, s.E_model,
                s.verdict.c_str());
    EXPECT_GT(s.sum_abs_rho, prev);
    prev = s.sum_abs_rho;
  }
}

TEST(PscAudit, VerifyCliBadInputExits2WithoutOutput) {
  const std::string dir = test::tempDir("verify_bad");
  const std::string out = dir + "/out";
  auto r = test::run("verify --config " + test::standConfig() + " --out " + out + " --window -1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--window"), std::string::npos) << r.out;
  r = test::run("verify --config " + test::standConfig() + " --out " + out +
                " --plant-controller /nonexistent.yaml");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("nonexistent"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(PscAudit, VerifyCliRunWritesOutputsAndInjectionFlipsExitCode) {
  const std::string dir = test::tempDir("verify_run");
  const std::string base = "verify --config " + test::standConfig() + " --settle 0.5 --pre 0.1 --window 0.3";
  auto r = test::run(base + " --out " + dir + "/a");
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.out;
  for (const char* f : {"summary.json", "verify.csv", "figure.svg"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/a/" + f)) << f;
  // A violation with no flag: 1 J into one step 0.2 s after the push (the push flag is gone).
  r = test::run(base + " --out " + dir + "/b --inject 1 --inject-time 0.2");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("violated"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(" 0 with no flag"), std::string::npos) << r.out;
}

TEST(PscAudit, ConfigRejectsUnknownPscKey) {
  const std::string dir = test::tempDir("verify_cfg");
  const std::string cfg = dir + "/c.yaml";
  FILE* f = std::fopen(cfg.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fprintf(f, "model: {urdf: %s, plant: %s}\ncontroller:\n  type: psc\n  psc: {k_dm: 0.02, kdm: 1}\n",
               test::urdf().c_str(), test::plantYaml().c_str());
  std::fclose(f);
  const auto r = test::run("verify --config " + cfg + " --out " + dir + "/out");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("controller.psc.kdm"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
}
