// ROS34PW2 (bruce/ode/rosenbrock.hpp) against closed-form solutions and, on the plant, against
// CVODE at a tight tolerance.
#include "bruce/control/joint_pd.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/ode/rosenbrock.hpp"
#include "bruce/scenario/config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

using bruce::ode::OdeSystem;
using bruce::ode::RosenbrockOptions;
using bruce::ode::RosenbrockSolver;

namespace {

/// Prothero-Robinson: y' = lambda (y - phi(t)) + phi'(t), phi = sin; exact y = sin t from
/// y(0) = 0 for every lambda. Non-autonomous, with df/dt supplied.
class ProtheroRobinson : public OdeSystem {
 public:
  explicit ProtheroRobinson(double lambda) : l(lambda) {}
  int size() const override { return 1; }
  int rhs(double t, const double* y, double* f) override {
    f[0] = l * (y[0] - std::sin(t)) + std::cos(t);
    return 0;
  }
  bool hasJacobian() const override { return true; }
  int jacobian(double, const double*, const double*, double* J) override {
    J[0] = l;
    return 0;
  }
  bool timeDerivative(double t, const double*, const double*, double* ft) override {
    ft[0] = -l * std::cos(t) - std::sin(t);
    return true;
  }
  double l;
};

/// Damped mass-spring x'' = -k x - c x' as (x, v): a linear system with a closed form. The
/// Jacobian it reports is `jac_scale` times the true one (1: exact; otherwise a W-method test).
/// x is kinematic (x' = v does not depend on x): eliminable by the Schur complement.
class MassSpring : public OdeSystem {
 public:
  MassSpring(double k_, double c_, double jac_scale = 1.0) : k(k_), c(c_), s(jac_scale) {}
  int size() const override { return 2; }
  int rhs(double, const double* y, double* f) override {
    f[0] = y[1];
    f[1] = -k * y[0] - c * y[1];
    return 0;
  }
  bool hasJacobian() const override { return true; }
  int jacobian(double, const double*, const double*, double* J) override {  // column-major
    J[0] = 0;
    J[1] = -k * s;
    J[2] = 1;
    J[3] = -c * s;
    return 0;
  }
  std::vector<int> eliminableStates() const override { return {0}; }
  /// x(t) from x(0) = 1, v(0) = 0 (underdamped).
  double exact(double t) const {
    const double z = c / (2 * std::sqrt(k)), w = std::sqrt(k), wd = w * std::sqrt(1 - z * z);
    return std::exp(-z * w * t) * (std::cos(wd * t) + z * w / wd * std::sin(wd * t));
  }
  double k, c, s;
};

/// Fixed steps h (error control off: a tolerance no step can fail) from t = 0 to T.
RosenbrockOptions fixedStep(double h, int jacobian_max_age = 1,
                            bruce::ode::RosenbrockMethod method = bruce::ode::RosenbrockMethod::Ros34pw2) {
  RosenbrockOptions o;
  o.method = method;
  o.rtol = 1e30;
  o.atol = 1e30;
  o.first_step = h;
  o.max_step = h;
  o.jacobian_max_age = jacobian_max_age;
  return o;
}

double errorAt(OdeSystem& sys, const RosenbrockOptions& o, std::vector<double> y, double T, double exact) {
  RosenbrockSolver rw(sys, o);
  rw.reset(0.0, y.data());
  EXPECT_EQ(rw.advance(T, y.data()), 0) << rw.errorMessage();
  return std::abs(y[0] - exact);
}

/// Observed order from the errors at h and h/2 (and h/4: the mean of the two estimates).
double observedOrder(OdeSystem& sys, std::vector<double> y0, double T, double exact, double h, int age = 1,
                     bruce::ode::RosenbrockMethod method = bruce::ode::RosenbrockMethod::Ros34pw2) {
  const double e1 = errorAt(sys, fixedStep(h, age, method), y0, T, exact);
  const double e2 = errorAt(sys, fixedStep(h / 2, age, method), y0, T, exact);
  const double e3 = errorAt(sys, fixedStep(h / 4, age, method), y0, T, exact);
  const double p = 0.5 * (std::log2(e1 / e2) + std::log2(e2 / e3));
  std::printf("errors %.3g %.3g %.3g: observed order %.3f\n", e1, e2, e3, p);
  return p;
}

}  // namespace

