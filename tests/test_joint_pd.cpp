// control/: plain Eigen, no allocation in a control step.
#include "alloc_counter.hpp"
#include "bruce/common/observation.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/ilc/lifted.hpp"

#include <gtest/gtest.h>

namespace {
bruce::Observation fakeObservation(int nj, int na) {
  bruce::Observation o;
  o.joint_pos = Eigen::VectorXd::LinSpaced(nj, -0.5, 0.5);
  o.joint_vel = Eigen::VectorXd::Zero(nj);
  o.motor_pos = Eigen::VectorXd::LinSpaced(na, -0.4, 0.4);
  o.motor_vel = Eigen::VectorXd::LinSpaced(na, 0.1, 0.2);
  o.actuator_joint = Eigen::VectorXi::LinSpaced(na, 0, na - 1);
  return o;
}
}  // namespace

TEST(Control, JointPdLaw) {
  bruce::Observation o = fakeObservation(16, 10);
  bruce::control::JointPd pd({50.0, 0.5});
  pd.reset(o);  // holds the link angles at reset
  Eigen::VectorXd tau(10);
  pd.compute(o, tau);
  for (int a = 0; a < 10; ++a)
    EXPECT_NEAR(tau[a], 50.0 * (o.joint_pos[a] - o.motor_pos[a]) - 0.5 * o.motor_vel[a], 1e-12);
}

TEST(Control, JointPdStepAllocatesNothing) {
  if (!bruce::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  bruce::Observation o = fakeObservation(16, 10);
  bruce::control::JointPd pd;
  pd.reset(o);
  Eigen::VectorXd tau(10);
  pd.compute(o, tau);  // warm
  const long before = bruce::test::allocations();
  for (int i = 0; i < 1000; ++i) {
    o.motor_pos[0] += 1e-4;
    pd.compute(o, tau);
  }
  EXPECT_EQ(bruce::test::allocations() - before, 0);
  // The counter itself works.
  const long b2 = bruce::test::allocations();
  std::vector<double> v(100);
  EXPECT_GT(bruce::test::allocations() - b2, 0);
}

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

TEST(Ilc, ToeplitzAndSpectralRadius) {
  Eigen::VectorXd m(3);
  m << 0.5, 0.2, 0.1;
  const Eigen::MatrixXd P = bruce::ilc::toeplitz(m, 6);
  EXPECT_EQ(P(0, 0), 0.5);
  EXPECT_EQ(P(3, 2), 0.2);
  EXPECT_EQ(P(3, 1), 0.1);
  EXPECT_EQ(P(5, 3), 0.1);
  EXPECT_EQ(P(5, 5), 0.5);  // every row has the full diagonal
  EXPECT_EQ(P(5, 1), 0.0);  // beyond the Markov parameters
  EXPECT_EQ(P(1, 2), 0.0);  // lower triangular
  // I - L P with L = 1: triangular with 1 - p1 = 0.5 on the diagonal, so rho = 0.5. The matrix
  // is a defective Jordan-like block: eigenvalues are perturbed by ~eps^(1/6).
  const Eigen::MatrixXd E = Eigen::MatrixXd::Identity(6, 6) - P;
  EXPECT_NEAR(bruce::ilc::spectralRadius(E), 0.5, 1e-2);
  EXPECT_GE(bruce::ilc::maxSingularValue(E), 0.5);
}
