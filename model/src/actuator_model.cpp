#include "bruce/model/actuator_model.hpp"

#include <algorithm>

namespace bruce::model {

ActuatorModel::ActuatorModel(const ActuatorModelParams& params, const std::vector<std::string>& names)
    : p_(params), in_pair_(names.size(), 0) {
  if (p_.hip_differential)
    for (const char* side : {"r", "l"}) {
      const auto find = [&](const std::string& n) {
        const auto it = std::find(names.begin(), names.end(), n);
        return it == names.end() ? -1 : static_cast<int>(it - names.begin());
      };
      const int pitch = find(std::string("hip_pitch_") + side), roll = find(std::string("hip_roll_") + side);
      if (pitch >= 0 && roll >= 0) {
        pairs_.emplace_back(pitch, roll);
        in_pair_[static_cast<std::size_t>(pitch)] = in_pair_[static_cast<std::size_t>(roll)] = 1;
      }
    }
  ring_ = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(names.size()), p_.delay_ticks + 1);
  ahead_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(names.size()));
}

void ActuatorModel::reset(const Eigen::Ref<const Eigen::VectorXd>& command) noexcept {
  for (Eigen::Index c = 0; c < ring_.cols(); ++c) ring_.col(c) = command;
  head_ = 0;
  ahead_ = command;
  limit(ahead_);
}

void ActuatorModel::saveState(StateWriter& w) const {
  w.put(ring_);
  w.put(ahead_);
  w.put(head_);
}

bool ActuatorModel::restoreState(StateReader& r) {
  return r.get(ring_) && r.get(ahead_) && r.get(head_) && head_ >= 0 && head_ < ring_.cols();
}

void ActuatorModel::limit(Eigen::Ref<Eigen::VectorXd> tau) const noexcept {
  const double bmax = motorTorqueLimit();
  const auto clip = [bmax](double b) { return std::clamp(b, -bmax, bmax); };
  for (Eigen::Index i = 0; i < tau.size(); ++i)
    if (!in_pair_[static_cast<std::size_t>(i)]) tau[i] = clip(tau[i]);
  for (const auto& [pi, ri] : pairs_) {
    const double tp = tau[pi], tr = tau[ri];
    const double b2 = clip(0.5 * (tp - tr)), b3 = clip(-0.5 * (tp + tr));
    tau[pi] = b2 - b3;
    tau[ri] = -(b2 + b3);
  }
}

void ActuatorModel::apply(const Eigen::Ref<const Eigen::VectorXd>& command,
                          Eigen::Ref<Eigen::VectorXd> applied) noexcept {
  const Eigen::Index d = ring_.cols();
  ring_.col(head_) = command;
  // The oldest entry (written d - 1 ticks ago) acts now.
  const Eigen::Index oldest = (head_ + 1) % d;
  applied = ring_.col(oldest);
  head_ = static_cast<int>(oldest);
  limit(applied);
  ahead_ = ring_.col((head_ + 1) % d);
  limit(ahead_);
}

}  // namespace bruce::model
