#include "bruce/scenario/config.hpp"

#include "bruce/common/yaml_reader.hpp"
#include "bruce/model/sensing_params.hpp"
#include "bruce/scenario/robot_sensing.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace bruce::scenario {

using namespace bruce::model;

namespace fs = std::filesystem;

static std::string resolve(const std::string& base_file, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute() || base_file.empty()) return p;
  return (fs::path(base_file).parent_path() / p).lexically_normal().string();
}

SimConfig loadSimConfig(const std::string& path) {
  SimConfig c;
  c.source = path;
  YamlMap root = YamlMap::loadFile(path);
  if (auto m = root.optionalMap("model")) {
    c.urdf = resolve(path, m->string("urdf", c.urdf));
    c.plant = resolve(path, m->string("plant", c.plant));
    c.rigid = m->boolean("rigid", c.rigid);
    m->finish();
  }
  if (auto m = root.optionalMap("initial")) {
    c.com_height = m->positive("com_height", c.com_height, 1.0);
    c.base_rpy = m->vec3("base_rpy", c.base_rpy);
    if (auto jp = m->optionalMap("joint_positions")) {
      for (const auto& k : jp->keys()) c.joint_positions[k] = jp->number(k, 0.0, -10.0, 10.0);
      jp->finish();
    }
    m->finish();
  }
  if (auto m = root.optionalMap("simulation")) {
    c.duration = m->positive("duration", c.duration, 3600.0);
    c.settle = m->number("settle", c.settle, 0.0, 3600.0);
    c.settle_damping = m->number("settle_damping", c.settle_damping, 0.0, 1e3);
    c.control_dt = m->positive("control_dt", c.control_dt, 0.1);
    c.decimate = static_cast<int>(m->integer("decimate", c.decimate, 1, 100000));
    c.seed = static_cast<unsigned long>(m->integer("seed", static_cast<long>(c.seed), 0, 1L << 62));
    m->finish();
  }
  if (auto m = root.optionalMap("integrator")) {
    setIntegrator(c.integrator, m->string("type", toString(c.integrator.type)), path, m->keyPath("type"));
    ode::CvodeOptions& cv = c.integrator.cvode;
    setRtol(c.integrator, m->number("rtol", cv.rtol), path, m->keyPath("rtol"));
    cv.atol = m->number("atol", cv.atol, 0.0, 1.0);
    const std::string jac =
        m->string("jacobian", cv.use_system_jacobian ? "analytic" : "difference", {"analytic", "difference"});
    cv.use_system_jacobian = jac == "analytic";
    cv.max_step = m->number("max_step", cv.max_step, 0.0, 1.0);
    cv.max_num_steps = m->integer("max_steps", cv.max_num_steps, 1, 100000000);
    const std::string tr = m->string("tick_restart", "auto", {"auto", "never", "always"});
    c.integrator.tick_restart = tr == "auto"    ? TickRestart::Auto
                                : tr == "never" ? TickRestart::Never
                                                : TickRestart::Always;
    cv.delta_gamma_max_lsetup = m->number("delta_gamma_max_lsetup", cv.delta_gamma_max_lsetup, 0.0, 100.0);
    cv.nonlin_conv_coef = m->number("nonlin_conv_coef", cv.nonlin_conv_coef, 0.0, 1.0);
    c.integrator.articulated_rhs = m->string("rhs", c.integrator.articulated_rhs ? "articulated" : "simbody",
                                             {"simbody", "articulated"}) == "articulated";
    m->finish();
  }
  if (auto m = root.optionalMap("controller")) {
    c.controller.type = m->string("type", c.controller.type, {"pd", "cic", "qp", "psc", "none"});
    control::JointPdOptions& pd = c.controller.pd;
    pd.kp = m->number("kp", pd.kp, 0.0, 1e4);
    pd.kd = m->number("kd", pd.kd, 0.0, 1e3);
    control::QpAlgorithm& qa = c.controller.qp.algorithm;
    const auto qp_names = qpSolverNames();
    std::vector<std::string> names;
    std::string qp_default;
    for (const auto& [name, alg] : qp_names) {
      names.push_back(name);
      if (alg == qa) qp_default = name;
    }
    const std::string qs = m->string("qp_solver", qp_default, names);
    for (const auto& [name, alg] : qp_names)
      if (name == qs) qa = alg;
    if (auto ps = m->optionalMap("psc")) {
      PscConfig& q = c.controller.psc;
      control::PscOptions& po = q.options;
      q.plant = resolve(path, ps->string("plant", q.plant));
      po.k_dm = ps->number("k_dm", po.k_dm, 0.0, 100.0);
      po.k_dj = ps->number("k_dj", po.k_dj, 0.0, 100.0);
      const Eigen::Vector3d k_cm = ps->vec3("k_cm", po.k_cm.diagonal());
      const Eigen::Vector3d k_cd = ps->vec3("k_cd", po.k_cd.diagonal());
      for (int i = 0; i < 3; ++i) {
        if (!(k_cm[i] >= 0)) ps->fail("k_cm", "must be non-negative");
        if (!(k_cd[i] >= 0)) ps->fail("k_cd", "must be non-negative");
      }
      po.k_cm = k_cm.asDiagonal();
      po.k_cd = k_cd.asDiagonal();
      po.dead_zone = ps->positive("dead_zone", po.dead_zone, 100.0);
      po.max_psc_torque = ps->number("max_psc_torque", po.max_psc_torque, 0.0, 1e3);
      po.max_psc_gain = ps->number("max_psc_gain", po.max_psc_gain, 0.0, 1e3);
      po.nominal_cic = ps->boolean("nominal_cic", po.nominal_cic);
      const std::string form = ps->string("formulation", control::pscFormulationName(po.formulation),
                                          control::pscFormulationNames());
      po.tank_initial = ps->number("tank_initial", po.tank_initial, 0.0, 1e3);
      po.tank_max = ps->number("tank_max", po.tank_max, 0.0, 1e3);
      po.tank_min = ps->number("tank_min", po.tank_min, 0.0, 1e3);
      po.tank_fill = ps->number("tank_fill", po.tank_fill, 0.0, 1.0);
      po.tank_spring_storage = ps->boolean("tank_spring_storage", po.tank_spring_storage);
      control::setPscFormulation(po, form);  // after the key: "tank_spring" sets it
      if (po.tank_initial > po.tank_max) ps->fail("tank_initial", "must not exceed tank_max");
      ps->finish();
    }
    m->finish();
  }
  if (auto m = root.optionalMap("push")) {
    PushParams& p = c.push;
    p.enabled = m->boolean("enabled", p.enabled);
    p.link = m->string("link", p.link);
    p.point = m->vec3("point", p.point);
    p.force_W = m->vec3("force", p.force_W);
    p.start = m->number("start", p.start, 0.0, 3600.0);
    p.duration = m->positive("duration", p.duration, 10.0);
    const std::string shape =
        m->string("shape", p.shape == PushParams::Shape::Rectangular ? "rectangular" : "half_sine",
                  {"rectangular", "half_sine"});
    p.shape = shape == "rectangular" ? PushParams::Shape::Rectangular : PushParams::Shape::HalfSine;
    p.count = static_cast<int>(m->integer("count", p.count, 1, 100000));
    p.interval = m->positive("interval", p.interval, 3600.0);
    if (p.count > 1 && p.interval <= p.duration) m->fail("interval", "must be longer than push.duration");
    m->finish();
  }
  if (auto m = root.optionalMap("sensing")) {
    setSensing(c.sensing, m->string("mode", c.sensing.mode), path, m->keyPath("mode"));
    c.sensing.params = resolve(path, m->string("params", c.sensing.params));
    c.sensing.seed =
        static_cast<unsigned long>(m->integer("seed", static_cast<long>(c.sensing.seed), 0, 1L << 62));
    m->finish();
  }
  root.finish();
  if (c.settle + c.push.start + (c.push.count - 1) * c.push.interval + c.push.duration > c.duration &&
      c.push.enabled)
    throw InputError(path, "push.start", "the push must end before simulation.duration");
  setPlant(c, c.plant);
  return c;
}

