#include "bruce/scenario/audit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bruce::scenario {

using namespace bruce::model;

AuditDesign AuditDesign::of(const control::PscController& c) {
  AuditDesign d;
  d.gains = c.options();
  d.p_d = c.cic().dcmReference();
  d.b = c.cic().b();
  d.c_z0 = c.gravityReference();
  return d;
}

const char* auditFlagName(int bit_index) {
  static const char* names[kNumAuditFlags] = {"dead_zone", "saturation",  "infeasible_force",
                                              "slip",      "p_vn_switch", "push"};
  return bit_index >= 0 && bit_index < kNumAuditFlags ? names[bit_index] : "?";
}

LyapunovAudit::LyapunovAudit(Plant& plant, const AuditDesign& design, const AuditOptions& options)
    : plant_(plant), design_(design), opt_(options), obs_(plant.makeObservation()) {
  const PlantParams& pp = plant.params();
  const auto& names = plant.jointNames();
  joint_damping_.assign(names.size(), 0.0);
  for (std::size_t j = 0; j < names.size(); ++j) {
    const JointParams* jp = pp.find(names[j]);
    if (!jp) continue;
    joint_damping_[j] = jp->link_damping;
    if (jp->mode == JointMode::Held) {
      joint_damping_[j] += jp->hold_kd;
      held_.push_back({static_cast<int>(j), jp->hold_position, jp->hold_kp});
    }
  }
  const int na = plant.numActuators();
  J_ = D_ = K_ = Fc_ = Vc_ = Eigen::VectorXd::Zero(na);
  for (int a = 0; a < na; ++a) {
    const JointParams* jp = pp.find(plant.actuatorNames()[static_cast<std::size_t>(a)]);
    if (jp && jp->mode == JointMode::Elastic) {
      J_[a] = jp->motor_inertia;
      D_[a] = jp->motor_damping;
      K_[a] = jp->stiffness;
      Fc_[a] = jp->motor_coulomb;
      Vc_[a] = jp->motor_coulomb_velocity;
    }
  }
  Mu_ = Eigen::VectorXd::Zero(plant.nu());
}

LyapunovAudit::Terms LyapunovAudit::evaluate() {
  Terms T;
  plant_.observe(obs_);
  plant_.observeDynamics(obs_);
  const Observation& o = obs_;
  T.t = o.t;
  Mu_.noalias() = o.mass_matrix * o.u;
  double v = 0.5 * o.u.dot(Mu_);  // all of it: the base's translation is in u (counted once)
  v += o.mass * plant_.params().gravity * (o.com_W.z() - design_.c_z0);
  for (const Held& h : held_) {
    const double d = o.joint_pos[h.joint] - h.pos;
    v += 0.5 * h.kp * d * d;
  }
  double w = 0;
  for (Eigen::Index j = 0; j < o.joint_vel.size(); ++j)
    w += joint_damping_[static_cast<std::size_t>(j)] * o.joint_vel[j] * o.joint_vel[j];
  for (Eigen::Index a = 0; a < o.motor_vel.size(); ++a) {
    if (J_[a] <= 0) continue;  // rigid joint: no motor states
    const double thd = o.motor_vel[a];
    const double qd = o.joint_vel[o.actuator_joint[a]];
    v += 0.5 * J_[a] * thd * thd;
    if (design_.passive || design_.gains.tank_spring_storage) {  // the storage holds the true springs
      const double defl = o.motor_pos[a] - o.joint_pos[o.actuator_joint[a]];
      v += 0.5 * K_[a] * defl * defl;
    }
    w += (D_[a] + design_.gains.k_dm) * thd * thd + design_.gains.k_dj * qd * qd;
    if (Fc_[a] > 0) w += Fc_[a] * std::tanh(thd / Vc_[a]) * thd;  // the plant's motor Coulomb friction
  }
  T.v_base = v;
  T.w_base = w;
  double p_unused = 0;
  samplePowers(o, p_unused, T.w_phys);  // the plant's own part of W (sampleContacts() compares it)
  if (!design_.passive) {
    const Eigen::Vector3d p_E = design_.p_d - (o.com_W + design_.b * o.com_vel_W);
    T.s_cm = 0.5 * p_E.dot(design_.gains.k_cm * p_E);
    T.p_E = p_E;
    T.c_cd = p_E.dot(design_.gains.k_cd * p_E);
  }
  T.H = plant_.totalEnergy();
  for (int k = 0; k < kNumContacts; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    T.p_slip += o.contact_vel_W[kk].dot(o.contact_force_W[kk]);
    if (o.contact_force_W[kk].z() > opt_.slip_min_fz) T.loaded |= 1u << k;
    if (o.contact_force_W[kk].z() > opt_.slip_min_fz &&
        o.contact_vel_W[kk].head<2>().norm() > opt_.slip_speed)
      T.slip = true;
  }
  T.push_vel = plant_.pushPointVelocity();
  return T;
}

