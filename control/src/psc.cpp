#include "bruce/control/psc.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bruce::control {

const char* pscFormulationName(PscFormulation f) noexcept {
  switch (f) {
    case PscFormulation::Headroom:
      return "headroom";
    case PscFormulation::Tank:
      return "tank";
    case PscFormulation::MinNorm:
      break;
  }
  return "min_norm";
}

std::vector<std::string> pscFormulationNames() { return {"min_norm", "headroom", "tank", "tank_spring"}; }

bool setPscFormulation(PscOptions& o, const std::string& name) {
  if (name == "min_norm")
    o.formulation = PscFormulation::MinNorm;
  else if (name == "headroom")
    o.formulation = PscFormulation::Headroom;
  else if (name == "tank")
    o.formulation = PscFormulation::Tank;
  else if (name == "tank_spring")
    o.formulation = PscFormulation::Tank, o.tank_spring_storage = true;
  else
    return false;
  return true;
}

PscController::PscController(const PscActuators& model, const PscOptions& options)
    : model_(model), opt_(options), cic_(options.cic) {}

PscController::PscController(const PscActuators& model, const PscOptions& options, CicController& nominal)
    : model_(model), opt_(options), cic_(options.cic), nominal_(&nominal) {}

void PscController::reset(const Observation& first) {
  nominal_->reset(first);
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
  lo_ = hi_ = alloc_ = Eigen::VectorXd::Zero(na);
  c_z0_ = first.com_W.z();
  tank_ = opt_.tank_initial;
  u_spring_prev_ = s_dcm_prev_ = g_prev_ = 0;
  tau_out_ = theta_prev_ = Eigen::VectorXd::Zero(na);
  last_t_ = first.t;
  first_ = true;
  prev_p_vn_ = true;
  step_ = PscStep{};
  counters_ = {};
}

// State: the CIC's (21), then c_z0, last_t, first, prev_p_vn.
std::vector<double> PscController::saveState() const {
  std::vector<double> s = nominal_->saveState();
  s.push_back(c_z0_);
  s.push_back(last_t_);
  s.push_back(first_ ? 1.0 : 0.0);
  s.push_back(prev_p_vn_ ? 1.0 : 0.0);
  if (opt_.formulation == PscFormulation::Tank) {  // then tank, the booking memory, torque, angles, size
    s.push_back(tank_);
    s.push_back(u_spring_prev_);
    s.push_back(s_dcm_prev_);
    s.push_back(g_prev_);
    for (Eigen::Index a = 0; a < tau_out_.size(); ++a) s.push_back(tau_out_[a]);
    for (Eigen::Index a = 0; a < theta_prev_.size(); ++a) s.push_back(theta_prev_[a]);
    s.push_back(static_cast<double>(tau_out_.size()));
  }
  return s;
}