void setPlant(SimConfig& cfg, const std::string& file) {
  cfg.plant_params = loadPlantParams(file);
  cfg.plant = file;
}

const std::vector<std::pair<std::string, control::QpAlgorithm>>& qpSolverNames() {
  static const std::vector<std::pair<std::string, control::QpAlgorithm>> names = {
      {"goldfarb-idnani", control::QpAlgorithm::GoldfarbIdnani},
      {"bleic", control::QpAlgorithm::Bleic},
      {"dense-ipm", control::QpAlgorithm::DenseIpm},
      {"dense-aul", control::QpAlgorithm::DenseAul}};
  return names;
}

const std::vector<std::string>& integratorNames() {
  static const std::vector<std::string> names = {"cvode", "rkm", "cpodes", "ros34pw2", "lieuler", "ros2"};
  return names;
}

void setIntegrator(IntegratorOptions& o, const std::string& name, const std::string& file,
                   const std::string& key) {
  const auto& names = integratorNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError(file, key, "must be one of {" + list + "}, got '" + name + "'");
  }
  o.type = integratorFromString(name);
}

const std::vector<std::string>& sensingNames() {
  static const std::vector<std::string> names = {"oracle", "robot"};
  return names;
}

void setSensing(SensingConfig& s, const std::string& name, const std::string& file, const std::string& key) {
  const auto& names = sensingNames();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw InputError(file, key, "must be one of {oracle, robot}, got '" + name + "'");
  s.mode = name;
}

void setRtol(IntegratorOptions& o, double v, const std::string& file, const std::string& key) {
  std::ostringstream os;
  os << v;
  if (!std::isfinite(v)) throw InputError(file, key, "must be a finite number, got " + os.str());
  if (!(v > 0)) throw InputError(file, key, "must be positive, got " + os.str());
  if (v > 0.1) throw InputError(file, key, "must be at most 0.1, got " + os.str());
  o.cvode.rtol = v;
}

std::unique_ptr<Plant> makePlant(const SimConfig& cfg) {
  PlantParams pp = cfg.plant_params;
  if (cfg.rigid) pp.makeRigid();
  if (cfg.sensing.robot()) liftDifferentialLimits(pp, loadSensingParams(cfg.sensing.params).actuators);
  auto plant = std::make_unique<Plant>(cfg.urdf, pp);
  PushParams push = cfg.push;
  push.start = cfg.settle + cfg.push.start;
  try {
    plant->setPush(push);
  } catch (const InputError& e) {
    throw InputError(cfg.source, "push.link", e.what());
  }
  return plant;
}

void placeStanding(Plant& plant, const SimConfig& cfg) {
  Eigen::VectorXd q = plant.stancePose(cfg.com_height);
  for (const auto& [name, v] : cfg.joint_positions) {
    const int j = plant.jointIndex(name);
    if (j < 0) throw InputError(cfg.source, "initial.joint_positions." + name, "no such joint in the URDF");
    q[j] = v;
  }
  const double h = plant.standingBaseHeight(q, cfg.base_rpy);
  plant.setTime(0.0);
  plant.setPose(q, Eigen::Vector3d(0, 0, h), cfg.base_rpy);
}

}  // namespace bruce::scenario
