// The right-hand side by the articulated-body algorithm (Plant::rhsArticulated) against
// Simbody's realisation (Plant::rhs), the reference it must reproduce; and the Jacobian's
// closed-form kinematic map N(q) against difference quotients of Simbody's q_dot; and the
// per-tick observation from the same model (Plant::observeArticulated) against Plant::observe.
#include "bruce/model/plant.hpp"
#include "bruce/model/simulation.hpp"
#include "fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace bruce::model;

namespace {

PlantParams bruceParams() { return loadPlantParams(bruce::test::plantYaml()); }

/// A seeded random state around the stance: base tilted and sunk so that the sole points are in
/// contact (some sliding), springs deflected, every speed and motor rate non-zero.
Eigen::VectorXd randomState(Plant& p, std::mt19937& rng, double sink) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const Eigen::VectorXd q0 = p.stancePose(0.365);
  Eigen::VectorXd q = q0;
  for (int j = 0; j < q.size(); ++j) q[j] += 0.1 * U(rng);
  const Eigen::Vector3d rpy(0.05 * U(rng), 0.05 * U(rng), 0.3 * U(rng));
  const double h = p.standingBaseHeight(q, rpy);
  p.setPose(q, Eigen::Vector3d(0.01 * U(rng), 0.01 * U(rng), h - sink), rpy);
  Eigen::VectorXd y = p.state();
  const int nq = p.nq(), nu = p.nu();
  for (int i = 0; i < nu; ++i) y[nq + i] = 0.5 * U(rng);
  for (int i = 0; i < p.nz(); i += 2) {
    y[nq + nu + i] += 0.05 * U(rng);    // theta - q
    y[nq + nu + i + 1] = 2.0 * U(rng);  // motor rate
  }
  return y;
}

double relErr(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

}  // namespace

namespace {
/// rhsArticulated against rhs at 20 seeded random loaded states of the plant `pp`.
void expectEqualAtRandomStates(const PlantParams& pp) {
  Plant p(bruce::test::urdf(), pp);
  ASSERT_TRUE(p.hasArticulatedRhs());
  PushParams push;
  push.enabled = true;
  push.start = 0.0;
  push.duration = 1.0;
  push.force_W = Eigen::Vector3d(25.0, -10.0, 5.0);
  p.setPush(push);
  std::mt19937 rng(20261215);
  const int n = p.stateSize(), nq = p.nq(), nu = p.nu();
  int loaded_states = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd y = randomState(p, rng, trial % 4 == 0 ? -0.01 : 0.001);
    Eigen::VectorXd tau(p.numActuators());
    for (int a = 0; a < tau.size(); ++a) tau[a] = 3.0 * std::sin(1.3 * a + trial);
    p.setMotorTorques(tau);
    p.setSettleDamping(trial % 3 == 0 ? 2.0 : 0.0);
    const double t = 0.5;
    // NaN-filled outputs: a slot an evaluation leaves unwritten (the free base's unused q of
    // Simbody's Euler-angle mode) must fail the comparison, not pass on whatever memory held.
    Eigen::VectorXd ref = Eigen::VectorXd::Constant(n, std::nan("")), aba = ref;
    ASSERT_EQ(p.rhs(t, y.data(), ref.data()), 0);
    ASSERT_EQ(p.rhsArticulated(t, y.data(), aba.data()), 0);
    p.setState(y);
    bruce::Observation o = p.makeObservation();
    if (o.normal_force_total > 1.0) ++loaded_states;
    // q_dot exact to rounding; accelerations (every joint, the base) and motor rows to 1e-10 of
    // the largest (the contacts' stiff forces make them of order 1e2..1e4).
    EXPECT_LT(relErr(aba.head(nq), ref.head(nq)), 1e-13) << "trial " << trial;
    EXPECT_LT(relErr(aba.segment(nq, nu), ref.segment(nq, nu)), 1e-10) << "trial " << trial;
    if (p.nz() > 0) {  // the rigid plant has no motor states
      EXPECT_LT(relErr(aba.tail(p.nz()), ref.tail(p.nz())), 1e-12) << "trial " << trial;
    }
    for (int i = 0; i < nu; ++i)
      EXPECT_NEAR(aba[nq + i], ref[nq + i], 1e-10 * std::max(1.0, std::abs(ref[nq + i])))
          << "u " << i << " trial " << trial;
  }
  EXPECT_GE(loaded_states, 10);  // the contact forces were exercised
}
}  // namespace

