// Building the Simbody system from a URDF and the plant file: parse, collapse fixed joints into
// mobilised bodies, attach the joint parameters and actuators, place the contact points, add the
// forces, realise the topology and size the workspaces (Plant::Impl::build, in that order).
#include "plant_impl.hpp"
#include "urdf_checks.hpp"

#include "bruce/common/error.hpp"
#include "bruce/common/input_file.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>

namespace bruce::model {

// ------------------------------------------------------------------------------------------
// URDF -> Simbody
namespace {

/// Captures urdfdom's console_bridge messages so the error names what the parser said.
class CaptureLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;
};

SimTK::Transform toTransform(const urdf::Pose& p) {
  SimTK::Quaternion q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  return SimTK::Transform(SimTK::Rotation(q), SimTK::Vec3(p.position.x, p.position.y, p.position.z));
}

/// Mass properties of a URDF link about its own origin, in its own frame, with its mass and inertia
/// times `scale` (plant.yaml's link_mass_scale; 1 = the URDF's).
SimTK::MassProperties linkMassProps(const urdf::Link& link, double scale) {
  if (!link.inertial) return SimTK::MassProperties(0, SimTK::Vec3(0), SimTK::Inertia(0));
  const urdf::Inertial& in = *link.inertial;
  const SimTK::Transform X_LI = toTransform(in.origin);
  const SimTK::Inertia I_I =
      SimTK::Inertia(SimTK::Vec3(in.ixx, in.iyy, in.izz), SimTK::Vec3(in.ixy, in.ixz, in.iyz)) * scale;
  const SimTK::Inertia I_L_com = I_I.reexpress(~X_LI.R());
  const SimTK::Vec3 com = X_LI.p();
  const SimTK::Inertia I_L_o = I_L_com.shiftFromMassCenter(com, in.mass * scale);
  return SimTK::MassProperties(in.mass * scale, com, I_L_o);
}

/// Sum of two mass properties expressed in the same frame about its origin.
SimTK::MassProperties addMass(const SimTK::MassProperties& a, const SimTK::MassProperties& b) {
  const double m = a.getMass() + b.getMass();
  if (m <= 0) return a;
  const SimTK::Vec3 c = (a.getMass() * a.getMassCenter() + b.getMass() * b.getMassCenter()) / m;
  return SimTK::MassProperties(m, c, a.getInertia() + b.getInertia());
}

std::vector<std::string> jointFileOrder(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<std::string> names;
  static const std::regex re(R"(<joint\b[^>]*\bname\s*=\s*["']([^"']+)["'])");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    names.push_back((*it)[1]);
  return names;
}

/// A parsed URDF and the order its joints appear in the file (urdfdom's maps are sorted by name;
/// the plant's joints, and every vector indexed by joint, follow the file).
struct UrdfSource {
  urdf::ModelInterfaceSharedPtr model;
  std::vector<std::string> order;
  int rank(const std::string& name) const {
    auto it = std::find(order.begin(), order.end(), name);
    return static_cast<int>(it - order.begin());
  }
};

UrdfSource parseUrdf(const std::string& urdf_path) {
  {
    refuseFolder(urdf_path, "a URDF file");
    std::ifstream probe(urdf_path);
    if (!probe) throw InputError(urdf_path, "", "cannot open the URDF file");
  }
  CaptureLog capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  console_bridge::restorePreviousOutputHandler();
  if (!model)
    throw InputError(
        urdf_path, "",
        "not a valid URDF" + (capture.messages.empty() ? std::string() : ": " + capture.messages));
  if (!model->getRoot()) throw InputError(urdf_path, "", "has no root link");
  checkUrdfPhysics(*model, urdf_path);
  return {model, jointFileOrder(urdf_path)};
}

using MovableJoints = std::vector<std::pair<urdf::JointConstSharedPtr, SimTK::Transform>>;

