// The estimator's Eigen kinematic tree against the Simbody plant it was read from, at random states:
// contact points, their Jacobians, the mass centre and its velocity, and gravity's generalised force.
#include "bruce/estimation/tree_kinematics.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_tree.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <random>

using bruce::estimation::TreeKinematics;

using bruce::estimation::skew;

TEST(EstimationKinematics, MatchesTheSimbodyPlantAtRandomStates) {
  bruce::model::Plant plant(bruce::test::urdf(), bruce::model::loadPlantParams(bruce::test::plantYaml()));
  const bruce::RobotTree tree = bruce::model::describeTree(plant);
  ASSERT_EQ(static_cast<int>(tree.bodies.size()), plant.numJoints());
  EXPECT_NEAR(tree.totalMass(), plant.totalMass(), 1e-12);
  TreeKinematics kin(tree);
  bruce::Observation truth = plant.makeObservation();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const int nq = plant.nq(), nu = plant.nu();
  double worst_pos = 0, worst_jac = 0, worst_com = 0, worst_comv = 0, worst_grav = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd y = plant.state();
    for (int i = 0; i < nq + nu; ++i) y[i] = U(rng);
    plant.setState(y);
    plant.observe(truth);
    plant.observeDynamics(truth);
    const Eigen::Matrix3d& R = truth.base_R_W;
    const Eigen::Vector3d& p = truth.base_pos_W;
    kin.update(truth.joint_pos);
    Eigen::MatrixXd J(3, kin.numJoints());
    for (int k = 0; k < bruce::kNumContacts; ++k) {
      const auto sk = static_cast<std::size_t>(k);
      worst_pos = std::max(worst_pos, (p + R * kin.contactPos(k) - truth.contact_pos_W[sk]).norm());
      kin.contactJacobian(k, J);
      Eigen::MatrixXd Jfull = Eigen::MatrixXd::Zero(3, nu);
      Jfull.block<3, 3>(0, 0) = -skew(R * kin.contactPos(k));
      Jfull.block<3, 3>(0, 3).setIdentity();
      for (int j = 0; j < kin.numJoints(); ++j)
        Jfull.col(tree.bodies[static_cast<std::size_t>(j)].u_index) = R * J.col(j);
      worst_jac = std::max(worst_jac, (Jfull - truth.contact_jacobian[sk]).cwiseAbs().maxCoeff());
    }
    worst_com = std::max(worst_com, (p + R * kin.com() - truth.com_W).norm());
    kin.comJacobian(J);
    const Eigen::Vector3d c_W = R * kin.com();
    const Eigen::Vector3d vcom = truth.base_vel_W + truth.base_omega_W.cross(c_W) + R * (J * truth.joint_vel);
    worst_comv = std::max(worst_comv, (vcom - truth.com_vel_W).norm());
    // bias = C(q, u) u - g(q); with u = 0 the joint rows are -g(q).
    Eigen::VectorXd y0 = plant.state();
    for (int i = nq; i < nq + nu; ++i) y0[i] = 0;
    plant.setState(y0);
    plant.observe(truth);
    plant.observeDynamics(truth);
    Eigen::VectorXd g(kin.numJoints());
    kin.jointGravity(R.transpose() * Eigen::Vector3d(0, 0, -tree.gravity), g);
    for (int j = 0; j < kin.numJoints(); ++j)
      worst_grav =
          std::max(worst_grav, std::abs(g[j] + truth.bias[tree.bodies[static_cast<std::size_t>(j)].u_index]));
  }
  // Both evaluate the same closed-form kinematics in double precision: agreement to rounding.
  EXPECT_LT(worst_pos, 1e-9);
  EXPECT_LT(worst_jac, 1e-9);
  EXPECT_LT(worst_com, 1e-9);
  EXPECT_LT(worst_comv, 1e-9);
  EXPECT_LT(worst_grav, 1e-9);
}