TEST(Rosenbrock, ThirdOrderOnProtheroRobinsonNonStiff) {
  ProtheroRobinson pr(-1.0);
  const double p = observedOrder(pr, {0.0}, 1.0, std::sin(1.0), 0.1);
  // ROS34PW2 has classical order 3 (Rang and Angermann 2005): 3 within the asymptotic spread.
  EXPECT_GT(p, 2.8);
  EXPECT_LT(p, 3.3);
}

TEST(Rosenbrock, ThirdOrderOnMassSpringWithTheExactJacobian) {
  MassSpring ms(100.0, 0.5);
  const double p = observedOrder(ms, {1.0, 0.0}, 1.0, ms.exact(1.0), 0.01);
  EXPECT_GT(p, 2.8);
  EXPECT_LT(p, 3.3);
}

TEST(Rosenbrock, WMethodKeepsOrderTwoWithAWrongJacobian) {
  // The reported Jacobian is 0.7 x the true one: as a W-method, ROS34PW2 keeps at least order 2.
  MassSpring ms(100.0, 0.5, 0.7);
  const double p = observedOrder(ms, {1.0, 0.0}, 1.0, ms.exact(1.0), 0.01, 1000);
  EXPECT_GT(p, 1.8);
}

TEST(Rosenbrock, StiffProtheroRobinsonStaysOnTheSmoothSolution) {
  // lambda h = -1e4 .. -1e3: far outside any explicit method's stability region. L-stability
  // damps the stiff mode; the error is that of the smooth solution, and it falls with h.
  ProtheroRobinson pr(-1e5);
  const double e1 = errorAt(pr, fixedStep(0.1), {0.0}, 1.0, std::sin(1.0));
  const double e2 = errorAt(pr, fixedStep(0.01), {0.0}, 1.0, std::sin(1.0));
  EXPECT_LT(e1, 1e-3);
  EXPECT_LT(e2, e1);
}

TEST(Rosenbrock, AdaptiveStepMeetsTheToleranceOnAStiffSpring) {
  // k = 1e6 (1 kHz), light damping: the adaptive solver must resolve it to ~rtol.
  MassSpring ms(1e6, 20.0);
  for (double rtol : {1e-4, 1e-6}) {
    RosenbrockOptions o;
    o.rtol = rtol;
    o.atol = rtol * 1e-2;
    RosenbrockSolver rw(ms, o);
    std::vector<double> y = {1.0, 0.0};
    rw.reset(0.0, y.data());
    double max_err = 0;
    for (int k = 1; k <= 20; ++k) {  // 20 "ticks" of 1 ms, exactly at each
      ASSERT_EQ(rw.advance(1e-3 * k, y.data()), 0) << rw.errorMessage();
      EXPECT_EQ(rw.time(), 1e-3 * k);
      max_err = std::max(max_err, std::abs(y[0] - ms.exact(1e-3 * k)));
    }
    // Local error per step ~rtol; ~20 oscillation periods accumulate a few hundred steps.
    EXPECT_LT(max_err, 1e3 * rtol) << "rtol " << rtol;
    EXPECT_GT(rw.counters().steps, 20);
    EXPECT_EQ(rw.counters().schur_factorizations, rw.counters().factorizations);
  }
}

