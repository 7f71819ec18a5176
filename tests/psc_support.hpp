#pragma once
// PSC tests: the controller's actuator model from a plant.yaml, the audit's design from a
// controller, and one audited PSC run (the app does the same in apps/bruce/controllers.cpp and
// cmd_verify.cpp).
#include "bruce/control/psc.hpp"
#include "bruce/model/audit.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/model/psc_actuators.hpp"
#include "bruce/model/simulation.hpp"

namespace bruce::test {

using model::pscActuators;  // bruce/model/psc_actuators.hpp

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
