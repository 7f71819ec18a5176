// Link side of identification: the plant's inverse dynamics against its forward dynamics, the
// link damping N from hanging logs (noise-free and with the sensor model), the cases where N
// cannot be identified, and the motor-side Coulomb friction of the plant recovered from a log.
#include "bruce/common/error.hpp"
#include "bruce/identification/identify.hpp"
#include "bruce/identification/link_damping.hpp"
#include "bruce/identification/recorder.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_params.hpp"
#include "fixtures.hpp"
#include "ident_synth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

using namespace bruce::identification;

namespace {

bruce::model::PlantParams nominal() { return bruce::model::loadPlantParams(bruce::test::plantYaml()); }

std::string write(const std::string& name, const std::string& text) {
  static const std::string d = bruce::test::tempDir("ident_link");
  const std::string p = d + "/" + name;
  std::ofstream(p) << text;
  return p;
}

const std::vector<std::string> kRightLeg{"hip_yaw_r", "hip_pitch_r", "hip_roll_r", "knee_pitch_r",
                                         "ankle_pitch_r"};

}  // namespace

TEST(IdentLink, InverseDynamicsBalancesTheForwardModel) {
  // Closed form: at any state, the accelerations of the forward model put back into the inverse
  // dynamics give exactly the plant's joint torques: K (theta - q) - N q_d (elastic), the servo
  // minus N q_d (held), -N q_d (passive).
  bruce::test::HangingRobot hanging(nominal());
  bruce::model::Plant& plant = *hanging.plant;
  bruce::model::PlantParams pp = hanging.params;
  hanging.setPose(hangingPose(plant.jointNames(), pp));
  Eigen::VectorXd y = plant.state();
  const int nq = plant.nq(), nu = plant.nu();
  ASSERT_EQ(nq, plant.numJoints());
  for (int i = 0; i < nq; ++i) y[i] += 0.1 * std::sin(1.3 * i), y[nq + i] = 0.7 * std::cos(0.8 * i);
  for (int i = 0; i < plant.nz(); i += 2) y[nq + nu + i] = y[i / 2] + 0.02, y[nq + nu + i + 1] = 0.3;
  plant.setState(y);
  Eigen::VectorXd yd(y.size());
  ASSERT_EQ(plant.rhs(0.0, y.data(), yd.data()), 0);
  Eigen::VectorXd q(nq), u(nq), ud(nq), tau;
  for (int j = 0; j < nq; ++j)
    q[j] = y[plant.jointQIndex(j)], u[j] = y[nq + plant.jointUIndex(j)],
    ud[j] = yd[nq + plant.jointUIndex(j)];
  plant.inverseDynamics(q, u, ud, tau);
  const auto& names = plant.jointNames();
  int elastic = 0;
  for (int j = 0; j < nq; ++j) {
    const bruce::model::JointParams* jp = pp.find(names[static_cast<std::size_t>(j)]);
    double expect = -(jp ? jp->link_damping : 0.0) * u[j];
    if (jp && jp->mode == bruce::model::JointMode::Elastic) {
      const int a =
          static_cast<int>(std::find(plant.actuatorNames().begin(), plant.actuatorNames().end(), jp->name) -
                           plant.actuatorNames().begin());
      expect += jp->stiffness * (y[nq + nu + 2 * a] - q[j]);
      ++elastic;
    } else if (jp && jp->mode == bruce::model::JointMode::Held) {
      expect += jp->hold_kp * (jp->hold_position - q[j]) - jp->hold_kd * u[j];
    }
    EXPECT_NEAR(tau[j], expect, 1e-9 * (1 + std::abs(expect))) << names[static_cast<std::size_t>(j)];
  }
  EXPECT_EQ(elastic, 10);
  pp.floating_base = true;
  bruce::model::Plant floating(bruce::test::urdf(), pp);
  EXPECT_THROW(floating.inverseDynamics(q, u, ud, tau), std::invalid_argument);
}

TEST(IdentLink, ZeroPhaseFilterAndDifferencesOnASine) {
  // A 5 Hz sine through the 20 Hz zero-phase Butterworth: no delay, gain |H|^2 =
  // 1 / (1 + (f/fc)^4) (4th order), and the 5-point differences within (w h)^4 / 30.
  const double h = 1e-3, f = 5.0, w = 2 * M_PI * f;
  Eigen::VectorXd x(4000);
  for (int k = 0; k < x.size(); ++k) x[k] = std::sin(w * k * h);
  const Eigen::VectorXd y = zeroPhaseLowPass(x, 20.0, h);
  const double gain = 1.0 / (1.0 + std::pow(std::tan(M_PI * f * h) / std::tan(M_PI * 20.0 * h), 4));
  double worst = 0;
  for (int k = 1000; k < 3000; ++k) worst = std::max(worst, std::abs(y[k] - gain * x[k]));
  EXPECT_LT(worst, 1e-6);
  Eigen::VectorXd d1, d2;
  centralDifferences(x, h, d1, d2);
  double e1 = 0, e2 = 0;
  for (int k = 2; k + 2 < x.size(); ++k)
    e1 = std::max(e1, std::abs(d1[k] - w * std::cos(w * k * h))),
    e2 = std::max(e2, std::abs(d2[k] + w * w * std::sin(w * k * h)));
  EXPECT_LT(e1, 1.2 * std::pow(w * h, 4) / 30 * w);
  EXPECT_LT(e2, 1.2 * std::pow(w * h, 4) / 90 * w * w);
}