namespace {
using namespace bruce::model;
/// CoM at every tick of 0.3 s of the standing robot (landing on its contacts, PD holding).
std::vector<Eigen::Vector3d> standingCom(const IntegratorOptions& o, SimulationCounters* c = nullptr) {
  bruce::scenario::SimConfig cfg = bruce::scenario::loadSimConfig(bruce::test::standConfig());
  auto p = bruce::scenario::makePlant(cfg);
  bruce::scenario::placeStanding(*p, cfg);
  Simulation sim(*p, o);
  bruce::control::JointPd pd;
  sim.setController(&pd);
  std::vector<Eigen::Vector3d> com;
  sim.runUntil(0.3, [&](const bruce::Observation&, const Eigen::VectorXd&) { com.push_back(p->com()); });
  if (c) *c = sim.counters();
  return com;
}
std::vector<Eigen::Vector3d> standingCom(IntegratorType type, double rtol, SimulationCounters* c = nullptr) {
  IntegratorOptions o;
  o.type = type;
  o.cvode.rtol = rtol;
  return standingCom(o, c);
}
double maxDiff(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double m = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}
}  // namespace

TEST(Rosenbrock, PlantAgreesWithTightCvode) {
  const auto ref = standingCom(IntegratorType::Cvode, 1e-9);
  SimulationCounters c;
  const auto r6 = standingCom(IntegratorType::Ros34pw2, 1e-6, &c);
  const auto r4 = standingCom(IntegratorType::Ros34pw2, 1e-4);
  ASSERT_EQ(ref.size(), r6.size());
  const double e6 = maxDiff(ref, r6), e4 = maxDiff(ref, r4);
  // rtol 1e-6 on ~0.4 m positions (atol 1e-8 m) over 300 ticks: 10 um is a wide bound.
  EXPECT_LT(e6, 1e-5);
  RecordProperty("com_error_rtol_1e-6_m", std::to_string(e6));
  RecordProperty("com_error_rtol_1e-4_m", std::to_string(e4));
  std::printf("max CoM difference to CVODE 1e-9: %.3g m (rtol 1e-6), %.3g m (rtol 1e-4)\n", e6, e4);
  // Tightening the tolerance converges towards the reference.
  EXPECT_LT(e6, e4);
  EXPECT_GT(c.steps, 0);
  // Four RHS per accepted step; a rejected attempt stops at a failed RHS or uses all four.
  EXPECT_GE(c.rhs_evals, 4 * c.steps);
  EXPECT_LE(c.rhs_evals, 4 * (c.steps + c.error_test_failures));
  EXPECT_GT(c.jacobian_evals, 0);
  EXPECT_LT(c.jacobian_evals, c.steps);  // the W-method reuses its Jacobian
}

// The fixed-step linearly implicit Euler method of the same solver (RosenbrockMethod::
// LinearlyImplicitEuler, the benchmarks' MuJoCo-class baseline).
namespace {
RosenbrockOptions euler(double h, int jacobian_max_age = 1) {
  RosenbrockOptions o;
  o.method = bruce::ode::RosenbrockMethod::LinearlyImplicitEuler;
  o.fixed_step = h;
  o.jacobian_max_age = jacobian_max_age;
  return o;
}
}  // namespace

TEST(LinearlyImplicitEuler, IsBackwardEulerOnALinearSystem) {
  // On a linear system with the exact Jacobian one step is backward Euler: y_1 = (I - h A)^-1 y_0,
  // here in closed form for the 2 x 2 mass-spring (through the Schur complement of x).
  const double k = 1e4, c = 3.0, h = 1e-3;
  MassSpring ms(k, c);
  RosenbrockSolver rw(ms, euler(h));
  std::vector<double> y = {1.0, 0.5};
  rw.reset(0.0, y.data());
  double x = 1.0, v = 0.5;
  for (int n = 1; n <= 50; ++n) {
    ASSERT_EQ(rw.advance(n * h, y.data()), 0) << rw.errorMessage();
    // (I - h A) (x1, v1) = (x, v), A = [[0, 1], [-k, -c]]: x1 - h v1 = x, h k x1 + (1 + h c) v1 = v.
    const double det = (1 + h * c) + h * h * k;
    const double x1 = ((1 + h * c) * x + h * v) / det, v1 = (v - h * k * x) / det;
    x = x1;
    v = v1;
    EXPECT_NEAR(y[0], x, 1e-12) << "step " << n;
    EXPECT_NEAR(y[1], v, 1e-12) << "step " << n;
  }
  // One RHS and no error test per step; the step size is fixed, so one factorisation.
  EXPECT_EQ(rw.counters().steps, 50);
  EXPECT_EQ(rw.counters().rejected, 0);
  EXPECT_EQ(rw.counters().rhs_evals, 50);
  EXPECT_EQ(rw.counters().factorizations, rw.counters().jacobian_evals);
}

