// bruce inspect: kinematics and mass properties at one joint configuration, as JSON, so the
// model can be checked against other tools.
#include "bruce/common/data_paths.hpp"
#include "bruce/common/error.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"

#include <cmath>
#include <iostream>
#include <memory>

namespace bruce::app {

namespace {

struct InspectArgs {
  std::string urdf = scenario::bundledUrdf();
  std::string plant = scenario::bundledPlant();
  std::vector<std::string> q;
  std::vector<double> base{0, 0, 0, 0, 0, 0};
  double stance = 0;
  std::string out;
};

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

int runInspect(const InspectArgs& a) {
  model::PlantParams pp = model::loadPlantParams(a.plant);
  model::Plant plant(a.urdf, pp);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(plant.numJoints());
  if (a.stance > 0) q = plant.stancePose(a.stance);
  for (const std::string& kv : a.q) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw InputError("", "--q", "expects name=value, got '" + kv + "'");
    const std::string name = kv.substr(0, eq);
    const int j = plant.jointIndex(name);
    if (j < 0) throw InputError(a.urdf, "--q " + name, "no such joint");
    try {
      std::size_t used = 0;
      const std::string text = kv.substr(eq + 1);
      q[j] = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument("trailing text");
    } catch (const std::exception&) {
      throw InputError("", "--q " + name, "value is not a number");
    }
    if (!std::isfinite(q[j]) || std::abs(q[j]) > 100)
      throw InputError("", "--q " + name, "must be a finite angle in [-100, 100] rad");
  }
  if (a.base.size() != 6) throw InputError("", "--base", "expects x y z roll pitch yaw");
  plant.setPose(q, Eigen::Vector3d(a.base[0], a.base[1], a.base[2]),
                Eigen::Vector3d(a.base[3], a.base[4], a.base[5]));
  Observation o = plant.makeObservation();
  nlohmann::json j;
  j["version"] = kVersion;
  j["urdf"] = a.urdf;
  j["plant"] = a.plant;
  j["total_mass"] = plant.totalMass();
  j["state_layout"] = {{"nq", plant.nq()}, {"nu", plant.nu()}, {"nz", plant.nz()}};
  j["com"] = vec(o.com_W);
  j["joints"] = nlohmann::json::array();
  for (int i = 0; i < plant.numJoints(); ++i)
    j["joints"].push_back(
        {{"name", plant.jointNames()[static_cast<std::size_t>(i)]},
         {"q", q[i]},
         {"u_index", plant.jointUIndex(i)},
         {"mode", model::toString(pp.find(plant.jointNames()[static_cast<std::size_t>(i)])
                                      ? pp.find(plant.jointNames()[static_cast<std::size_t>(i)])->mode
                                      : model::JointMode::Passive)}});
  j["u_layout"] =
      plant.floatingBase()
          ? "[base angular velocity (world, 3), base origin velocity (world, 3), joints by u_index]"
          : "[joints by u_index]";
  j["links"] = nlohmann::json::array();
  for (const auto& l : plant.linkPoses()) {
    nlohmann::json R = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) R.push_back({l.R_W(r, 0), l.R_W(r, 1), l.R_W(r, 2)});
    j["links"].push_back({{"name", l.name}, {"position", vec(l.position_W)}, {"rotation", R}});
  }
  const char* names[4] = {"r_toe", "r_heel", "l_toe", "l_heel"};
  j["contacts"] = nlohmann::json::array();
  for (int k = 0; k < kNumContacts; ++k) {
    nlohmann::json J = nlohmann::json::array();
    const auto& Jk = o.contact_jacobian[static_cast<std::size_t>(k)];
    for (int r = 0; r < 3; ++r) {
      nlohmann::json row = nlohmann::json::array();
      for (int c = 0; c < Jk.cols(); ++c) row.push_back(Jk(r, c));
      J.push_back(row);
    }
    j["contacts"].push_back({{"name", names[k]},
                             {"position", vec(o.contact_pos_W[static_cast<std::size_t>(k)])},
                             {"jacobian", J}});
  }
  if (a.out.empty())
    std::cout << j.dump(2) << "\n";
  else
    writeJsonAtomic(a.out, j);
  return 0;
}

}  // namespace

Action addInspect(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* sub =
      app.add_subcommand("inspect", "Mass, CoM, link poses, contact points and Jacobians as JSON");
  sub->add_option("--urdf", args->urdf, "robot description")->capture_default_str();
  sub->add_option("--plant", args->plant, "plant parameters (contact points, joint modes)")
      ->capture_default_str();
  sub->add_option("--q", args->q, "joint angle, name=value [rad] (repeatable)");
  sub->add_option("--stance", args->stance, "start from the bent-knee stance with this CoM height [m]")
      ->check(finiteIn(0, 1.0));
  sub->add_option("--base", args->base, "base pose: x y z roll pitch yaw")
      ->expected(6)
      ->check(finiteIn(-1e6, 1e6));
  sub->add_option("--out,-o", args->out, "write the JSON here instead of stdout");
  return [args] { return runInspect(*args); };
}

namespace {
const CommandRegistrar kRegister{"inspect", &addInspect};
}  // namespace

}  // namespace bruce::app
