#include "controllers.hpp"

#include "bruce/common/error.hpp"
#include "bruce/control/cic.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/control/qp_balance.hpp"

namespace bruce::app {

const std::vector<std::string>& controllerNames() {
  static const std::vector<std::string> names = {"pd", "qp", "cic"};
  return names;
}

control::PscOptions pscOptions(const model::PscConfig& c) {
  control::PscOptions o;
  o.k_dm = c.k_dm;
  o.k_dj = c.k_dj;
  o.k_cm = c.k_cm.asDiagonal();
  o.k_cd = c.k_cd.asDiagonal();
  o.dead_zone = c.dead_zone;
  o.max_psc_torque = c.max_psc_torque;
  o.max_psc_gain = c.max_psc_gain;
  o.nominal_cic = c.nominal_cic;
  return o;
}

std::unique_ptr<Controller> makeController(const std::string& type, const model::SimConfig& cfg) {
  if (type == "pd")
    return std::make_unique<control::JointPd>(control::JointPdOptions{cfg.controller.kp, cfg.controller.kd});
  if (type == "cic") return std::make_unique<control::CicController>();
  if (type == "qp") {
    control::QpBalanceOptions o;
    const std::string& s = cfg.controller.qp_solver;
    o.algorithm = s == "bleic"       ? control::QpAlgorithm::Bleic
                  : s == "dense-ipm" ? control::QpAlgorithm::DenseIpm
                  : s == "dense-aul" ? control::QpAlgorithm::DenseAul
                                     : control::QpAlgorithm::GoldfarbIdnani;
    return std::make_unique<control::QpBalance>(o);
  }
  if (type == "psc") {
    const std::string file = cfg.controller.psc.plant.empty() ? cfg.plant : cfg.controller.psc.plant;
    return std::make_unique<control::PscController>(model::pscActuators(model::loadPlantParams(file)),
                                                    pscOptions(cfg.controller.psc));
  }
  throw InputError("", "--controller", "unknown controller '" + type + "' (pd, qp, cic, psc)");
}

}  // namespace bruce::app
