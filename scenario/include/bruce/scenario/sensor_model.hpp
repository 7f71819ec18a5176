#pragma once
// The sensor model: from the simulator's truth to what BRUCE measures (estimation::SensorPacket),
// once per 1 kHz tick, seeded and deterministic. It reads the truth and writes the estimator's
// packet, so it lives in scenario/ (beside the loop that joins the two), never in estimation/ (the
// robot's side) nor in model/ (the simulator, which does not depend on estimation/).
//
// Model (figures: SensingParams, data/bruce/sensing.yaml, docs/sensing.md):
//  - Actuators (ActuatorSensors, actuator_sensors.hpp: the model the identification recorder uses
//    too): the motor-shaft angle N theta quantised to 2 pi / 2^bits, divided back by the gear N;
//    the motor rate theta_dot plus white noise; the torque k_t (tau / k_t + n_i) from the current with
//    white current noise n_i. Each goes through the on-board low-pass new = (1 - a) old + a raw,
//    which starts at the first raw sample.
//  - IMU at the base origin, axes along the base frame: gyro R^T omega + b_g + n_g; accelerometer
//    R^T (a - g) + b_a + n_a, with a the mean base acceleration over the last tick (velocity
//    difference / dt, what an averaging accelerometer reports). White noise per sample: density x
//    sqrt(1 / dt); biases start at a seeded draw and random-walk. With a mounting error
//    (imu.mounting_roll / mounting_pitch) both read in the IMU's axes, R_BI = Rx(roll) Ry(pitch) from
//    the base's, and the board's filter tracks the IMU's orientation R R_BI.
//  - Orientation: the IMU board's filter, modelled as a Mahony complementary filter on the measured
//    gyro and accelerometer (q <- q exp(dt (w_m - b_hat + kp e)), e = a_hat x (R_hat^T e_z),
//    b_hat' = -ki e), started at the true orientation. Its error (tilt from accelerations, yaw drift
//    from the gyro bias) is what the robot lives with.
//  - Foot switches: pressed when the point's normal force exceeds the threshold; for chatter_duration
//    after a touch-down (rounded to whole ticks, the touch-down tick included) each reading is
//    pressed with chatter_probability.
// measure() allocates nothing and throws nothing. Random numbers: one std::mt19937_64 seeded with the
// run's seed, drawn in a fixed order.
#include "bruce/common/observation.hpp"
#include "bruce/common/state_buffer.hpp"
#include "bruce/estimation/sensor_packet.hpp"
#include "bruce/model/sensing_params.hpp"
#include "bruce/scenario/actuator_sensors.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <random>

namespace bruce::scenario {

class SensorModel {
 public:
  SensorModel(const model::SensorParams& params, unsigned long seed);
  /// The packet of the current truth. truth: Plant::observe() (motor states, base pose and
  /// velocity, contact forces); tau_applied: the motor torques the plant applies (actuator order).
  void measure(const Observation& truth, const Eigen::Ref<const Eigen::VectorXd>& tau_applied,
               estimation::SensorPacket& out) noexcept;
  const model::SensorParams& params() const { return p_; }
  /// Step of the quantised motor angle at the joint [rad].
  double encoderStep() const { return actuators_.encoderStep(); }
  const Eigen::Vector3d& gyroBias() const { return bg_; }
  const Eigen::Vector3d& accelBias() const { return ba_; }
  /// Everything the next measure() depends on - the on-board filters, the biases, the IMU
  /// filter, the switches' chatter and the random generator with its distributions' cached
  /// draws - for a snapshot: restoreState() on a model of the same parameters draws the same
  /// noises from there on. Not for the control loop (allocates). False when the list is malformed.
  void saveState(StateWriter& w) const;
  bool restoreState(StateReader& r);

 private:
  model::SensorParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  std::uniform_real_distribution<double> u01_{0.0, 1.0};
  ActuatorSensors actuators_;
  bool first_ = true;
  Eigen::Vector3d bg_ = Eigen::Vector3d::Zero(), ba_ = Eigen::Vector3d::Zero(),
                  bhat_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_prev_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_filter_ = Eigen::Quaterniond::Identity();
  std::array<bool, kNumContacts> loaded_{};
  std::array<int, kNumContacts> chatter_left_{};  ///< ticks of chatter still to come
  int chatter_ticks_ = 0;
  bool mounted_ = false;                                      ///< a mounting error is set
  Eigen::Quaterniond q_BI_ = Eigen::Quaterniond::Identity();  ///< the IMU's axes in the base's
  Eigen::Matrix3d R_IB_ = Eigen::Matrix3d::Identity();        ///< base axes -> IMU axes
  Eigen::Vector3d gauss3() noexcept;
};

}  // namespace bruce::scenario
