#pragma once
// PSC tests: the controller's actuator model from a plant.yaml and the audit's design from a
// controller (both from scenario/, which the app uses too).
#include "bruce/control/psc.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/audit.hpp"
#include "bruce/scenario/controllers.hpp"

namespace bruce::test {

using scenario::pscActuators;  // bruce/scenario/controllers.hpp

/// Call after the controller's reset() (p_d, b and the gravity reference come from it).
inline scenario::AuditDesign auditDesign(const control::PscController& c) {
  return scenario::AuditDesign::of(c);
}

}  // namespace bruce::test
