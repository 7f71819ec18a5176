// The run configuration reads the YAML straight into the libraries' options structs and carries
// the plant's parameters (scenario/config.hpp): a key reaches the library's own field, an absent
// key leaves the library's default, the parameters handed over are the ones the plant is built
// from (not a file read again), and CVODE's "atol 0 = rtol / 100" is what the solver integrates
// with (against an explicit atol on an ODE with a closed-form solution). The trial of the ILC
// export is the one its replay runs (TrialSpec).
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/evaluate.hpp"
#include "bruce/ode/cvode_solver.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/controllers.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

using namespace bruce;

namespace {

std::string writeConfig(const std::string& tag, const std::string& body) {
  const std::string dir = test::tempDir(tag);
  const std::string path = dir + "/run.yaml";
  std::ofstream(path) << "model:\n  urdf: " << test::source("data/bruce/bruce.urdf")
                      << "\n  plant: " << test::plantYaml() << "\n"
                      << body;
  return path;
}

/// y' = -k y, y(0) = 1: y(t) = exp(-k t).
struct Decay : ode::OdeSystem {
  double k = 50.0;
  int size() const override { return 1; }
  int rhs(double, const double* y, double* ydot) override {
    ydot[0] = -k * y[0];
    return 0;
  }
};

std::vector<double> integrate(const ode::CvodeOptions& o) {
  Decay d;
  ode::CvodeSolver cv(d, o);
  double y = 1.0;
  cv.reset(0.0, &y);
  std::vector<double> out;
  for (int i = 1; i <= 20; ++i) {
    cv.setStopTime(0.01 * i);
    EXPECT_EQ(cv.advance(0.01 * i, &y), 0) << cv.errorMessage();
    out.push_back(y);
  }
  return out;
}

}  // namespace

TEST(RunConfigOptions, KeysReachTheControllersOwnOptions) {
  const std::string path = writeConfig("cfg_keys",
                                       "controller:\n  type: psc\n  kp: 42\n  qp_solver: bleic\n  psc:\n"
                                       "    k_dm: 0.03\n    k_cm: [1, 2, 3]\n    nominal_cic: false\n");
  const scenario::SimConfig c = scenario::loadSimConfig(path);
  EXPECT_EQ(c.controller.pd.kp, 42.0);
  EXPECT_EQ(c.controller.pd.kd, control::JointPdOptions{}.kd);  // absent: the library's default
  EXPECT_EQ(c.controller.qp.algorithm, control::QpAlgorithm::Bleic);
  const control::PscOptions& p = c.controller.psc.options;
  EXPECT_EQ(p.k_dm, 0.03);
  EXPECT_EQ(p.k_dj, control::PscOptions{}.k_dj);
  EXPECT_EQ(p.k_cm(0, 0), 1.0);
  EXPECT_EQ(p.k_cm(1, 1), 2.0);
  EXPECT_EQ(p.k_cm(2, 2), 3.0);
  EXPECT_EQ(p.k_cm(0, 1), 0.0);  // a diagonal, as the law expects
  EXPECT_FALSE(p.nominal_cic);
}

TEST(RunConfigOptions, IntegratorKeysReachCvodeOptions) {
  const std::string path =
      writeConfig("cfg_integ", "integrator:\n  rtol: 1.0e-6\n  atol: 1.0e-9\n  jacobian: difference\n");
  const scenario::SimConfig c = scenario::loadSimConfig(path);
  EXPECT_EQ(c.integrator.cvode.rtol, 1e-6);
  EXPECT_EQ(c.integrator.cvode.atol, 1e-9);
  EXPECT_FALSE(c.integrator.cvode.use_system_jacobian);
  EXPECT_EQ(c.integrator.cvode.delta_gamma_max_lsetup, ode::CvodeOptions{}.delta_gamma_max_lsetup);
}

TEST(RunConfigOptions, PlantParametersAreCarriedAndBuiltFrom) {
  scenario::SimConfig c = scenario::loadSimConfig(test::standConfig());
  const model::PlantParams file = model::loadPlantParams(c.plant);
  ASSERT_FALSE(c.plant_params.joints.empty());
  ASSERT_EQ(c.plant_params.joints.size(), file.joints.size());
  for (std::size_t i = 0; i < file.joints.size(); ++i)
    EXPECT_EQ(c.plant_params.joints[i].stiffness, file.joints[i].stiffness) << file.joints[i].name;
  // Parameters the caller changed (not in any file) are the ones the plant is built from.
  model::JointParams* j = nullptr;
  for (auto& jj : c.plant_params.joints)
    if (jj.mode == model::JointMode::Elastic) j = &jj;
  ASSERT_NE(j, nullptr);
  const double K = j->stiffness * 1.37 + 0.5;
  j->stiffness = K;
  const auto plant = scenario::makePlant(c);
  const std::string name = j->name;  // j points into c.plant_params, which setPlant replaces
  const model::JointParams* built = plant->params().find(name);
  ASSERT_NE(built, nullptr);
  EXPECT_EQ(built->stiffness, K);
  // setPlant replaces both the file and the parameters.
  scenario::setPlant(c, test::plantYaml());
  EXPECT_EQ(c.plant, test::plantYaml());
  ASSERT_NE(c.plant_params.find(name), nullptr);
  EXPECT_EQ(c.plant_params.find(name)->stiffness, file.find(name)->stiffness);
}

TEST(RunConfigOptions, CvodeAtolZeroIsRtolOverHundred) {
  ode::CvodeOptions implicit;  // atol 0: the documented default rtol / 100
  implicit.rtol = 1e-5;
  ode::CvodeOptions explicit_atol = implicit;
  explicit_atol.atol = implicit.rtol / 100.0;
  ode::CvodeOptions other = implicit;  // a different atol must integrate differently (the test bites)
  other.atol = 1e-3;
  const std::vector<double> a = integrate(implicit), b = integrate(explicit_atol), c = integrate(other);
  ASSERT_EQ(a.size(), b.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i], b[i]) << i;
    differs = differs || a[i] != c[i];
    // and it is a solution: within 100 x rtol of exp(-k t) (a global error over 20 stop times)
    EXPECT_NEAR(a[i], std::exp(-50.0 * 0.01 * static_cast<double>(i + 1)), 100 * implicit.rtol) << i;
  }
  EXPECT_TRUE(differs);
}

TEST(RunConfigOptions, ReplayRunsTheExportedTrial) {
  ilc::CompensationExport c;
  c.trial = {2.5, 0.25, 0.125, 0.75, 0.5};  // settle, warm-up, pre-push, window, tail
  c.error_signal = "reference";
  c.k_dcm = 2.0;
  c.lead = 3;
  const ilc::TrainerOptions o = ilc::replayOptions(c);
  EXPECT_EQ(o.trial.settle, 2.5);
  EXPECT_EQ(o.trial.warmup, 0.25);
  EXPECT_EQ(o.trial.pre_push, 0.125);
  EXPECT_EQ(o.trial.window, 0.75);
  EXPECT_EQ(o.trial.tail, 0.5);
  EXPECT_EQ(o.error, "reference");
  EXPECT_EQ(o.lead, 3);
  EXPECT_EQ(o.iterations, 0);
  EXPECT_FALSE(o.estimate);
}