void LyapunovAudit::samplePowers(const Observation& o, double& p_slip, double& w_phys) const {
  p_slip = 0;
  for (int k = 0; k < kNumContacts; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    p_slip += o.contact_vel_W[kk].dot(o.contact_force_W[kk]);
  }
  w_phys = 0;
  for (Eigen::Index j = 0; j < o.joint_vel.size(); ++j)
    w_phys += joint_damping_[static_cast<std::size_t>(j)] * o.joint_vel[j] * o.joint_vel[j];
  for (Eigen::Index a = 0; a < o.motor_vel.size(); ++a) {
    if (J_[a] <= 0) continue;
    const double thd = o.motor_vel[a];
    w_phys += D_[a] * thd * thd;
    if (Fc_[a] > 0) w_phys += Fc_[a] * std::tanh(thd / Vc_[a]) * thd;
  }
}

void LyapunovAudit::sampleContacts() {
  if (!started_) begin();
  const double t = plant_.time();
  double p = 0, w = 0;
  plant_.observe(obs_);
  samplePowers(obs_, p, w);
  slip_fine_ += 0.5 * (slip_fine_p_ + p) * (t - slip_fine_t_);
  wphys_fine_ += 0.5 * (wphys_fine_p_ + w) * (t - slip_fine_t_);
  slip_fine_t_ = t;
  slip_fine_p_ = p;
  wphys_fine_p_ = w;
  slip_sampled_ = true;
}

void LyapunovAudit::begin() {
  prev_ = evaluate();
  slip_fine_ = wphys_fine_ = 0;
  slip_fine_t_ = prev_.t;
  slip_fine_p_ = prev_.p_slip;
  slip_sampled_ = false;
  wphys_fine_p_ = prev_.w_phys;
  started_ = true;
  R_ = R_model_ = R_tank_ = R_model_inside_ = 0;
  seen_ = 0;
  pending_ = Pending{};
  rows_.clear();
  window_steps_ = 0;
  sum_ = AuditSummary{};
  sum_.tol_step_J = opt_.tol_step * opt_.energy_ref;
  sum_.tol_trial_J = opt_.tol_trial * opt_.energy_ref;
  sum_.H0 = prev_.H;
  sum_.max_R = sum_.max_R_model = sum_.max_R_tank = -INFINITY;
  sum_.max_R_model_inside = 0;
}

