#pragma once
// The state estimator: from what BRUCE measures (SensorPacket) to the Observation every controller
// already takes, with nothing from the simulator's truth.
//
// Model, per 1 kHz tick:
//  0. The actuator driver's low-pass filter is known and linear: with onboard_filter_alpha set, its
//     input (the raw angle, rate and torque) is recovered from two consecutive readings.
//  1. Link angles from the motor angles theta: rigid, q = theta (as BRUCE's own software assumes);
//     corrected for the spring deflection, q = theta - tau / K with tau the measured torque and K
//     the identified stiffness (in a slow motion the spring carries the motor torque); or (the
//     default) from a per-joint observer of the motor side (SpringObserver) that also estimates the
//     deflection rate, which the controllers' motor-side damping d_m (theta_dot - q_dot) needs: with
//     q_dot = theta_dot that term vanishes and the spring mode of the elastic plant is left undamped.
//     Joints without an actuator (arms: position servos) sit at their servo goal.
//  2. Base orientation R: the IMU filter's quaternion; angular velocity omega = R (gyro - bias).
//  3. Stance: each foot switch debounced (a state change needs `debounce_ticks` equal readings), so the
//     chatter of a touch-down does not toggle the contact.
//  4. Base position and velocity: the linear contact-aided Kalman filter of the MIT Cheetah 3
//     (ContactKF, Bledt et al. 2018) with the IMU acceleration a = R f + g as its input and the
//     stance points' kinematics r_k = R x_k(q), w_k = omega x r_k + R J_k(q) qdot as its measurements.
//  5. Mass centre c = p + R c_B(q), its velocity v + omega x (R c_B) + R J_c qdot.
//  6. Contact forces, quasi-statically from each leg's joint torques: with the leg's five joints,
//     J_leg^T f_B = -g_leg(q) - tau_leg (g_leg: gravity's generalised force on the leg joints, J_leg:
//     its stance points' Jacobians in the base frame), solved for the stance points' forces as the
//     damped minimum-norm f = A^T (A A^T + lambda I)^-1 b; swing points carry zero force. The ZMP
//     follows from these forces (flat ground).
//  The Observation's rigid-body dynamics (mass matrix, bias, J_dot u) are not estimated here: a loop
//  that needs them (the QP baseline) evaluates its model at the estimated state.
//
// Why Bledt's linear filter and not the contact-aided invariant EKF (Hartley et al., IJRR 2020):
// BRUCE's IMU board already runs its own orientation filter, which the robot's software trusts, so
// the remaining problem (position and velocity given R) is linear and the filter is exact; it has a
// constant size, fixed-size matrices and no manifold operations, which keeps the step allocation-free
// and cheap; the InEKF's gain (consistent orientation and bias estimates) matters most for yaw and
// long walks, not for a humanoid standing and recovering from pushes.
//
// step() allocates nothing and throws nothing once `obs` came from makeObservation().
//
// Example:
//   StateEstimator est(tree, options);
//   Observation obs = est.makeObservation();
//   est.reset(first_packet, start_xy);
//   for (each tick) { est.step(packet, obs); controller.compute(obs, tau); }
#include "bruce/common/observation.hpp"
#include "bruce/common/robot_tree.hpp"
#include "bruce/estimation/contact_kf.hpp"
#include "bruce/estimation/sensor_packet.hpp"
#include "bruce/estimation/spring_observer.hpp"
#include "bruce/estimation/tree_kinematics.hpp"

#include <Eigen/Cholesky>
#include <array>
#include <vector>