void PscController::restoreState(const std::vector<double>& s) {
  const bool tank = opt_.formulation == PscFormulation::Tank;
  std::size_t n = s.size();
  if (tank) {
    if (n < 9) return;
    const auto na = static_cast<std::size_t>(s.back());
    if (n < 9 + 2 * na) return;
    n -= 5 + 2 * na;
    tank_ = s[n];
    u_spring_prev_ = s[n + 1];
    s_dcm_prev_ = s[n + 2];
    g_prev_ = s[n + 3];
    tau_out_.resize(static_cast<Eigen::Index>(na));
    theta_prev_.resize(static_cast<Eigen::Index>(na));
    for (std::size_t a = 0; a < na; ++a) {
      tau_out_[static_cast<Eigen::Index>(a)] = s[n + 4 + a];
      theta_prev_[static_cast<Eigen::Index>(a)] = s[n + 4 + na + a];
    }
  }
  if (n < 4) return;
  nominal_->restoreState(std::vector<double>(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(n - 4)));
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
    nominal_->compute(obs, tau_cic_);
  else
    tau_cic_.setZero();

  PscStep st;
  st.p_comp = opt_.nominal_cic ? nominal_->compensationPower() : 0.0;
  // Slip power: every contact's v^T f (fixed feet: zero).
  for (int k = 0; k < kNumContacts; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    st.p_slip += obs.contact_vel_W[kk].dot(obs.contact_force_W[kk]);
  }
  // Spring power with the controller's K: link side q_dot^T K (theta - q), motor side
  // -theta_dot^T K (theta - q); the nominal torque's power; the link damping demand.
  double th2 = 0, w_model = 0;
  for (Eigen::Index a = 0; a < na; ++a) {
    const int j = obs.actuator_joint[a];
    const double qd = obs.joint_vel[j], thd = obs.motor_vel[a];
    const double defl = obs.motor_pos[a] - obs.joint_pos[j];
    st.p_spring += (qd - thd) * model_.stiffness[a] * defl;
    st.p_nominal += thd * tau_cic_[a];
    st.p_dj += opt_.k_dj * qd * qd;
    th2 += thd * thd;
    w_model += (model_.motor_damping[a] + opt_.k_dm) * thd * thd + model_.link_damping[a] * qd * qd;
  }
  const bool tank = opt_.formulation == PscFormulation::Tank;
  st.theta_dot_norm = std::sqrt(th2);
  st.dead_zone = !(st.theta_dot_norm >= opt_.dead_zone);
  st.p_vn = tank || !st.dead_zone;
  // DCM storage: p_E = p_d - p, p_E_dot = -(c_dot + b c_ddot), c_ddot from the measured
  // contact forces (the push is unknown to the controller: a model error while it acts).
  const double b = nominal_->b();
  const double m = obs.mass;
  Eigen::Vector3d f_sum = Eigen::Vector3d::Zero();
  for (const auto& f : obs.contact_force_W) f_sum += f;
  const Eigen::Vector3d c_ddot =
      m > 0 ? Eigen::Vector3d(f_sum / m - Eigen::Vector3d(0, 0, opt_.cic.gravity)) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d p = obs.com_W + b * obs.com_vel_W;
  const Eigen::Vector3d p_E = nominal_->dcmReference() - p;
  const Eigen::Vector3d p_E_dot = -(obs.com_vel_W + b * c_ddot);
  if (st.p_vn) {
    st.p_dcm = p_E.dot(opt_.k_cm * p_E_dot);
    st.p_cd = p_E.dot(opt_.k_cd * p_E);
  }
  st.tau_f = -(st.p_slip + st.p_spring + st.p_nominal + st.p_dcm + st.p_cd) - st.p_dj;

  // Tank: the exact booking of the previous step (k) at this tick (k + 1). What entered V beyond
  // -W over it is the integral of theta_dot^T (tau_sent + K_DM theta_dot) + P_slip + P_spring + P_dcm
  // + P_cd + P_dj (tau_cic cancels out of delivered - tau_f): the held torque's work
  // (theta_k+1 - theta_k)^T tau_sent,k, minus the change of the spring energy 1/2 (theta - q)^T K
  // (theta - q), plus the change of the DCM storage 1/2 p_E^T K_CM p_E (the push's share included:
  // differences of measured states), plus the trapezoid of the rest. The tank pays it.
  double u_spring = 0, g = st.p_slip + st.p_cd + st.p_dj, work = 0;
  const double s_dcm = 0.5 * p_E.dot(opt_.k_cm * p_E);
  if (tank) {
    for (Eigen::Index a = 0; a < na; ++a) {
      const int j = obs.actuator_joint[a];
      const double thd = obs.motor_vel[a];
      const double defl = obs.motor_pos[a] - obs.joint_pos[j];
      u_spring += 0.5 * model_.stiffness[a] * defl * defl;
      g += opt_.k_dm * thd * thd;
      work += (obs.motor_pos[a] - theta_prev_[a]) * tau_out_[a];
    }
    st.tank_before = tank_;
    if (!first_) {
      // With the spring energy in the storage (tank_spring_storage) its change is not booked: what
      // enters V + U_spring is the held torque's work and the rest, without the model's K.
      const double du = opt_.tank_spring_storage ? 0.0 : u_spring - u_spring_prev_;
      st.tank_booked = work - du + (s_dcm - s_dcm_prev_) + 0.5 * (g + g_prev_) * dt;
      st.tank_paid = std::min(st.tank_booked, tank_);
      st.tank_unpaid = st.tank_booked - st.tank_paid;
      tank_ -= st.tank_paid;
    }
  }
  // Tank: delivering nothing leaves -tau_f dt to the tank; the law brakes only as much as keeps
  // it >= 0 (the target power), and only then can the dead zone stop it.
  double target = st.tau_f, fill = 0, avail = 0;
  bool act = !st.dead_zone;
  bool must = false;
  if (tank) {
    fill = opt_.tank_fill * (w_model + st.p_cd + st.p_dj) * dt;
    tank_ += fill;
    st.tank_fill = fill;
    if (tank_ > opt_.tank_max) {
      st.tank_clip = tank_ - opt_.tank_max;
      tank_ = opt_.tank_max;
    }
    // Delivering nothing would leave about -tau_f dt to the tank over this step (first order): brake
    // only when that would take it below tank_min, to the power that keeps it there.
    avail = tank_ - opt_.tank_min;
    // The power that keeps the storage level: tau_f cancels the spring power for V; V + U_spring
    // (tank_spring_storage) holds the spring, so its demand is tau_f without that cancellation (summed
    // without the spring term, so that no model K enters, not even by rounding).
    const double demand =
        opt_.tank_spring_storage ? -(st.p_slip + st.p_nominal + st.p_dcm + st.p_cd) - st.p_dj : st.tau_f;
    must = -demand * dt > avail;
    if (must) target = demand + avail / dt;
    act = must && !st.dead_zone;
    st.dead_zone = must && st.dead_zone;
    (void)avail;
  }
  const bool headroom = opt_.formulation == PscFormulation::Headroom;
  const double cap = opt_.max_psc_torque;
  if (headroom && act) st.saturated = !allocateHeadroom(obs, target);
  // Allocation (minimum norm along theta_dot), the cap, the motor limits.
  double scale = act && !headroom ? target / th2 : 0.0;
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
    const double t_psc = headroom ? (act ? alloc_[a] : 0.0) : scale * thd;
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
  st.limited = st.saturated;
  if (tank) {
    // Flagged only what the tank cannot pay: the brake could not reach its target (saturation) or
    // could not act (dead zone), or the last step's booking exceeded the tank.
    st.saturated = (must && st.saturated) || st.tank_unpaid > 0;
    st.tank_after = tank_;
    for (Eigen::Index a = 0; a < na; ++a) {
      tau_out_[a] = tau[a];
      theta_prev_[a] = obs.motor_pos[a];
    }
    u_spring_prev_ = u_spring;
    s_dcm_prev_ = s_dcm;
    g_prev_ = g;
  }
  const ForceViolations v = checkContactForces(nominal_->contactForces(), opt_.cic.friction_mu);
  st.infeasible_force = opt_.nominal_cic && (v.pulling > 0 || v.friction > 0);
  st.p_vn_switched = !first_ && st.p_vn != prev_p_vn_;
  prev_p_vn_ = st.p_vn;

  first_ = false;
  last_t_ = obs.t;
  ++counters_.steps;
  if (st.dead_zone) ++counters_.dead_zone;
  if (st.saturated) ++counters_.saturated;
  if (st.limited) ++counters_.limited;
  if (st.p_vn_switched) ++counters_.p_vn_switches;
  if (st.infeasible_force) ++counters_.infeasible_force;
  counters_.energy_demanded += st.tau_f * dt;
  counters_.energy_delivered += st.power_delivered * dt;
  step_ = st;
}