void LyapunovAudit::afterStep(const control::PscStep& c, double injected) {
  if (!started_) begin();
  const Terms next = evaluate();
  const bool m = design_.passive ? false : c.p_vn;
  AuditRow row;
  row.t = prev_.t;
  const double dt = next.t - prev_.t;
  if (seen_ == 0)
    sum_.V0 = prev_.V(m);
  else
    row.e_jump = prev_.V(m) - prev_.V(prev_mode_);
  ++seen_;
  const PushParams& push = plant_.push();
  const Eigen::Vector3d F = push.enabled ? push.forceAt(prev_.t + 0.5 * dt) : Eigen::Vector3d::Zero();
  const double e_ext = F.dot(0.5 * (prev_.push_vel + next.push_vel)) * dt;
  const double e_diss = 0.5 * (prev_.W(m) + next.W(m)) * dt;
  row.V = prev_.V(m);
  row.W = prev_.W(m);
  row.H = prev_.H;
  row.P_ext = dt > 0 ? e_ext / dt : 0.0;
  row.r = (next.V(m) - prev_.V(m)) + e_diss - e_ext + injected;
  row.e_slip_tick = 0.5 * (prev_.p_slip + next.p_slip) * dt;
  row.e_slip_fine = row.e_slip_tick;
  if (slip_sampled_) {
    row.e_slip_fine = slip_fine_ + 0.5 * (slip_fine_p_ + next.p_slip) * (next.t - slip_fine_t_);
    row.e_wphys_tick = 0.5 * (prev_.w_phys + next.w_phys) * dt;
    row.e_wphys_fine = wphys_fine_ + 0.5 * (wphys_fine_p_ + next.w_phys) * (next.t - slip_fine_t_);
  }
  wphys_fine_p_ = next.w_phys;
  slip_fine_ = wphys_fine_ = 0;
  slip_fine_t_ = next.t;
  slip_fine_p_ = next.p_slip;
  slip_sampled_ = false;
  unsigned f = 0;
  if (c.dead_zone) f |= kFlagDeadZone;
  if (c.saturated) f |= kFlagSaturation;
  if (c.infeasible_force) f |= kFlagInfeasibleForce;
  // The law assumes contacts that hold: a loaded point sliding at either tick, or a point that loads
  // (touches down) or unloads (lifts off) over the step, breaks it.
  if (prev_.slip || next.slip || prev_.loaded != next.loaded) f |= kFlagSlip;
  if (c.p_vn_switched) f |= kFlagPvnSwitch;
  if (push.enabled && (push.forceAt(prev_.t).squaredNorm() > 0 || F.squaredNorm() > 0)) f |= kFlagPush;
  row.flags = f;
  if (!design_.passive && c.p_comp != 0) row.p_comp = c.p_comp;
  const bool tank = !design_.passive && design_.gains.formulation == control::PscFormulation::Tank;
  if (tank) {
    // The law books step k exactly at tick k + 1 (PscStep::tank_booked): the row waits for it.
    if (pending_.active) closeTankRow(c);
    row.tank = c.tank_before;
    pending_.active = true;
    pending_row_ = row;
    pending_step_ = c;
    pending_.dt = dt;
    pending_.e_diss = e_diss;
    pending_.e_ext = e_ext;
    pending_.V_next = next.V(m);
    pending_.H_next = next.H;
    prev_ = next;
    prev_mode_ = m;
    return;
  }
  if (!design_.passive) {
    row.e_dz = c.dead_zone ? -c.tau_f * dt : 0.0;
    row.e_sat = c.dead_zone ? c.power_saturation * dt : (c.power_delivered - c.tau_f) * dt;
  }
  if (m && F.squaredNorm() > 0)
    row.e_pdcm = -(design_.b / obs_.mass) * (0.5 * (prev_.p_E + next.p_E)).dot(design_.gains.k_cm * F) * dt;
  if (!design_.passive && c.p_comp != 0) {
    // The compensation's share of what the law did not deliver (audit.hpp, AuditRow::e_comp).
    double frac = 1.0;
    if (!c.dead_zone)
      frac = std::abs(c.tau_f) > 0 ? std::clamp(1.0 - c.power_delivered / c.tau_f, 0.0, 1.0) : 0.0;
    row.e_comp = frac * c.p_comp * dt;
    if (c.dead_zone)
      row.e_dz -= row.e_comp;
    else
      row.e_sat -= row.e_comp;
  }
  row.rho = row.r - row.e_dz - row.e_sat - row.e_comp - row.e_pdcm;
  finishRow(row, dt, e_diss, e_ext, next.V(m), next.H);
  prev_ = next;
  prev_mode_ = m;
}

void LyapunovAudit::closeTankRow(const control::PscStep& c) {
  // Step k's energy entering V beyond -W and the port: booked exactly by the law at tick k + 1
  // (motor work of the held torque, spring and DCM storage differences, the trapezoid of the
  // rest, the push's effect on the DCM storage included); the tank paid tank_paid of it and the
  // unpaid rest is flagged as saturation.
  AuditRow& row = pending_row_;
  const control::PscStep& own = pending_step_;
  const double dt = pending_.dt;
  row.e_tank = c.tank_paid;
  row.e_sat = c.tank_unpaid;
  if (c.tank_unpaid > 0) row.flags |= kFlagSaturation;
  if (own.p_comp != 0) {
    const double frac =
        std::abs(own.tau_f) > 0 ? std::clamp(1.0 - own.power_delivered / own.tau_f, 0.0, 1.0) : 0.0;
    row.e_comp = frac * own.p_comp * dt;
    (std::abs(row.e_sat) <= std::abs(row.e_tank) ? row.e_tank : row.e_sat) -= row.e_comp;
  }
  row.rho = row.r - row.e_sat - row.e_comp - row.e_tank;
  // docs/theory.md's residual on V + T: the tank's change over the step is fill - paid - clip.
  R_tank_ += row.r - c.tank_paid - c.tank_clip;
  if (R_tank_ > sum_.max_R_tank) {
    sum_.max_R_tank = R_tank_;
    sum_.max_R_tank_time = row.t;
  }
  sum_.E_tank += row.e_tank;
  sum_.tank_min = rows_.empty() ? c.tank_after : std::min(sum_.tank_min, c.tank_after);
  sum_.tank_final = c.tank_after;
  sum_.tank_filled += c.tank_fill;
  finishRow(row, dt, pending_.e_diss, pending_.e_ext, pending_.V_next, pending_.H_next);
  pending_.active = false;
}

