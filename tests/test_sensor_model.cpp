// The sensor model against closed forms: encoder quantisation, the on-board filter's step response
// and its variance reduction, white-noise levels, the bias random walk, the foot switches' chatter,
// the orientation filter at rest, and determinism from the seed.
#include "bruce/scenario/sensor_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using bruce::Observation;
using bruce::estimation::SensorPacket;
using bruce::model::SensorParams;
using bruce::scenario::SensorModel;

namespace {
Observation restingTruth() {
  Observation o;
  o.motor_pos = Eigen::VectorXd::Zero(10);
  o.motor_vel = Eigen::VectorXd::Zero(10);
  for (auto& f : o.contact_force_W) f = Eigen::Vector3d(0, 0, 11.0);
  return o;
}
SensorParams quiet() {
  SensorParams p;
  p.actuator.sigma_rate = 0;
  p.actuator.sigma_current = 0;
  p.actuator.filter_alpha = 1.0;
  p.imu.gyro_noise_density = p.imu.gyro_bias_initial = p.imu.gyro_bias_walk = 0;
  p.imu.accel_noise_density = p.imu.accel_bias_initial = p.imu.accel_bias_walk = 0;
  return p;
}
double stddev(const std::vector<double>& x) {
  double m = 0, s = 0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}
}  // namespace

TEST(SensorModel, EncoderQuantisesTheMotorShaftBeforeTheGear) {
  SensorModel s(quiet(), 1);
  const double step = 2 * M_PI / 16384.0 / 9.0;  // 14 bits per motor turn, gear 9
  EXPECT_NEAR(s.encoderStep(), step, 1e-18);
  Observation o = restingTruth();
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(10);
  SensorPacket p;
  double sum2 = 0, worst = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    o.motor_pos.setConstant(-0.7 + 1.4 * i / n);  // a sweep: the error is uniform on a step
    s.measure(o, tau, p);
    const double e = p.motor_pos[0] - o.motor_pos[0];
    const double c = p.motor_pos[0] / step;
    EXPECT_NEAR(c, std::round(c), 1e-6);
    worst = std::max(worst, std::abs(e));
    sum2 += e * e;
  }
  EXPECT_LE(worst, 0.5 * step * (1 + 1e-9));
  EXPECT_NEAR(std::sqrt(sum2 / n), step / std::sqrt(12.0), 0.02 * step);  // uniform: step / sqrt(12)
}

TEST(SensorModel, OnboardFilterStepAndVariance) {
  SensorParams p = quiet();
  p.actuator.filter_alpha = 0.1;
  SensorModel s(p, 1);
  Observation o = restingTruth();
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(10);
  SensorPacket pk;
  s.measure(o, tau, pk);  // starts at 0
  tau.setConstant(2.0);
  for (int n = 1; n <= 30; ++n) {
    s.measure(o, tau, pk);
    EXPECT_NEAR(pk.motor_torque[3], 2.0 * (1 - std::pow(0.9, n)), 1e-12);
  }
  // White noise of variance s^2 through new = 0.9 old + 0.1 raw: variance s^2 a / (2 - a).
  SensorParams pn = p;
  pn.actuator.sigma_rate = 0.01;
  pn.actuator.sigma_current = 0.03;
  SensorModel sn(pn, 3);
  tau.setZero();
  std::vector<double> rate, torque;
  for (int i = 0; i < 60000; ++i) {
    sn.measure(o, tau, pk);
    if (i > 100) rate.push_back(pk.motor_vel[0]), torque.push_back(pk.motor_torque[0]);
  }
  const double f = std::sqrt(0.1 / 1.9);
  // The samples are correlated over ~10 ticks: 60000 of them estimate a std to about 2 %.
  EXPECT_NEAR(stddev(rate), 0.01 * f, 0.05 * 0.01 * f);
  EXPECT_NEAR(stddev(torque), 0.35 * 0.03 * f, 0.05 * 0.35 * 0.03 * f);
}

TEST(SensorModel, ImuNoiseAndBiasWalk) {
  SensorParams p = quiet();
  p.imu.gyro_noise_density = 8.7e-5;
  p.imu.accel_noise_density = 5.9e-4;
  SensorModel s(p, 9);
  Observation o = restingTruth();
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(10);
  SensorPacket pk;
  std::vector<double> gx, az;
  for (int i = 0; i < 50000; ++i) {
    s.measure(o, tau, pk);
    gx.push_back(pk.gyro_B.x());
    az.push_back(pk.accel_B.z());
  }
  EXPECT_NEAR(stddev(gx), 8.7e-5 / std::sqrt(1e-3), 0.02 * 8.7e-5 / std::sqrt(1e-3));
  EXPECT_NEAR(stddev(az), 5.9e-4 / std::sqrt(1e-3), 0.02 * 5.9e-4 / std::sqrt(1e-3));
  // At rest the accelerometer reads +g along the base z axis (specific force).
  double mean_az = 0;
  for (double v : az) mean_az += v;
  EXPECT_NEAR(mean_az / az.size(), 9.80665, 1e-3);
  // Random-walk bias: increments of the (noise-free) reading have std walk sqrt(dt).
  SensorParams pw = quiet();
  pw.imu.gyro_bias_walk = 1e-4;
  SensorModel w(pw, 4);
  std::vector<double> inc;
  double last = 0;
  for (int i = 0; i < 50000; ++i) {
    w.measure(o, tau, pk);
    if (i > 0) inc.push_back(pk.gyro_B.y() - last);
    last = pk.gyro_B.y();
  }
  EXPECT_NEAR(stddev(inc), 1e-4 * std::sqrt(1e-3), 0.02 * 1e-4 * std::sqrt(1e-3));
}