TEST(IdentLink, NoiseFreeHangingLogGivesLinkDamping) {
  // Truth N = 0.004 (twice the nominal value, so the estimate cannot come from the nominal file).
  RecordOptions o = bruce::test::noiseFreeHanging(kRightLeg, 4.0, 0.3, 21);
  o.integrator.cvode.rtol = 1e-8;
  const double n_truth = 0.004;
  o.modify = [&](bruce::model::PlantParams& p) {
    for (auto& j : p.joints)
      if (j.mode == bruce::model::JointMode::Elastic) j.link_damping = n_truth;
  };
  const Recording r = record(o);
  const MotorLog log = readMotorLog(write("noise_free.csv", r.csv));
  LinkDampingOptions lo;
  lo.urdf = bruce::test::urdf();
  const std::vector<LinkDampingEstimate> est = identifyLinkDamping({log}, nominal(), kRightLeg, lo);
  ASSERT_EQ(est.size(), kRightLeg.size());
  for (const LinkDampingEstimate& e : est) {
    std::printf(
        "  %-14s N %.6g (truth %.4g) sigma %.2g, K_link %.5g, rms rate %.3g rad/s, rms tau_ID %.3g N m, "
        "rms residual %.3g N m  %s\n",
        e.joint.c_str(), e.raw_value, n_truth, e.sigma, e.link_stiffness, e.rms_rate, e.rms_id_torque,
        e.rms_residual, e.message.c_str());
    ASSERT_TRUE(e.attempted) << e.message;
    // Tolerance from the differentiation error: the inverse dynamics runs on the exact-rate
    // samples and the zero-phase filter acts on every term alike, so what is left is the error of
    // the 5-point second difference, (w h)^4 / 90 of the inertial torque: 2.8e-6 at the 20 Hz
    // cutoff. Against the damping torque, rms tau_ID / (N rms q_d) <= 300 here (checked), that
    // is at most 8.4e-4 of N. Allowed: 1e-3 (CVODE at rtol 1e-8 and 12 digits are far below).
    EXPECT_TRUE(e.identifiable) << e.message;
    const double ratio = e.rms_id_torque / (n_truth * e.rms_rate);
    EXPECT_LT(ratio, 300.0) << e.joint;
    EXPECT_NEAR(e.raw_value, n_truth, 1e-3 * n_truth) << e.joint;
  }
}

TEST(IdentLink, RealisticSensorsTruthWithinThreeSigmaOrFlagged) {
  // The bundled hanging log (12 s, realistic sensor model, seed 101; truth N = 0.002) through
  // identify(): the motor-side K fixes the spring torque of the link-side balance.
  const MotorLog log = readMotorLog(bruce::test::source("data/logs/hanging_multisine.csv"));
  const auto truth =
      bruce::model::loadPlantParams(bruce::test::source("data/logs/hanging_multisine.truth.yaml"));
  IdentifyOptions o;
  o.link.urdf = bruce::test::urdf();
  const IdentifyResult r = identify({log}, nominal(), o);
  int identified = 0;
  for (const JointResult& jr : r.joints) {
    const LinkDampingEstimate& e = jr.link_damping;
    const double t = truth.find(e.joint)->link_damping;
    std::printf("  %-14s N %.5g +- %.2g (1 sigma; truth %.4g, z %.2f), K used %.5g (%s), K_l %.5g  %s\n",
                e.joint.c_str(), e.raw_value, e.sigma, t, e.sigma > 0 ? (e.raw_value - t) / e.sigma : 0.0,
                e.stiffness_used, e.stiffness_fixed ? "motor side" : "fitted", e.link_stiffness,
                e.message.c_str());
    ASSERT_TRUE(e.attempted) << e.message;
    if (e.identifiable) {
      ++identified;
      EXPECT_LE(std::abs(e.raw_value - t), 3 * e.sigma) << e.joint;
    } else {
      EXPECT_NE(e.message.find("not identifiable"), std::string::npos);
    }
  }
  EXPECT_GE(identified, 1);
  // Written into the plant file where identified.
  const auto out = applyResult(nominal(), r);
  for (const JointResult& jr : r.joints) {
    if (jr.link_damping.identifiable) {
      EXPECT_EQ(out.find(jr.joint)->link_damping, jr.link_damping.value);
    }
  }
}

