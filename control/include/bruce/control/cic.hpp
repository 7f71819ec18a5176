#pragma once
// CF-CIC: contact-force centre-of-mass impedance control (paper (10)-(14), docs/theory.md 1-2).
//
// Per tick (all vectors in the world frame, f_k = ground force ON the robot):
//   p = c + b c_dot,  c_E = p_d - p,  c_E_dot = -c_dot                         (centroidal.hpp)
//   f   = Kp c_E + Kd c_E_dot + Ki int(c_E) + (0, 0, m g) + f_GD^c            force rows (11)/(21)
//   n   = Kr e_R - Dr omega,  e_R = rotvec(R_d R^T)                            moment rows, torso
//   f_cd = Phi_c^# [f ; n]                                                     (12)-(13)
//   tau_a = -(sum_k J_k^T f_cd,k)[u_a] + bias[u_a] - Dm (theta_dot_a - q_dot_a)  (14) + link
//         gravity (Observation::bias, optional) + motor-side damping
// int(c_E) is clamped so that |Ki int| <= integral_limit per axis (anti-windup). f_GD^c is the
// ILC's compensation input (zero unless set). The motor-side damping Dm acts on the spring
// deflection rate theta_dot - q_dot (both encoders are motor/joint-side measurements): it damps
// the ~50-60 Hz motor/spring mode of the series-elastic legs without resisting slow link motion.
// Every tick also counts where f_cd asks a point to pull (fz < 0) or leaves the friction cone.
// Docs: docs/cic.md. No allocation in compute() (tests/test_cic_math.cpp proves it).
//
// Example:
//   bruce::control::CicController cic;         // paper gains
//   sim.setController(&cic);                   // reset() takes the reference from the stance
//   cic.setCompensation(f_c);                  // per tick, from the ILC
#include "bruce/common/controller.hpp"
#include "bruce/control/centroidal.hpp"
#include "bruce/control/contact_map.hpp"

#include <Eigen/Core>

namespace bruce::control {

struct CicOptions {
  /// CoM stiffness Kp [N/m] (paper: diag(100, 150, 1000)).
  Eigen::Vector3d kp = Eigen::Vector3d(100.0, 150.0, 1000.0);
  /// CoM damping Kd [N s/m] (paper: diag(1, 1, 5)); with c_E = p_E, Kp b adds ~19-190 N s/m.
  Eigen::Vector3d kd = Eigen::Vector3d(1.0, 1.0, 5.0);
  /// CoM integral gain Ki [N/(m s)]: Kp / (5 s) on every axis; far inside the Routh
  /// bound Ki < (Kp b + Kd) Kp / m (about 450 N/(m s) in x).
  Eigen::Vector3d ki = Eigen::Vector3d(20.0, 30.0, 200.0);
  /// Anti-windup: |Ki int(c_E)| <= this per axis [N].
  Eigen::Vector3d integral_limit = Eigen::Vector3d(3.0, 3.0, 10.0);
  /// Conditional integration: the integral state is held (not integrated) on every tick whose
  /// ILC input f_GD^c is non-zero, i.e. while a learned window plays. The window owns the push's
  /// transient, so the integral does not wind up on it and is left for the slow biases
  /// (docs/ilc.md, "Settling: the integral and the learned window"). Without a compensation (the plain
  /// CF-CIC) it changes nothing.
  bool hold_integral_while_compensated = false;
  /// Torso orientation stiffness Kr about world x, y, z [N m/rad]. The manufacturer's body
  /// orientation gains ([1000, 1000, 200] 1/s^2) are accelerations: times BRUCE's locked-joint
  /// inertia about the CoM (0.12, 0.11, 0.046 kg m^2) they give (120, 110, 9). Half of that:
  /// the same CoM response with half the spring-deflection rate in a push (docs/cic.md).
  Eigen::Vector3d kr = Eigen::Vector3d(50.0, 50.0, 4.0);
  /// Torso orientation damping Dr [N m s/rad] (manufacturer [50, 50, 20] 1/s x inertia / 2):
  /// damping ratio ~0.5 about x and y.
  Eigen::Vector3d dr = Eigen::Vector3d(2.5, 2.5, 0.4);
  /// Desired CoM height above the sole plane [m]; <= 0 takes the height at reset().
  double z_vc = 0.0;
  double gravity = 9.80665;  ///< [m/s^2]
  /// Motor-side damping on theta_dot - q_dot [N m s/rad]: damping ratio 0.4-0.6 of the motor
  /// mode (2 zeta sqrt(K J) with K = 120-250 N m/rad, J = 0.00182 kg m^2).
  double motor_damping = 0.6;
  double pinv_damping = 1e-3;  ///< relative Tikhonov damping of Phi_c^# (contact_map.hpp)
  double friction_mu = 0.5;    ///< friction cone for the violation count (the QP's mu)
  /// Add the joint rows of Observation::bias (the legs' own gravity, Coriolis) to tau, so that
  /// tau is the exact static torque for f_cd; needs the dynamics in the observation
  /// (needsDynamics()). Off is the paper's bare (14): the legs (2.9 of 4.45 kg) are then
  /// uncompensated, the torso pitches ~0.015 rad and the CoM settles ~13 mm ahead (docs/cic.md).
  bool compensate_link_bias = true;
  double nominal_dt = 1e-3;       ///< [s] integral step on the first tick or a time jump
  double min_normal_force = 1.0;  ///< [N] below it the desired ZMP is not defined
};

/// Per-trial counters (resetCounters() starts a trial).
struct CicCounters {
  long steps = 0;
  long pulling_steps = 0;           ///< steps where some f_cd point has fz < 0
  long friction_steps = 0;          ///< steps where some loaded point leaves the friction cone
  long integral_clamped_steps = 0;  ///< steps where the anti-windup clamp was active
  double max_condition = 0;         ///< worst cond(Phi_c) seen
};

class CicController final : public Controller {
 public:
  explicit CicController(const CicOptions& options = {});
  void reset(const Observation& first) override;
  void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override;
  const char* name() const noexcept override { return "cic"; }
  bool needsDynamics() const noexcept override { return opt_.compensate_link_bias; }
  std::vector<double> saveState() const override;
  void restoreState(const std::vector<double>& state) override;

