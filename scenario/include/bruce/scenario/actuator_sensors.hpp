#pragma once
// The leg actuators' sensors, one model for the robot-sensing loop (SensorModel, sensor_model.hpp)
// and the identification recorder (identification/recorder.hpp), with the figures of
// model::ActuatorSensorParams (data/bruce/sensing.yaml, docs/sensing.md). Per channel and tick:
//   angle   the joint-side motor angle quantised to the encoder's step 2 pi / (2^bits x gear)
//           (the encoder sits on the motor shaft, before the gear);
//   rate    the motor rate plus white noise sigma_rate;
//   torque  from the current: k_t (tau / k_t + n_i), n_i white current noise sigma_current;
// then each through the driver's on-board low-pass new = (1 - alpha) old + alpha raw, which starts
// at the first raw sample. The noises come from the caller's generator, the rate's draw then the
// current's, so each caller keeps its own order of draws (the loop draws the IMU's after the
// actuators', the recorder the test rig's link encoder after each joint's).
// measure() allocates nothing and throws nothing.
#include "bruce/common/state_buffer.hpp"
#include "bruce/model/sensing_params.hpp"

#include <cmath>
#include <random>
#include <vector>

namespace bruce::scenario {

class ActuatorSensors {
 public:
  /// channels: the number of actuators read; noise false: no noise (and no draws); quantise false:
  /// the angle unquantised.
  ActuatorSensors(const model::ActuatorSensorParams& params, int channels, bool noise = true,
                  bool quantise = true);
  /// Channel i's raw sample of this tick (theta, omega: the joint-side motor angle and rate; tau: the
  /// motor torque), filtered. Call for every channel, then endTick().
  void measure(int i, double theta, double omega, double tau, std::mt19937_64& rng,
               std::normal_distribution<double>& n01) noexcept {
    const auto si = static_cast<std::size_t>(i);
    const model::ActuatorSensorParams& A = p_;
    const double raw_pos = quantise_ ? step_ * std::round(theta / step_) : theta;
    const double raw_vel = noise_ ? omega + A.sigma_rate * n01(rng) : omega;
    const double raw_tau =
        noise_ ? A.torque_constant * (tau / A.torque_constant + A.sigma_current * n01(rng)) : tau;
    const double a = A.filter_alpha;
    if (first_) {
      pos_[si] = raw_pos, vel_[si] = raw_vel, tau_[si] = raw_tau;
    } else {
      pos_[si] = (1 - a) * pos_[si] + a * raw_pos;
      vel_[si] = (1 - a) * vel_[si] + a * raw_vel;
      tau_[si] = (1 - a) * tau_[si] + a * raw_tau;
    }
  }
  /// After every channel of a tick: the filters run from the next sample on.
  void endTick() noexcept { first_ = false; }
  /// Channel i's filtered readings (what the driver reports).
  double angle(int i) const { return pos_[static_cast<std::size_t>(i)]; }
  double rate(int i) const { return vel_[static_cast<std::size_t>(i)]; }
  double torque(int i) const { return tau_[static_cast<std::size_t>(i)]; }
  /// The encoder's step at the joint [rad].
  double encoderStep() const { return step_; }
  const model::ActuatorSensorParams& params() const { return p_; }
  /// The filters' states, for a snapshot.
  void saveState(StateWriter& w) const;
  bool restoreState(StateReader& r);

 private:
  model::ActuatorSensorParams p_;
  bool noise_, quantise_;
  double step_;
  bool first_ = true;
  std::vector<double> pos_, vel_, tau_;
};

}  // namespace bruce::scenario
