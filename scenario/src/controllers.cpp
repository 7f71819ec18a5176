#include "bruce/scenario/controllers.hpp"

#include "bruce/common/error.hpp"
#include "bruce/control/cic.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/control/qp_balance.hpp"

namespace bruce::scenario {

const std::vector<std::string>& controllerNames() {
  static const std::vector<std::string> names = {"pd", "qp", "cic"};
  return names;
}

control::PscActuators pscActuators(const model::PlantParams& p) {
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

std::unique_ptr<Controller> makeController(const std::string& type, const SimConfig& cfg) {
  if (type == "pd") return std::make_unique<control::JointPd>(cfg.controller.pd);
  if (type == "cic") return std::make_unique<control::CicController>();
  if (type == "qp") return std::make_unique<control::QpBalance>(cfg.controller.qp);
  if (type == "psc") {
    const std::string& own = cfg.controller.psc.plant;
    return std::make_unique<control::PscController>(
        pscActuators(own.empty() ? cfg.plant_params : model::loadPlantParams(own)),
        cfg.controller.psc.options);
  }
  throw InputError("", "--controller", "unknown controller '" + type + "' (pd, qp, cic, psc)");
}

std::unique_ptr<control::PscController> makePscAround(const SimConfig& cfg, control::CicController& cic) {
  const std::string& own = cfg.controller.psc.plant;
  return std::make_unique<control::PscController>(
      pscActuators(own.empty() ? cfg.plant_params : model::loadPlantParams(own)), cfg.controller.psc.options,
      cic);
}

}  // namespace bruce::scenario
