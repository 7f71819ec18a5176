// The actuator model: the command's delay, the per-motor current limit and the hip differential's
// coupled limit |tau_pitch| + |tau_roll| <= 2 k_t i_max.
#include "bruce/model/actuator_model.hpp"

#include <gtest/gtest.h>

#include <random>

using bruce::model::ActuatorModel;
using bruce::model::ActuatorModelParams;

namespace {
const std::vector<std::string> kNames = {"hip_yaw_r",     "hip_pitch_r",  "hip_roll_r",  "knee_pitch_r",
                                         "ankle_pitch_r", "hip_yaw_l",    "hip_pitch_l", "hip_roll_l",
                                         "knee_pitch_l",  "ankle_pitch_l"};
}

TEST(ActuatorModel, HipDifferentialLimit) {
  ActuatorModelParams p;
  p.delay_ticks = 0;
  ActuatorModel m(p, kNames);
  ASSERT_EQ(m.hipPairs().size(), 2u);
  EXPECT_NEAR(m.motorTorqueLimit(), 10.5, 1e-12);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-30, 30);
  Eigen::VectorXd cmd(10), out(10);
  for (int trial = 0; trial < 2000; ++trial) {
    for (int i = 0; i < 10; ++i) cmd[i] = U(rng);
    m.apply(cmd, out);
    for (const auto& [pi, ri] : m.hipPairs()) {
      EXPECT_LE(std::abs(out[pi]) + std::abs(out[ri]), 21.0 + 1e-12);
      // A request inside the diamond passes unchanged.
      if (std::abs(cmd[pi]) + std::abs(cmd[ri]) <= 21.0) {
        EXPECT_NEAR(out[pi], cmd[pi], 1e-12);
        EXPECT_NEAR(out[ri], cmd[ri], 1e-12);
      }
      // The two motors' torques b2 = (p - r)/2, b3 = -(p + r)/2 are each within 10.5 N m.
      EXPECT_LE(std::abs(0.5 * (out[pi] - out[ri])), 10.5 + 1e-12);
      EXPECT_LE(std::abs(0.5 * (out[pi] + out[ri])), 10.5 + 1e-12);
    }
    for (int i : {0, 3, 4, 5, 8, 9}) EXPECT_NEAR(out[i], std::clamp(cmd[i], -10.5, 10.5), 1e-15);
  }
  // Pitch alone may reach 21 N m through the two motors; a single joint motor cannot.
  cmd.setZero();
  cmd[1] = 25;
  cmd[3] = 25;
  m.apply(cmd, out);
  EXPECT_NEAR(out[1], 21.0, 1e-12);
  EXPECT_NEAR(out[2], 0.0, 1e-12);
  EXPECT_NEAR(out[3], 10.5, 1e-12);
}

TEST(ActuatorModel, DelaysTheCommand) {
  for (int delay : {0, 1, 3}) {
    ActuatorModelParams p;
    p.delay_ticks = delay;
    ActuatorModel m(p, kNames);
    Eigen::VectorXd cmd = Eigen::VectorXd::Constant(10, -1.0), out(10);
    m.reset(cmd);
    for (int k = 0; k < 10; ++k) {
      cmd.setConstant(0.1 * k);
      m.apply(cmd, out);
      const double expect = k - delay >= 0 ? 0.1 * (k - delay) : -1.0;
      EXPECT_NEAR(out[0], expect, 1e-15) << "delay " << delay << " tick " << k;
    }
  }
}

TEST(ActuatorModel, NoDifferentialMeansIndependentLimits) {
  ActuatorModelParams p;
  p.delay_ticks = 0;
  p.hip_differential = false;
  ActuatorModel m(p, kNames);
  EXPECT_TRUE(m.hipPairs().empty());
  Eigen::VectorXd cmd = Eigen::VectorXd::Constant(10, 20.0), out(10);
  m.apply(cmd, out);
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(out[i], 10.5, 1e-15);
}
