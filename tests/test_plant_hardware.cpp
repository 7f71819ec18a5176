// The hardware-like truth's plant laws (docs/hardware_truth.md): a payload mass, transmission
// backlash, the Stribeck rise of the motor friction with a sharp sign; each against its closed
// form, the analytic Jacobian against difference quotients of the right-hand side, and the energy
// balance of a run against the dissipated power.
#include "bruce/common/error.hpp"
#include "bruce/model/dissipation.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/simulation.hpp"
#include "fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

using namespace bruce::model;

namespace {

std::string hardwareYaml() { return bruce::test::source("data/bruce/plant_hardware.yaml"); }

JointParams elasticJoint() {
  JointParams j;
  j.mode = JointMode::Elastic;
  j.stiffness = 200;
  j.motor_inertia = 0.0018;
  return j;
}

TEST(HardwareTruth, PayloadAddsItsMassAndMovesTheCoMAsAPointMass) {
  const PlantParams nominal = loadPlantParams(bruce::test::plantYaml());
  const PlantParams hw = loadPlantParams(hardwareYaml());
  ASSERT_EQ(hw.payloads.size(), 1u);
  const Payload& py = hw.payloads[0];
  Plant a(bruce::test::urdf(), nominal), b(bruce::test::urdf(), hw);
  // The paper's 4.8 kg (docs/hardware_truth.md).
  EXPECT_NEAR(b.totalMass(), a.totalMass() + py.mass, 1e-12);
  EXPECT_NEAR(b.totalMass(), 4.8, 0.005);
  // Same pose in both: c_b = (M c_a + m p_W) / (M + m), p_W the payload point in the world.
  const Eigen::VectorXd q = a.stancePose(0.365);
  const Eigen::Vector3d base(0.1, -0.2, 0.4), rpy(0.05, -0.1, 0.3);
  a.setPose(q, base, rpy);
  b.setPose(q, base, rpy);
  Eigen::Vector3d p_W = Eigen::Vector3d::Constant(NAN);
  for (const auto& lp : a.linkPoses())
    if (lp.name == py.link) p_W = lp.position_W + lp.R_W * py.position;
  const Eigen::Vector3d expect = (a.totalMass() * a.com() + py.mass * p_W) / (a.totalMass() + py.mass);
  EXPECT_LT((b.com() - expect).norm(), 1e-12);
  EXPECT_GT((b.com() - a.com()).norm(), 1e-3);  // the payload does move it
}

TEST(HardwareTruth, BacklashSpringClosedFormAndEnergyConsistent) {
  JointParams j = elasticJoint();
  j.backlash = 0.004;
  const double h = 0.002;
  EXPECT_EQ(springTorque(j, 0.0015), 0.0);
  EXPECT_EQ(springTorque(j, -0.0015), 0.0);
  EXPECT_EQ(springSlope(j, 0.001), 0.0);
  EXPECT_DOUBLE_EQ(springTorque(j, 0.01), 200 * (0.01 - h));
  EXPECT_DOUBLE_EQ(springTorque(j, -0.01), 200 * (-0.01 + h));
  EXPECT_EQ(springSlope(j, 0.01), 200.0);
  // Energy: its derivative is the torque (central differences away from the kinks).
  for (double d : {-0.02, -0.005, 0.0, 0.001, 0.007, 0.03}) {
    const double e = 1e-7;
    EXPECT_NEAR((springEnergy(j, d + e) - springEnergy(j, d - e)) / (2 * e), springTorque(j, d), 1e-6) << d;
  }
  // Without backlash: the linear spring, bit for bit as before.
  j.backlash = 0;
  EXPECT_EQ(springTorque(j, 0.013), 200 * 0.013);
  EXPECT_EQ(springEnergy(j, 0.013), 0.5 * 200 * 0.013 * 0.013);
}

TEST(HardwareTruth, StribeckFrictionLevelsAndSlope) {
  JointParams j = elasticJoint();
  j.motor_coulomb = 0.03;
  j.motor_static_friction = 0.045;
  j.motor_stribeck_velocity = 0.05;
  j.motor_coulomb_velocity = 0.001;
  // Just past the sharp sign (w = 20 v_s), far below v_st: close to F_s; far above v_st: F_c.
  EXPECT_NEAR(motorDryFriction(j, 0.02), 0.03 + 0.015 * std::exp(-0.16), 1e-9);
  EXPECT_NEAR(motorDryFriction(j, 1.0), 0.03, 1e-9);
  EXPECT_NEAR(motorDryFriction(j, -1.0), -0.03, 1e-9);
  EXPECT_EQ(motorDryFriction(j, 0.0), 0.0);
  // The drop: the level falls with speed between the two.
  EXPECT_GT(motorDryFriction(j, 0.02), motorDryFriction(j, 0.08));
  for (double w : {-0.3, -0.04, 0.003, 0.02, 0.07, 0.5}) {
    const double e = 1e-8;
    EXPECT_NEAR((motorDryFriction(j, w + e) - motorDryFriction(j, w - e)) / (2 * e),
                motorDryFrictionSlope(j, w), 1e-5 * (1 + std::fabs(motorDryFrictionSlope(j, w))))
        << w;
  }
  // Without F_s the smooth Coulomb law, bit for bit.
  j.motor_static_friction = 0;
  volatile double w = 0.0007;  // not folded at compile time (GCC's folded tanh is correctly rounded)
  EXPECT_EQ(motorDryFriction(j, w), j.motor_coulomb * std::tanh(w / j.motor_coulomb_velocity));
}

/// Motor rows of the analytic Jacobian against central differences of the RHS, at a state whose
/// springs are deflected by `deflection` and whose motors turn at `rate` (away from the kinks).
double motorRowsError(Plant& p, double deflection, double rate) {
  const Eigen::VectorXd q = p.stancePose(0.365);
  p.setPose(q, Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d::Zero());
  Eigen::VectorXd y = p.state();
  const int n = p.stateSize(), nq = p.nq(), nu = p.nu(), nz = p.nz();
  for (int i = 0; i < nz; i += 2) {
    y[nq + nu + i] += (i % 4 ? 1 : -1) * deflection;
    y[nq + nu + i + 1] = (i % 4 ? -1 : 1) * rate;
  }
  p.setState(y);
  Eigen::MatrixXd Ja(n, n);
  p.approximateJacobian(0.0, y.data(), Ja.data());
  const Eigen::MatrixXd Jfd = bruce::test::differenceJacobian(p, y);
  return (Ja.bottomRows(nz) - Jfd.bottomRows(nz)).norm() / Jfd.bottomRows(nz).norm();
}

TEST(HardwareTruth, JacobianMotorRowsExactOutsideAndInsideTheBacklash) {
  Plant p(bruce::test::urdf(), loadPlantParams(hardwareYaml()));
  // Outside the band (0.02 rad > b/2 = 0.0015) at 0.3 rad/s (Stribeck tail): the full spring.
  EXPECT_LT(motorRowsError(p, 0.02, 0.3), 1e-5);
  // Inside the band (0.0005 rad): no spring at all in these rows, only friction and damping.
  EXPECT_LT(motorRowsError(p, 0.0005, 0.04), 1e-5);
}

TEST(HardwareTruth, EnergyFallsByTheDissipatedWork) {
  // No gravity or contacts: springs with backlash, link and motor damping and the Stribeck
  // friction, started deflected and moving. The energy lost over 0.2 s must equal the integral of
  // model/dissipation.hpp's power (trapezoid at 0.1 ms, Richardson estimate of its error, three
  // times allowed, plus 10 rtol |E|), and never rise.
  PlantParams pp = loadPlantParams(hardwareYaml());
  pp.contact.enabled = false;
  pp.gravity = 0;
  Plant p(bruce::test::urdf(), pp);
  const Eigen::VectorXd q = p.stancePose(0.365);
  p.setPose(q, Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d::Zero());
  Eigen::VectorXd y = p.state();
  for (int i = 0; i < p.nz(); i += 2) {
    y[p.nq() + p.nu() + i] += 0.03 * ((i / 2) % 3 - 1);
    y[p.nq() + p.nu() + i + 1] = 0.8 * std::cos(1.3 * i);
  }
  p.setState(y);
  IntegratorOptions o;
  o.cvode.rtol = 1e-9;
  o.cvode.atol = 1e-11;
  Simulation sim(p, o, 1e-4);
  std::vector<double> t{p.time()}, energy{p.totalEnergy()}, power{dissipatedPower(p).total()};
  double worst_rise = 0;
  sim.runUntil(0.2, [&](const bruce::Observation&, const Eigen::VectorXd&) {
    t.push_back(p.time());
    energy.push_back(p.totalEnergy());
    power.push_back(dissipatedPower(p).total());
    worst_rise = std::max(worst_rise, energy.back() - energy[energy.size() - 2]);
  });
  const std::size_t n = (t.size() - 1) / 2 * 2;
  double e_h = 0, e_2h = 0;
  for (std::size_t k = 0; k < n; ++k) e_h += 0.5 * (power[k] + power[k + 1]) * (t[k + 1] - t[k]);
  for (std::size_t k = 0; k < n; k += 2) e_2h += 0.5 * (power[k] + power[k + 2]) * (t[k + 2] - t[k]);
  const double loss = energy[0] - energy[n];
  const double tol = 3 * std::abs(e_h - e_2h) + 10.0 * o.cvode.rtol * std::abs(energy[0]);
  std::printf("hardware truth, passive 0.2 s: dissipated %.7g J, energy loss %.7g J, tolerance %.2g J\n", e_h,
              loss, tol);
  EXPECT_GT(loss, 0.05 * energy[0]);
  EXPECT_NEAR(e_h, loss, tol);
  EXPECT_LT(worst_rise, 1e-7 * energy[0]);
}

TEST(HardwareTruth, BadPayloadsAndLawsNameTheKey) {
  const std::string dir = bruce::test::tempDir("hw_bad");
  std::ifstream in(hardwareYaml());
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string good = buf.str();
  const auto expectError = [&](const std::string& from, const std::string& to, const std::string& fragment) {
    std::string text = good;
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    const std::string path = dir + "/plant.yaml";
    std::ofstream(path) << text;
    try {
      Plant p(bruce::test::urdf(), loadPlantParams(path));
      ADD_FAILURE() << "accepted: " << to;
    } catch (const bruce::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expectError("link: base_link", "link: no_such_link", "payloads.electronics.link");
  expectError("mass: 0.35", "mass: -1", "payloads.electronics.mass");
  expectError("mass: 0.35", "mass: .nan", "payloads.electronics.mass");
  expectError("backlash: 0.003", "backlash: 0.5", "backlash");
  expectError("motor_static_friction: 0.045", "motor_static_friction: -0.1", "motor_static_friction");
}

}  // namespace