void LyapunovAudit::finishRow(AuditRow row, double dt, double e_diss, double e_ext, double V_next,
                              double H_next) {
  const unsigned f = row.flags;
  R_ += row.r;
  R_model_ += row.rho;
  row.R = R_;
  row.R_model = R_model_;
  // The window: ring buffers of rho and flags (sized on the first step from its dt).
  if (window_steps_ == 0) {
    window_steps_ = std::max(1L, std::lround(opt_.window / (dt > 0 ? dt : 1e-3)));
    ring_rho_.assign(static_cast<std::size_t>(window_steps_), 0.0);
    ring_flags_.assign(static_cast<std::size_t>(window_steps_), 0u);
    ring_rho_c_.assign(static_cast<std::size_t>(window_steps_), 0.0);
    window_flag_count_ = {};
    window_sum_ = window_sum_c_ = 0;
    sum_.window_steps = window_steps_;
  }
  const auto slot = static_cast<std::size_t>(static_cast<long>(rows_.size()) % window_steps_);
  window_sum_ += row.rho - ring_rho_[slot];
  for (int b = 0; b < kNumAuditFlags; ++b) {
    if (ring_flags_[slot] & (1u << b)) --window_flag_count_[static_cast<std::size_t>(b)];
    if (f & (1u << b)) ++window_flag_count_[static_cast<std::size_t>(b)];
  }
  ring_rho_[slot] = row.rho;
  ring_flags_[slot] = f;
  const double rho_c = row.rho - (row.e_slip_fine - row.e_slip_tick) + (row.e_wphys_fine - row.e_wphys_tick);
  window_sum_c_ += rho_c - ring_rho_c_[slot];
  ring_rho_c_[slot] = rho_c;
  unsigned wf = 0;
  for (int b = 0; b < kNumAuditFlags; ++b)
    if (window_flag_count_[static_cast<std::size_t>(b)] > 0) wf |= 1u << b;
  row.rho_window = window_sum_;
  row.window_flags = wf;
  row.violation = row.rho_window > sum_.tol_step_J;

  AuditSummary& s = sum_;
  ++s.steps;
  for (int b = 0; b < kNumAuditFlags; ++b)
    if (f & (1u << b)) ++s.flag_steps[static_cast<std::size_t>(b)];
  if (row.violation) {
    ++s.violations;
    if (wf == 0) ++s.violations_unflagged;
    for (int b = 0; b < kNumAuditFlags; ++b)
      if (wf & (1u << b)) ++s.violations_by_flag[static_cast<std::size_t>(b)];
    if (wf & kFlagSlip) {
      if (s.violations_slip == 0 || row.rho_window > s.worst_rho_slip) {
        s.worst_rho_slip = row.rho_window;
        s.worst_rho_slip_time = row.t;
      }
      ++s.violations_slip;
    } else {
      ++s.violations_inside;
    }
  }
  // The class's steps: those whose window holds a contact that does not hold (the impact's residual
  // alternates in sign over the steps after it: the window keeps them together).
  if (wf & kFlagSlip) {
    ++s.slip_window_steps;
    s.E_model_slip += row.rho;
    s.E_contact_slip += row.e_slip_tick;
    s.E_contact_subtick += row.e_slip_fine - row.e_slip_tick;
  } else {
    R_model_inside_ += row.rho;
    if (R_model_inside_ > s.max_R_model_inside) {
      s.max_R_model_inside = R_model_inside_;
      s.max_R_model_inside_time = row.t;
    }
  }
  if (window_sum_c_ > s.tol_step_J) ++s.violations_subtick_corrected;
  if (rows_.empty() || window_sum_c_ > s.worst_rho_subtick_corrected)
    s.worst_rho_subtick_corrected = window_sum_c_;
  if (row.e_slip_fine != row.e_slip_tick || row.e_wphys_fine != row.e_wphys_tick) s.contacts_sampled = true;
  if (row.R > s.max_R) {
    s.max_R = row.R;
    s.max_R_time = row.t;
  }
  if (row.R_model > s.max_R_model) {
    s.max_R_model = row.R_model;
    s.max_R_model_time = row.t;
  }
  if (s.worst_step < 0 || row.rho_window > s.worst_rho) {
    s.worst_rho = row.rho_window;
    s.worst_time = row.t;
    s.worst_step = static_cast<long>(rows_.size());
    s.worst_flags = wf;
  }
  s.max_step_rho = rows_.empty() ? row.rho : std::max(s.max_step_rho, row.rho);
  s.sum_abs_rho += std::abs(row.rho);
  s.E_diss += e_diss;
  s.E_ext += e_ext;
  s.E_push_dcm += row.e_pdcm;
  s.E_sat += row.e_sat;
  s.E_deadzone += row.e_dz;
  s.E_jump += row.e_jump;
  s.E_comp += row.e_comp;
  s.E_comp_gross += row.p_comp * dt;
  if (row.e_comp > 0) {
    s.E_comp_injected += row.e_comp;
    ++s.comp_up_steps;
  }
  s.E_model += row.rho;
  s.VN = V_next;
  s.HN = H_next;
  rows_.push_back(row);
}

