#include "plant_impl.hpp"
#include "urdf_checks.hpp"

#include "bruce/common/error.hpp"
#include "bruce/common/input_file.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>

namespace bruce::model {

// ------------------------------------------------------------------------------------------
// Push
double PushParams::pulseStart(double t) const {
  if (count <= 1 || t < start) return start;
  const double k = std::min(std::floor((t - start) / interval), static_cast<double>(count - 1));
  return start + k * interval;
}

Eigen::Vector3d PushParams::forceAt(double t) const {
  if (!enabled) return Eigen::Vector3d::Zero();
  const double t0 = pulseStart(t);
  if (t < t0 || t >= t0 + duration) return Eigen::Vector3d::Zero();
  if (shape == Shape::Rectangular) return force_W;
  return force_W * (M_PI / 2.0) * std::sin(M_PI * (t - t0) / duration);
}

// ------------------------------------------------------------------------------------------
// Contact law
Eigen::Vector3d ContactLaw::force(const Eigen::Vector3d& p, const Eigen::Vector3d& v) const {
  const double d = ground - p.z();
  if (!enabled || d <= 0) return Eigen::Vector3d::Zero();
  const double fn = k * std::pow(d, e) * (1.0 + a * (-v.z()));
  if (fn <= 0) return Eigen::Vector3d::Zero();
  const double s = std::sqrt(v.x() * v.x() + v.y() * v.y() + vs * vs);
  return Eigen::Vector3d(-mu * fn * v.x() / s, -mu * fn * v.y() / s, fn);
}

double ContactLaw::potential(const Eigen::Vector3d& p) const {
  const double d = ground - p.z();
  if (!enabled || d <= 0) return 0.0;
  return k * std::pow(d, e + 1.0) / (e + 1.0);
}

void ContactLaw::derivatives(const Eigen::Vector3d& p, const Eigen::Vector3d& v, Eigen::Vector3d& dfdpz,
                             Eigen::Matrix3d& dfdv) const {
  dfdpz.setZero();
  dfdv.setZero();
  const double d = ground - p.z();
  if (!enabled || d <= 0) return;
  const double ddot = -v.z();
  const double fn = k * std::pow(d, e) * (1.0 + a * ddot);
  if (fn <= 0) return;
  const double dfn_dpz = -e * k * std::pow(d, e - 1.0) * (1.0 + a * ddot);
  const double dfn_dvz = -k * std::pow(d, e) * a;
  const double s2 = v.x() * v.x() + v.y() * v.y() + vs * vs;
  const double s = std::sqrt(s2);
  const Eigen::Vector2d vt(v.x(), v.y());
  const Eigen::Vector2d g = -mu * vt / s;  // f_t = g * fn
  Eigen::Matrix2d dg = -mu * (Eigen::Matrix2d::Identity() / s - vt * vt.transpose() / (s2 * s));
  dfdpz << g.x() * dfn_dpz, g.y() * dfn_dpz, dfn_dpz;
  dfdv.topLeftCorner<2, 2>() = fn * dg;
  dfdv(0, 2) = g.x() * dfn_dvz;
  dfdv(1, 2) = g.y() * dfn_dvz;
  dfdv(2, 2) = dfn_dvz;
}

// ------------------------------------------------------------------------------------------
// Custom force: elastic couplings, motor dynamics (z states), servos, damping, contacts, push.
class BruceForces : public SimTK::Force::Custom::Implementation {
 public:
  explicit BruceForces(Plant::Impl& p) : P(p) {}

  void realizeTopology(SimTK::State& s) const override {
    SimTK::Vector z0(P.nz, 0.0);
    if (P.nz > 0) P.forces.allocateZ(s, z0);
  }

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector& mobilityForces) const override {
    const SimTK::Vector& q = s.getQ();
    const SimTK::Vector& u = s.getU();
    const SimTK::Vector& z = s.getZ();
    for (const JointInfo& j : P.joints) {
      const double qj = q[j.q], uj = u[j.u];
      double f = -j.par.link_damping * uj;
      switch (j.par.mode) {
        case JointMode::Elastic:
          f += j.par.stiffness * (z[P.z_offset + 2 * j.elastic] - qj);
          break;
        case JointMode::Rigid:
          f += P.tau[j.actuator];
          break;
        case JointMode::Held:
          f += j.par.hold_kp * (j.par.hold_position - qj) - j.par.hold_kd * uj;
          break;
        case JointMode::Passive:
          break;
      }
      mobilityForces[j.u] += f;
    }
    if (P.settle_damping > 0)
      for (int i = 0; i < P.nu; ++i) mobilityForces[i] -= P.settle_damping * u[i];
    if (P.law.enabled) {
      for (const ContactInfo& c : P.contacts) {
        const SimTK::MobilizedBody& b = P.mobod(c.mobod);
        const SimTK::Vec3 p = b.findStationLocationInGround(s, c.station);
        const SimTK::Vec3 v = b.findStationVelocityInGround(s, c.station);
        const Eigen::Vector3d f = P.law.force({p[0], p[1], p[2]}, {v[0], v[1], v[2]});
        if (f.z() > 0) b.applyForceToBodyPoint(s, c.station, SimTK::Vec3(f.x(), f.y(), f.z()), bodyForces);
      }
    }
    if (P.push.enabled) {
      const Eigen::Vector3d f = P.push.forceAt(s.getTime());
      if (f.squaredNorm() > 0)
        P.mobod(P.push_body)
            .applyForceToBodyPoint(s, P.push_station, SimTK::Vec3(f.x(), f.y(), f.z()), bodyForces);
    }
  }

