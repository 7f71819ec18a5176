#pragma once
// The actuator model: what becomes of a torque command before it reaches the joints.
//  - Delay: the command of tick k acts from tick k + delay_ticks (a ring of commands).
//  - Current limit: each motor's torque |b| <= k_t i_max (10.5 N m at 30 A, 0.35 N m/A).
//  - Hip differential: per leg, hip pitch and roll are driven by two motors b2, b3 with
//    pitch = (b2 - b3) / 2 and roll = -(b2 + b3) / 2 (angles). By virtual work the motor torques are
//    b2 = (tau_p - tau_r) / 2 and b3 = -(tau_p + tau_r) / 2, and back tau_p = b2 - b3,
//    tau_r = -(b2 + b3); limiting each motor gives |tau_p| + |tau_r| <= 2 k_t i_max (21 N m).
//  Other joints have one motor each. Not modelled: the knee-ankle coupling of the lower leg (its
//  motors' torques are treated as independent), motor dynamics beyond the plant's own.
// apply() allocates nothing and throws nothing.
#include "bruce/common/state_buffer.hpp"
#include "bruce/model/sensing_params.hpp"

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace bruce::model {

class ActuatorModel {
 public:
  /// actuator_names: the plant's actuator order; hip pairs are found by the names hip_pitch_<s>
  /// and hip_roll_<s>.
  ActuatorModel(const ActuatorModelParams& params, const std::vector<std::string>& actuator_names);
  /// Fill the delay line with a command (the one in force before the first tick).
  void reset(const Eigen::Ref<const Eigen::VectorXd>& command) noexcept;
  /// Push this tick's command, get the torques that act during this tick.
  void apply(const Eigen::Ref<const Eigen::VectorXd>& command, Eigen::Ref<Eigen::VectorXd> applied) noexcept;
  /// The torques that will act during the next tick, as apply() will return them (the command
  /// pushed delay_ticks - 1 ticks ago, limited); with no delay, the last command.
  const Eigen::VectorXd& ahead() const noexcept { return ahead_; }
  /// The limits alone (no delay): the torques the motors can deliver for a joint-torque request.
  void limit(Eigen::Ref<Eigen::VectorXd> tau) const noexcept;
  double motorTorqueLimit() const { return p_.current_limit * p_.torque_constant; }
  const std::vector<std::pair<int, int>>& hipPairs() const { return pairs_; }  ///< (pitch, roll)
  /// The delay line (the commands in flight), for a snapshot; restoreState() on a model of the
  /// same parameters and actuators continues it exactly. False when the list is too short.
  void saveState(StateWriter& w) const;
  bool restoreState(StateReader& r);

 private:
  ActuatorModelParams p_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<char> in_pair_;
  Eigen::MatrixXd ring_;  ///< n x (delay + 1)
  Eigen::VectorXd ahead_;
  int head_ = 0;
};

}  // namespace bruce::model
