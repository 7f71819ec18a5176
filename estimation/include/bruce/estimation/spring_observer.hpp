#pragma once
// Per series-elastic joint, a Kalman filter of the motor side that estimates the spring's deflection
// and its rate from what the actuator reports (motor angle and rate) and what it was told (torque).
//
// Model (the plant's motor side, docs/plant.md): with theta the motor angle, omega its rate and
// d = theta - q the spring deflection,
//   J omega_dot = tau_m - D omega - K d + w_t,   d_ddot = omega_dot - w_q  (w_t, w_q: a draw per tick;
//   w_q is the link's acceleration; link_random_walk = false: d_ddot = w_d, the older model),
// so x = [theta, omega, d, d_dot] is linear: x_dot = A x + B tau_m + noise, discretised once at
// construction (Phi = exp(A dt) by a 10-term series, B_d = int exp(A s) B ds). Measurements: theta
// (encoder, sigma_theta) and omega (sigma_omega). A spring oscillation moves the motor through K d / J:
// that is what makes d and d_dot observable. The link angle and rate follow as q = theta - d,
// q_dot = omega - d_dot.
// step() allocates nothing and throws nothing (fixed-size 4 x 4 matrices).
#include "bruce/common/state_buffer.hpp"

#include <Eigen/Core>

namespace bruce::estimation {

struct SpringObserverOptions {
  double stiffness = 200;          ///< K [N m/rad]
  double motor_inertia = 0.00182;  ///< J [kg m^2]
  double motor_damping = 0.02;     ///< D [N m s/rad]
  double dt = 1e-3;                ///< [s]
  double sigma_torque = 0.02;      ///< unmodelled motor torque, a draw per tick [N m]
  double sigma_dacc = 20.0;  ///< deflection (link_random_walk: link) acceleration, a draw per tick [rad/s^2]
  /// The model of the deflection's acceleration. true: d_ddot = omega_dot - q_ddot with the link's
  /// acceleration q_ddot the random draw - the link, carrying the robot, is far heavier than the
  /// motor's reflected inertia and barely moves at the motor mode's frequency (~60 Hz), so a motor
  /// acceleration is a deflection acceleration. false: d_ddot itself is the draw (phase 1's model;
  /// its deflection-rate estimate lags the motor mode, docs/sensing.md).
  bool link_random_walk = true;
  double sigma_theta = 1.3e-5;  ///< motor angle (encoder step / sqrt 12) [rad]
  double sigma_omega = 0.01;    ///< motor rate [rad/s]
};

class SpringObserver {
 public:
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  using Mat4 = Eigen::Matrix<double, 4, 4>;
  SpringObserver() = default;
  explicit SpringObserver(const SpringObserverOptions& o);
  /// Start at rest: deflection tau / K.
  void reset(double theta, double omega, double tau) noexcept;
  /// One tick: tau = the motor torque that acted over the last tick; then the readings.
  void step(double tau, double theta, double omega) noexcept;
  /// The state one tick ahead under the torque that will act over it (no measurement).
  Vec4 predict(double tau_next) const noexcept { return Phi_ * x_ + Bd_ * tau_next; }
  double deflection() const { return x_[2]; }
  double deflectionRate() const { return x_[3]; }
  const Vec4& state() const { return x_; }
  /// The filter's state and covariance, for a snapshot (the model matrices are the options').
  void saveState(StateWriter& w) const;
  bool restoreState(StateReader& r);

 private:
  SpringObserverOptions o_;
  Mat4 Phi_ = Mat4::Identity(), Q_ = Mat4::Zero(), P_ = Mat4::Identity();
  Vec4 Bd_ = Vec4::Zero(), x_ = Vec4::Zero();
};

}  // namespace bruce::estimation
