#pragma once
// Private: the Simbody side of Plant. Included only by model/ sources.
#include "bruce/model/plant.hpp"

#include <Simbody.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <map>
#include <memory>

namespace bruce::model {

/// Force on the robot from one compliant point contact (docs/plant.md, plant_params.hpp):
/// position p and velocity v of the point in world. Also returns the elastic potential.
struct ContactLaw {
  double k, e, a /* 1.5 c */, mu, vs, ground;
  bool enabled;
  Eigen::Vector3d force(const Eigen::Vector3d& p, const Eigen::Vector3d& v) const;
  double potential(const Eigen::Vector3d& p) const;
  /// d force / d p_z (column 3 of d f/d p; the other columns are zero) and d f / d v.
  void derivatives(const Eigen::Vector3d& p, const Eigen::Vector3d& v, Eigen::Vector3d& dfdpz,
                   Eigen::Matrix3d& dfdv) const;
};

struct JointInfo {
  std::string name;
  SimTK::MobilizedBodyIndex mobod;
  int q = 0, u = 0;  ///< indices into q and u
  JointParams par;
  int actuator = -1;  ///< index into the actuator vector, or -1
  int elastic = -1;   ///< index of its (theta, theta_dot) pair in z, or -1
};

struct ContactInfo {
  SimTK::MobilizedBodyIndex mobod;
  SimTK::Vec3 station;  ///< in the body frame
};

/// The articulated-body algorithm's view of the tree (plant_aba.cpp).
struct ArticulatedModel;
struct ArticulatedModelDeleter {
  void operator()(ArticulatedModel* m) const;
};

struct Plant::Impl {
  std::string urdf_path;
  PlantParams params;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::State state;
  SimTK::Force::Custom::Implementation* force_impl = nullptr;  // owned by Simbody
  SimTK::Force::Gravity* gravity = nullptr;
  SimTK::Vector zero_mobility, residual, zero_udot;
  SimTK::Vector_<SimTK::Vec3> jdotu;
  SimTK::MobilizedBodyIndex base;
  std::map<std::string, std::pair<SimTK::MobilizedBodyIndex, SimTK::Transform>> frames;
  std::vector<JointInfo> joints;  ///< URDF file order
  std::vector<std::string> joint_names;
  std::vector<int> actuator_joint;  ///< joint index of each actuator
  std::vector<std::string> actuator_names;
  std::array<ContactInfo, kNumContacts> contacts;
  ContactLaw law{};
  Eigen::VectorXd tau;  ///< saturated motor torques (actuator order)
  PushParams push;
  SimTK::MobilizedBodyIndex push_body;
  SimTK::Vec3 push_station;
  double total_mass = 0;
  double settle_damping = 0;
  int nq = 0, nu = 0, nz = 0;
  int z_offset = 0;                         ///< start of our z in the global z vector
  int base_q = 0, base_u = 0, base_nq = 0;  ///< the free base's first q and u, its q count (0: welded)
  bool closed_form_n = false;               ///< approximateJacobian's N(q) in closed form (checked at build)
  /// Plant::rhsArticulated's model; null when the tree has a mobiliser it does not handle.
  std::unique_ptr<ArticulatedModel, ArticulatedModelDeleter> aba;
  // Workspaces (sized once).
  SimTK::Matrix M_sim, JS_sim;
  SimTK::Vector tmp_in, tmp_out;
  SimTK::Array_<SimTK::MobilizedBodyIndex> jac_bodies;
  SimTK::Array_<SimTK::Vec3> jac_stations;
  Eigen::MatrixXd M, Minv_K, Kq, Ku, Kz, Nmat, Ninv, Jc;
  Eigen::LLT<Eigen::MatrixXd> llt;

  void build();
  void setY(double t, const double* y);
  const SimTK::MobilizedBody& mobod(SimTK::MobilizedBodyIndex i) const { return matter.getMobilizedBody(i); }
};

/// Generalised force on joint j's mobility at link angle q and rate u: link damping, then the
/// spring (elastic: motor angle th), the motor torque (rigid) or the servo (held). One expression
/// for Simbody's custom force and the articulated-body path.
inline double jointForce(const Plant::Impl& P, const JointInfo& j, double qj, double uj, double th) {
  double f = -j.par.link_damping * uj;
  switch (j.par.mode) {
    case JointMode::Elastic:
      f += springTorque(j.par, th - qj);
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
  return f;
}

/// Motor acceleration of elastic joint j at motor angle th, rate thd and link angle qj: viscous D
/// plus, when set, Coulomb F_c with the smooth sign tanh(theta_dot / v_s) (the identification
/// model's) and the Stribeck rise to F_s at rest (plant_params.hpp); without them the friction is
/// D theta_dot alone.
inline double motorAcceleration(const Plant::Impl& P, const JointInfo& j, double th, double thd, double qj) {
  double friction = j.par.motor_damping * thd;
  if (j.par.motor_coulomb > 0 || j.par.motor_static_friction > 0) friction += motorDryFriction(j.par, thd);
  return (P.tau[j.actuator] - friction - springTorque(j.par, th - qj)) / j.par.motor_inertia;
}

/// The observation's joint, motor and u entries from q, u and the global z (anything indexable:
/// Simbody's state vectors, or pointers into a y = (q, u, z) copy).
template <class Q, class U, class Z>
void fillJointObservation(const Plant::Impl& P, Observation& o, const Q& q, const U& u, const Z& z) {
  for (std::size_t i = 0; i < P.joints.size(); ++i) {
    o.joint_pos[static_cast<Eigen::Index>(i)] = q[P.joints[i].q];
    o.joint_vel[static_cast<Eigen::Index>(i)] = u[P.joints[i].u];
  }
  for (std::size_t a = 0; a < P.actuator_joint.size(); ++a) {
    const JointInfo& j = P.joints[static_cast<std::size_t>(P.actuator_joint[a])];
    const auto ai = static_cast<Eigen::Index>(a);
    if (j.elastic >= 0) {
      o.motor_pos[ai] = z[P.z_offset + 2 * j.elastic];
      o.motor_vel[ai] = z[P.z_offset + 2 * j.elastic + 1];
    } else {
      o.motor_pos[ai] = q[j.q];
      o.motor_vel[ai] = u[j.u];
    }
  }
  for (int i = 0; i < P.nu; ++i) o.u[i] = u[i];
}

/// N(q) (nq x nu) and N^-1(q) (nu x nq) of the plant's mobilisers in closed form (plant_jacobian.cpp);
/// closedFormNMatches() says whether they reproduce Simbody's for this model.
void closedFormN(const Plant::Impl& P, const SimTK::State& s, Eigen::MatrixXd& N, Eigen::MatrixXd& Ninv);
bool closedFormNMatches(Plant::Impl& P);

/// Reads the tree, joint frames and mass properties from Simbody (after build); null when a
/// mobiliser is not the plant's own (free or welded root, pins).
ArticulatedModel* buildArticulatedModel(Plant::Impl& P);

/// The plant's custom force (plant_forces.cpp): elastic couplings, motor-side states, servos,
/// damping, contacts and the push. The caller hands it to a SimTK::Force::Custom, which owns it.
SimTK::Force::Custom::Implementation* makeBruceForces(Plant::Impl& P);

inline Eigen::Vector3d toE(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }
inline Eigen::Matrix3d toE(const SimTK::Rotation& R) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = R.asMat33()(i, j);
  return m;
}

}  // namespace bruce::model
