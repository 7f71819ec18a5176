// The Lyapunov audit (scenario/audit.hpp) on short simulations: a passive system passes, negative
// damping and an injected energy are flagged, the residual shrinks with dt at the expected
// order, a mismatched K shows up as model energy that grows with the mismatch, and the energy
// balance closes. `bruce verify`: exit codes and no partial output on bad input.
#include "bruce/control/joint_pd.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/scenario/audit.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/psc_run.hpp"
#include "bruce/scenario/run.hpp"
#include "psc_support.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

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
  model::PlantParams params = model::loadPlantParams(test::plantYaml());
  std::unique_ptr<model::Plant> plant;
  explicit Hanging(double motor_coulomb = 0.0) {
    params.floating_base = false;
    for (auto& j : params.joints)
      if (j.mode == model::JointMode::Elastic) j.motor_coulomb = motor_coulomb;
    plant = std::make_unique<model::Plant>(test::urdf(), params);
    // Near the static pose: legs straight down, arms at their servos' hold positions.
    Eigen::VectorXd q = Eigen::VectorXd::Zero(plant->numJoints());
    for (const auto& j : params.joints)
      if (j.mode == model::JointMode::Held) q[plant->jointIndex(j.name)] = j.hold_position;
    plant->setPose(q, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero());
    Eigen::VectorXd y = plant->state();
    const int nq = plant->nq(), nu = plant->nu();
    for (int i = 0; i < nu; ++i) y[nq + i] = 0.1 * std::sin(1.7 * i);
    for (int e = 0; e < plant->nz() / 2; ++e) y[nq + nu + 2 * e] += (e % 2 ? 0.002 : -0.002);
    plant->setState(y);
  }
  /// Audit a run of `duration` under `ctrl` with control period dt.
  scenario::AuditSummary run(Controller& ctrl, double k_dm, double dt, double duration, double inject_at = -1,
                             double inject = 0) {
    model::IntegratorOptions io;
    io.rtol = 1e-9;
    model::Simulation sim(*plant, io, dt);
    sim.setController(&ctrl);
    sim.start();
    scenario::AuditDesign d;
    d.passive = true;
    d.gains.k_dm = k_dm;
    d.c_z0 = plant->com().z();
    scenario::LyapunovAudit audit(*plant, d);
    audit.begin();
    const double t_end = sim.time() + duration;
    while (sim.time() < t_end - 1e-9) {
      const double t = sim.time();
      sim.step();
      audit.afterStep({}, (inject_at >= 0 && std::abs(t - inject_at) < 0.5 * dt) ? inject : 0.0);
    }
    return audit.summary();
  }
};

/// Settled standing robot handed over to PSC (controller model scaled), the default push
/// 0.05 s later; `duration` audited.
struct Standing {
  scenario::SimConfig cfg = scenario::loadSimConfig(test::standConfig());
  std::unique_ptr<model::Plant> plant;
  model::Snapshot snap;
  Standing() {
    cfg.push.enabled = false;
    plant = scenario::makePlant(cfg);
    snap = scenario::settledSnapshot(*plant, cfg, 1.0);
  }
  scenario::AuditSummary run(double k_scale, double dt, double duration, bool with_push = true,
                             double rtol = 1e-8) {
    scenario::AuditedPscSpec spec;
    spec.push = scenario::SimConfig::defaultPush();
    spec.push.enabled = with_push;
    spec.push.start = snap.t + 0.05;
    spec.actuators = test::pscActuators(plant->params());
    spec.actuators.stiffness *= k_scale;
    spec.integrator = cfg.integrator;
    spec.integrator.rtol = rtol;
    spec.control_dt = dt;  // the snapshot's tick is recounted in this period
    spec.t_end = snap.t + duration;
    const scenario::AuditedPscRun r = scenario::runAuditedPsc(*plant, snap, spec);
    EXPECT_TRUE(r.failure.empty()) << r.failure;
    return r.summary;
  }
};

}  // namespace

TEST(PscAudit, PassiveSystemPasses) {
  // Zero motor torque: nothing but the plant's own springs, servos and dampers.
  Hanging h;
  RateFeedback none(0.0);
  const scenario::AuditSummary s = h.run(none, 0.0, 1e-3, 0.5);
  std::printf("passive: worst window %.3g J, max step rho %.3g J\n", s.worst_rho, s.max_step_rho);
  EXPECT_FALSE(s.violated) << s.verdict;
  EXPECT_EQ(s.violations, 0);
  // The balance closes by construction; E_model is the integration error only.
  EXPECT_NEAR(s.VN - s.V0, -s.E_diss + s.E_ext + s.E_push_dcm + s.E_sat + s.E_deadzone + s.E_jump + s.E_model,
              1e-12);
  EXPECT_LT(std::abs(s.E_model), 1e-2 * s.E_diss);
  std::printf("passive: %s; E_diss %.4g J, E_model %.3g J\n", s.verdict.c_str(), s.E_diss, s.E_model);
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
  double prev = 0;
  for (double dt : {5e-4, 2.5e-4, 1.25e-4}) {
    Hanging h;
    RateFeedback none(0.0);
    const scenario::AuditSummary s = h.run(none, 0.0, dt, 0.2);
    if (prev > 0) {
      const double ratio = prev / s.sum_abs_rho;
      std::printf("passive dt %.0e: sum|rho| %.3g J, ratio %.2f\n", dt, s.sum_abs_rho, ratio);
      EXPECT_GT(ratio, 3.0);
      EXPECT_LT(ratio, 5.5);
    }
    prev = s.sum_abs_rho;
  }
}

TEST(PscAudit, PscResidualIsFirstOrderInDt) {
  // PSC cancels powers at the tick; the torque is then held while the cancelled powers drift:
  // rho_k = O(dt^2) per step, the sum over a fixed time O(dt): halving dt halves it.
  Standing st;
  // No push: while it acts the controller's DCM rate misses b F / m, a model error that does
  // not shrink with dt. The hand-over from the PD's stance to the CIC reference is the motion.
  double prev = 0;
  for (double dt : {1e-3, 5e-4, 2.5e-4}) {
    const scenario::AuditSummary s = st.run(1.0, dt, 0.25, false);
    if (prev > 0) {
      const double ratio = prev / s.sum_abs_rho;
      std::printf("PSC dt %.2e: sum|rho| %.3g J, ratio %.2f\n", dt, s.sum_abs_rho, ratio);
      EXPECT_GT(ratio, 1.5);
      EXPECT_LT(ratio, 3.0);
    }
    prev = s.sum_abs_rho;
  }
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