TEST(IdentLink, NotIdentifiableWithoutLinkColumnsOrFixedBase) {
  MotorLog log;
  log.source = "motor_only.csv";
  log.dt = 1e-3;
  log.time = Eigen::VectorXd::LinSpaced(2000, 0.0, 1.999);
  log.meta["experiment"] = "hanging";
  JointSeries j;
  j.name = "knee_pitch_r";
  j.theta = j.dtheta = j.tau = Eigen::VectorXd::Zero(2000);
  log.joints.push_back(j);
  LinkDampingOptions lo;
  lo.urdf = bruce::test::urdf();
  auto e = identifyLinkDamping({log}, nominal(), {"knee_pitch_r"}, lo);
  EXPECT_FALSE(e[0].identifiable);
  EXPECT_FALSE(e[0].attempted);
  EXPECT_NE(e[0].message.find("no link-side columns"), std::string::npos) << e[0].message;
  log.joints[0].has_link = true;
  log.joints[0].q = log.joints[0].dq = Eigen::VectorXd::Zero(2000);
  log.meta["experiment"] = "standing";
  e = identifyLinkDamping({log}, nominal(), {"knee_pitch_r"}, lo);
  EXPECT_FALSE(e[0].identifiable);
  EXPECT_NE(e[0].message.find("not a hanging"), std::string::npos) << e[0].message;
  // A still link: no information about N, reported as such (never a number).
  log.meta["experiment"] = "hanging";
  e = identifyLinkDamping({log}, nominal(), {"knee_pitch_r"}, lo);
  EXPECT_FALSE(e[0].identifiable);
  EXPECT_NE(e[0].message.find("not identifiable"), std::string::npos) << e[0].message;
}

TEST(IdentLink, MotorCoulombFrictionRecoveredAndWritten) {
  // The plant's motor-side Coulomb friction (F_c tanh(theta_dot / v_s)) in the recorder's truth,
  // identified back from a noise-free hanging log and written into plant.yaml.
  const RecordOptions o = bruce::test::noiseFreeHangingWith(
      "knee_pitch_r", 2.0, 0.2, 5,
      [](bruce::model::JointParams& j) { j.motor_coulomb = 0.05, j.motor_coulomb_velocity = 0.5; });
  const Recording r = record(o);
  EXPECT_EQ(r.truth.find("knee_pitch_r")->motor_coulomb, 0.05);
  const MotorLog log = readMotorLog(write("coulomb.csv", r.csv));
  const IdentifyResult res = identify({log}, nominal(), {});
  const JointResult& jr = res.joints[0];
  std::printf("recorder with F_c 0.05, noise-free: K %.4f D %.6f J %.7f F_c %.6f (%s)\n", jr.params[0].value,
              jr.params[1].value, jr.params[2].value, jr.params[3].value, jr.message.c_str());
  ASSERT_TRUE(jr.fitted && jr.converged) << jr.message;
  ASSERT_TRUE(jr.params[3].identifiable);
  // Same smooth sign in plant and model; what remains is the 2-substep RK4 of the fit and the
  // Hermite link interpolation (K within 0.01 %, D within 0.3 % in the F_c = 0 case): 2 %.
  EXPECT_NEAR(jr.params[3].value, 0.05, 0.02 * 0.05);
  EXPECT_NEAR(jr.params[0].value, 250.0, 0.005 * 250.0);
  const auto out = applyResult(nominal(), res);
  EXPECT_NEAR(out.find("knee_pitch_r")->motor_coulomb, jr.params[3].value, 1e-15);
  const std::string path = write("plant_fc.yaml", "");
  bruce::model::savePlantParams(out, path);
  const auto back = bruce::model::loadPlantParams(path);
  EXPECT_EQ(back.find("knee_pitch_r")->motor_coulomb, out.find("knee_pitch_r")->motor_coulomb);
  EXPECT_EQ(back.find("knee_pitch_r")->motor_coulomb_velocity, 0.5);
  EXPECT_EQ(back.find("hip_pitch_r")->motor_coulomb, 0.0);
}

TEST(IdentLink, PlantYamlRejectsNegativeCoulombFriction) {
  std::ifstream in(bruce::test::plantYaml());
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto at = text.find("knee_pitch_r:");
  ASSERT_NE(at, std::string::npos);
  const auto brace = text.find('{', at);
  ASSERT_NE(brace, std::string::npos);
  text.insert(brace + 1, "motor_coulomb: -0.1, ");
  const std::string p = write("bad_fc.yaml", text);
  try {
    bruce::model::loadPlantParams(p);
    FAIL() << "accepted a negative motor_coulomb";
  } catch (const bruce::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("motor_coulomb"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad_fc.yaml"), std::string::npos) << e.what();
  }
}
