// Physical invariants and closed-form reference systems.
#include "bruce/model/dissipation.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/simulation.hpp"
#include "fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <vector>

using namespace bruce::model;

namespace {

PlantParams bruceParams() { return loadPlantParams(bruce::test::plantYaml()); }

/// Stance pose, floating, with springs deflected and the body moving.
void perturbedStance(Plant& p, double height) {
  const Eigen::VectorXd q = p.stancePose(0.365);
  p.setPose(q, Eigen::Vector3d(0, 0, height), Eigen::Vector3d(0.02, -0.03, 0.01));
  Eigen::VectorXd y = p.state();
  for (int i = 0; i < p.nz(); i += 2) y[p.nq() + p.nu() + i] += 0.05 * ((i / 2) % 3 - 1);  // theta - q
  for (int i = 0; i < p.nu(); ++i) y[p.nq() + i] = 0.3 * std::sin(1.7 * i);
  for (int i = 1; i < p.nz(); i += 2) y[p.nq() + p.nu() + i] = 0.5 * std::cos(0.9 * i);
  p.setState(y);
}

/// BDF damps undamped oscillations numerically: at rtol 1e-10 the 60-400 Hz elastic modes lose
/// ~4e-6 of the energy in 2 s (RungeKuttaMerson loses 3e-9). 1e-12 keeps CVODE's own drift near 1e-7.
IntegratorOptions tight(double rtol = 1e-12) {
  IntegratorOptions o;
  o.cvode.rtol = rtol;
  o.cvode.atol = rtol * 1e-2;
  return o;
}

/// The stance at rest 5 mm above its standing height: dropped onto the compliant ground.
void dropStance(Plant& p) {
  const Eigen::VectorXd q = p.stancePose(0.365);
  const double h = p.standingBaseHeight(q, Eigen::Vector3d::Zero());
  p.setPose(q, Eigen::Vector3d(0, 0, h + 0.005), Eigen::Vector3d::Zero());
}

struct OneJoint {
  std::string dir, urdf, plant;
  double I = 2.0e-3, K = 40.0, J = 1.5e-3;
};

/// A fixed base and one link on an elastic revolute joint (no gravity, no damping):
/// the relative angle r = theta - q obeys r'' = -K (1/I + 1/J) r.
OneJoint oneJoint(double motor_damping = 0.0) {
  OneJoint s;
  s.dir = bruce::test::tempDir("onejoint");
  s.urdf = s.dir + "/one.urdf";
  s.plant = s.dir + "/one.yaml";
  std::ofstream(s.urdf) << R"(<robot name="one">
  <link name="base_link"><inertial><origin xyz="0 0 0"/><mass value="1"/>
    <inertia ixx="1e-2" iyy="1e-2" izz="1e-2" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0 0 0"/><mass value="0.5"/>
    <inertia ixx="1e-3" iyy="1e-3" izz=")"
                        << s.I << R"(" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
</robot>)";
  std::ofstream(s.plant) << "gravity: 0\nfloating_base: false\njoints:\n  j1: {mode: elastic, stiffness: "
                         << s.K << ", link_damping: 0, motor_inertia: " << s.J
                         << ", motor_damping: " << motor_damping
                         << "}\ncontact:\n  enabled: false\n  points:\n"
                            "    r_toe: {frame: base_link}\n    r_heel: {frame: base_link}\n"
                            "    l_toe: {frame: arm}\n    l_heel: {frame: arm}\n";
  return s;
}

double relativeAngleError(IntegratorType type, double rtol) {
  OneJoint s = oneJoint();
  Plant p(s.urdf, loadPlantParams(s.plant));
  const double delta = 0.1, w = std::sqrt(s.K * (1 / s.I + 1 / s.J));
  Eigen::VectorXd y = Eigen::VectorXd::Zero(p.stateSize());
  y[p.nq() + p.nu()] = delta;  // theta = delta, q = 0, at rest
  p.setState(y);
  IntegratorOptions o;
  o.type = type;
  o.cvode.rtol = rtol;
  o.cvode.atol = rtol * 1e-2;
  Simulation sim(p, o);
  double worst = 0;
  sim.runUntil(0.5, [&](const bruce::Observation& obs, const Eigen::VectorXd&) {
    const double r = obs.motor_pos[0] - obs.joint_pos[0];
    worst = std::max(worst, std::abs(r - delta * std::cos(w * obs.t)));
  });
  return worst / delta;
}

}  // namespace