TEST(ArticulatedRhs, EqualsSimbodysAtRandomStates) { expectEqualAtRandomStates(bruceParams()); }

TEST(ArticulatedRhs, EqualsSimbodysOnTheRigidPlant) {
  // The bundled rigid configuration (data/configs/stand_push_rigid.yaml): no motor states, the
  // torque on the link.
  PlantParams pp = bruceParams();
  pp.makeRigid();
  expectEqualAtRandomStates(pp);
}

TEST(ArticulatedRhs, SimulationWithItFollowsSimbodysTrajectory) {
  // 50 ms of a dropped stance (contact impacts) under CVODE at a tight tolerance: the two RHS
  // give the same trajectory to well below the integration tolerance's effect on the CoM.
  PlantParams pp = bruceParams();
  auto run = [&](bool articulated) {
    Plant p(bruce::test::urdf(), pp);
    const Eigen::VectorXd q = p.stancePose(0.365);
    const double h = p.standingBaseHeight(q, Eigen::Vector3d::Zero());
    p.setPose(q, Eigen::Vector3d(0, 0, h + 0.002), Eigen::Vector3d(0.01, 0.0, 0.0));
    IntegratorOptions o;
    o.cvode.rtol = 1e-9;
    o.articulated_rhs = articulated;
    Simulation sim(p, o, 1e-3);
    sim.runUntil(0.05);
    return p.com();
  };
  const Eigen::Vector3d a = run(true), b = run(false);
  EXPECT_LT((a - b).norm(), 1e-8);
}

