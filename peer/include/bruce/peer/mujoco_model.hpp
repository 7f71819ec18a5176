#pragma once
// peer/: BRUCE in MuJoCo, the independent engine the tests and the benchmark compare the plant with.
// Header-only, used only where Debian's libmujoco-dev is present (tests/test_mujoco_peer.cpp,
// bench/bench_vs_mujoco.cpp); nothing in the libraries depends on it.
//
// The MuJoCo model is written from urdfdom's parse of the project's URDF and from plant.yaml, not
// from the plant's Simbody tree:
//   - body frames = URDF link frames, placed by the joint origins; hinges on the joint axes, no
//     limits; fixed joints as welded child bodies; the URDF inertias (rotated into the body axes).
//   - rigid (default): every revolute joint is a hinge without damping, springs or motors: the
//     multibody tree alone, for comparing M(q), the bias forces and Jacobians.
//   - elastic (MjcfOptions::elastic): the plant's series-elastic joints made the way a MuJoCo user
//     makes them: per elastic joint a rotor body on the parent at the joint, a hinge on the same
//     axis with armature J (the reflected motor inertia) and damping D, a fixed tendon
//     theta - q with stiffness K as the spring, the link hinge with the link damping, and a
//     torque motor on the rotor (limited to the plant's torque limit). Held joints (arms) are
//     hinges with stiffness hold_kp about hold_position and damping hold_kd + link damping. The
//     motor Coulomb friction is left out (MuJoCo's frictionloss is a dry-friction constraint, not
//     the plant's smooth law).
//   - contacts (MjcfOptions::contacts): a small sphere at each sole point of plant.yaml and a
//     ground plane, friction mu; MuJoCo's own soft contact (default solref/solimp), not the plant's
//     Hunt-Crossley law.
// MuJoCo's compiler stores each body's inertia as principal moments and axes from its 3x3 eigen
// solver, which leaves about 1e-8 kg m^2 on BRUCE's base link (8e-7 relative); loadPeer()
// recomputes them with Eigen so that the peer is exact to double precision.
#include "bruce/model/plant_params.hpp"

#include <mujoco/mujoco.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace bruce::peer {

struct MjcfOptions {
  bool floating = true;          ///< free joint on the root link; false: welded at the origin
  bool elastic = false;          ///< rotors, tendon springs, motors, held arms (see above)
  bool contacts = false;         ///< sole spheres and a ground plane
  double sphere_radius = 0.002;  ///< [m], the sole spheres' radius (centred on the points: a stance
                                 ///< on the ground is raised by it)
};

struct MjcfModel {
  std::string xml;
  std::map<std::string, Eigen::Matrix3d> inertias;  ///< per body, about its CoM, in its axes
  std::vector<std::string> motors;                  ///< elastic joints with a rotor and a motor
};

namespace detail {
inline std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}
inline std::string vec3(const urdf::Vector3& v) { return num(v.x) + " " + num(v.y) + " " + num(v.z); }
inline std::string quat(const urdf::Rotation& r) {  // MuJoCo: w x y z
  return num(r.w) + " " + num(r.x) + " " + num(r.y) + " " + num(r.z);
}

struct Writer {
  const model::PlantParams& params;
  const MjcfOptions& opt;
  MjcfModel& out;
  std::ostringstream tendons, actuators;

