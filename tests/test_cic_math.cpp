// control/: CF-CIC maths on synthetic inputs (no simulation): contact map and its pseudo-inverse,
// DCM identities, the controller law and its sign, no allocation in a step, push-recovery metrics.
#include "alloc_counter.hpp"
#include "bruce/common/observation.hpp"
#include "bruce/control/centroidal.hpp"
#include "bruce/control/cic.hpp"
#include "bruce/control/contact_map.hpp"
#include "bruce/control/metrics.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

using namespace bruce::control;

namespace {
constexpr double kG = 9.80665;
// BRUCE-like stance: toes 50 mm ahead of the ankle, heels 35 mm behind, feet 0.16 m apart.
std::array<Eigen::Vector3d, 4> stanceContacts() {
  return {Eigen::Vector3d(0.05, -0.08, 0), Eigen::Vector3d(-0.035, -0.08, 0), Eigen::Vector3d(0.05, 0.08, 0),
          Eigen::Vector3d(-0.035, 0.08, 0)};
}
const Eigen::Vector3d kCom(0.0075, 0.0, 0.365);

// An observation with a floating base (6 u's) and nj joints, of which the first na are actuated;
// random contact Jacobians.
bruce::Observation fakeObservation(int nj = 16, int na = 10, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  bruce::Observation o;
  const int nu = 6 + nj;
  o.t = 0.0;
  o.mass = 4.45;
  o.com_W = kCom;
  o.contact_pos_W = stanceContacts();
  o.joint_pos = Eigen::VectorXd::Zero(nj);
  o.joint_vel = Eigen::VectorXd::Zero(nj);
  o.motor_pos = Eigen::VectorXd::Zero(na);
  o.motor_vel = Eigen::VectorXd::Zero(na);
  o.actuator_joint.resize(na);
  o.actuator_u.resize(na);
  for (int a = 0; a < na; ++a) {
    o.actuator_joint[a] = a;
    o.actuator_u[a] = 6 + a;
  }
  o.u = Eigen::VectorXd::Zero(nu);
  for (auto& J : o.contact_jacobian) J = Eigen::MatrixXd::NullaryExpr(3, nu, [&]() { return U(rng); });
  for (auto& f : o.contact_force_W) f = Eigen::Vector3d(0, 0, o.mass * kG / 4);
  return o;
}
}  // namespace

// --- Contact map ---------------------------------------------------------------------------
TEST(CicContactMap, HatIsTheCrossProduct) {
  const Eigen::Vector3d a(0.3, -1.2, 2.0), b(-0.7, 0.4, 1.1);
  EXPECT_LT((hat(a) * b - a.cross(b)).norm(), 1e-15);
}

TEST(CicContactMap, PseudoInverseIsARightInverseAtFullRank) {
  ContactMap Phi;
  contactMap(stanceContacts(), kCom, Phi);
  ContactPinv pinv;
  ASSERT_TRUE(pinv.update(Phi));
  const Eigen::Matrix<double, 6, 6> P = Phi * pinv.matrix();
  // Relative damping 1e-3 perturbs the weakest direction by (1e-3 cond)^2.
  const double tol = 2 * std::pow(1e-3 * pinv.condition(), 2) + 1e-12;
  EXPECT_LT((P - Eigen::Matrix<double, 6, 6>::Identity()).cwiseAbs().maxCoeff(), tol);
  EXPECT_GT(pinv.condition(), 1.0);
  EXPECT_LT(pinv.condition(), 100.0);  // BRUCE's stance: well inside the damping's reach
  // Undamped: exact to round-off.
  ContactPinv exact(0.0);
  ASSERT_TRUE(exact.update(Phi));
  EXPECT_LT((Phi * exact.matrix() - Eigen::Matrix<double, 6, 6>::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  const Vector6d& sv = pinv.singularValues();
  std::printf("cond(Phi_c) standing = %.2f; singular values %.4f %.4f %.4f %.4f %.4f %.4f\n",
              pinv.condition(), sv[0], sv[1], sv[2], sv[3], sv[4], sv[5]);
}

TEST(CicContactMap, DistributedForcesReproduceTheWrench) {
  ContactMap Phi;
  contactMap(stanceContacts(), kCom, Phi);
  ContactPinv pinv;
  ASSERT_TRUE(pinv.update(Phi));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    Vector6d w;
    w << 5 * U(rng), 5 * U(rng), 43.6 + 10 * U(rng), 0.5 * U(rng), 0.5 * U(rng), 0.1 * U(rng);
    const Vector12d f = pinv.matrix() * w;
    const Vector6d back = Phi * f;
    EXPECT_LT((back - w).norm(), 1e-4 * w.norm());
    // Force rows: the sum of the point forces; moment rows: the moment about the CoM.
    Eigen::Vector3d F = Eigen::Vector3d::Zero(), M = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) {
      F += f.segment<3>(3 * k);
      M += (stanceContacts()[static_cast<std::size_t>(k)] - kCom).cross(Eigen::Vector3d(f.segment<3>(3 * k)));
    }
    EXPECT_LT((F - w.head<3>()).norm(), 1e-4 * w.norm());
    EXPECT_LT((M - w.tail<3>()).norm(), 1e-4 * w.norm());
  }
}

