#include "bruce/control/cic.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace bruce::control {

CicController::CicController(const CicOptions& options) : opt_(options), pinv_(options.pinv_damping) {}

void CicController::reset(const Observation& first) {
  mass_ = first.mass;
  const Eigen::Vector3d centre = supportCentre(first.contact_pos_W);
  const double z_vc = opt_.z_vc > 0 ? opt_.z_vc : first.com_W.z() - centre.z();
  b_ = lipmTimeConstant(std::max(z_vc, 1e-3), opt_.gravity);
  p_d_ = standingDcmReference(first.contact_pos_W, z_vc);
  R_d_ = first.base_R_W;
  integral_.setZero();
  first_tick_ = true;
  last_t_ = first.t;
  err_ = ComError{};
  f_gd_.setZero();
  f_cd_.setZero();
  comp_power_ = 0;
  tau_u_ = Eigen::VectorXd::Zero(first.u.size());
  counters_ = {};
}

// State: p_d (3), R_d (9), integral (3), f_comp (3), b, last_t, first_tick.
std::vector<double> CicController::saveState() const {
  std::vector<double> s;
  s.reserve(21);
  for (int i = 0; i < 3; ++i) s.push_back(p_d_[i]);
  for (int i = 0; i < 9; ++i) s.push_back(R_d_.data()[i]);
  for (int i = 0; i < 3; ++i) s.push_back(integral_[i]);
  for (int i = 0; i < 3; ++i) s.push_back(f_comp_[i]);
  s.push_back(b_);
  s.push_back(last_t_);
  s.push_back(first_tick_ ? 1.0 : 0.0);
  return s;
}

void CicController::restoreState(const std::vector<double>& s) {
  if (s.size() != 21) return;
  for (int i = 0; i < 3; ++i) p_d_[i] = s[static_cast<std::size_t>(i)];
  for (int i = 0; i < 9; ++i) R_d_.data()[i] = s[static_cast<std::size_t>(3 + i)];
  for (int i = 0; i < 3; ++i) integral_[i] = s[static_cast<std::size_t>(12 + i)];
  for (int i = 0; i < 3; ++i) f_comp_[i] = s[static_cast<std::size_t>(15 + i)];
  b_ = s[18];
  last_t_ = s[19];
  first_tick_ = s[20] != 0.0;
}

void CicController::compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept {
  // CoM errors (10): c_E = p_d - p.
  err_ = comError(p_d_, obs.com_W, obs.com_vel_W, b_);

  // Integral with anti-windup (clamp of the integral state).
  double dt = obs.t - last_t_;
  if (first_tick_ || !(dt > 0) || dt > 10 * opt_.nominal_dt) dt = opt_.nominal_dt;
  first_tick_ = false;
  last_t_ = obs.t;
  if (!(opt_.hold_integral_while_compensated && (f_comp_.array() != 0.0).any())) integral_ += err_.c_E * dt;
  bool clamped = false;
  for (int i = 0; i < 3; ++i) {
    if (opt_.ki[i] > 0) {
      const double lim = opt_.integral_limit[i] / opt_.ki[i];
      if (std::abs(integral_[i]) > lim) {
        integral_[i] = std::copysign(lim, integral_[i]);
        clamped = true;
      }
    } else {
      integral_[i] = 0;
    }
  }

  // Force rows (11)/(21) plus gravity and the ILC input.
  f_gd_.head<3>() = opt_.kp.cwiseProduct(err_.c_E) + opt_.kd.cwiseProduct(err_.c_E_dot) +
                    opt_.ki.cwiseProduct(integral_) + f_comp_;
  f_gd_[2] += mass_ * opt_.gravity;

  // Moment rows: torso orientation impedance about the CoM (world axes).
  const Eigen::Matrix3d Re = R_d_ * obs.base_R_W.transpose();
  const Eigen::AngleAxisd aa(Re);
  const Eigen::Vector3d e_R = aa.angle() * aa.axis();
  f_gd_.tail<3>() = opt_.kr.cwiseProduct(e_R) - opt_.dr.cwiseProduct(obs.base_omega_W);

  // Distribution (12)-(13).
  contactMap(obs.contact_pos_W, obs.com_W, Phi_);
  pos_ = obs.contact_pos_W;
  pinv_.update(Phi_);
  f_cd_.noalias() = pinv_.matrix() * f_gd_;

  ++counters_.steps;
  const ForceViolations v = checkContactForces(f_cd_, opt_.friction_mu);
  if (v.pulling > 0) ++counters_.pulling_steps;
  if (v.friction > 0) ++counters_.friction_steps;
  if (clamped) ++counters_.integral_clamped_steps;
  counters_.max_condition = std::max(counters_.max_condition, pinv_.condition());

  // Joint torques (14): tau = -J_c^T f_cd on the actuated joints, plus motor-side damping.
  tau_u_.setZero();
  for (int k = 0; k < kNumContacts; ++k)
    tau_u_.noalias() +=
        obs.contact_jacobian[static_cast<std::size_t>(k)].transpose() * f_cd_.segment<3>(3 * k);
  const bool bias = opt_.compensate_link_bias && obs.has_dynamics && obs.bias.size() == tau_u_.size();
  for (Eigen::Index a = 0; a < tau.size(); ++a) {
    const int iu = obs.actuator_u[a];
    double t = -tau_u_[iu];
    if (bias) t += obs.bias[iu];
    t -= opt_.motor_damping * (obs.motor_vel[a] - obs.joint_vel[obs.actuator_joint[a]]);
    tau[a] = t;
  }
  // The compensation's share of tau (f_cd is linear in f_GD): tau_c = -(sum_k J_k^T f_c,k)[u_a] with
  // f_c = Phi_c^# [f_GD^c; 0]; its power at the motor rates theta_dot^T tau_c = -sum_k f_c,k^T (J_k w),
  // w the motor rates placed at the actuated velocity indices.
  comp_power_ = 0;
  if (f_comp_.squaredNorm() > 0) {
    const Vector12d f_c = pinv_.matrix().leftCols<3>() * f_comp_;
    for (int k = 0; k < kNumContacts; ++k) {
      const auto& Jk = obs.contact_jacobian[static_cast<std::size_t>(k)];
      Eigen::Vector3d Jw = Eigen::Vector3d::Zero();
      for (Eigen::Index a = 0; a < tau.size(); ++a) Jw += Jk.col(obs.actuator_u[a]) * obs.motor_vel[a];
      comp_power_ -= f_c.segment<3>(3 * k).dot(Jw);
    }
  }
}

bool CicController::desiredZmp(Eigen::Vector2d& zmp) const noexcept {
  std::array<Eigen::Vector3d, kNumContacts> f;
  for (int k = 0; k < kNumContacts; ++k) f[static_cast<std::size_t>(k)] = f_cd_.segment<3>(3 * k);
  return zmpFromContactForces(pos_, f, zmp, opt_.min_normal_force);
}

}  // namespace bruce::control
