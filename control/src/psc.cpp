#include "bruce/control/psc.hpp"

#include <algorithm>
#include <cmath>

namespace bruce::control {

PscController::PscController(const PscActuators& model, const PscOptions& options)
    : model_(model), opt_(options), cic_(options.cic) {}

void PscController::reset(const Observation& first) {
  cic_.reset(first);
  const Eigen::Index na = first.motor_vel.size();
  auto fit = [na](Eigen::VectorXd& v, double def) {
    if (v.size() != na) v = Eigen::VectorXd::Constant(na, def);
  };
  fit(model_.stiffness, 0.0);
  fit(model_.motor_damping, 0.0);
  fit(model_.motor_inertia, 0.0);
  fit(model_.link_damping, 0.0);
  fit(model_.torque_limit, 0.0);
  tau_cic_ = Eigen::VectorXd::Zero(na);
  tau_cmd_ = Eigen::VectorXd::Zero(na);
  c_z0_ = first.com_W.z();
  last_t_ = first.t;
  first_ = true;
  prev_p_vn_ = true;
  step_ = PscStep{};
  counters_ = {};
}

// State: the CIC's (21), then c_z0, last_t, first, prev_p_vn.
std::vector<double> PscController::saveState() const {
  std::vector<double> s = cic_.saveState();
  s.push_back(c_z0_);
  s.push_back(last_t_);
  s.push_back(first_ ? 1.0 : 0.0);
  s.push_back(prev_p_vn_ ? 1.0 : 0.0);
  return s;
}

void PscController::restoreState(const std::vector<double>& s) {
  if (s.size() < 4) return;
  cic_.restoreState(std::vector<double>(s.begin(), s.end() - 4));
  const std::size_t n = s.size();
  c_z0_ = s[n - 4];
  last_t_ = s[n - 3];
  first_ = s[n - 2] != 0.0;
  prev_p_vn_ = s[n - 1] != 0.0;
}

void PscController::compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept {
  const Eigen::Index na = tau.size();
  // Control period: from the time stamps (the nominal one on the first tick or a time jump).
  double dt = obs.t - last_t_;
  if (first_ || !(dt > 0) || dt > 10 * opt_.cic.nominal_dt) dt = opt_.cic.nominal_dt;
  // Nominal torque: CF-CIC.
  if (opt_.nominal_cic)
    cic_.compute(obs, tau_cic_);
  else
    tau_cic_.setZero();

  PscStep st;
  // Slip power: every contact's v^T f (fixed feet: zero).
  for (int k = 0; k < kNumContacts; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    st.p_slip += obs.contact_vel_W[kk].dot(obs.contact_force_W[kk]);
  }
  // Spring power with the controller's K: link side q_dot^T K (theta - q), motor side
  // -theta_dot^T K (theta - q); the nominal torque's power; the link damping demand.
  double th2 = 0;
  for (Eigen::Index a = 0; a < na; ++a) {
    const int j = obs.actuator_joint[a];
    const double qd = obs.joint_vel[j], thd = obs.motor_vel[a];
    const double defl = obs.motor_pos[a] - obs.joint_pos[j];
    st.p_spring += (qd - thd) * model_.stiffness[a] * defl;
    st.p_nominal += thd * tau_cic_[a];
    st.p_dj += opt_.k_dj * qd * qd;
    th2 += thd * thd;
  }
  st.theta_dot_norm = std::sqrt(th2);
  st.dead_zone = !(st.theta_dot_norm >= opt_.dead_zone);
  st.p_vn = !st.dead_zone;
  // DCM storage: p_E = p_d - p, p_E_dot = -(c_dot + b c_ddot), c_ddot from the measured
  // contact forces (the push is unknown to the controller: a model error while it acts).
  const double b = cic_.b();
  const double m = obs.mass;
  Eigen::Vector3d f_sum = Eigen::Vector3d::Zero();
  for (const auto& f : obs.contact_force_W) f_sum += f;
  const Eigen::Vector3d c_ddot =
      m > 0 ? Eigen::Vector3d(f_sum / m - Eigen::Vector3d(0, 0, opt_.cic.gravity)) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d p = obs.com_W + b * obs.com_vel_W;
  const Eigen::Vector3d p_E = cic_.dcmReference() - p;
  const Eigen::Vector3d p_E_dot = -(obs.com_vel_W + b * c_ddot);
  if (st.p_vn) {
    st.p_dcm = p_E.dot(opt_.k_cm * p_E_dot);
    st.p_cd = p_E.dot(opt_.k_cd * p_E);
  }
  st.tau_f = -(st.p_slip + st.p_spring + st.p_nominal + st.p_dcm + st.p_cd) - st.p_dj;

  // Allocation (minimum norm along theta_dot), the cap, the motor limits.
  double scale = st.dead_zone ? 0.0 : st.tau_f / th2;
  const double cap = opt_.max_psc_torque;
  if (cap > 0 && std::abs(scale) * st.theta_dot_norm > cap) {
    scale = std::copysign(cap / st.theta_dot_norm, scale);
    st.saturated = true;
  }
  if (opt_.max_psc_gain > 0) {
    if (std::abs(scale) > opt_.max_psc_gain) {
      scale = std::copysign(opt_.max_psc_gain, scale);
      st.saturated = true;
    }
  }
  double delivered = 0, sat = 0;
  for (Eigen::Index a = 0; a < na; ++a) {
    const double thd = obs.motor_vel[a];
    const double t_psc = scale * thd;
    const double cmd = tau_cic_[a] - opt_.k_dm * thd + t_psc;
    tau_cmd_[a] = cmd;
    double out = cmd;
    const double lim = model_.torque_limit[a];
    if (lim > 0 && std::abs(out) > lim) {
      out = std::copysign(lim, out);
      st.saturated = true;
    }
    tau[a] = out;
    delivered += thd * t_psc;
    sat += thd * (out - cmd);
  }
  st.power_saturation = sat;
  st.power_delivered = delivered + sat;
  const ForceViolations v = checkContactForces(cic_.contactForces(), opt_.cic.friction_mu);
  st.infeasible_force = opt_.nominal_cic && (v.pulling > 0 || v.friction > 0);
  st.p_vn_switched = !first_ && st.p_vn != prev_p_vn_;
  prev_p_vn_ = st.p_vn;

  first_ = false;
  last_t_ = obs.t;
  ++counters_.steps;
  if (st.dead_zone) ++counters_.dead_zone;
  if (st.saturated) ++counters_.saturated;
  if (st.p_vn_switched) ++counters_.p_vn_switches;
  if (st.infeasible_force) ++counters_.infeasible_force;
  counters_.energy_demanded += st.tau_f * dt;
  counters_.energy_delivered += st.power_delivered * dt;
  step_ = st;
}

}  // namespace bruce::control