/// Records `link` and every link welded to it (through fixed joints) in P.frames at their pose
/// X_BL in the body being built (body index left invalid: the caller assigns it), adds their
/// mass properties to mp, and appends the movable joints leaving them to `movable`.
void gatherWelded(Plant::Impl& P, const UrdfSource& src, const urdf::LinkConstSharedPtr& l,
                  const SimTK::Transform& X_BL, SimTK::MassProperties& mp, MovableJoints& movable) {
  P.frames[l->name] = {SimTK::MobilizedBodyIndex(), X_BL};
  mp = addMass(mp, linkMassProps(*l, P.params.link_mass_scale).calcTransformedMassProps(~X_BL));
  // Point masses of plant.yaml's `payloads` on this link (none by default).
  for (const Payload& py : P.params.payloads)
    if (py.link == l->name) {
      const SimTK::Vec3 c(py.position.x(), py.position.y(), py.position.z());
      const SimTK::MassProperties pm(py.mass, c, SimTK::Inertia::pointMassAt(c, py.mass));
      mp = addMass(mp, pm.calcTransformedMassProps(~X_BL));
    }
  std::vector<urdf::JointConstSharedPtr> kids(l->child_joints.begin(), l->child_joints.end());
  std::sort(kids.begin(), kids.end(),
            [&](auto& a, auto& b) { return src.rank(a->name) < src.rank(b->name); });
  for (const auto& j : kids) {
    const SimTK::Transform X_LJ = toTransform(j->parent_to_joint_origin_transform);
    urdf::LinkConstSharedPtr child = src.model->getLink(j->child_link_name);
    if (j->type == urdf::Joint::FIXED) {
      gatherWelded(P, src, child, X_BL * X_LJ, mp, movable);
    } else if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      movable.emplace_back(j, X_BL * X_LJ);
    } else {
      throw InputError(P.urdf_path, "joint " + j->name,
                       "has a type this loader does not support (revolute, continuous and "
                       "fixed joints only; the floating base is implicit)");
    }
  }
}

SimTK::MassProperties massOrTiny(const SimTK::MassProperties& mp) {
  return mp.getMass() > 0 ? mp : SimTK::MassProperties(1e-9, SimTK::Vec3(0), SimTK::Inertia(1e-12));
}

/// The root body (free or welded to ground) with the links welded to it; returns the movable
/// joints leaving it.
MovableJoints addRootBody(Plant::Impl& P, const UrdfSource& src) {
  SimTK::MassProperties root_mp(0, SimTK::Vec3(0), SimTK::Inertia(0));
  MovableJoints movable;
  gatherWelded(P, src, src.model->getRoot(), SimTK::Transform(), root_mp, movable);
  SimTK::Body::Rigid root_body(massOrTiny(root_mp));
  if (P.params.floating_base) {
    SimTK::MobilizedBody::Free free(P.matter.Ground(), SimTK::Transform(), root_body, SimTK::Transform());
    P.base = free.getMobilizedBodyIndex();
  } else {
    const SimTK::Vec3 p0(P.params.fixed_base_position.x(), P.params.fixed_base_position.y(),
                         P.params.fixed_base_position.z());
    SimTK::MobilizedBody::Weld weld(P.matter.Ground(), SimTK::Transform(p0), root_body, SimTK::Transform());
    P.base = weld.getMobilizedBodyIndex();
  }
  P.total_mass = root_mp.getMass();
  for (auto& [name, fr] : P.frames)
    if (!fr.first.isValid()) fr.first = P.base;
  return movable;
}