TEST(LinearlyImplicitEuler, FirstOrderOnProtheroRobinson) {
  ProtheroRobinson pr(-1.0);
  double e[3];
  for (int i = 0; i < 3; ++i) e[i] = errorAt(pr, euler(0.01 / (1 << i)), {0.0}, 1.0, std::sin(1.0));
  const double p = 0.5 * (std::log2(e[0] / e[1]) + std::log2(e[1] / e[2]));
  EXPECT_GT(p, 0.9);
  EXPECT_LT(p, 1.1);
}

TEST(LinearlyImplicitEuler, SplitsAnIntervalIntoEqualSteps) {
  // 1 ms in steps of at most 0.3 ms: four equal steps of 0.25 ms, ending exactly at 1 ms.
  MassSpring ms(100.0, 0.5);
  RosenbrockSolver rw(ms, euler(3e-4));
  std::vector<double> y = {1.0, 0.0};
  rw.reset(0.0, y.data());
  ASSERT_EQ(rw.advance(1e-3, y.data()), 0);
  EXPECT_EQ(rw.time(), 1e-3);
  EXPECT_EQ(rw.counters().steps, 4);
  EXPECT_DOUBLE_EQ(rw.counters().last_step, 2.5e-4);
}

TEST(LinearlyImplicitEuler, NeedsAFixedStep) {
  MassSpring ms(100.0, 0.5);
  EXPECT_THROW(RosenbrockSolver(ms, euler(0.0)), std::invalid_argument);
}

TEST(LinearlyImplicitEuler, PlantConvergesToTightCvodeAtFirstOrder) {
  // The standing robot under the PD (0.3 s): halving the fixed step from 0.1 ms to 50 us about
  // halves the CoM error against CVODE at rtol 1e-9 (order 1; 1.5..2.5 allows the asymptotic
  // spread).
  const auto ref = standingCom(IntegratorType::Cvode, 1e-9);
  auto lie = [&](double h) {
    IntegratorOptions o;
    o.type = IntegratorType::LinearlyImplicitEuler;
    o.cvode.max_step = h;
    SimulationCounters c;
    const auto com = standingCom(o, &c);
    EXPECT_EQ(c.steps, static_cast<long>(std::lround(0.3 / h)));
    return maxDiff(ref, com);
  };
  const double e1 = lie(1e-4), e2 = lie(5e-5);
  std::printf("linearly implicit Euler: max CoM difference %.3g m (0.1 ms), %.3g m (50 us)\n", e1, e2);
  EXPECT_GT(e1 / e2, 1.5);
  EXPECT_LT(e1 / e2, 2.5);
}

// ROS2 (RosenbrockMethod::Ros2, Verwer et al. 1999): the two-stage method of the same solver.
namespace {
RosenbrockOptions ros2(RosenbrockOptions o) {
  o.method = bruce::ode::RosenbrockMethod::Ros2;
  return o;
}
double ros2Order(OdeSystem& sys, std::vector<double> y0, double T, double exact, double h, int age = 1) {
  return observedOrder(sys, std::move(y0), T, exact, h, age, bruce::ode::RosenbrockMethod::Ros2);
}
}  // namespace