AuditSummary LyapunovAudit::summary() const {
  AuditSummary s = sum_;
  s.trial_violated = s.steps > 0 && s.max_R_model > s.tol_trial_J;
  s.violated = s.violations > 0 || s.trial_violated;
  s.trial_violated_inside = s.steps > 0 && s.max_R_model_inside > s.tol_trial_J;
  // The trial criterion is not split: a running sum cannot be cut by steps (an impact's residual
  // alternates in sign over the steps after it, and dropping some of them biases the rest); the inside
  // verdict is the step criterion, the trial is reported whole (and on the steps outside the windows).
  s.violated_inside = s.violations_inside > 0;
  char buf[1024];
  if (!s.violated)
    std::snprintf(buf, sizeof buf,
                  "no violation in %ld steps at tolerance %.3g J per %ld-step window, %.3g J per trial",
                  s.steps, s.tol_step_J, s.window_steps, s.tol_trial_J);
  else
    std::snprintf(buf, sizeof buf,
                  "violated: %ld of %ld steps with a %ld-step residual above %.3g J (%ld with no flag: the "
                  "claim; %ld with a flag: an assumption); max running model residual %.3g J against %.3g J",
                  s.violations, s.steps, s.window_steps, s.tol_step_J, s.violations_unflagged,
                  s.violations - s.violations_unflagged, s.max_R_model, s.tol_trial_J);
  s.verdict = buf;
  // The class outside the law's assumptions, when it holds violations (else the verdict is unchanged).
  if (s.violated && s.violations_slip > 0) {
    const long slip_steps = s.flag_steps[3];  // kFlagSlip = 1 << 3
    char inside[256];
    if (s.violated_inside)
      std::snprintf(inside, sizeof inside, "violated: %ld steps; the trial as above", s.violations_inside);
    else
      std::snprintf(inside, sizeof inside, "no violating window%s",
                    s.trial_violated ? "; the trial as above" : "");
    std::snprintf(
        buf, sizeof buf,
        "; outside the law's assumptions: slip, %ld of these steps (a contact sliding, touching down or "
        "lifting off in the window; the largest windowed residual %.3g J; %.3g J of residual on the %ld "
        "steps "
        "of such windows, %ld flagged); inside the assumptions: %s",
        s.violations_slip, s.violations_slip > 0 ? s.worst_rho_slip : 0.0, s.E_model_slip,
        s.slip_window_steps, slip_steps, inside);
    s.verdict += buf;
  }
  return s;
}

}  // namespace bruce::scenario
