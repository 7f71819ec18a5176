#pragma once
// Parameters of what the simulated robot senses and how its actuators act: the sensor model
// (scenario/sensor_model.hpp) and the actuator model (model/actuator_model.hpp). Loaded from
// data/bruce/sensing.yaml (schema and the reasoning behind each default: docs/sensing.md).
// Every default is the field initialiser; SI units.
#include <string>

namespace bruce::model {

/// Koala BEAR leg actuators: encoder, rate and current, then the driver's low-pass filter.
struct ActuatorSensorParams {
  int encoder_bits = 14;          ///< per motor-shaft turn [bit]
  double gear_ratio = 9.0;        ///< motor turns per joint turn [-]
  double sigma_rate = 0.01;       ///< white noise on the motor rate, at the output [rad/s]
  double torque_constant = 0.35;  ///< k_t at the output [N m/A]
  double sigma_current = 0.03;    ///< white current noise [A]
  double filter_alpha = 0.1;      ///< on-board low-pass: new = (1 - alpha) old + alpha raw [-]
};

/// The base IMU (ST ISM330DHCX) and the orientation filter of its board.
struct ImuParams {
  double gyro_noise_density = 8.7e-5;   ///< [rad/s/sqrt(Hz)] (5 mdps/sqrt(Hz))
  double gyro_bias_initial = 2e-3;      ///< standard deviation of the bias at start [rad/s]
  double gyro_bias_walk = 1e-4;         ///< bias random walk [rad/s/sqrt(s)]
  double accel_noise_density = 5.9e-4;  ///< [m/s^2/sqrt(Hz)] (60 ug/sqrt(Hz))
  double accel_bias_initial = 0.02;     ///< [m/s^2]
  double accel_bias_walk = 1e-3;        ///< [m/s^2/sqrt(s)]
  double filter_kp = 1.0;               ///< orientation filter's accelerometer gain [rad/s]
  double filter_ki = 0.0;               ///< its integral (gyro bias) gain [rad/s^2]
  /// Mounting error: the IMU's axes are the base's turned by roll about x, then pitch about y
  /// (R_BI = Rx(roll) Ry(pitch)); the estimator does not know it and takes the IMU's orientation for
  /// the base's [rad]. 0 = mounted exactly (the paper's "calibration issues": about 1 deg).
  double mounting_roll = 0.0;
  double mounting_pitch = 0.0;
};

struct FootSwitchParams {
  double threshold = 5.0;            ///< normal force that presses a switch [N]
  double chatter_duration = 0.005;   ///< after a touch-down the reading is random for this long [s]
  double chatter_probability = 0.5;  ///< probability of reading "pressed" while it chatters [-]
};

struct SensorParams {
  double dt = 1e-3;  ///< sample period [s] (the control tick)
  ActuatorSensorParams actuator;
  ImuParams imu;
  FootSwitchParams foot_switch;
};

struct ActuatorModelParams {
  int delay_ticks = 1;            ///< a command acts this many control ticks later [-]
  double current_limit = 30.0;    ///< per motor [A]
  double torque_constant = 0.35;  ///< [N m/A] at the output
  bool hip_differential = true;   ///< hip pitch and roll share two motors
};

struct SensingParams {
  std::string source;  ///< file read ("" = defaults)
  SensorParams sensors;
  ActuatorModelParams actuators;
};

/// Load and validate a sensing.yaml. Throws bruce::InputError naming the file and the key.
SensingParams loadSensingParams(const std::string& path);

}  // namespace bruce::model
