#pragma once
// The PSC controller's own actuator model (control/psc.hpp, Simbody-free) filled from a plant
// parameter set: K, D, J for elastic joints (zero for rigid ones), link damping N and the torque
// limit, in the file's actuator order. Header-only: users link bruce_model and bruce_control.
#include "bruce/control/psc.hpp"
#include "bruce/model/plant_params.hpp"

namespace bruce::model {

inline control::PscActuators pscActuators(const PlantParams& p) {
  const auto n = static_cast<Eigen::Index>(p.actuators.size());
  control::PscActuators a;
  a.stiffness = a.motor_damping = a.motor_inertia = a.link_damping = a.torque_limit =
      Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const JointParams* j = p.find(p.actuators[static_cast<std::size_t>(i)]);
    if (!j) continue;
    if (j->mode == JointMode::Elastic) {
      a.stiffness[i] = j->stiffness;
      a.motor_damping[i] = j->motor_damping;
      a.motor_inertia[i] = j->motor_inertia;
    }
    a.link_damping[i] = j->link_damping;
    a.torque_limit[i] = j->torque_limit;
  }
  return a;
}

}  // namespace bruce::model