TEST(CicContactMap, RankDeficientMapStaysFinite) {
  // Four collinear points: no moment about the line; the damped inverse stays bounded.
  const std::array<Eigen::Vector3d, 4> line = {Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(-0.035, 0, 0),
                                               Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d(-0.01, 0, 0)};
  ContactMap Phi;
  contactMap(line, Eigen::Vector3d(0, 0, 0.0), Phi);  // CoM on the line too
  ContactPinv pinv;
  ASSERT_TRUE(pinv.update(Phi));
  EXPECT_GT(pinv.condition(), 1e6);
  EXPECT_TRUE(pinv.matrix().allFinite());
  EXPECT_LT(pinv.matrix().norm(), 1e4);
}

TEST(CicContactMap, ZmpAtTheCentreUnderSymmetricForces) {
  // CoM above the support centre, pure vertical wrench: equal normal forces, ZMP at the centre.
  const auto p = stanceContacts();
  const Eigen::Vector3d centre = supportCentre(p);
  ContactMap Phi;
  contactMap(p, Eigen::Vector3d(centre.x(), centre.y(), 0.365), Phi);
  ContactPinv pinv;
  ASSERT_TRUE(pinv.update(Phi));
  Vector6d w = Vector6d::Zero();
  w[2] = 4.45 * kG;
  const Vector12d f = pinv.matrix() * w;
  std::array<Eigen::Vector3d, 4> fk;
  for (int k = 0; k < 4; ++k) {
    fk[static_cast<std::size_t>(k)] = f.segment<3>(3 * k);
    EXPECT_NEAR(f[3 * k + 2], w[2] / 4, 1e-6 * w[2]);
  }
  Eigen::Vector2d zmp;
  ASSERT_TRUE(bruce::zmpFromContactForces(p, fk, zmp));
  EXPECT_NEAR(zmp.x(), centre.x(), 1e-9);
  EXPECT_NEAR(zmp.y(), centre.y(), 1e-9);
  const ForceViolations v = checkContactForces(f, 0.5);
  EXPECT_EQ(v.pulling, 0);
  EXPECT_EQ(v.friction, 0);
}

TEST(CicContactMap, ViolationCounting) {
  Vector12d f;
  f << 0, 0, 10, 6, 0, 10, 0, 0, -1, 0, 0, 0;  // ok, outside the cone, pulling, unloaded (ok)
  const ForceViolations v = checkContactForces(f, 0.5);
  EXPECT_EQ(v.pulling, 1);
  EXPECT_EQ(v.friction, 1);
}

// --- Centroidal identities (docs/theory.md section 1) ------------------------------------
TEST(CicCentroidal, DcmIdentities) {
  const double b = lipmTimeConstant(0.365, kG);
  EXPECT_NEAR(b, std::sqrt(0.365 / kG), 1e-15);
  const Eigen::Vector3d c(0.01, -0.02, 0.36), cd(0.1, 0.05, -0.01), F(3.0, -1.0, 2.0);
  const double m = 4.45;
  const Eigen::Vector3d p = dcm(c, cd, b);
  EXPECT_LT((p - (c + b * cd)).norm(), 1e-15);
  // Corrected (3): p_dot = c_dot + b c_ddot with m c_ddot = F.
  EXPECT_LT((dcmRate(c, p, F, m, b) - (cd + b * F / m)).norm(), 1e-14);
  // (10) with the measured c_dot: c_E = p_d - p.
  const Eigen::Vector3d p_d(0.0075, 0, 0.365);
  const ComError e = comError(p_d, c, cd, b);
  EXPECT_LT((e.c_E - (p_d - p)).norm(), 1e-15);
  EXPECT_LT((e.c_d - (p_d - b * cd)).norm(), 1e-15);
  EXPECT_LT((e.c_E_dot + cd).norm(), 1e-15);
  // Standing reference: above the support centre at z_vc.
  const Eigen::Vector3d r = standingDcmReference(stanceContacts(), 0.365);
  EXPECT_NEAR(r.x(), 0.0075, 1e-15);
  EXPECT_NEAR(r.y(), 0.0, 1e-15);
  EXPECT_NEAR(r.z(), 0.365, 1e-15);
}