namespace bruce::estimation {

/// Rigid: q = theta, q_dot = theta_dot. Deflection: q = theta - tau / K (quasi-static), q_dot =
/// theta_dot. Observer: per joint a SpringObserver estimates the deflection and its rate from the motor
/// side's dynamics, q = theta - d, q_dot = omega - d_dot (the spring rate the controllers damp).
enum class LinkAngleModel { Rigid, Deflection, Observer };

struct EstimatorOptions {
  double dt = 1e-3;                                       ///< tick [s]
  LinkAngleModel link_angles = LinkAngleModel::Observer;  ///< how q and q_dot follow from the motor
  std::array<double, kNumLegActuators> stiffness{};       ///< K per actuator [N m/rad]; 0 = rigid
  std::array<double, kNumLegActuators> motor_inertia{};   ///< J per actuator [kg m^2] (Observer)
  std::array<double, kNumLegActuators> motor_damping{};   ///< D per actuator [N m s/rad] (Observer)
  SpringObserverOptions spring;         ///< the observers' noises (K, J, D, dt come from the fields above)
  std::vector<double> fixed_joint_pos;  ///< per joint [rad]: used for joints without an actuator
  int debounce_ticks = 3;               ///< equal switch readings before a contact changes [-]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< subtracted from the gyro [rad/s]
  double force_regularisation = 1e-6;                   ///< lambda of the contact-force solve [(N m)^2]
  /// Undo the actuator driver's known low-pass new = (1 - a) old + a raw on angle, rate and torque:
  /// raw = (new - (1 - a) old) / a recovers each raw sample (exactly, up to rounding) and removes
  /// the filter's ~10 ms lag. 0 = use the filtered values as they come.
  double onboard_filter_alpha = 0.1;
  /// One-tick prediction (Observer link angles): with the torque that will act over the next tick
  /// known (the command sent last tick, commandAhead()), report the motor and link states of the
  /// spring observers one tick ahead - at the time the command computed now takes effect under a
  /// one-tick actuator delay. 0 = the states at the last reading.
  int predict_ticks = 0;
  /// The spring observers' torque input. true: the torque the robot's computer sent for the last
  /// tick (commandApplied(); the sensor model's torque-from-current noise is measurement noise, the
  /// motor delivers the command), so the current noise stays out of the motor-side states; false:
  /// the measured torque k_t i. The contact-force estimate always uses the measured torque.
  bool observer_uses_command = true;
  /// First-order low-pass [Hz] on the reported CoM velocity and base angular velocity (the rates
  /// the balance controllers damp with, not the motor side's deflection rate); 0 = off (default).
  /// A loop-cost experiment (BENCHMARKS.md, "Robot sensing"): it keeps the estimate's white noise
  /// above the balance bandwidth out of the torque command, at the price of its phase lag.
  double balance_rate_cutoff_hz = 0;
  ContactKfOptions kf;
};

class StateEstimator {
 public:
  StateEstimator(const RobotTree& tree, const EstimatorOptions& options);

  /// An Observation with every size fixed (step() then allocates nothing).
  Observation makeObservation() const;
  /// Start: the contacts whose switches are pressed are on the ground; the base is at the height
  /// that puts them there, at base_xy in the plane (the world frame's definition), at rest.
  void reset(const SensorPacket& first, const Eigen::Vector2d& base_xy) noexcept;
  /// One tick.
  void step(const SensorPacket& packet, Observation& obs) noexcept;
  /// The motor torques (actuator order) that will act over the next tick: what the robot's
  /// computer sent (not a measurement). Used by the next step() when predict_ticks > 0.
  void commandAhead(const Eigen::Ref<const Eigen::VectorXd>& tau) noexcept;
  /// The motor torques (actuator order) sent for the tick that just ended (after the actuator
  /// limits, which the computer knows). Used by the next step() when observer_uses_command.
  void commandApplied(const Eigen::Ref<const Eigen::VectorXd>& tau) noexcept;

  /// Everything the next step() depends on (the filters' states and covariances, the debouncers,
  /// the last readings, the commands), for a snapshot: restoreState() on an estimator of the same
  /// tree and options continues the saved one's run bit for bit. Not for the control loop (allocates).
  void saveState(StateWriter& w) const;
  /// False (the estimator then in an unspecified state: reset() it) when the list is too short.
  bool restoreState(StateReader& r);

  const ContactKF& filter() const { return kf_; }
  const TreeKinematics& kinematics() const { return kin_; }
  const std::array<bool, kNumContacts>& stance() const { return stance_; }
  const EstimatorOptions& options() const { return opt_; }

 private:
  EstimatorOptions opt_;
  TreeKinematics kin_;
  ContactKF kf_;
  int nj_ = 0, nu_ = 0;
  std::array<double, kNumLegActuators> tau_ahead_{}, tau_applied_{};
  bool have_ahead_ = false, have_applied_ = false;
  Eigen::VectorXd q_, qd_, gq_;
  Eigen::MatrixXd J_;                                           ///< 3 x nj workspace
  std::array<Eigen::Matrix<double, 3, 5>, kNumContacts> Jleg_;  ///< contact Jacobians on their leg's joints
  std::array<int, kNumLegActuators> act_joint_{};
  std::array<bool, kNumContacts> stance_{}, last_reading_{};
  std::array<int, kNumContacts> same_count_{};
  std::array<Eigen::Vector3d, kNumContacts> r_W_, w_W_;
  std::array<double, kNumLegActuators> last_pos_{}, last_vel_{}, last_tau_{};  ///< previous readings
  std::array<double, kNumLegActuators> raw_pos_{}, raw_vel_{}, raw_tau_{};     ///< this tick's raw values
  std::array<SpringObserver, kNumLegActuators> spring_;
  std::array<bool, kNumLegActuators> has_spring_{};
  double rate_lp_alpha_ = 0;  ///< balance_rate_cutoff_hz as a per-tick weight (0: off)
  bool rate_lp_started_ = false;
  Eigen::Vector3d lp_com_vel_ = Eigen::Vector3d::Zero(), lp_omega_ = Eigen::Vector3d::Zero();
  void unfilter(const SensorPacket& p, bool first) noexcept;
  void jointsFrom() noexcept;
  void debounce(const SensorPacket& p) noexcept;
  void contactForces(const Eigen::Matrix3d& R, Observation& obs) noexcept;
};

}  // namespace bruce::estimation