TEST(Ros2, SecondOrderOnProtheroRobinsonNonStiff) {
  // From h = 0.02 (at 0.1 the errors are not yet asymptotic: observed 1.78, rising with 1/h).
  ProtheroRobinson pr(-1.0);
  const double p = ros2Order(pr, {0.0}, 1.0, std::sin(1.0), 0.02);
  EXPECT_GT(p, 1.8);
  EXPECT_LT(p, 2.3);
}

TEST(Ros2, SecondOrderWithAWrongJacobian) {
  // Order 2 for any W (Verwer et al. 1999): a Jacobian 0.7 x the true one, never refreshed,
  // keeps order 2, not only "at least 1".
  MassSpring ms(100.0, 0.5, 0.7);
  const double p = ros2Order(ms, {1.0, 0.0}, 1.0, ms.exact(1.0), 0.01, 1000);
  EXPECT_GT(p, 1.8);
  EXPECT_LT(p, 2.3);
}

TEST(Ros2, StiffProtheroRobinsonStaysOnTheSmoothSolution) {
  // L-stable (gamma = 1 + 1/sqrt 2): lambda h = -1e4 is damped, the smooth solution's error falls.
  ProtheroRobinson pr(-1e5);
  const double e1 = errorAt(pr, ros2(fixedStep(0.1)), {0.0}, 1.0, std::sin(1.0));
  const double e2 = errorAt(pr, ros2(fixedStep(0.01)), {0.0}, 1.0, std::sin(1.0));
  EXPECT_LT(e1, 1e-2);
  EXPECT_LT(e2, e1);
}

TEST(Ros2, AdaptiveStepMeetsTheToleranceOnAStiffSpring) {
  // The embedded order-1 estimate drives the step: the error tracks rtol, two RHS per step.
  MassSpring ms(1e6, 20.0);
  double last_err = 1;
  for (double rtol : {1e-3, 1e-5}) {
    RosenbrockOptions o;
    o.rtol = rtol;
    o.atol = rtol * 1e-2;
    RosenbrockSolver rw(ms, ros2(o));
    std::vector<double> y = {1.0, 0.0};
    rw.reset(0.0, y.data());
    double max_err = 0;
    for (int k = 1; k <= 20; ++k) {
      ASSERT_EQ(rw.advance(1e-3 * k, y.data()), 0) << rw.errorMessage();
      EXPECT_EQ(rw.time(), 1e-3 * k);
      max_err = std::max(max_err, std::abs(y[0] - ms.exact(1e-3 * k)));
    }
    std::printf("ROS2 rtol %g: max error %.3g, %ld steps\n", rtol, max_err, rw.counters().steps);
    EXPECT_LT(max_err, 1e3 * rtol) << "rtol " << rtol;
    EXPECT_LT(max_err, last_err);
    last_err = max_err;
    const auto c = rw.counters();
    EXPECT_GE(c.rhs_evals, 2 * c.steps);
    EXPECT_LE(c.rhs_evals, 2 * (c.steps + c.rejected));
  }
}

TEST(Ros2, PlantAgreesWithTightCvode) {
  const auto ref = standingCom(IntegratorType::Cvode, 1e-9);
  const auto r5 = standingCom(IntegratorType::Ros2, 1e-5);
  const auto r3 = standingCom(IntegratorType::Ros2, 1e-3);
  ASSERT_EQ(ref.size(), r5.size());
  const double e5 = maxDiff(ref, r5), e3 = maxDiff(ref, r3);
  std::printf("ROS2: max CoM difference to CVODE 1e-9: %.3g m (rtol 1e-5), %.3g m (rtol 1e-3)\n", e5, e3);
  EXPECT_LT(e5, 1e-5);  // as ROS34PW2 at 1e-6: a wide bound on ~0.4 m positions
  EXPECT_LT(e5, e3);
}
