#pragma once
// The linear Kalman filter of the MIT Cheetah 3 (Bledt et al., "MIT Cheetah 3: Design and Control
// of a Robust, Dynamic Quadruped Robot", IROS 2018, section V), for BRUCE's four contact points.
//
// State (world frame, 18): x = [p, v, s_1 .. s_4]: base origin position and velocity, and the
// positions of the four contact points (right toe, right heel, left toe, left heel).
// Process, with the orientation R taken as known (from the IMU) and a = R f + g the base
// acceleration from the accelerometer's specific force f:
//   p+ = p + dt v + dt^2/2 a,  v+ = v + dt a,  s_k+ = s_k
//   Q = dt diag(sp^2 I, sa^2 I, ss_k^2 I), ss_k = stance_drift while point k is in stance and
//   swing_drift otherwise (a swinging point forgets where it was).
// Measurements, for each point k in stance (rows of points in swing are switched off):
//   s_k - p = r_k        (r_k = R x_k(q): leg kinematics, noise sr)
//   v      = -w_k        (w_k = omega x r_k + R J_k qdot: the point does not move, noise sv)
//   s_k.z  = ground      (flat ground, noise sh)
// Update (structured; the same posterior as the dense 28-row Joseph-form update to rounding,
// tests/test_estimation_contact_kf.cpp): every row of H is a unit vector or a difference of two,
// and R is diagonal. The stance points' velocity rows all measure v with the same noise: they
// enter as one 3-row measurement of their mean with noise sv^2 / n (the same information). The
// rows (at most 4 x 4 + 3 = 19) are then taken one at a time, each a scalar update: P h is two
// columns of P, no product with H, no matrix to factor; P -= m m^T / s (for the optimal gain the
// Joseph form equals this expression) is formed so that P stays exactly symmetric. Every array
// is fixed size: no allocation, no exception.
#include "bruce/common/state_buffer.hpp"

#include <Eigen/Core>
#include <array>

namespace bruce::estimation {

/// (*) The accelerometer's white noise alone is a 0.6 mm/s/sqrt(s) velocity walk; its bias (about
/// 0.02 m/s^2) dominates, and 0.03 covers a bias of that size over a second while letting the IMU,
/// not the legs, carry the velocity through a push's 10 ms. The kinematic velocity's 0.05 m/s covers
/// the rate noise through the leg Jacobians and the springs' deflection rate, which the motor rate
/// does not see. Chosen on bench_estimation's open-loop push (docs/sensing.md).
struct ContactKfOptions {
  double sigma_pos_process = 1e-3;  ///< sp: base position random walk [m/sqrt(s)]
  double sigma_acc = 0.03;          ///< sa: accelerometer error as a velocity random walk [m/s^2/sqrt(s)] (*)
  double stance_drift = 1e-3;       ///< contact point drift in stance [m/sqrt(s)]
  double swing_drift = 10.0;        ///< contact point drift in swing [m/sqrt(s)]
  double sigma_kin_pos = 2e-3;      ///< sr: leg kinematics position [m]
  double sigma_kin_vel = 0.05;      ///< sv: leg kinematics velocity [m/s]
  double sigma_height = 2e-3;       ///< sh: stance point height above the ground [m]
  double ground_height = 0.0;       ///< [m]
  double initial_sigma_pos = 0.01;  ///< [m], of p and of each s_k at reset
  double initial_sigma_vel = 0.05;  ///< [m/s]
};

class ContactKF {
 public:
  static constexpr int N = 18;
  static constexpr int M = 28;   ///< 7 rows per contact point (the dense form of the model)
  static constexpr int Mc = 19;  ///< rows of the structured update: 4 per point, 3 of velocity
  using StateVec = Eigen::Matrix<double, N, 1>;
  using StateMat = Eigen::Matrix<double, N, N>;

  explicit ContactKF(const ContactKfOptions& options = {}) : opt_(options) {}

  /// Start from base position p and velocity v, contact points at p + r_k.
  void reset(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
             const std::array<Eigen::Vector3d, 4>& r) noexcept;
  /// Time update with the world-frame base acceleration a_W [m/s^2].
  void predict(const Eigen::Vector3d& a_W, double dt, const std::array<bool, 4>& stance) noexcept;
  /// Measurement update: r_k = s_k - p and w_k = -v for the points in stance (world frame).
  void update(const std::array<Eigen::Vector3d, 4>& r, const std::array<Eigen::Vector3d, 4>& w,
              const std::array<bool, 4>& stance) noexcept;

  const StateVec& state() const { return x_; }
  const StateMat& covariance() const { return P_; }
  Eigen::Vector3d position() const { return x_.segment<3>(0); }
  Eigen::Vector3d velocity() const { return x_.segment<3>(3); }
  const ContactKfOptions& options() const { return opt_; }
  /// The state and its covariance, for a snapshot (everything else is per-update workspace).
  void saveState(StateWriter& w) const;
  bool restoreState(StateReader& r);

 private:
  ContactKfOptions opt_;
  StateVec x_ = StateVec::Zero();
  StateMat P_ = StateMat::Identity();
  // Per-update workspace of the structured update (row j of H is e_a[j] - e_b[j], b[j] < 0: e_a[j]).
  std::array<int, Mc> a_{}, b_{};
  Eigen::Matrix<double, Mc, 1> z_, r_;  ///< measured values, noise variances
  StateVec mv_;                         ///< P h of the row being taken
};

}  // namespace bruce::estimation