TEST(Dynamics, SingleElasticJointNaturalFrequency) {
  // Closed form: omega = sqrt(K (1/I + 1/J)); 0.5 s holds ~14 periods.
  EXPECT_LT(relativeAngleError(IntegratorType::Cvode, 1e-10), 1e-6);
}

TEST(Dynamics, CvodeAndCpodesBothCorrectInOneProcess) {
  // Debian's Simbody carries an old bundled SUNDIALS; the project links its own CVODE privately
  // (docs/theory.md section 7). Both must give the closed-form answer in the same process.
  const double cv = relativeAngleError(IntegratorType::Cvode, 1e-9);
  const double cp = relativeAngleError(IntegratorType::CPodes, 1e-9);
  const double cv2 = relativeAngleError(IntegratorType::Cvode, 1e-9);
  EXPECT_LT(cv, 1e-5);
  EXPECT_LT(cp, 1e-5);
  EXPECT_EQ(cv, cv2);  // CPodes in between did not disturb CVODE
}

TEST(Dynamics, EnergyConservedWithoutGravityContactsOrDamping) {
  PlantParams pp = bruceParams();
  pp.removeDamping();
  pp.contact.enabled = false;
  pp.gravity = 0;
  Plant p(bruce::test::urdf(), pp);
  perturbedStance(p, 0.5);
  const double e0 = p.totalEnergy();
  ASSERT_GT(e0, 0.01);
  Simulation sim(p, tight());
  double worst = 0;
  sim.runUntil(2.0, [&](const bruce::Observation&, const Eigen::VectorXd&) {
    worst = std::max(worst, std::abs(p.totalEnergy() - e0));
  });
  EXPECT_LT(worst / e0, 1e-6) << "E0 = " << e0 << " J, worst drift " << worst << " J";
}

TEST(Dynamics, EnergyConservedInFreeFall) {
  PlantParams pp = bruceParams();
  pp.removeDamping();
  pp.contact.enabled = false;
  Plant p(bruce::test::urdf(), pp);
  perturbedStance(p, 0.5);
  const double e0 = p.totalEnergy();
  Simulation sim(p, tight(1e-10));
  double worst = 0;
  sim.runUntil(2.0, [&](const bruce::Observation&, const Eigen::VectorXd&) {
    worst = std::max(worst, std::abs(p.totalEnergy() - e0));
  });
  // Scale: the kinetic energy gained in 2 s of free fall, 1/2 m (g t)^2.
  const double scale = 0.5 * p.totalMass() * std::pow(9.80665 * 2.0, 2);
  EXPECT_LT(worst / scale, 1e-6);
}

TEST(Dynamics, EnergyNeverRisesWithDamping) {
  // Dropped from 5 mm onto the compliant ground, no motor torque: joints, motors and contacts
  // only dissipate. Allowed rise per tick: integration error at rtol 1e-9.
  Plant p(bruce::test::urdf(), bruceParams());
  dropStance(p);
  const IntegratorOptions o = tight(1e-9);
  Simulation sim(p, o);
  double prev = p.totalEnergy(), worst_rise = 0, total_drop = 0;
  const double e0 = prev;
  sim.runUntil(0.5, [&](const bruce::Observation&, const Eigen::VectorXd&) {
    const double e = p.totalEnergy();
    worst_rise = std::max(worst_rise, e - prev);
    prev = e;
  });
  total_drop = e0 - prev;
  EXPECT_GT(total_drop, 1e-3);                 // it did dissipate
  EXPECT_LT(worst_rise, 1e-7 * std::abs(e0));  // and never gained
}