namespace {
/// observeArticulated against observe (Simbody's realisation and calcStationJacobian) at 20
/// seeded random loaded states: every kinematic entry to 1e-12 (lengths of order 1 m, speeds of
/// order 1 m/s), the contact forces, which multiply the sinking depth by a stiffness of 2e6
/// N/m^1.5, to 1e-10 of the largest; the joint and motor entries are copies (exact).
void expectEqualObservations(const PlantParams& pp) {
  Plant p(bruce::test::urdf(), pp);
  ASSERT_TRUE(p.hasArticulatedRhs());
  std::mt19937 rng(20261216);
  bruce::Observation ref = p.makeObservation(), aba = p.makeObservation();
  int loaded_states = 0;
  for (int trial = 0; trial < 20; ++trial) {
    p.setState(randomState(p, rng, trial % 4 == 0 ? -0.01 : 0.001));
    p.setTime(0.1 * trial);
    p.observe(ref);
    aba.contact_jacobian[0].setConstant(std::nan(""));  // an unwritten entry must fail
    p.observeArticulated(aba);
    if (ref.normal_force_total > 1.0) ++loaded_states;
    const std::string at = "trial " + std::to_string(trial);
    EXPECT_EQ(aba.t, ref.t) << at;
    EXPECT_LT((aba.base_pos_W - ref.base_pos_W).cwiseAbs().maxCoeff(), 1e-12) << at;
    EXPECT_LT((aba.base_R_W - ref.base_R_W).cwiseAbs().maxCoeff(), 1e-12) << at;
    EXPECT_LT(aba.base_quat_W.angularDistance(ref.base_quat_W), 1e-12) << at;
    EXPECT_LT((aba.base_omega_W - ref.base_omega_W).cwiseAbs().maxCoeff(), 1e-12) << at;
    EXPECT_LT((aba.base_vel_W - ref.base_vel_W).cwiseAbs().maxCoeff(), 1e-12) << at;
    EXPECT_LT((aba.com_W - ref.com_W).cwiseAbs().maxCoeff(), 1e-12) << at;
    EXPECT_LT((aba.com_vel_W - ref.com_vel_W).cwiseAbs().maxCoeff(), 1e-12) << at;
    EXPECT_EQ(aba.joint_pos, ref.joint_pos) << at;
    EXPECT_EQ(aba.joint_vel, ref.joint_vel) << at;
    EXPECT_EQ(aba.motor_pos, ref.motor_pos) << at;
    EXPECT_EQ(aba.motor_vel, ref.motor_vel) << at;
    EXPECT_EQ(aba.u, ref.u) << at;
    double fmax = 1.0;
    for (int k = 0; k < bruce::kNumContacts; ++k)
      fmax = std::max(fmax, ref.contact_force_W[k].cwiseAbs().maxCoeff());
    for (int k = 0; k < bruce::kNumContacts; ++k) {
      const std::string atk = at + " contact " + std::to_string(k);
      EXPECT_LT((aba.contact_pos_W[k] - ref.contact_pos_W[k]).cwiseAbs().maxCoeff(), 1e-12) << atk;
      EXPECT_LT((aba.contact_vel_W[k] - ref.contact_vel_W[k]).cwiseAbs().maxCoeff(), 1e-12) << atk;
      EXPECT_LT((aba.contact_force_W[k] - ref.contact_force_W[k]).cwiseAbs().maxCoeff(), 1e-10 * fmax) << atk;
      ASSERT_TRUE(aba.contact_jacobian[k].allFinite()) << atk;
      EXPECT_LT((aba.contact_jacobian[k] - ref.contact_jacobian[k]).cwiseAbs().maxCoeff(), 1e-12) << atk;
    }
    EXPECT_NEAR(aba.normal_force_total, ref.normal_force_total, 1e-10 * fmax) << at;
    EXPECT_EQ(aba.zmp_valid, ref.zmp_valid) << at;
    if (ref.zmp_valid) {
      EXPECT_LT((aba.zmp_W - ref.zmp_W).cwiseAbs().maxCoeff(), 1e-10) << at;
    }
  }
  EXPECT_GE(loaded_states, 10);
}
}  // namespace

TEST(ArticulatedObservation, EqualsSimbodysAtRandomStates) { expectEqualObservations(bruceParams()); }

TEST(ArticulatedObservation, EqualsSimbodysOnTheRigidPlant) {
  PlantParams pp = bruceParams();
  pp.makeRigid();
  expectEqualObservations(pp);
}

TEST(ClosedFormN, JacobianKinematicBlockIsTheDerivativeOfSimbodysQdot) {
  // q_dot = N(q) u is linear in u: central differences of Simbody's rhs in u give N to
  // rounding; the Jacobian's block dq_dot/du must equal it.
  PlantParams pp = bruceParams();
  Plant p(bruce::test::urdf(), pp);
  std::mt19937 rng(7);
  const int n = p.stateSize(), nq = p.nq(), nu = p.nu();
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd y = randomState(p, rng, 0.0);
    Eigen::MatrixXd J(n, n);
    p.approximateJacobian(0.0, y.data(), J.data());
    Eigen::VectorXd fp(n), fm(n);
    for (int j = 0; j < nu; ++j) {
      Eigen::VectorXd yp = y, ym = y;
      const double d = 1e-3;
      yp[nq + j] += d;
      ym[nq + j] -= d;
      p.rhs(0.0, yp.data(), fp.data());
      p.rhs(0.0, ym.data(), fm.data());
      const Eigen::VectorXd col = (fp.head(nq) - fm.head(nq)) / (2 * d);
      EXPECT_LT((J.block(0, nq + j, nq, 1) - col).cwiseAbs().maxCoeff(), 1e-11) << "u " << j;
    }
    EXPECT_TRUE(J.block(0, 0, nq, nq).isZero(0.0));
  }
}
