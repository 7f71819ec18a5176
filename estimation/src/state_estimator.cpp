#include "bruce/estimation/state_estimator.hpp"

#include <cmath>

namespace bruce::estimation {

StateEstimator::StateEstimator(const RobotTree& tree, const EstimatorOptions& options)
    : opt_(options), kin_(tree), kf_(options.kf) {
  nj_ = kin_.numJoints();
  nu_ = 6 + nj_;
  q_ = Eigen::VectorXd::Zero(nj_);
  qd_ = Eigen::VectorXd::Zero(nj_);
  gq_ = Eigen::VectorXd::Zero(nj_);
  J_ = Eigen::MatrixXd::Zero(3, nj_);
  for (int a = 0; a < kNumLegActuators; ++a)
    act_joint_[static_cast<std::size_t>(a)] = a < static_cast<int>(tree.actuator_joint.size())
                                                  ? tree.actuator_joint[static_cast<std::size_t>(a)]
                                                  : -1;
  opt_.fixed_joint_pos.resize(static_cast<std::size_t>(nj_), 0.0);
  for (std::size_t a = 0; a < kNumLegActuators; ++a) {
    has_spring_[a] = opt_.stiffness[a] > 0 && opt_.motor_inertia[a] > 0;
    if (!has_spring_[a]) continue;
    SpringObserverOptions so = opt_.spring;
    so.stiffness = opt_.stiffness[a];
    so.motor_inertia = opt_.motor_inertia[a];
    so.motor_damping = opt_.motor_damping[a];
    so.dt = opt_.dt;
    spring_[a] = SpringObserver(so);
  }
  for (auto& J : Jleg_) J.setZero();
  if (opt_.balance_rate_cutoff_hz > 0)
    rate_lp_alpha_ = 1.0 - std::exp(-2.0 * 3.14159265358979323846 * opt_.balance_rate_cutoff_hz * opt_.dt);
}

Observation StateEstimator::makeObservation() const {
  Observation o;
  o.mass = kin_.totalMass();
  o.joint_pos = Eigen::VectorXd::Zero(nj_);
  o.joint_vel = Eigen::VectorXd::Zero(nj_);
  o.motor_pos = Eigen::VectorXd::Zero(kNumLegActuators);
  o.motor_vel = Eigen::VectorXd::Zero(kNumLegActuators);
  o.actuator_joint = Eigen::VectorXi::Zero(kNumLegActuators);
  o.actuator_u = Eigen::VectorXi::Zero(kNumLegActuators);
  for (int a = 0; a < kNumLegActuators; ++a) {
    const int j = act_joint_[static_cast<std::size_t>(a)];
    o.actuator_joint[a] = j;
    o.actuator_u[a] = j >= 0 ? kin_.tree().bodies[static_cast<std::size_t>(j)].u_index : -1;
  }
  o.u = Eigen::VectorXd::Zero(nu_);
  for (int k = 0; k < kNumContacts; ++k) {
    const auto sk = static_cast<std::size_t>(k);
    o.contact_pos_W[sk].setZero();
    o.contact_vel_W[sk].setZero();
    o.contact_force_W[sk].setZero();
    o.contact_bias_acc_W[sk].setZero();
    o.contact_jacobian[sk] = Eigen::MatrixXd::Zero(3, nu_);
  }
  o.mass_matrix = Eigen::MatrixXd::Zero(nu_, nu_);
  o.bias = Eigen::VectorXd::Zero(nu_);
  return o;
}

void StateEstimator::unfilter(const SensorPacket& p, bool first) noexcept {
  const double a = opt_.onboard_filter_alpha;
  for (std::size_t i = 0; i < kNumLegActuators; ++i) {
    if (a > 0 && a < 1 && !first) {
      raw_pos_[i] = (p.motor_pos[i] - (1 - a) * last_pos_[i]) / a;
      raw_vel_[i] = (p.motor_vel[i] - (1 - a) * last_vel_[i]) / a;
      raw_tau_[i] = (p.motor_torque[i] - (1 - a) * last_tau_[i]) / a;
    } else {
      raw_pos_[i] = p.motor_pos[i], raw_vel_[i] = p.motor_vel[i], raw_tau_[i] = p.motor_torque[i];
    }
    last_pos_[i] = p.motor_pos[i], last_vel_[i] = p.motor_vel[i], last_tau_[i] = p.motor_torque[i];
    if (has_spring_[i]) {
      if (first)
        spring_[i].reset(raw_pos_[i], raw_vel_[i], raw_tau_[i]);
      else
        spring_[i].step(opt_.observer_uses_command && have_applied_ ? tau_applied_[i] : raw_tau_[i],
                        raw_pos_[i], raw_vel_[i]);
    }
  }
}

void StateEstimator::jointsFrom() noexcept {
  for (int j = 0; j < nj_; ++j) q_[j] = opt_.fixed_joint_pos[static_cast<std::size_t>(j)], qd_[j] = 0;
  for (int a = 0; a < kNumLegActuators; ++a) {
    const auto sa = static_cast<std::size_t>(a);
    const int j = act_joint_[sa];
    if (j < 0) continue;
    double q = raw_pos_[sa], qd = raw_vel_[sa];
    if (opt_.link_angles == LinkAngleModel::Deflection && opt_.stiffness[sa] > 0) {
      q -= raw_tau_[sa] / opt_.stiffness[sa];
    } else if (opt_.link_angles == LinkAngleModel::Observer && has_spring_[sa]) {
      const SpringObserver::Vec4& x = spring_[sa].state();
      q = x[0] - x[2];
      qd = x[1] - x[3];
    }
    q_[j] = q;
    qd_[j] = qd;
  }
}

void StateEstimator::commandAhead(const Eigen::Ref<const Eigen::VectorXd>& tau) noexcept {
  for (Eigen::Index i = 0; i < tau.size() && i < kNumLegActuators; ++i)
    tau_ahead_[static_cast<std::size_t>(i)] = tau[i];
  have_ahead_ = true;
}

void StateEstimator::commandApplied(const Eigen::Ref<const Eigen::VectorXd>& tau) noexcept {
  for (Eigen::Index i = 0; i < tau.size() && i < kNumLegActuators; ++i)
    tau_applied_[static_cast<std::size_t>(i)] = tau[i];
  have_applied_ = true;
}

void StateEstimator::debounce(const SensorPacket& p) noexcept {
  for (std::size_t k = 0; k < kNumContacts; ++k) {
    const bool s = p.foot_switch[k];
    same_count_[k] = s == last_reading_[k] ? same_count_[k] + 1 : 1;
    last_reading_[k] = s;
    if (s != stance_[k] && same_count_[k] >= opt_.debounce_ticks) stance_[k] = s;
  }
}

void StateEstimator::reset(const SensorPacket& first, const Eigen::Vector2d& base_xy) noexcept {
  have_ahead_ = have_applied_ = false;  // no command known yet
  rate_lp_started_ = false;
  unfilter(first, true);
  jointsFrom();
  kin_.update(q_);
  const Eigen::Matrix3d R = first.imu_quat_W.normalized().toRotationMatrix();
  double z = 0;
  int n = 0;
  for (std::size_t k = 0; k < kNumContacts; ++k) {
    stance_[k] = last_reading_[k] = first.foot_switch[k];
    same_count_[k] = opt_.debounce_ticks;
    r_W_[k] = R * kin_.contactPos(static_cast<int>(k));
    if (stance_[k]) z += opt_.kf.ground_height - r_W_[k].z(), ++n;
  }
  if (n == 0) {  // no contact: put the lowest point on the ground
    double lowest = r_W_[0].z();
    for (const auto& r : r_W_) lowest = std::min(lowest, r.z());
    z = opt_.kf.ground_height - lowest, n = 1;
  }
  kf_.reset(Eigen::Vector3d(base_xy.x(), base_xy.y(), z / n), Eigen::Vector3d::Zero(), r_W_);
}

void StateEstimator::saveState(StateWriter& w) const {
  w.put(tau_ahead_);
  w.put(tau_applied_);
  w.put(have_ahead_);
  w.put(have_applied_);
  w.put(stance_);
  w.put(last_reading_);
  w.put(same_count_);
  w.put(last_pos_);
  w.put(last_vel_);
  w.put(last_tau_);
  for (std::size_t a = 0; a < kNumLegActuators; ++a)
    if (has_spring_[a]) spring_[a].saveState(w);
  kf_.saveState(w);
  w.put(rate_lp_started_);
  w.put(lp_com_vel_);
  w.put(lp_omega_);
}

bool StateEstimator::restoreState(StateReader& r) {
  bool ok = r.get(tau_ahead_) && r.get(tau_applied_) && r.get(have_ahead_) && r.get(have_applied_) &&
            r.get(stance_) && r.get(last_reading_) && r.get(same_count_) && r.get(last_pos_) &&
            r.get(last_vel_) && r.get(last_tau_);
  for (std::size_t a = 0; a < kNumLegActuators && ok; ++a)
    if (has_spring_[a]) ok = spring_[a].restoreState(r);
  return ok && kf_.restoreState(r) && r.get(rate_lp_started_) && r.get(lp_com_vel_) && r.get(lp_omega_);
}

void StateEstimator::step(const SensorPacket& p, Observation& o) noexcept {
  unfilter(p, false);
  jointsFrom();
  kin_.update(q_);
  const Eigen::Quaterniond quat = p.imu_quat_W.normalized();
  const Eigen::Matrix3d R = quat.toRotationMatrix();
  const Eigen::Vector3d omega = R * (p.gyro_B - opt_.gyro_bias);
  debounce(p);
  const Eigen::Vector3d g_W(0, 0, -kin_.tree().gravity);
  kf_.predict(R * p.accel_B + g_W, opt_.dt, stance_);
  for (int k = 0; k < kNumContacts; ++k) {
    const auto sk = static_cast<std::size_t>(k);
    kin_.contactJacobian(k, J_);
    r_W_[sk] = R * kin_.contactPos(k);
    Eigen::Vector3d Jqd;
    Jqd.noalias() = J_ * qd_;
    w_W_[sk] = omega.cross(r_W_[sk]) + R * Jqd;
    // Contact Jacobian on u = [omega_W, v_W, joint rates]: v_k = v - r_k x omega + R J qdot.
    Eigen::MatrixXd& Jk = o.contact_jacobian[sk];
    Jk.block<3, 3>(0, 0) = -skew(r_W_[sk]);
    Jk.block<3, 3>(0, 3).setIdentity();
    for (int j = 0; j < nj_; ++j)
      Jk.col(kin_.tree().bodies[static_cast<std::size_t>(j)].u_index) = R * J_.col(j);
    // Its columns on the joints of its leg, in the base frame (for the force estimate).
    const int leg = k / 2;
    for (int c = 0; c < 5; ++c) {
      const int j = act_joint_[static_cast<std::size_t>(5 * leg + c)];
      Jleg_[sk].col(c) = j >= 0 ? J_.col(j) : Eigen::Vector3d::Zero().eval();
    }
  }
  kf_.update(r_W_, w_W_, stance_);

  const Eigen::Vector3d pos = kf_.position(), vel = kf_.velocity();
  o.t = p.t;
  o.base_pos_W = pos;
  o.base_quat_W = quat;
  o.base_R_W = R;
  o.base_omega_W = omega;
  o.base_vel_W = vel;
  o.joint_pos = q_;
  o.joint_vel = qd_;
  // The motor side: the spring observer's estimate where there is one (it fuses the encoder, the
  // rate and the torque: the rate's white noise, which the controllers' damping would turn into
  // torque jumps at every tick, is filtered), else the readings.
  for (int a = 0; a < kNumLegActuators; ++a) {
    const auto sa = static_cast<std::size_t>(a);
    const bool obs_motor = opt_.link_angles == LinkAngleModel::Observer && has_spring_[sa];
    o.motor_pos[a] = obs_motor ? spring_[sa].state()[0] : raw_pos_[sa];
    o.motor_vel[a] = obs_motor ? spring_[sa].state()[1] : raw_vel_[sa];
  }
  // The one-tick prediction of the motor side (the kinematics above stay at the reading's time).
  if (opt_.predict_ticks > 0 && have_ahead_ && opt_.link_angles == LinkAngleModel::Observer)
    for (int a = 0; a < kNumLegActuators; ++a) {
      const auto sa = static_cast<std::size_t>(a);
      const int j = act_joint_[sa];
      if (!has_spring_[sa] || j < 0) continue;
      const SpringObserver::Vec4 x = spring_[sa].predict(tau_ahead_[sa]);
      o.motor_pos[a] = x[0], o.motor_vel[a] = x[1];
      o.joint_pos[j] = x[0] - x[2], o.joint_vel[j] = x[1] - x[3];
    }
  o.u.segment<3>(0) = omega;
  o.u.segment<3>(3) = vel;
  for (int j = 0; j < nj_; ++j) o.u[kin_.tree().bodies[static_cast<std::size_t>(j)].u_index] = qd_[j];
  for (std::size_t k = 0; k < kNumContacts; ++k) {
    o.contact_pos_W[k] = pos + r_W_[k];
    o.contact_vel_W[k] = vel + w_W_[k];
  }
  const Eigen::Vector3d c_W = R * kin_.com();
  kin_.comJacobian(J_);
  o.com_W = pos + c_W;
  Eigen::Vector3d Jqd;
  Jqd.noalias() = J_ * qd_;
  o.com_vel_W = vel + omega.cross(c_W) + R * Jqd;
  if (rate_lp_alpha_ > 0) {
    if (!rate_lp_started_) lp_com_vel_ = o.com_vel_W, lp_omega_ = o.base_omega_W, rate_lp_started_ = true;
    lp_com_vel_ += rate_lp_alpha_ * (o.com_vel_W - lp_com_vel_);
    lp_omega_ += rate_lp_alpha_ * (o.base_omega_W - lp_omega_);
    o.com_vel_W = lp_com_vel_;
    o.base_omega_W = lp_omega_;
  }
  o.has_dynamics = false;
  contactForces(R, o);
  o.normal_force_total = 0;
  for (const auto& f : o.contact_force_W) o.normal_force_total += f.z();
  o.zmp_valid = zmpFromContactForces(o.contact_pos_W, o.contact_force_W, o.zmp_W,
                                     0.02 * kin_.totalMass() * kin_.tree().gravity);
}

void StateEstimator::contactForces(const Eigen::Matrix3d& R, Observation& o) noexcept {
  kin_.jointGravity(R.transpose() * Eigen::Vector3d(0, 0, -kin_.tree().gravity), gq_);
  for (int leg = 0; leg < 2; ++leg) {
    Eigen::Matrix<double, 5, 6> A = Eigen::Matrix<double, 5, 6>::Zero();
    Eigen::Matrix<double, 5, 1> b;
    for (int c = 0; c < 5; ++c) {
      const int a = 5 * leg + c;
      const int j = act_joint_[static_cast<std::size_t>(a)];
      b[c] = -(j >= 0 ? gq_[j] : 0.0) - raw_tau_[static_cast<std::size_t>(a)];
    }
    for (int m = 0; m < 2; ++m) {
      const auto k = static_cast<std::size_t>(2 * leg + m);
      if (stance_[k]) A.block<5, 3>(0, 3 * m) = Jleg_[k].transpose();
    }
    Eigen::Matrix<double, 5, 5> AAt = A * A.transpose();
    AAt.diagonal().array() += opt_.force_regularisation;
    const Eigen::Matrix<double, 6, 1> f = A.transpose() * AAt.ldlt().solve(b);
    for (int m = 0; m < 2; ++m) {
      const auto k = static_cast<std::size_t>(2 * leg + m);
      o.contact_force_W[k] = stance_[k] ? (R * f.segment<3>(3 * m)).eval() : Eigen::Vector3d::Zero().eval();
    }
  }
}

}  // namespace bruce::estimation