  /// The ILC input f_GD^c [N], added to the force rows from the next compute() on.
  void setCompensation(const Eigen::Vector3d& f_c) noexcept { f_comp_ = f_c; }
  const Eigen::Vector3d& compensation() const noexcept { return f_comp_; }
  /// Override the desired DCM (after reset()).
  void setDcmReference(const Eigen::Vector3d& p_d) noexcept { p_d_ = p_d; }
  void resetCounters() noexcept { counters_ = {}; }
  const CicCounters& counters() const noexcept { return counters_; }
  const CicOptions& options() const noexcept { return opt_; }

  // Last tick, for logs and the ILC --------------------------------------------------------
  double b() const noexcept { return b_; }
  const Eigen::Vector3d& dcmReference() const noexcept { return p_d_; }
  const ComError& comErrors() const noexcept { return err_; }
  const Vector6d& wrench() const noexcept { return f_gd_; }          ///< f_GD [N, N m]
  const Vector12d& contactForces() const noexcept { return f_cd_; }  ///< f_cd (on the robot) [N]
  double condition() const noexcept { return pinv_.condition(); }
  /// ZMP of f_cd (eq. 15); false when its normal force is below min_normal_force.
  bool desiredZmp(Eigen::Vector2d& zmp) const noexcept;
  const Eigen::Vector3d& integral() const noexcept { return integral_; }  ///< int c_E [m s]
  /// The power of the compensation's share of the last tau at the motor rates, theta_dot^T tau_c [W]
  /// (tau_c: the torque f_GD^c alone produces through (12)-(14); zero without a compensation).
  double compensationPower() const noexcept { return comp_power_; }

 private:
  CicOptions opt_;
  double b_ = 0;
  double mass_ = 0;
  Eigen::Vector3d p_d_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_d_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_comp_ = Eigen::Vector3d::Zero();
  double last_t_ = 0;
  bool first_tick_ = true;
  ComError err_;
  ContactMap Phi_ = ContactMap::Zero();
  ContactPinv pinv_;
  Vector6d f_gd_ = Vector6d::Zero();
  Vector12d f_cd_ = Vector12d::Zero();
  std::array<Eigen::Vector3d, kNumContacts> pos_{};  ///< contact points of the last tick
  Eigen::VectorXd tau_u_;                            ///< sum_k J_k^T f_k (nu), sized in reset()
  double comp_power_ = 0;                            ///< theta_dot^T tau_c of the last tick [W]
  CicCounters counters_;
};

}  // namespace bruce::control