/// One pin-jointed body per movable joint, breadth first from the root, children in file order;
/// then P.joints sorted into file order.
void addJointBodies(Plant::Impl& P, const UrdfSource& src, const MovableJoints& from_root) {
  std::vector<std::tuple<urdf::JointConstSharedPtr, SimTK::Transform, SimTK::MobilizedBodyIndex>> queue;
  for (auto& [j, X] : from_root) queue.emplace_back(j, X, P.base);
  for (std::size_t qi = 0; qi < queue.size(); ++qi) {
    auto [j, X_PJ, parent] = queue[qi];
    urdf::LinkConstSharedPtr child = src.model->getLink(j->child_link_name);
    SimTK::MassProperties mp(0, SimTK::Vec3(0), SimTK::Inertia(0));
    MovableJoints kids;
    // Links welded to the child are recorded relative to the child's frame.
    const auto before = P.frames;
    gatherWelded(P, src, child, SimTK::Transform(), mp, kids);
    P.total_mass += mp.getMass();
    SimTK::Vec3 axis(j->axis.x, j->axis.y, j->axis.z);
    if (axis.norm() < 1e-12) throw InputError(P.urdf_path, "joint " + j->name, "has a zero axis");
    const SimTK::Rotation R_JA(SimTK::UnitVec3(axis), SimTK::ZAxis);  // Pin's z along the axis
    SimTK::MobilizedBody::Pin pin(P.matter.updMobilizedBody(parent), X_PJ * SimTK::Transform(R_JA),
                                  SimTK::Body::Rigid(massOrTiny(mp)), SimTK::Transform(R_JA));
    const SimTK::MobilizedBodyIndex idx = pin.getMobilizedBodyIndex();
    for (auto& [name, fr] : P.frames)
      if (!before.count(name)) fr.first = idx;
    JointInfo info;
    info.name = j->name;
    info.mobod = idx;
    P.joints.push_back(info);
    for (auto& [k, X] : kids) queue.emplace_back(k, X, idx);
  }
  std::sort(P.joints.begin(), P.joints.end(),
            [&](const JointInfo& a, const JointInfo& b) { return src.rank(a.name) < src.rank(b.name); });
}

/// The plant file's parameters onto the joints (unnamed joints are passive), then the actuators
/// and the elastic (motor-side) state pairs they own.
void attachJointParams(Plant::Impl& P) {
  for (const Payload& py : P.params.payloads)
    if (!P.frames.count(py.link))
      throw InputError(P.params.source, "payloads." + py.name + ".link",
                       "names a link ('" + py.link + "') that the URDF " + P.urdf_path + " does not have");
  for (const auto& jp : P.params.joints) {
    auto it =
        std::find_if(P.joints.begin(), P.joints.end(), [&](const JointInfo& j) { return j.name == jp.name; });
    if (it == P.joints.end())
      throw InputError(P.params.source, "joints." + jp.name,
                       "names a joint that the URDF " + P.urdf_path + " does not have");
    it->par = jp;
  }
  for (auto& j : P.joints) {
    if (!P.params.find(j.name)) {
      j.par.name = j.name;
      j.par.mode = JointMode::Passive;
    }
    P.joint_names.push_back(j.name);
  }
  int ne = 0;
  for (std::size_t a = 0; a < P.params.actuators.size(); ++a) {
    const auto it = std::find(P.joint_names.begin(), P.joint_names.end(), P.params.actuators[a]);
    if (it == P.joint_names.end())
      throw InputError(P.params.source, "actuators",
                       "names joint '" + P.params.actuators[a] + "', which the URDF lacks");
    JointInfo& j = P.joints[static_cast<std::size_t>(it - P.joint_names.begin())];
    j.actuator = static_cast<int>(a);
    if (j.par.mode == JointMode::Elastic) j.elastic = ne++;
    P.actuator_joint.push_back(static_cast<int>(it - P.joint_names.begin()));
    P.actuator_names.push_back(j.name);
  }
  P.nz = 2 * ne;
  P.tau = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(P.actuator_joint.size()));
}

