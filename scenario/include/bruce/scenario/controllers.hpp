#pragma once
// scenario/controllers.hpp: the controllers a run can use, built by name from the run
// configuration (config.hpp), and the PSC's own actuator model filled from a plant parameter set.
// Names: "pd" (joint PD holding the stance, controller.kp [N m/rad] / kd [N m s/rad]), "cic"
// (CF-CIC, the paper's gains), "qp" (the manufacturer's whole-body QP, controller.qp_solver),
// "psc" (the power-shaping law, gains from controller.psc, its actuator model from
// controller.psc.plant or the simulator's plant). Defaults: the field initialisers of config.hpp.
#include "bruce/common/controller.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/scenario/config.hpp"

#include <memory>
#include <string>
#include <vector>

namespace bruce::scenario {

/// Throws InputError (option --controller) for an unknown name.
std::unique_ptr<Controller> makeController(const std::string& type, const SimConfig& cfg);
/// The controllers of the push comparison ("pd", "qp", "cic"); "psc" is built by makeController()
/// too but is not compared there (`bruce verify` runs it).
const std::vector<std::string>& controllerNames();
/// The PSC's actuator model from a plant parameter set, in the file's actuator order: stiffness K
/// [N m/rad], motor damping D [N m s/rad], motor inertia J [kg m^2] for elastic joints (zero for
/// rigid ones), link damping N [N m s/rad] and the torque limit [N m] for every actuator.
control::PscActuators pscActuators(const model::PlantParams& p);
/// The PSC of the configuration (controller.psc: gains, and its own model from controller.psc.plant
/// or the simulator's plant) around an external CF-CIC `cic`, which must outlive it (the ILC
/// trainer's, whose compensation it sets: TrainerOptions::psc).
std::unique_ptr<control::PscController> makePscAround(const SimConfig& cfg, control::CicController& cic);

}  // namespace bruce::scenario