  void realizeAcceleration(const SimTK::State& s) const override {
    if (P.nz == 0) return;
    const SimTK::Vector& q = s.getQ();
    const SimTK::Vector& z = s.getZ();
    SimTK::Vector& zd = s.updZDot();
    for (const JointInfo& j : P.joints) {
      if (j.elastic < 0) continue;
      const int i = P.z_offset + 2 * j.elastic;
      const double th = z[i], thd = z[i + 1];
      zd[i] = thd;
      // Motor-side friction: viscous D plus, when set, Coulomb F_c with the smooth sign
      // tanh(theta_dot / v_s) (the identification model's); F_c = 0 leaves the expression as it was.
      double friction = j.par.motor_damping * thd;
      if (j.par.motor_coulomb > 0)
        friction += j.par.motor_coulomb * std::tanh(thd / j.par.motor_coulomb_velocity);
      zd[i + 1] = (P.tau[j.actuator] - friction - j.par.stiffness * (th - q[j.q])) / j.par.motor_inertia;
    }
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    const SimTK::Vector& q = s.getQ();
    const SimTK::Vector& z = s.getZ();
    double pe = 0;
    for (const JointInfo& j : P.joints) {
      if (j.par.mode == JointMode::Elastic) {
        const double dq = z[P.z_offset + 2 * j.elastic] - q[j.q];
        pe += 0.5 * j.par.stiffness * dq * dq;
      } else if (j.par.mode == JointMode::Held) {
        const double dq = q[j.q] - j.par.hold_position;
        pe += 0.5 * j.par.hold_kp * dq * dq;
      }
    }
    for (const ContactInfo& c : P.contacts) {
      const SimTK::Vec3 p = P.mobod(c.mobod).findStationLocationInGround(s, c.station);
      pe += P.law.potential({p[0], p[1], p[2]});
    }
    return pe;
  }

  bool dependsOnlyOnPositions() const override { return false; }

 private:
  Plant::Impl& P;
};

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

/// Mass properties of a URDF link about its own origin, in its own frame.
SimTK::MassProperties linkMassProps(const urdf::Link& link) {
  if (!link.inertial) return SimTK::MassProperties(0, SimTK::Vec3(0), SimTK::Inertia(0));
  const urdf::Inertial& in = *link.inertial;
  const SimTK::Transform X_LI = toTransform(in.origin);
  const SimTK::Inertia I_I(SimTK::Vec3(in.ixx, in.iyy, in.izz), SimTK::Vec3(in.ixy, in.ixz, in.iyz));
  const SimTK::Inertia I_L_com = I_I.reexpress(~X_LI.R());
  const SimTK::Vec3 com = X_LI.p();
  const SimTK::Inertia I_L_o = I_L_com.shiftFromMassCenter(com, in.mass);
  return SimTK::MassProperties(in.mass, com, I_L_o);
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

}  // namespace