TEST(SensorModel, OrientationFilterHoldsAtRestWithoutErrors) {
  SensorModel s(quiet(), 2);
  Observation o = restingTruth();
  o.base_R_W = Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  o.base_quat_W = Eigen::Quaterniond(o.base_R_W);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(10);
  SensorPacket pk;
  for (int i = 0; i < 1000; ++i) s.measure(o, tau, pk);
  EXPECT_LT(Eigen::AngleAxisd(pk.imu_quat_W.toRotationMatrix().transpose() * o.base_R_W).angle(), 1e-9);
}

// A mounting error (roll a, pitch b) turns what the IMU reads: at rest with the base level the
// specific force in the IMU's axes is R_BI^T (0, 0, g) = (-g cos a sin b, g sin a, g cos a cos b)
// (R_BI = Rx(a) Ry(b)), and the board's filter holds the IMU's orientation, which differs from the
// base's by exactly the mounting angle (|R_BI| = the angle of Rx(a) Ry(b), cos = (trace - 1) / 2).
TEST(SensorModel, MountingErrorTurnsTheImuAxes) {
  SensorParams p = quiet();
  const double a = 0.004, b = 0.0175;  // about 0.23 and 1.0 deg
  p.imu.mounting_roll = a;
  p.imu.mounting_pitch = b;
  SensorModel s(p, 3);
  Observation o = restingTruth();
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(10);
  SensorPacket pk;
  for (int i = 0; i < 2000; ++i) s.measure(o, tau, pk);
  const double g = 9.80665;
  EXPECT_NEAR(pk.accel_B.x(), -g * std::cos(a) * std::sin(b), 1e-9);
  EXPECT_NEAR(pk.accel_B.y(), g * std::sin(a), 1e-9);
  EXPECT_NEAR(pk.accel_B.z(), g * std::cos(a) * std::cos(b), 1e-9);
  const double trace = std::cos(b) + std::cos(a) + std::cos(a) * std::cos(b);
  const double angle = std::acos((trace - 1) / 2);
  EXPECT_NEAR(Eigen::AngleAxisd(pk.imu_quat_W.toRotationMatrix()).angle(), angle, 1e-9);
  // And without one the same run reads the base's axes exactly.
  SensorModel s0(quiet(), 3);
  for (int i = 0; i < 2000; ++i) s0.measure(o, tau, pk);
  EXPECT_EQ(pk.accel_B.x(), 0.0);
  EXPECT_LT(Eigen::AngleAxisd(pk.imu_quat_W.toRotationMatrix()).angle(), 1e-12);
}

TEST(SensorModel, FootSwitchesChatterOnlyAfterTouchDown) {
  SensorParams p = quiet();
  SensorModel s(p, 5);
  Observation o = restingTruth();
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(10);
  SensorPacket pk;
  long pressed_in_chatter = 0, chatter_ticks = 0;
  for (int cycle = 0; cycle < 400; ++cycle) {
    for (int i = 0; i < 20; ++i) {  // 20 ms in the air, then 20 ms on the ground
      o.t += 1e-3;
      for (auto& f : o.contact_force_W) f.z() = 0.0;
      s.measure(o, tau, pk);
      for (bool b : pk.foot_switch) EXPECT_FALSE(b);
    }
    for (int i = 0; i < 20; ++i) {
      o.t += 1e-3;
      for (auto& f : o.contact_force_W) f.z() = 11.0;
      s.measure(o, tau, pk);
      if (i < 5) {  // chatter_duration 5 ms = 5 ticks, from the touch-down tick
        for (bool b : pk.foot_switch) pressed_in_chatter += b ? 1 : 0, ++chatter_ticks;
      } else {
        for (bool b : pk.foot_switch) EXPECT_TRUE(b);
      }
    }
  }
  // Bernoulli(0.5) over 4 switches x 5 ticks x 400 touch-downs: 8000 draws, std 0.56 %.
  EXPECT_NEAR(static_cast<double>(pressed_in_chatter) / chatter_ticks, 0.5, 0.03);
}

TEST(SensorModel, SameSeedSamePackets) {
  auto run = [](unsigned long seed) {
    SensorModel s(SensorParams{}, seed);
    Observation o = restingTruth();
    Eigen::VectorXd tau = Eigen::VectorXd::Constant(10, 1.5);
    SensorPacket pk;
    std::vector<double> v;
    for (int i = 0; i < 100; ++i) {
      o.t = i * 1e-3;
      s.measure(o, tau, pk);
      v.push_back(pk.motor_torque[2]), v.push_back(pk.gyro_B.z()), v.push_back(pk.imu_quat_W.x());
    }
    return v;
  };
  EXPECT_EQ(run(1), run(1));
  EXPECT_NE(run(1), run(2));
}
