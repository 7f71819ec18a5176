#pragma once
// PSC tests: the controller's actuator model from a plant.yaml, the audit's design from a
// controller, and one audited PSC run (the app does the same in apps/bruce/controllers.cpp and
// cmd_verify.cpp).
#include "bruce/control/psc.hpp"
#include "bruce/model/audit.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/model/simulation.hpp"

namespace bruce::test {

inline control::PscActuators pscActuators(const model::PlantParams& p) {
  const auto n = static_cast<Eigen::Index>(p.actuators.size());
  control::PscActuators a;
  a.stiffness = a.motor_damping = a.motor_inertia = a.link_damping = a.torque_limit =
      Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const model::JointParams* j = p.find(p.actuators[static_cast<std::size_t>(i)]);
    if (!j) continue;
    if (j->mode == model::JointMode::Elastic) {
      a.stiffness[i] = j->stiffness;
      a.motor_damping[i] = j->motor_damping;
      a.motor_inertia[i] = j->motor_inertia;
    }
    a.link_damping[i] = j->link_damping;
    a.torque_limit[i] = j->torque_limit;
  }
  return a;
}

/// Call after the controller's reset() (p_d, b and the gravity reference come from it).
inline model::AuditDesign auditDesign(const control::PscController& c) {
  model::AuditDesign d;
  d.p_d = c.cic().dcmReference();
  d.b = c.cic().b();
  d.k_cm = c.options().k_cm;
  d.k_cd = c.options().k_cd;
  d.k_dm = c.options().k_dm;
  d.k_dj = c.options().k_dj;
  d.c_z0 = c.gravityReference();
  return d;
}

inline model::AuditControl auditControl(const control::PscStep& s) {
  model::AuditControl a;
  a.tau_f = s.tau_f;
  a.power_delivered = s.power_delivered;
  a.power_saturation = s.power_saturation;
  a.dead_zone = s.dead_zone;
  a.saturated = s.saturated;
  a.p_vn = s.p_vn;
  a.p_vn_switched = s.p_vn_switched;
  a.infeasible_force = s.infeasible_force;
  return a;
}

}  // namespace bruce::test