TEST(Dynamics, DissipatedPowerIsTheRateOfEnergyLoss) {
  // model/dissipation.hpp against Simbody's energy: dropped from 5 mm onto the compliant ground, no
  // motor torque, every dissipative force at work (contact damping and friction, link and servo
  // damping, motor friction). The integral of the dissipated power must equal the fall of
  // totalEnergy. Sampled at 0.1 ms: the trapezoid's error is about (E_h - E_2h) / 3 (Richardson),
  // allowed three times that; CVODE at rtol 1e-9 holds the energy to about rtol |H|, allowed ten
  // times that.
  Plant p(bruce::test::urdf(), bruceParams());
  dropStance(p);
  const IntegratorOptions o = tight(1e-9);
  Simulation sim(p, o, 1e-4);
  std::vector<double> t{p.time()}, energy{p.totalEnergy()}, power{dissipatedPower(p).total()};
  double contact = 0;
  sim.runUntil(0.1, [&](const bruce::Observation&, const Eigen::VectorXd&) {
    const Dissipation d = dissipatedPower(p);
    contact += d.contact * 1e-4;  // its share, rectangle rule (printed and bounded below only)
    t.push_back(p.time());
    energy.push_back(p.totalEnergy());
    power.push_back(d.total());
  });
  const std::size_t n = (t.size() - 1) / 2 * 2;
  double e_h = 0, e_2h = 0;
  for (std::size_t k = 0; k < n; ++k) e_h += 0.5 * (power[k] + power[k + 1]) * (t[k + 1] - t[k]);
  for (std::size_t k = 0; k < n; k += 2) e_2h += 0.5 * (power[k] + power[k + 2]) * (t[k + 2] - t[k]);
  const double loss = energy[0] - energy[n];
  const double tol = std::abs(e_h - e_2h) + 10.0 * o.cvode.rtol * std::abs(energy[0]);
  std::printf(
      "drop: dissipated %.7g J (2h: %.7g J), of which contacts ~%.3g J; energy loss %.7g J; tolerance %.2g "
      "J\n",
      e_h, e_2h, contact, loss, tol);
  EXPECT_GT(contact, 0.1 * loss);  // the contact term carries a real share
  EXPECT_NEAR(e_h, loss, tol);
}

TEST(Dynamics, MotorCoulombFrictionOnlyDissipates) {
  // No gravity, contacts or viscous damping: the motor-side Coulomb friction F_c tanh(w / v_s)
  // is the only loss. Energy must never rise (allowance: CVODE at rtol 1e-10) and must fall by
  // the friction work, the integral of F_c tanh(w / v_s) w over the motors (trapezoid at 1 kHz on
  // the sampled motor rates: 2 % allowed for the quadrature of the fast elastic modes).
  PlantParams pp = bruceParams();
  pp.removeDamping();
  pp.contact.enabled = false;
  pp.gravity = 0;
  for (auto& j : pp.joints)
    if (j.mode == JointMode::Elastic) j.motor_coulomb = 0.02, j.motor_coulomb_velocity = 0.5;
  Plant p(bruce::test::urdf(), pp);
  perturbedStance(p, 0.5);
  const double e0 = p.totalEnergy();
  Simulation sim(p, tight(1e-10));
  auto friction_power = [&](const bruce::Observation& o) {
    double pw = 0;
    for (Eigen::Index a = 0; a < o.motor_vel.size(); ++a)
      pw += 0.02 * std::tanh(o.motor_vel[a] / 0.5) * o.motor_vel[a];
    return pw;
  };
  double prev = e0, worst_rise = 0, work = 0, p_prev = friction_power(sim.observation());
  sim.runUntil(0.5, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
    const double e = p.totalEnergy();
    worst_rise = std::max(worst_rise, e - prev);
    prev = e;
    const double pw = friction_power(o);
    work += 0.5 * (pw + p_prev) * 1e-3;
    p_prev = pw;
  });
  EXPECT_LT(worst_rise, 1e-7 * e0);
  EXPECT_GT(e0 - prev, 0.01 * e0);  // it did dissipate
  EXPECT_NEAR(e0 - prev, work, 0.02 * work) << "E0 " << e0 << " J";
}

TEST(Dynamics, MotorDampingDecaysTheElasticMode) {
  OneJoint s = oneJoint(0.05);
  Plant p(s.urdf, loadPlantParams(s.plant));
  Eigen::VectorXd y = Eigen::VectorXd::Zero(p.stateSize());
  y[p.nq() + p.nu()] = 0.1;
  p.setState(y);
  const double e0 = p.totalEnergy();
  Simulation sim(p, tight(1e-9));
  sim.runUntil(0.5);
  EXPECT_LT(p.totalEnergy(), 0.5 * e0);
}

