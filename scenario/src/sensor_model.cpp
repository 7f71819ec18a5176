#include "bruce/scenario/sensor_model.hpp"

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

namespace bruce::scenario {

using namespace bruce::model;

SensorModel::SensorModel(const SensorParams& params, unsigned long seed)
    : p_(params), rng_(seed), actuators_(params.actuator, estimation::kNumLegActuators) {
  chatter_ticks_ = static_cast<int>(std::lround(p_.foot_switch.chatter_duration / p_.dt));
  bg_ = p_.imu.gyro_bias_initial * gauss3();
  ba_ = p_.imu.accel_bias_initial * gauss3();
  mounted_ = p_.imu.mounting_roll != 0.0 || p_.imu.mounting_pitch != 0.0;
  q_BI_ = Eigen::Quaterniond(Eigen::AngleAxisd(p_.imu.mounting_roll, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(p_.imu.mounting_pitch, Eigen::Vector3d::UnitY()));
  R_IB_ = q_BI_.toRotationMatrix().transpose();
}

// The random generator and the distributions (the normal one caches its second draw) go through
// their standard text form, 6 bytes to a double (exact below 2^53).
void SensorModel::saveState(StateWriter& w) const {
  std::ostringstream os;
  os << rng_ << ' ' << n01_ << ' ' << u01_;
  const std::string text = os.str();
  w.put(static_cast<double>(text.size()));
  for (std::size_t i = 0; i < text.size(); i += 6) {
    std::uint64_t v = 0;
    for (std::size_t b = 0; b < 6 && i + b < text.size(); ++b)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(text[i + b])) << (8 * b);
    w.put(static_cast<double>(v));
  }
  w.put(first_);
  actuators_.saveState(w);
  w.put(bg_);
  w.put(ba_);
  w.put(bhat_);
  w.put(v_prev_);
  w.put(q_filter_.coeffs());
  w.put(loaded_);
  w.put(chatter_left_);
}

bool SensorModel::restoreState(StateReader& r) {
  double len = 0;
  if (!r.get(len) || !(len >= 0) || len > 1e6) return false;
  const auto n = static_cast<std::size_t>(len);
  std::string text(n, ' ');
  for (std::size_t i = 0; i < n; i += 6) {
    double d = 0;
    if (!r.get(d)) return false;
    const auto v = static_cast<std::uint64_t>(d);
    for (std::size_t b = 0; b < 6 && i + b < n; ++b) text[i + b] = static_cast<char>((v >> (8 * b)) & 0xff);
  }
  std::istringstream is(text);
  is >> rng_ >> n01_ >> u01_;
  if (!is) return false;
  return r.get(first_) && actuators_.restoreState(r) && r.get(bg_) && r.get(ba_) && r.get(bhat_) &&
         r.get(v_prev_) && r.get(q_filter_.coeffs()) && r.get(loaded_) && r.get(chatter_left_);
}

Eigen::Vector3d SensorModel::gauss3() noexcept {
  const double x = n01_(rng_);
  const double y = n01_(rng_);
  const double z = n01_(rng_);
  return Eigen::Vector3d(x, y, z);
}

void SensorModel::measure(const Observation& truth, const Eigen::Ref<const Eigen::VectorXd>& tau_applied,
                          estimation::SensorPacket& out) noexcept {
  const double dt = p_.dt;
  out.t = truth.t;
  // Actuators.
  const Eigen::Index na = std::min<Eigen::Index>(truth.motor_pos.size(), estimation::kNumLegActuators);
  for (Eigen::Index i = 0; i < na; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const int ii = static_cast<int>(i);
    actuators_.measure(ii, truth.motor_pos[i], truth.motor_vel[i], tau_applied[i], rng_, n01_);
    out.motor_pos[si] = actuators_.angle(ii);
    out.motor_vel[si] = actuators_.rate(ii);
    out.motor_torque[si] = actuators_.torque(ii);
  }
  actuators_.endTick();
  // IMU.
  const ImuParams& I = p_.imu;
  const Eigen::Matrix3d& R = truth.base_R_W;
  const double rt = std::sqrt(dt), inv_rt = 1.0 / rt;
  const Eigen::Vector3d a_W =
      first_ ? Eigen::Vector3d::Zero() : Eigen::Vector3d((truth.base_vel_W - v_prev_) / dt);
  v_prev_ = truth.base_vel_W;
  const Eigen::Vector3d g_W(0, 0, -9.80665);
  bg_ += I.gyro_bias_walk * rt * gauss3();
  ba_ += I.accel_bias_walk * rt * gauss3();
  // The true rate and specific force in the IMU's axes (the base's unless it is mounted askew).
  Eigen::Vector3d w_I = R.transpose() * truth.base_omega_W;
  Eigen::Vector3d f_I = R.transpose() * (a_W - g_W);
  if (mounted_) {
    w_I = R_IB_ * w_I;
    f_I = R_IB_ * f_I;
  }
  out.gyro_B = w_I + bg_ + I.gyro_noise_density * inv_rt * gauss3();
  out.accel_B = f_I + ba_ + I.accel_noise_density * inv_rt * gauss3();
  // The IMU board's orientation filter: it estimates the IMU's orientation, which the estimator
  // takes for the base's.
  if (first_) {
    q_filter_ = mounted_ ? (truth.base_quat_W * q_BI_).normalized() : truth.base_quat_W.normalized();
  } else {
    const Eigen::Vector3d up_meas =
        out.accel_B.norm() > 1e-9 ? out.accel_B.normalized() : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_est = q_filter_.toRotationMatrix().transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d e = up_meas.cross(up_est);
    bhat_ -= I.filter_ki * dt * e;
    const Eigen::Vector3d w = out.gyro_B - bhat_ + I.filter_kp * e;
    const double angle = w.norm() * dt;
    if (angle > 0) q_filter_ = q_filter_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / w.norm()));
    q_filter_.normalize();
  }
  out.imu_quat_W = q_filter_;
  // Foot switches.
  const FootSwitchParams& F = p_.foot_switch;
  for (std::size_t k = 0; k < kNumContacts; ++k) {
    const bool loaded = truth.contact_force_W[k].z() > F.threshold;
    if (loaded && !loaded_[k] && !first_) chatter_left_[k] = chatter_ticks_;
    loaded_[k] = loaded;
    const double u = u01_(rng_);  // drawn every tick: the stream does not depend on the contacts
    out.foot_switch[k] = loaded && chatter_left_[k] > 0 ? u < F.chatter_probability : loaded;
    if (chatter_left_[k] > 0) --chatter_left_[k];
  }
  first_ = false;
}

}  // namespace bruce::scenario
