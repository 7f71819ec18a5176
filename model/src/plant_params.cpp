#include "bruce/model/plant_params.hpp"

#include "bruce/common/atomic_file.hpp"
#include "bruce/common/yaml_reader.hpp"

#include <iomanip>
#include <sstream>

namespace bruce::model {

const char* toString(JointMode m) {
  switch (m) {
    case JointMode::Elastic:
      return "elastic";
    case JointMode::Rigid:
      return "rigid";
    case JointMode::Held:
      return "held";
    case JointMode::Passive:
      return "passive";
  }
  return "?";
}

const JointParams* PlantParams::find(const std::string& joint) const {
  for (const auto& j : joints)
    if (j.name == joint) return &j;
  return nullptr;
}

void PlantParams::makeRigid() {
  for (auto& j : joints)
    if (j.mode == JointMode::Elastic) j.mode = JointMode::Rigid;
}

void PlantParams::removeDamping() {
  for (auto& j : joints) {
    j.link_damping = 0;
    j.motor_damping = 0;
    j.motor_coulomb = 0;
    j.motor_static_friction = 0;
    j.hold_kd = 0;
  }
  contact.dissipation = 0;
}

namespace {

void readElastic(YamlMap& m, JointParams& j) {
  j.stiffness = m.positive("stiffness", j.stiffness);
  j.link_damping = m.number("link_damping", j.link_damping, 0.0);
  j.motor_inertia = m.positive("motor_inertia", j.motor_inertia);
  j.motor_damping = m.number("motor_damping", j.motor_damping, 0.0);
  j.motor_coulomb = m.number("motor_coulomb", j.motor_coulomb, 0.0);
  j.motor_coulomb_velocity = m.positive("motor_coulomb_velocity", j.motor_coulomb_velocity);
  j.motor_static_friction = m.number("motor_static_friction", j.motor_static_friction, 0.0, 100.0);
  j.motor_stribeck_velocity = m.positive("motor_stribeck_velocity", j.motor_stribeck_velocity, 100.0);
  j.backlash = m.number("backlash", j.backlash, 0.0, 0.2);
  j.torque_limit = m.number("torque_limit", j.torque_limit, 0.0);
}

void readHeld(YamlMap& m, JointParams& j) {
  j.hold_kp = m.positive("kp", j.hold_kp);
  j.hold_kd = m.number("kd", j.hold_kd, 0.0);
  j.hold_position = m.number("position", j.hold_position);
}

}  // namespace

PlantParams loadPlantParams(const std::string& path) {
  YamlMap root = YamlMap::loadFile(path);
  PlantParams p;
  p.source = path;
  p.gravity = root.number("gravity", p.gravity, 0.0, 100.0);
  p.floating_base = root.boolean("floating_base", p.floating_base);
  p.fixed_base_position = root.vec3("fixed_base_position", p.fixed_base_position);

  // Defaults shared by joints of one mode; a joint entry overrides any of them.
  JointParams elastic_def;
  elastic_def.mode = JointMode::Elastic;
  elastic_def.stiffness = 200;
  elastic_def.link_damping = 0.002;
  elastic_def.motor_inertia = 0.00182;
  elastic_def.motor_damping = 0.01;
  elastic_def.torque_limit = 0;
  if (auto d = root.optionalMap("elastic_defaults")) {
    readElastic(*d, elastic_def);
    d->finish();
  }
  JointParams held_def;
  held_def.mode = JointMode::Held;
  held_def.hold_kp = 5.0;
  held_def.hold_kd = 0.05;
  if (auto d = root.optionalMap("held_defaults")) {
    readHeld(*d, held_def);
    d->finish();
  }

  YamlMap joints = root.map("joints");
  for (const std::string& name : joints.keys()) {
    YamlMap jm = joints.map(name);
    const std::string mode = jm.string("mode", "", {"elastic", "rigid", "held", "passive"});
    if (mode.empty()) jm.fail("mode", "is required (elastic, rigid, held or passive)");
    JointParams j;
    if (mode == "elastic" || mode == "rigid") {
      j = elastic_def;
      readElastic(jm, j);
      j.mode = mode == "elastic" ? JointMode::Elastic : JointMode::Rigid;
    } else if (mode == "held") {
      j = held_def;
      readHeld(jm, j);
      j.link_damping = jm.number("link_damping", 0.0, 0.0);
    } else {
      j.mode = JointMode::Passive;
      j.link_damping = jm.number("link_damping", 0.0, 0.0);
    }
    j.name = name;
    jm.finish();
    p.joints.push_back(j);
  }

  std::vector<std::string> def_act;
  for (const auto& j : p.joints)
    if (j.mode == JointMode::Elastic || j.mode == JointMode::Rigid) def_act.push_back(j.name);
  p.actuators = root.stringList("actuators", def_act);
  for (std::size_t i = 0; i < p.actuators.size(); ++i) {
    const JointParams* j = p.find(p.actuators[i]);
    const std::string key = "actuators[" + std::to_string(i) + "]";
    if (!j) root.fail(key, "names joint '" + p.actuators[i] + "', which 'joints' does not list");
    if (j->mode != JointMode::Elastic && j->mode != JointMode::Rigid)
      root.fail(key, "joint '" + p.actuators[i] + "' is not elastic or rigid");
    for (std::size_t k = 0; k < i; ++k)
      if (p.actuators[k] == p.actuators[i]) root.fail(key, "lists '" + p.actuators[i] + "' twice");
  }
  for (const auto& j : p.joints)
    if (j.mode == JointMode::Elastic || j.mode == JointMode::Rigid) {
      bool listed = false;
      for (const auto& a : p.actuators) listed = listed || a == j.name;
      if (!listed) root.fail("actuators", "does not list actuated joint '" + j.name + "'");
    }

  YamlMap c = root.map("contact");
  ContactParams& cp = p.contact;
  cp.enabled = c.boolean("enabled", cp.enabled);
  cp.stiffness = c.positive("stiffness", cp.stiffness);
  cp.exponent = c.number("exponent", cp.exponent, 1.0, 2.0);
  cp.dissipation = c.number("dissipation", cp.dissipation, 0.0, 100.0);
  cp.friction = c.number("friction", cp.friction, 0.0, 10.0);
  cp.slip_velocity = c.positive("slip_velocity", cp.slip_velocity, 1.0);
  cp.ground_height = c.number("ground_height", cp.ground_height);
  YamlMap pts = c.map("points");
  const char* names[4] = {"r_toe", "r_heel", "l_toe", "l_heel"};
  for (int k = 0; k < 4; ++k) {
    YamlMap pm = pts.map(names[k]);
    cp.points[static_cast<std::size_t>(k)].name = names[k];
    cp.points[static_cast<std::size_t>(k)].frame = pm.string("frame", "");
    if (cp.points[static_cast<std::size_t>(k)].frame.empty()) pm.fail("frame", "is required");
    cp.points[static_cast<std::size_t>(k)].position = pm.vec3("position", Eigen::Vector3d::Zero());
    pm.finish();
  }
  pts.finish();
  c.finish();

  if (auto pl = root.optionalMap("payloads")) {
    for (const std::string& name : pl->keys()) {
      YamlMap e = pl->map(name);
      Payload py;
      py.name = name;
      py.link = e.string("link", "");
      if (py.link.empty()) e.fail("link", "is required (the URDF link the mass is fixed to)");
      py.mass = e.positive("mass", 0.0, 100.0);
      py.position = e.vec3("position", Eigen::Vector3d::Zero());
      e.finish();
      p.payloads.push_back(py);
    }
    pl->finish();
  }
  p.link_mass_scale = root.positive("link_mass_scale", p.link_mass_scale, 10.0);
  root.finish();
  return p;
}

void savePlantParams(const PlantParams& p, const std::string& path) {
  std::ostringstream os;
  os << std::setprecision(17);
  os << "# BRUCE plant parameters (schema: docs/plant.md)\n";
  os << "gravity: " << p.gravity << "\n";
  os << "floating_base: " << (p.floating_base ? "true" : "false") << "\n";
  os << "fixed_base_position: [" << p.fixed_base_position.x() << ", " << p.fixed_base_position.y() << ", "
     << p.fixed_base_position.z() << "]\n";
  os << "joints:\n";
  for (const auto& j : p.joints) {
    os << "  " << j.name << ": {mode: " << toString(j.mode);
    if (j.mode == JointMode::Elastic || j.mode == JointMode::Rigid) {
      os << ", stiffness: " << j.stiffness << ", link_damping: " << j.link_damping
         << ", motor_inertia: " << j.motor_inertia << ", motor_damping: " << j.motor_damping
         << ", torque_limit: " << j.torque_limit;
      if (j.motor_coulomb != 0 || j.motor_coulomb_velocity != 0.5)  // written only when not the default
        os << ", motor_coulomb: " << j.motor_coulomb
           << ", motor_coulomb_velocity: " << j.motor_coulomb_velocity;
      if (j.motor_static_friction != 0)
        os << ", motor_static_friction: " << j.motor_static_friction
           << ", motor_stribeck_velocity: " << j.motor_stribeck_velocity;
      if (j.backlash != 0) os << ", backlash: " << j.backlash;
    } else if (j.mode == JointMode::Held)
      os << ", kp: " << j.hold_kp << ", kd: " << j.hold_kd << ", position: " << j.hold_position
         << ", link_damping: " << j.link_damping;
    else
      os << ", link_damping: " << j.link_damping;
    os << "}\n";
  }
  os << "actuators: [";
  for (std::size_t i = 0; i < p.actuators.size(); ++i) os << (i ? ", " : "") << p.actuators[i];
  os << "]\n";
  const ContactParams& c = p.contact;
  os << "contact:\n  enabled: " << (c.enabled ? "true" : "false") << "\n  stiffness: " << c.stiffness
     << "\n  exponent: " << c.exponent << "\n  dissipation: " << c.dissipation
     << "\n  friction: " << c.friction << "\n  slip_velocity: " << c.slip_velocity
     << "\n  ground_height: " << c.ground_height << "\n  points:\n";
  for (const auto& pt : c.points)
    os << "    " << pt.name << ": {frame: " << pt.frame << ", position: [" << pt.position.x() << ", "
       << pt.position.y() << ", " << pt.position.z() << "]}\n";
  if (!p.payloads.empty()) {
    os << "payloads:\n";
    for (const auto& py : p.payloads)
      os << "  " << py.name << ": {link: " << py.link << ", mass: " << py.mass << ", position: ["
         << py.position.x() << ", " << py.position.y() << ", " << py.position.z() << "]}\n";
  }
  if (p.link_mass_scale != 1.0) os << "link_mass_scale: " << p.link_mass_scale << "\n";  // only when used
  writeFileAtomic(path, os.str());
}

}  // namespace bruce::model
