#include "bruce/ilc/plant_hash.hpp"

#include "bruce/common/error.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>

namespace bruce::ilc {

namespace {
std::string hex(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}
}  // namespace

std::string canonicalPlantText(const model::PlantParams& p) {
  std::string s = "bruce-plant-hash-v2\n";
  s += "gravity " + hex(p.gravity) + "\n";
  s += std::string("floating_base ") + (p.floating_base ? "1" : "0") + "\n";
  s += "fixed_base_position " + hex(p.fixed_base_position.x()) + " " + hex(p.fixed_base_position.y()) + " " +
       hex(p.fixed_base_position.z()) + "\n";
  std::vector<const model::JointParams*> joints;
  for (const auto& j : p.joints) joints.push_back(&j);
  std::sort(joints.begin(), joints.end(), [](const auto* a, const auto* b) { return a->name < b->name; });
  for (const model::JointParams* j : joints)
    s += "joint " + j->name + " " + model::toString(j->mode) + " " + hex(j->stiffness) + " " +
         hex(j->link_damping) + " " + hex(j->motor_inertia) + " " + hex(j->motor_damping) + " " +
         hex(j->torque_limit) + " " + hex(j->hold_position) + " " + hex(j->hold_kp) + " " + hex(j->hold_kd) +
         " " + hex(j->motor_coulomb) + " " + hex(j->motor_coulomb_velocity) +
         // The hardware-like laws, only when used (every plant without them keeps its hash).
         (j->motor_static_friction != 0 || j->backlash != 0
              ? " stribeck " + hex(j->motor_static_friction) + " " + hex(j->motor_stribeck_velocity) +
                    " backlash " + hex(j->backlash)
              : std::string()) +
         "\n";
  s += "actuators";
  for (const auto& a : p.actuators) s += " " + a;
  s += "\n";
  const model::ContactParams& c = p.contact;
  s += std::string("contact ") + (c.enabled ? "1" : "0") + " " + hex(c.stiffness) + " " + hex(c.exponent) +
       " " + hex(c.dissipation) + " " + hex(c.friction) + " " + hex(c.slip_velocity) + " " +
       hex(c.ground_height) + "\n";
  for (const auto& pt : c.points)
    s += "point " + pt.name + " " + pt.frame + " " + hex(pt.position.x()) + " " + hex(pt.position.y()) + " " +
         hex(pt.position.z()) + "\n";
  for (const auto& py : p.payloads)
    s += "payload " + py.name + " " + py.link + " " + hex(py.mass) + " " + hex(py.position.x()) + " " +
         hex(py.position.y()) + " " + hex(py.position.z()) + "\n";
  if (p.link_mass_scale != 1.0)  // only when used: every plant without it keeps its hash
    s += "link_mass_scale " + hex(p.link_mass_scale) + "\n";
  return s;
}

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 14695981039346656037ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::string plantHash(const model::PlantParams& p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx",
                static_cast<unsigned long long>(fnv1a64(canonicalPlantText(p))));
  return buf;
}

model::PlantParams withElasticJoints(const model::PlantParams& standing, const model::PlantParams& identified,
                                     const std::string& identified_file) {
  model::PlantParams p = standing;
  p.source = standing.source + " + elastic joints of " + identified_file;
  std::string missing;
  for (auto& j : p.joints) {
    if (j.mode != model::JointMode::Elastic) continue;
    const model::JointParams* s = identified.find(j.name);
    if (!s || s->mode != model::JointMode::Elastic) {
      missing += (missing.empty() ? "" : ", ") + j.name;
      continue;
    }
    const double limit = j.torque_limit;
    j = *s;
    j.torque_limit = limit;
  }
  if (!missing.empty())
    throw InputError(identified_file, "joints",
                     "has no elastic entry for the standing plant's elastic joint(s) " + missing +
                         " (every elastic joint is taken from this file)");
  return p;
}

}  // namespace bruce::ilc
