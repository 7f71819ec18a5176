#pragma once
// The controllers the command line can run, by name.
#include "bruce/common/controller.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/model/psc_actuators.hpp"
#include "bruce/model/sim_config.hpp"

#include <memory>
#include <string>
#include <vector>

namespace bruce::app {

/// "pd" (joint PD holding the stance, gains from the config), "cic" (CF-CIC, paper gains),
/// "qp" (the manufacturer's whole-body QP). Throws InputError for another name.
std::unique_ptr<Controller> makeController(const std::string& type, const model::SimConfig& cfg);
const std::vector<std::string>& controllerNames();
/// "psc" also works in makeController() (the PSC law, gains from controller.psc, its own actuator
/// model from controller.psc.plant or the simulator's plant.yaml); it is not in controllerNames()
/// (the push comparison), `bruce verify` runs it.
/// The PSC's actuator model (actuator order) from a plant.yaml's parameters.
using model::pscActuators;  // bruce/model/psc_actuators.hpp
control::PscOptions pscOptions(const model::PscConfig& c);

}  // namespace bruce::app