void Plant::Impl::build() {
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
  checkUrdfPhysics(*model, urdf_path);
  const std::vector<std::string> order = jointFileOrder(urdf_path);
  auto rank = [&](const std::string& n) {
    auto it = std::find(order.begin(), order.end(), n);
    return static_cast<int>(it - order.begin());
  };

  // Collapse fixed joints: every link maps to (mobilized body, pose in that body).
  struct BodyBuild {
    urdf::LinkConstSharedPtr link;
    SimTK::MassProperties mp{0, SimTK::Vec3(0), SimTK::Inertia(0)};
  };
  urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw InputError(urdf_path, "", "has no root link");

  // Recursive build: a body for every link reached through a movable joint.
  std::vector<std::pair<urdf::JointConstSharedPtr, SimTK::MobilizedBodyIndex>> pending;
  std::set<std::string> param_joints_used;

  // Gather links welded to `link` (through fixed joints) and their poses.
  std::function<void(const urdf::LinkConstSharedPtr&, const SimTK::Transform&, SimTK::MassProperties&,
                     std::vector<std::pair<urdf::JointConstSharedPtr, SimTK::Transform>>&)>
      gather = [&](const urdf::LinkConstSharedPtr& l, const SimTK::Transform& X_BL, SimTK::MassProperties& mp,
                   std::vector<std::pair<urdf::JointConstSharedPtr, SimTK::Transform>>& movable) {
        frames[l->name] = {SimTK::MobilizedBodyIndex(), X_BL};
        mp = addMass(mp, linkMassProps(*l).calcTransformedMassProps(~X_BL));
        std::vector<urdf::JointConstSharedPtr> kids(l->child_joints.begin(), l->child_joints.end());
        std::sort(kids.begin(), kids.end(), [&](auto& a, auto& b) { return rank(a->name) < rank(b->name); });
        for (const auto& j : kids) {
          const SimTK::Transform X_LJ = toTransform(j->parent_to_joint_origin_transform);
          urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
          if (j->type == urdf::Joint::FIXED) {
            gather(child, X_BL * X_LJ, mp, movable);
          } else if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
            movable.emplace_back(j, X_BL * X_LJ);
          } else {
            throw InputError(urdf_path, "joint " + j->name,
                             "has a type this loader does not support (revolute, continuous and "
                             "fixed joints only; the floating base is implicit)");
          }
        }
      };

  auto massOf = [](const SimTK::MassProperties& mp) {
    return mp.getMass() > 0 ? mp : SimTK::MassProperties(1e-9, SimTK::Vec3(0), SimTK::Inertia(1e-12));
  };

  // Root body.
  SimTK::MassProperties root_mp(0, SimTK::Vec3(0), SimTK::Inertia(0));
  std::vector<std::pair<urdf::JointConstSharedPtr, SimTK::Transform>> movable;
  std::vector<std::string> root_links_before;
  gather(root, SimTK::Transform(), root_mp, movable);
  SimTK::Body::Rigid root_body(massOf(root_mp));
  if (params.floating_base) {
    SimTK::MobilizedBody::Free free(matter.Ground(), SimTK::Transform(), root_body, SimTK::Transform());
    base = free.getMobilizedBodyIndex();
  } else {
    const SimTK::Vec3 p0(params.fixed_base_position.x(), params.fixed_base_position.y(),
                         params.fixed_base_position.z());
    SimTK::MobilizedBody::Weld weld(matter.Ground(), SimTK::Transform(p0), root_body, SimTK::Transform());
    base = weld.getMobilizedBodyIndex();
  }
  total_mass = root_mp.getMass();
  for (auto& [name, fr] : frames)
    if (!fr.first.isValid()) fr.first = base;

  // Breadth-first over movable joints, children in file order.
  std::vector<std::tuple<urdf::JointConstSharedPtr, SimTK::Transform, SimTK::MobilizedBodyIndex>> queue;
  for (auto& [j, X] : movable) queue.emplace_back(j, X, base);
  std::vector<std::tuple<std::string, SimTK::MobilizedBodyIndex>> created;
  for (std::size_t qi = 0; qi < queue.size(); ++qi) {
    auto [j, X_PJ, parent] = queue[qi];
    urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
    SimTK::MassProperties mp(0, SimTK::Vec3(0), SimTK::Inertia(0));
    std::vector<std::pair<urdf::JointConstSharedPtr, SimTK::Transform>> kids;
    // Links welded to the child are recorded relative to the child's frame.
    const auto before = frames;
    gather(child, SimTK::Transform(), mp, kids);
    total_mass += mp.getMass();
    SimTK::Vec3 axis(j->axis.x, j->axis.y, j->axis.z);
    if (axis.norm() < 1e-12) throw InputError(urdf_path, "joint " + j->name, "has a zero axis");
    const SimTK::Rotation R_JA(SimTK::UnitVec3(axis), SimTK::ZAxis);  // Pin's z along the axis
    SimTK::MobilizedBody::Pin pin(matter.updMobilizedBody(parent), X_PJ * SimTK::Transform(R_JA),
                                  SimTK::Body::Rigid(massOf(mp)), SimTK::Transform(R_JA));
    const SimTK::MobilizedBodyIndex idx = pin.getMobilizedBodyIndex();
    for (auto& [name, fr] : frames)
      if (!before.count(name)) fr.first = idx;
    JointInfo info;
    info.name = j->name;
    info.mobod = idx;
    joints.push_back(info);
    for (auto& [k, X] : kids) queue.emplace_back(k, X, idx);
  }
  // Joints in file order.
  std::sort(joints.begin(), joints.end(),
            [&](const JointInfo& a, const JointInfo& b) { return rank(a.name) < rank(b.name); });

  // Parameters per joint.
  for (const auto& jp : params.joints) {
    auto it =
        std::find_if(joints.begin(), joints.end(), [&](const JointInfo& j) { return j.name == jp.name; });
    if (it == joints.end())
      throw InputError(params.source, "joints." + jp.name,
                       "names a joint that the URDF " + urdf_path + " does not have");
    it->par = jp;
  }
  for (auto& j : joints) {
    if (!params.find(j.name)) {
      j.par.name = j.name;
      j.par.mode = JointMode::Passive;
    }
    joint_names.push_back(j.name);
  }
  int ne = 0;
  for (std::size_t a = 0; a < params.actuators.size(); ++a) {
    const auto it = std::find(joint_names.begin(), joint_names.end(), params.actuators[a]);
    if (it == joint_names.end())
      throw InputError(params.source, "actuators",
                       "names joint '" + params.actuators[a] + "', which the URDF lacks");
    JointInfo& j = joints[static_cast<std::size_t>(it - joint_names.begin())];
    j.actuator = static_cast<int>(a);
    if (j.par.mode == JointMode::Elastic) j.elastic = ne++;
    actuator_joint.push_back(static_cast<int>(it - joint_names.begin()));
    actuator_names.push_back(j.name);
  }
  nz = 2 * ne;
  tau = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(actuator_joint.size()));

  // Contacts.
  for (int k = 0; k < kNumContacts; ++k) {
    const ContactPointParams& cp = params.contact.points[static_cast<std::size_t>(k)];
    auto it = frames.find(cp.frame);
    if (it == frames.end())
      throw InputError(params.source, "contact.points." + cp.name + ".frame",
                       "names link '" + cp.frame + "', which the URDF " + urdf_path + " does not have");
    contacts[static_cast<std::size_t>(k)].mobod = it->second.first;
    contacts[static_cast<std::size_t>(k)].station =
        it->second.second * SimTK::Vec3(cp.position.x(), cp.position.y(), cp.position.z());
  }
  const ContactParams& c = params.contact;
  law = ContactLaw{c.stiffness,     c.exponent, 1.5 * c.dissipation, c.friction, c.slip_velocity,
                   c.ground_height, c.enabled};

  if (params.gravity > 0) gravity = new SimTK::Force::Gravity(forces, matter, -SimTK::ZAxis, params.gravity);
  force_impl = new BruceForces(*this);
  SimTK::Force::Custom(forces, force_impl);  // Simbody owns force_impl

  state = system.realizeTopology();
  if (params.floating_base) matter.setUseEulerAngles(state, true);
  system.realizeModel(state);
  nq = state.getNQ();
  nu = state.getNU();
  z_offset = state.getZStart(forces.getMySubsystemIndex());
  for (auto& j : joints) {
    const SimTK::MobilizedBody& b = mobod(j.mobod);
    j.q = b.getFirstQIndex(state);
    j.u = b.getFirstUIndex(state);
  }
  system.realize(state, SimTK::Stage::Position);

  // Workspaces.
  const int n = nq + nu + nz;
  (void)n;
  M_sim.resize(nu, nu);
  JS_sim.resize(3 * kNumContacts, nu);
  tmp_in.resize(std::max(nq, nu));
  tmp_out.resize(std::max(nq, nu));
  for (const ContactInfo& ci : contacts) {
    jac_bodies.push_back(ci.mobod);
    jac_stations.push_back(ci.station);
  }
  zero_mobility.resize(nu);
  zero_mobility = 0;
  zero_udot.resize(nu);
  zero_udot = 0;
  residual.resize(nu);
  jdotu.resize(kNumContacts);
  M.resize(nu, nu);
  Kq.resize(nu, nq);
  Ku.resize(nu, nu);
  Kz.resize(nu, std::max(nz, 1));
  Nmat.resize(nq, nu);
  Ninv.resize(nu, nq);
  Jc.resize(3 * kNumContacts, nu);
  Minv_K.resize(nu, nq + nu + std::max(nz, 1));
  llt.compute(Eigen::MatrixXd::Identity(nu, nu));  // sizes the factor (no uninitialised copy)
}

void Plant::Impl::setY(double t, const double* y) {
  state.setTime(t);
  SimTK::Vector& Y = state.updY();
  const int n = nq + nu + nz;
  for (int i = 0; i < n; ++i) Y[i] = y[i];
}

}  // namespace bruce::model
