#pragma once
// What BRUCE measures at one 1 kHz tick, and nothing else: the type that reaches the state
// estimator. It has no field for a link angle, a contact force, the mass centre or the base
// position, so the compiler keeps the simulator's truth out of the estimator.
//
// Leg actuators are in the plant's actuator (controller torque) order. Each reading is what the
// actuator's driver reports after its on-board low-pass filter (new = (1 - a) old + a raw).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace bruce::estimation {

inline constexpr int kNumLegActuators = 10;  ///< five per leg, right then left
inline constexpr int kNumFootSwitches = 4;   ///< right toe, right heel, left toe, left heel

struct SensorPacket {
  double t = 0;  ///< time stamp [s]
  // Leg actuators (Koala BEAR), output side of the gear ------------------------------------------
  std::array<double, kNumLegActuators> motor_pos{};     ///< encoder angle / gear ratio [rad]
  std::array<double, kNumLegActuators> motor_vel{};     ///< motor rate / gear ratio [rad/s]
  std::array<double, kNumLegActuators> motor_torque{};  ///< torque from current, k_t i [N m]
  // IMU on the base (its axes are the base frame's) ---------------------------------------------
  Eigen::Vector3d gyro_B = Eigen::Vector3d::Zero();                ///< angular rate [rad/s]
  Eigen::Vector3d accel_B = Eigen::Vector3d::Zero();               ///< specific force (a - g) [m/s^2]
  Eigen::Quaterniond imu_quat_W = Eigen::Quaterniond::Identity();  ///< the IMU filter's orientation
  // Foot contact switches -----------------------------------------------------------------------
  std::array<bool, kNumFootSwitches> foot_switch{};  ///< true = pressed
};

}  // namespace bruce::estimation
