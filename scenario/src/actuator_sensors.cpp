#include "bruce/scenario/actuator_sensors.hpp"

#include <cmath>

namespace bruce::scenario {

ActuatorSensors::ActuatorSensors(const model::ActuatorSensorParams& params, int channels, bool noise,
                                 bool quantise)
    : p_(params),
      noise_(noise),
      quantise_(quantise),
      step_(2.0 * 3.14159265358979323846 / std::ldexp(1.0, params.encoder_bits) / params.gear_ratio),
      pos_(static_cast<std::size_t>(channels), 0.0),
      vel_(static_cast<std::size_t>(channels), 0.0),
      tau_(static_cast<std::size_t>(channels), 0.0) {}

void ActuatorSensors::saveState(StateWriter& w) const {
  w.put(first_);
  for (const std::vector<double>* v : {&pos_, &vel_, &tau_})
    w.put(Eigen::Map<const Eigen::VectorXd>(v->data(), static_cast<Eigen::Index>(v->size())));
}

bool ActuatorSensors::restoreState(StateReader& r) {
  if (!r.get(first_)) return false;
  for (std::vector<double>* v : {&pos_, &vel_, &tau_}) {
    Eigen::Map<Eigen::VectorXd> m(v->data(), static_cast<Eigen::Index>(v->size()));
    if (!r.get(m)) return false;
  }
  return true;
}

}  // namespace bruce::scenario