TEST(Dynamics, ApproximateJacobianExactWhereTheModelIsLinear) {
  Plant p(bruce::test::urdf(), bruceParams());
  const Eigen::VectorXd q = p.stancePose(0.365);
  p.setPose(q, Eigen::Vector3d(0, 0, p.standingBaseHeight(q, Eigen::Vector3d::Zero())),
            Eigen::Vector3d::Zero());
  const int n = p.stateSize(), nq = p.nq(), nu = p.nu();
  Eigen::VectorXd y = p.state();
  Eigen::MatrixXd Ja(n, n);
  p.approximateJacobian(0.0, y.data(), Ja.data());
  const Eigen::MatrixXd Jfd = bruce::test::differenceJacobian(p, y);
  // d(u_dot)/d(theta) = M^-1 K: exact (the coupling is linear in theta).
  const auto blockErr = [&](int r0, int nr, int c0, int nc) {
    return (Ja.block(r0, c0, nr, nc) - Jfd.block(r0, c0, nr, nc)).norm() / Jfd.block(r0, c0, nr, nc).norm();
  };
  EXPECT_LT(blockErr(nq, nu, nq + nu, p.nz()), 1e-5);
  // Motor rows: exact.
  EXPECT_LT(blockErr(nq + nu, p.nz(), 0, n), 1e-5);
  // Whole u rows: the stiff terms dominate; what is left out (d M/d q, Coriolis, gravity) is small.
  EXPECT_LT(blockErr(nq, nu, 0, n), 0.05);
}

TEST(Dynamics, ObservedDynamicsSatisfyTheEquationsOfMotion) {
  // M u_dot + bias = tau_joints + sum_k J_k^T f_k, with u_dot from the plant's own RHS.
  PlantParams pp = bruceParams();
  Plant p(bruce::test::urdf(), pp);
  const Eigen::VectorXd q = p.stancePose(0.365);
  // Feet 0.5 mm deeper than static, springs deflected, everything moving.
  const double h = p.standingBaseHeight(q, Eigen::Vector3d(0.02, -0.03, 0.01));
  perturbedStance(p, h - 0.0005);
  const Eigen::VectorXd y = p.state();
  bruce::Observation o = p.makeObservation();
  p.observeDynamics(o);
  ASSERT_TRUE(o.has_dynamics);
  Eigen::VectorXd yd(p.stateSize());
  p.rhs(0.0, y.data(), yd.data());
  const Eigen::VectorXd udot = yd.segment(p.nq(), p.nu());
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(p.nu());
  for (int j = 0; j < p.numJoints(); ++j) {
    const JointParams* jp = pp.find(p.jointNames()[static_cast<std::size_t>(j)]);
    const double qj = o.joint_pos[j], uj = o.joint_vel[j];
    double f = -jp->link_damping * uj;
    if (jp->mode == JointMode::Held) f += jp->hold_kp * (jp->hold_position - qj) - jp->hold_kd * uj;
    tau[p.jointUIndex(j)] += f;
  }
  for (int a = 0; a < p.numActuators(); ++a) {
    const JointParams* jp = pp.find(p.actuatorNames()[static_cast<std::size_t>(a)]);
    tau[o.actuator_u[a]] += jp->stiffness * (o.motor_pos[a] - o.joint_pos[o.actuator_joint[a]]);
  }
  int loaded = 0;
  for (int k = 0; k < 4; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    tau += o.contact_jacobian[kk].transpose() * o.contact_force_W[kk];
    loaded += o.contact_force_W[kk].z() > 0;
  }
  EXPECT_GT(loaded, 0);
  const Eigen::VectorXd lhs = o.mass_matrix * udot + o.bias;
  EXPECT_LT((lhs - tau).norm(), 1e-8 * (1.0 + tau.norm())) << (lhs - tau).transpose();
  // J_dot u: the point acceleration is J u_dot + J_dot u; compare with a difference of velocities.
  const double dt = 1e-7;
  Eigen::VectorXd y2 = y + dt * yd;
  p.setState(y2);
  const bruce::Observation o2 = p.makeObservation();
  for (int k = 0; k < 4; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const Eigen::Vector3d acc_fd = (o2.contact_vel_W[kk] - o.contact_vel_W[kk]) / dt;
    const Eigen::Vector3d acc = o.contact_jacobian[kk] * udot + o.contact_bias_acc_W[kk];
    EXPECT_LT((acc - acc_fd).norm(), 1e-3 * (1.0 + acc.norm()));
  }
}
