#include "controllers.hpp"

#include "bruce/common/error.hpp"
#include "bruce/control/cic.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/control/qp_balance.hpp"

namespace bruce::app {

const std::vector<std::string>& controllerNames() {
  static const std::vector<std::string> names = {"pd", "qp", "cic"};
  return names;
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
  throw InputError("", "--controller", "unknown controller '" + type + "' (pd, qp, cic)");
}

}  // namespace bruce::app