bool PscController::allocateHeadroom(const Observation& obs, double target) noexcept {
  // The box of each motor's tau_psc: the cap, the gain limit, the motor limit around the rest of
  // its torque (a motor already beyond its limit is pulled back to it: a forced, flagged value).
  const Eigen::Index na = alloc_.size();
  bool ok = true;
  double th2 = 0;
  for (Eigen::Index a = 0; a < na; ++a) {
    const double thd = obs.motor_vel[a];
    th2 += thd * thd;
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    if (opt_.max_psc_torque > 0) {
      lo = -opt_.max_psc_torque;
      hi = opt_.max_psc_torque;
    }
    if (opt_.max_psc_gain > 0) {
      lo = std::max(lo, -opt_.max_psc_gain * std::abs(thd));
      hi = std::min(hi, opt_.max_psc_gain * std::abs(thd));
    }
    const double lim = model_.torque_limit[a];
    if (lim > 0) {
      const double base = tau_cic_[a] - opt_.k_dm * thd;
      lo = std::max(lo, -lim - base);
      hi = std::min(hi, lim - base);
      if (lo > hi) {
        lo = hi = base > 0 ? lim - base : -lim - base;
        ok = false;
      }
    }
    lo_[a] = lo;
    hi_[a] = hi;
  }
  // P(lambda) = sum theta_dot_a clamp(lambda theta_dot_a, lo_a, hi_a) is non-decreasing: bracket
  // the target, then bisect (bounded: 64 + 64 evaluations).
  auto power = [&](double lam) {
    double p = 0;
    for (Eigen::Index a = 0; a < na; ++a) {
      const double thd = obs.motor_vel[a];
      p += thd * std::clamp(lam * thd, lo_[a], hi_[a]);
    }
    return p;
  };
  const double lam0 = th2 > 0 ? target / th2 : 0.0;
  double a = std::min(0.0, lam0), b = std::max(0.0, lam0);
  for (int i = 0; i < 64 && power(b) < target; ++i) b = 2 * b + 1;
  for (int i = 0; i < 64 && power(a) > target; ++i) a = 2 * a - 1;
  const double p_hi = power(b), p_lo = power(a);
  double lam;
  if (p_hi < target) {
    lam = b;
    ok = false;
  } else if (p_lo > target) {
    lam = a;
    ok = false;
  } else {
    for (int i = 0; i < 64; ++i) {
      const double mid = 0.5 * (a + b);
      (power(mid) < target ? a : b) = mid;
    }
    lam = 0.5 * (a + b);
  }
  for (Eigen::Index k = 0; k < na; ++k) alloc_[k] = std::clamp(lam * obs.motor_vel[k], lo_[k], hi_[k]);
  return ok;
}

}  // namespace bruce::control