/// Contact points at their links (through the welded-frame poses) and the contact law.
void placeContacts(Plant::Impl& P) {
  for (int k = 0; k < kNumContacts; ++k) {
    const ContactPointParams& cp = P.params.contact.points[static_cast<std::size_t>(k)];
    auto it = P.frames.find(cp.frame);
    if (it == P.frames.end())
      throw InputError(P.params.source, "contact.points." + cp.name + ".frame",
                       "names link '" + cp.frame + "', which the URDF " + P.urdf_path + " does not have");
    P.contacts[static_cast<std::size_t>(k)].mobod = it->second.first;
    P.contacts[static_cast<std::size_t>(k)].station =
        it->second.second * SimTK::Vec3(cp.position.x(), cp.position.y(), cp.position.z());
  }
  const ContactParams& c = P.params.contact;
  P.law = ContactLaw{c.stiffness,     c.exponent, 1.5 * c.dissipation, c.friction, c.slip_velocity,
                     c.ground_height, c.enabled};
}

/// Gravity and the custom force; then topology, model stage and the joints' q / u indices.
void addForcesAndRealize(Plant::Impl& P) {
  if (P.params.gravity > 0)
    P.gravity = new SimTK::Force::Gravity(P.forces, P.matter, -SimTK::ZAxis, P.params.gravity);
  P.force_impl = makeBruceForces(P);
  SimTK::Force::Custom(P.forces, P.force_impl);  // Simbody owns force_impl

  P.state = P.system.realizeTopology();
  if (P.params.floating_base) P.matter.setUseEulerAngles(P.state, true);
  P.system.realizeModel(P.state);
  P.nq = P.state.getNQ();
  P.nu = P.state.getNU();
  P.z_offset = P.state.getZStart(P.forces.getMySubsystemIndex());
  for (auto& j : P.joints) {
    const SimTK::MobilizedBody& b = P.mobod(j.mobod);
    j.q = b.getFirstQIndex(P.state);
    j.u = b.getFirstUIndex(P.state);
  }
  if (P.params.floating_base) {
    const SimTK::MobilizedBody& b = P.mobod(P.base);
    P.base_q = b.getFirstQIndex(P.state);
    P.base_u = b.getFirstUIndex(P.state);
    P.base_nq = b.getNumQ(P.state);
  }
  P.system.realize(P.state, SimTK::Stage::Position);
}

/// Workspaces of rhs, the Jacobian and the observation, sized once.
void sizeWorkspaces(Plant::Impl& P) {
  const int nq = P.nq, nu = P.nu, nz = P.nz;
  P.M_sim.resize(nu, nu);
  P.JS_sim.resize(3 * kNumContacts, nu);
  P.tmp_in.resize(std::max(nq, nu));
  P.tmp_out.resize(std::max(nq, nu));
  for (const ContactInfo& ci : P.contacts) {
    P.jac_bodies.push_back(ci.mobod);
    P.jac_stations.push_back(ci.station);
  }
  P.zero_mobility.resize(nu);
  P.zero_mobility = 0;
  P.zero_udot.resize(nu);
  P.zero_udot = 0;
  P.residual.resize(nu);
  P.jdotu.resize(kNumContacts);
  P.M.resize(nu, nu);
  P.Kq.resize(nu, nq);
  P.Ku.resize(nu, nu);
  P.Kz.resize(nu, std::max(nz, 1));
  P.Nmat.resize(nq, nu);
  P.Ninv.resize(nu, nq);
  P.Jc.resize(3 * kNumContacts, nu);
  P.Minv_K.resize(nu, nq + nu + std::max(nz, 1));
  P.llt.compute(Eigen::MatrixXd::Identity(nu, nu));  // sizes the factor (no uninitialised copy)
  P.closed_form_n = closedFormNMatches(P);
}

}  // namespace

void Plant::Impl::build() {
  const UrdfSource src = parseUrdf(urdf_path);
  const MovableJoints from_root = addRootBody(*this, src);
  addJointBodies(*this, src, from_root);
  attachJointParams(*this);
  placeContacts(*this);
  addForcesAndRealize(*this);
  sizeWorkspaces(*this);
  aba.reset(buildArticulatedModel(*this));
}

void Plant::Impl::setY(double t, const double* y) {
  state.setTime(t);
  SimTK::Vector& Y = state.updY();
  const int n = nq + nu + nz;
  for (int i = 0; i < n; ++i) Y[i] = y[i];
}

}  // namespace bruce::model
