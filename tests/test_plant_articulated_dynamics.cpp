// The dynamics terms from the articulated-body model (model::observeDynamicsArticulated: the
// composite-rigid-body mass matrix, recursive Newton-Euler bias with gravity, J_dot u of the
// contact points) against Simbody's (Plant::observeDynamics: calcM, the residual force with
// gravity, calcBiasForStationJacobian), the reference they must reproduce, at seeded random
// states of the elastic and the rigid plant; and no allocation in the call (the robot-sensing
// loop evaluates it every tick).
#include "alloc_counter.hpp"
#include "bruce/model/articulated_dynamics.hpp"
#include "bruce/model/plant.hpp"
#include "fixtures.hpp"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include <cmath>
#include <random>
#include <string>

using namespace bruce::model;

namespace {

/// A seeded random state around the stance: base tilted and turned, joints off the stance, every
/// speed non-zero (the bias's Coriolis terms and J_dot u are exercised).
Eigen::VectorXd randomState(Plant& p, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Eigen::VectorXd q = p.stancePose(0.365);
  for (int j = 0; j < q.size(); ++j) q[j] += 0.3 * U(rng);
  const Eigen::Vector3d rpy(0.3 * U(rng), 0.3 * U(rng), 1.0 * U(rng));
  p.setPose(q, Eigen::Vector3d(0.1 * U(rng), 0.1 * U(rng), 0.4 + 0.05 * U(rng)), rpy);
  Eigen::VectorXd y = p.state();
  const int nq = p.nq(), nu = p.nu();
  for (int i = 0; i < nu; ++i) y[nq + i] = 2.0 * U(rng);
  return y;
}

void expectEqualDynamics(const PlantParams& pp) {
  Plant p(bruce::test::urdf(), pp);
  ASSERT_TRUE(p.hasArticulatedRhs());
  std::mt19937 rng(20261217);
  bruce::Observation ref = p.makeObservation(), aba = p.makeObservation();
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd y = randomState(p, rng);
    p.setState(y);
    p.observeDynamics(ref);
    // NaN-filled outputs: an entry the articulated path leaves unwritten must fail.
    aba.mass_matrix.setConstant(std::nan(""));
    aba.bias.setConstant(std::nan(""));
    for (auto& a : aba.contact_bias_acc_W) a.setConstant(std::nan(""));
    aba.has_dynamics = false;
    observeDynamicsArticulated(p, aba);
    const std::string at = "trial " + std::to_string(trial);
    ASSERT_TRUE(aba.has_dynamics) << at;
    ASSERT_TRUE(aba.mass_matrix.allFinite() && aba.bias.allFinite()) << at;
    // Entries of order 1e-3..5 kg (m^2); bias of order 1..50 N (m): 1e-12 of the largest, a few
    // thousand ulps of sums over the tree's 20-odd bodies.
    const double mmax = ref.mass_matrix.cwiseAbs().maxCoeff();
    EXPECT_LT((aba.mass_matrix - ref.mass_matrix).cwiseAbs().maxCoeff(), 1e-12 * mmax) << at;
    EXPECT_EQ((aba.mass_matrix - aba.mass_matrix.transpose()).cwiseAbs().maxCoeff(), 0.0) << at;
    const double bmax = ref.bias.cwiseAbs().maxCoeff();
    EXPECT_LT((aba.bias - ref.bias).cwiseAbs().maxCoeff(), 1e-12 * bmax) << at;
    for (int k = 0; k < bruce::kNumContacts; ++k) {
      const double amax = std::max(1.0, ref.contact_bias_acc_W[k].cwiseAbs().maxCoeff());
      EXPECT_LT((aba.contact_bias_acc_W[k] - ref.contact_bias_acc_W[k]).cwiseAbs().maxCoeff(), 1e-12 * amax)
          << at << " contact " << k;
    }
    // A mass matrix is positive definite.
    Eigen::LLT<Eigen::MatrixXd> llt(aba.mass_matrix);
    EXPECT_EQ(llt.info(), Eigen::Success) << at;
  }
}

}  // namespace

TEST(ArticulatedDynamics, EqualsSimbodysAtRandomStates) {
  expectEqualDynamics(loadPlantParams(bruce::test::plantYaml()));
}

TEST(ArticulatedDynamics, EqualsSimbodysOnTheRigidPlant) {
  PlantParams pp = loadPlantParams(bruce::test::plantYaml());
  pp.makeRigid();
  expectEqualDynamics(pp);
}

TEST(ArticulatedDynamics, AllocatesNothing) {
  if (!bruce::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under the sanitizer";
  Plant p(bruce::test::urdf(), loadPlantParams(bruce::test::plantYaml()));
  std::mt19937 rng(3);
  p.setState(randomState(p, rng));
  bruce::Observation o = p.makeObservation();
  observeDynamicsArticulated(p, o);  // warm
  const long before = bruce::test::allocations();
  for (int i = 0; i < 10; ++i) observeDynamicsArticulated(p, o);
  EXPECT_EQ(bruce::test::allocations() - before, 0);
}
