// The joint PD (control/joint_pd.hpp): its law, and no allocation in a control step.
#include "alloc_counter.hpp"
#include "bruce/common/observation.hpp"
#include "bruce/control/joint_pd.hpp"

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
