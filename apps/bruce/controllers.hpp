#pragma once
// The controllers the command line can run, by name.
#include "bruce/common/controller.hpp"
#include "bruce/model/sim_config.hpp"

#include <memory>
#include <string>
#include <vector>

namespace bruce::app {

/// "pd" (joint PD holding the stance, gains from the config), "cic" (CF-CIC, paper gains),
/// "qp" (the manufacturer's whole-body QP). Throws InputError for another name.
std::unique_ptr<Controller> makeController(const std::string& type, const model::SimConfig& cfg);
const std::vector<std::string>& controllerNames();

}  // namespace bruce::app