  void body(const urdf::LinkConstSharedPtr& link, std::ostream& o, bool root) {
    const urdf::JointConstSharedPtr j = root ? nullptr : urdf::JointConstSharedPtr(link->parent_joint);
    const model::JointParams* jp = j ? params.find(j->name) : nullptr;
    const bool revolute = j && j->type == urdf::Joint::REVOLUTE;
    // The rotor of an elastic joint hangs on the parent, at the joint, on the same axis.
    if (revolute && opt.elastic && jp && jp->mode == model::JointMode::Elastic) {
      const urdf::Pose& p = j->parent_to_joint_origin_transform;
      const std::string r = "rotor_" + j->name;
      o << "<body name=\"" << r << "\" pos=\"" << vec3(p.position) << "\" quat=\"" << quat(p.rotation)
        << "\">\n"
        << "<joint name=\"" << r << "\" type=\"hinge\" axis=\"" << vec3(j->axis)
        << "\" limited=\"false\" armature=\"" << num(jp->motor_inertia) << "\" damping=\""
        << num(jp->motor_damping) << "\"/>\n"
        << "<inertial pos=\"0 0 0\" mass=\"1e-9\" diaginertia=\"1e-12 1e-12 1e-12\"/>\n</body>\n";
      tendons << "<fixed name=\"spring_" << j->name << "\" stiffness=\"" << num(jp->stiffness)
              << "\" springlength=\"0\" limited=\"false\"><joint joint=\"" << r
              << "\" coef=\"1\"/><joint joint=\"" << j->name << "\" coef=\"-1\"/></fixed>\n";
      actuators << "<motor name=\"" << j->name << "\" joint=\"" << r << "\" gear=\"1\"";
      if (jp->torque_limit > 0)
        actuators << " ctrllimited=\"true\" ctrlrange=\"" << num(-jp->torque_limit) << " "
                  << num(jp->torque_limit) << "\"";
      actuators << "/>\n";
      out.motors.push_back(j->name);
    }
    o << "<body name=\"" << link->name << "\"";
    if (j) {
      const urdf::Pose& p = j->parent_to_joint_origin_transform;
      o << " pos=\"" << vec3(p.position) << "\" quat=\"" << quat(p.rotation) << "\"";
    }
    o << ">\n";
    if (root && opt.floating) o << "<freejoint name=\"root\"/>\n";
    if (revolute) {
      o << "<joint name=\"" << j->name << "\" type=\"hinge\" axis=\"" << vec3(j->axis)
        << "\" limited=\"false\"";
      if (opt.elastic && jp) {
        double damping = jp->link_damping;
        if (jp->mode == model::JointMode::Held) {
          damping += jp->hold_kd;
          o << " stiffness=\"" << num(jp->hold_kp) << "\" springref=\"" << num(jp->hold_position) << "\"";
        }
        o << " damping=\"" << num(damping) << "\"";
      }
      o << "/>\n";
    }
    if (link->inertial && link->inertial->mass > 0) {
      const auto& in = *link->inertial;
      const urdf::Rotation& r = in.origin.rotation;
      const Eigen::Matrix3d Ri = Eigen::Quaterniond(r.w, r.x, r.y, r.z).toRotationMatrix();
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Eigen::Matrix3d Ib = Ri * I * Ri.transpose();  // fullinertia is in the body's axes only
      out.inertias[link->name] = Ib;
      o << "<inertial pos=\"" << vec3(in.origin.position) << "\" mass=\"" << num(in.mass)
        << "\" fullinertia=\"" << num(Ib(0, 0)) << " " << num(Ib(1, 1)) << " " << num(Ib(2, 2)) << " "
        << num(Ib(0, 1)) << " " << num(Ib(0, 2)) << " " << num(Ib(1, 2)) << "\"/>\n";
    }
    if (opt.contacts)
      for (const auto& cp : params.contact.points)
        if (cp.frame == link->name)
          o << "<geom name=\"" << cp.name << "\" type=\"sphere\" size=\"" << num(opt.sphere_radius)
            << "\" pos=\"" << num(cp.position.x()) << " " << num(cp.position.y()) << " "
            << num(cp.position.z()) << "\" contype=\"1\" conaffinity=\"0\" condim=\"3\" friction=\""
            << num(params.contact.friction) << " 0.005 0.0001\"/>\n";
    for (const auto& child : link->child_links) body(child, o, false);
    o << "</body>\n";
  }
};
}  // namespace detail

/// The MuJoCo description of the URDF at `urdf_path` with `params` (see the header comment).
/// Returns an empty xml when the URDF does not parse.
inline MjcfModel mjcfFromUrdf(const std::string& urdf_path, const model::PlantParams& params,
                              const MjcfOptions& opt = {}) {
  MjcfModel out;
  std::ifstream f(urdf_path);
  std::stringstream text;
  text << f.rdbuf();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text.str());
  if (!model) return out;
  detail::Writer w{params, opt, out, {}, {}};
  std::ostringstream bodies;
  w.body(model->getRoot(), bodies, true);
  std::ostringstream o;
  o << "<mujoco model=\"bruce_peer\">\n<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "<option gravity=\"0 0 " << detail::num(-params.gravity) << "\"/>\n<worldbody>\n";
  if (opt.contacts)
    o << "<geom name=\"ground\" type=\"plane\" size=\"0 0 1\" pos=\"0 0 "
      << detail::num(params.contact.ground_height) << "\" contype=\"0\" conaffinity=\"1\"/>\n";
  o << bodies.str() << "</worldbody>\n";
  if (!w.tendons.str().empty()) o << "<tendon>\n" << w.tendons.str() << "</tendon>\n";
  if (!w.actuators.str().empty()) o << "<actuator>\n" << w.actuators.str() << "</actuator>\n";
  o << "</mujoco>\n";
  out.xml = o.str();
  return out;
}

/// Compile `model` (through a file in `folder`) and put the principal inertias to double precision.
/// Returns nullptr with `error` set when MuJoCo refuses it. The caller owns the result
/// (mj_deleteModel).
inline mjModel* loadPeer(const MjcfModel& model, const std::string& folder, std::string& error) {
  const std::string path = (std::filesystem::path(folder) / "bruce_peer.xml").string();
  std::ofstream(path) << model.xml;
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  error = err;
  if (!m) return nullptr;
  for (const auto& [name, Ib] : model.inertias) {
    const int b = mj_name2id(m, mjOBJ_BODY, name.c_str());
    if (b < 0) continue;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Ib);
    Eigen::Matrix3d V = es.eigenvectors();
    if (V.determinant() < 0) V.col(2) = -V.col(2);
    const Eigen::Quaterniond q(V);
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * b + k] = es.eigenvalues()[k];
    m->body_iquat[4 * b + 0] = q.w(), m->body_iquat[4 * b + 1] = q.x();
    m->body_iquat[4 * b + 2] = q.y(), m->body_iquat[4 * b + 3] = q.z();
  }
  return m;
}

}  // namespace bruce::peer