TEST(CicCentroidal, LipmSolutionSatisfiesTheZmpForm) {
  // LIPM with the ZMP at u: c_ddot = (c - u) / b^2; c(t) = u + A cosh(t/b) + B sinh(t/b).
  const double b = lipmTimeConstant(0.3, kG), u = 0.004, A = 0.01, B = -0.012;
  for (double t = 0; t < 0.5; t += 0.05) {
    const double c = u + A * std::cosh(t / b) + B * std::sinh(t / b);
    const double cd = (A * std::sinh(t / b) + B * std::cosh(t / b)) / b;
    const double cdd = (c - u) / (b * b);
    const Eigen::Vector3d C(c, 0, 0.3), Cd(cd, 0, 0), Cdd(cdd, 0, 0);
    EXPECT_NEAR(lipmZmp(C, Cdd, b).x(), u, 1e-12);
    const double p = dcm(C, Cd, b).x();
    const double pdot = dcmRate(C, dcm(C, Cd, b), 4.45 * Cdd, 4.45, b).x();
    EXPECT_NEAR(pdot, (p - u) / b, 1e-10);  // p_dot = (p - zmp) / b
  }
}

// --- The controller on a synthetic observation ---------------------------------------------
TEST(CicController, LawAndSign) {
  bruce::Observation o = fakeObservation();
  CicOptions opt;
  CicController cic(opt);
  cic.reset(o);
  // Reference from the stance, height from the CoM at reset.
  EXPECT_NEAR(cic.dcmReference().x(), 0.0075, 1e-15);
  EXPECT_NEAR(cic.dcmReference().z(), 0.365, 1e-15);
  EXPECT_NEAR(cic.b(), std::sqrt(0.365 / kG), 1e-15);
  o.com_W += Eigen::Vector3d(0.002, -0.001, 0.0005);
  o.com_vel_W = Eigen::Vector3d(0.01, 0.02, -0.003);
  o.motor_vel.setConstant(0.3);
  o.joint_vel.head(10).setConstant(0.1);
  Eigen::VectorXd tau(10);
  cic.compute(o, tau);
  const double b = cic.b();
  const Eigen::Vector3d cE = cic.dcmReference() - (o.com_W + b * o.com_vel_W);
  const Eigen::Vector3d integ = cE * opt.nominal_dt;
  Eigen::Vector3d f = opt.kp.cwiseProduct(cE) - opt.kd.cwiseProduct(o.com_vel_W) + opt.ki.cwiseProduct(integ);
  f.z() += o.mass * kG;
  EXPECT_LT((cic.wrench().head<3>() - f).norm(), 1e-12);
  EXPECT_LT(cic.wrench().tail<3>().norm(), 1e-12);  // torso at its reference, at rest
  // tau = -J^T f_cd on the actuated columns, minus the motor-side damping.
  Eigen::VectorXd Jtf = Eigen::VectorXd::Zero(o.u.size());
  for (int k = 0; k < 4; ++k)
    Jtf +=
        o.contact_jacobian[static_cast<std::size_t>(k)].transpose() * cic.contactForces().segment<3>(3 * k);
  for (int a = 0; a < 10; ++a) EXPECT_NEAR(tau[a], -Jtf[6 + a] - opt.motor_damping * 0.2, 1e-12);
  // The ILC input adds to the force rows.
  bruce::Observation o2 = o;
  o2.t = 1e-3;
  const Eigen::Vector3d before = cic.wrench().head<3>();
  cic.setCompensation(Eigen::Vector3d(1.0, -2.0, 0.5));
  cic.compute(o2, tau);
  const Eigen::Vector3d integ_step = cE * 1e-3;
  EXPECT_LT(
      (cic.wrench().head<3>() - before - Eigen::Vector3d(1.0, -2.0, 0.5) - opt.ki.cwiseProduct(integ_step))
          .norm(),
      1e-9);
}

TEST(CicController, OrientationRowsRestoreTheTorso) {
  bruce::Observation o = fakeObservation();
  CicController cic;
  cic.reset(o);
  // Torso pitched forward (+y rotation): the moment about the CoM must be -y.
  o.base_R_W = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::VectorXd tau(10);
  cic.compute(o, tau);
  EXPECT_NEAR(cic.wrench()[4], -cic.options().kr.y() * 0.05, 1e-9);
  EXPECT_NEAR(cic.wrench()[3], 0.0, 1e-9);
}

TEST(CicController, AntiWindupClampsTheIntegral) {
  bruce::Observation o = fakeObservation();
  CicController cic;
  cic.reset(o);
  o.com_W.x() -= 0.05;  // a large, persistent error
  Eigen::VectorXd tau(10);
  for (int i = 0; i < 5000; ++i) {
    o.t = 1e-3 * i;
    cic.compute(o, tau);
  }
  EXPECT_NEAR(cic.options().ki.x() * cic.integral().x(), cic.options().integral_limit.x(), 1e-12);
  EXPECT_GT(cic.counters().integral_clamped_steps, 0);
  EXPECT_EQ(cic.counters().steps, 5000);
}

// Conditional integration (CicOptions::hold_integral_while_compensated): the integral state does not
// move on a tick with a non-zero ILC input and integrates c_E dt as before on a tick without one;
// off (the default), a compensation does not stop it.
TEST(CicController, IntegralHeldWhileACompensationPlays) {
  bruce::Observation o = fakeObservation();
  CicOptions opt;
  opt.hold_integral_while_compensated = true;
  CicController held(opt);
  CicController free_(CicOptions{});
  held.reset(o);
  free_.reset(o);
  o.com_W.x() -= 0.004;  // a persistent error, far from the anti-windup clamp
  Eigen::VectorXd tau(10);
  auto step = [&](CicController& c, int i) {
    o.t = 1e-3 * i;
    c.compute(o, tau);
  };
  for (int i = 0; i < 10; ++i) step(held, i), step(free_, i);
  const Eigen::Vector3d before = held.integral();
  ASSERT_EQ(before, free_.integral());
  ASSERT_GT(std::abs(before.x()), 0.0);
  held.setCompensation(Eigen::Vector3d(0.0, 0.0, 1e-9));  // any non-zero component
  free_.setCompensation(Eigen::Vector3d(0.0, 0.0, 1e-9));
  for (int i = 10; i < 110; ++i) step(held, i), step(free_, i);
  EXPECT_EQ(held.integral(), before);  // bit for bit: not integrated
  const Eigen::Vector3d cE = held.comErrors().c_E;
  EXPECT_NEAR(free_.integral().x() - before.x(), 100 * 1e-3 * cE.x(), 1e-12);
  held.setCompensation(Eigen::Vector3d::Zero());  // the window is over: integrates again
  step(held, 110);
  EXPECT_NEAR(held.integral().x() - before.x(), 1e-3 * cE.x(), 1e-15);
}

TEST(CicController, SaveRestoreRoundTrip) {
  bruce::Observation o = fakeObservation();
  CicController a;
  a.reset(o);
  o.com_W.x() += 0.003;
  Eigen::VectorXd ta(10), tb(10);
  for (int i = 0; i < 10; ++i) {
    o.t = 1e-3 * i;
    a.compute(o, ta);
  }
  a.setCompensation(Eigen::Vector3d(0.1, 0.2, 0.3));
  const std::vector<double> s = a.saveState();
  CicController b;
  b.reset(fakeObservation());
  b.restoreState(s);
  o.t = 0.01;
  a.compute(o, ta);
  b.compute(o, tb);
  EXPECT_EQ((ta - tb).cwiseAbs().maxCoeff(), 0.0);
}

TEST(CicController, StepAllocatesNothing) {
  if (!bruce::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  bruce::Observation o = fakeObservation();
  CicOptions opt;
  opt.compensate_link_bias = true;
  o.has_dynamics = true;
  o.bias = Eigen::VectorXd::Zero(o.u.size());
  CicController cic(opt);
  cic.reset(o);
  Eigen::VectorXd tau(10);
  cic.compute(o, tau);  // warm
  Eigen::Vector2d zmp;
  const long before = bruce::test::allocations();
  for (int i = 0; i < 1000; ++i) {
    o.t = 1e-3 * (i + 1);
    o.com_W.x() += 1e-6;
    o.base_R_W = Eigen::AngleAxisd(1e-4 * i, Eigen::Vector3d::UnitX()).toRotationMatrix();
    cic.setCompensation(Eigen::Vector3d(1e-3 * i, 0, 0));
    cic.compute(o, tau);
    (void)cic.desiredZmp(zmp);
  }
  EXPECT_EQ(bruce::test::allocations() - before, 0);
  EXPECT_TRUE(tau.allFinite());
}

// --- Push-recovery metrics on closed-form signals -----------------------------------------
namespace {
struct Series {
  std::vector<double> t, e;
};
Series sample(double t0, double t1, double dt, const std::function<double(double)>& f) {
  Series s;
  for (long i = 0; t0 + i * dt <= t1 + 1e-12; ++i) {
    s.t.push_back(t0 + i * dt);
    s.e.push_back(f(s.t.back()));
  }
  return s;
}
}  // namespace

TEST(CicMetrics, PaperImprovement) {
  EXPECT_NEAR(improvement(18.37, 15.44, 0.99), 0.1686, 1e-4);  // the paper's 16.85 %
}

TEST(CicMetrics, DampedSinusoidPeakAndSettling) {
  // e = A exp(-s t) sin(w t) after t0 = 1: peak at tan(w tau) = w / s.
  const double A = 0.02, s = 2.0, w = 2 * M_PI * 1.5, t0 = 1.0;
  auto f = [&](double t) { return t < t0 ? 0.0 : A * std::exp(-s * (t - t0)) * std::sin(w * (t - t0)); };
  const Series x = sample(0, 6, 1e-4, f);
  const Peak pk = peakAbs(x.t, x.e, t0);
  const double tp = std::atan(w / s) / w;
  EXPECT_NEAR(pk.time - t0, tp, 2e-4);
  EXPECT_NEAR(pk.value, A * std::exp(-s * tp) * std::sin(w * tp), 1e-8);
  const double ess = steadyState(x.t, x.e, 5.0);
  EXPECT_NEAR(ess, 0.0, 1e-5);
  // The last excursion beyond 5 % of the peak lies within half a period before the envelope's
  // crossing A exp(-s t) = 0.05 peak.
  const double ts = settlingTime(x.t, x.e, pk.value, 0.0, t0);
  const double t_env = std::log(A / (0.05 * pk.value)) / s;
  EXPECT_LE(ts, t_env + 1e-3);
  EXPECT_GE(ts, t_env - M_PI / w);
  // |e| as the pushRecovery wrapper uses it: same settling time.
  std::vector<double> ea(x.e.size());
  for (std::size_t i = 0; i < ea.size(); ++i) ea[i] = std::abs(x.e[i]);
  EXPECT_NEAR(settlingTime(x.t, ea, pk.value, 0.0, t0), ts, 1e-12);
}

TEST(CicMetrics, ExponentialSettlingIsTauLn20) {
  const double tau = 0.4, ess = 0.001, A = 0.01;
  const Series x = sample(0, 5, 1e-4, [&](double t) { return ess + A * std::exp(-t / tau); });
  const double ts = settlingTime(x.t, x.e, ess + A, ess, 0.0);
  EXPECT_NEAR(ts, tau * std::log(20.0), 2e-4);
  // Not settled within the record: NaN.
  const Series y = sample(0, 0.5, 1e-3, [&](double t) { return A * std::exp(-t / tau); });
  EXPECT_TRUE(std::isnan(settlingTime(y.t, y.e, A, 0.0, 0.0)));
}

TEST(CicMetrics, RmsAndPeakRms) {
  const double A = 0.005, f = 7.0;
  const Series x = sample(0, 3, 1e-3, [&](double t) { return A * std::sin(2 * M_PI * f * t + 0.3); });
  EXPECT_NEAR(rmsWindow(x.t, x.e, 0.0, 2.0), A / std::sqrt(2.0), 2e-5);
  // Every local maximum of |sin| is A (to the sampling): the 10-peak RMS is A.
  const std::vector<double> pr = peakRms(x.e, 1000, 10);
  ASSERT_EQ(pr.size(), 3u);
  for (double v : pr) EXPECT_NEAR(v, A, 1e-3 * A);
  // A decaying envelope A exp(-t): in window [0, 1) the 10 largest peaks are the first 10 of
  // |sin|'s 14, at t_i = (i + 1/2) / 14 (phase 0, 7 Hz), times the envelope.
  const Series y =
      sample(0, 1.999, 1e-3, [&](double t) { return A * std::exp(-t) * std::sin(2 * M_PI * f * t); });
  double s2 = 0;
  for (int i = 0; i < 10; ++i) s2 += std::pow(A * std::exp(-(i + 0.5) / 14.0), 2);
  EXPECT_NEAR(peakRms(y.e, 1000, 10)[0], std::sqrt(s2 / 10), 2e-3 * A);
  EXPECT_TRUE(std::isnan(meanPeakRms(std::vector<double>(10, 1.0))));
}

TEST(CicMetrics, SupportMarginIsTheSignedDistanceToTheHull) {
  const std::vector<Eigen::Vector2d> pts = {{0.05, -0.08}, {-0.035, -0.08}, {0.05, 0.08}, {-0.035, 0.08}};
  EXPECT_EQ(convexHull(pts).size(), 4u);
  EXPECT_NEAR(supportMargin({0.0075, 0.0}, pts), 0.0425, 1e-15);  // nearest edges: toe and heel lines
  EXPECT_NEAR(supportMargin({0.0075, 0.07}, pts), 0.01, 1e-15);
  EXPECT_NEAR(supportMargin({0.06, 0.0}, pts), -0.01, 1e-15);   // 1 cm ahead of the toes
  EXPECT_NEAR(supportMargin({0.08, 0.12}, pts), -0.05, 1e-15);  // beyond a corner (3-4-5)
  // A point inside the hull but not a vertex does not change it.
  std::vector<Eigen::Vector2d> more = pts;
  more.push_back({0.0, 0.0});
  EXPECT_EQ(convexHull(more).size(), 4u);
  // Degenerate: one foot's line.
  EXPECT_NEAR(supportMargin({0.0, 0.0}, {{0.05, 0.08}, {-0.035, 0.08}}), -0.08, 1e-15);
}

TEST(CicMetrics, FellAndPushRecovery) {
  EXPECT_FALSE(fell({0.36, 0.355, 0.358}));
  EXPECT_TRUE(fell({0.36, 0.30}));
  EXPECT_TRUE(fell({0.36, std::nan("")}));
  const double A = 0.01, s = 3.0, w = 10.0, t0 = 0.5;
  const Series x = sample(0, 5, 1e-3, [&](double t) {
    return t < t0 ? 0.0 : A * std::exp(-s * (t - t0)) * std::sin(w * (t - t0));
  });
  const std::vector<double> z(x.t.size(), 0.36);
  const PushRecovery r = pushRecovery(x.t, x.e, x.e, z, t0);
  EXPECT_FALSE(r.fell);
  EXPECT_NEAR(r.peak.value, peakAbs(x.t, x.e, t0).value, 1e-15);
  EXPECT_NEAR(r.e_ss, 0.0, 1e-6);
  EXPECT_GT(r.settling_time, 0.0);
  EXPECT_LT(r.settling_time, std::log(A / (0.05 * r.peak.value)) / s + 1e-3);  // envelope bound
  EXPECT_GT(r.zmp_rms, 0.0);
}

// common/observation.hpp's zmpFromContactForces directly (the CIC's uses it through the map).
TEST(Control, ZmpAtCentreUnderSymmetricForces) {
  std::array<Eigen::Vector3d, 4> p = {Eigen::Vector3d(0.05, -0.08, 0), Eigen::Vector3d(-0.035, -0.08, 0),
                                      Eigen::Vector3d(0.05, 0.08, 0), Eigen::Vector3d(-0.035, 0.08, 0)};
  std::array<Eigen::Vector3d, 4> f;
  for (auto& x : f) x = Eigen::Vector3d(0, 0, 11.0);
  Eigen::Vector2d zmp;
  ASSERT_TRUE(bruce::zmpFromContactForces(p, f, zmp));
  EXPECT_NEAR(zmp.x(), 0.0075, 1e-12);
  EXPECT_NEAR(zmp.y(), 0.0, 1e-12);
  for (auto& x : f) x.setZero();
  EXPECT_FALSE(bruce::zmpFromContactForces(p, f, zmp));  // unloaded: no ZMP
}
