#pragma once
// Private: the Simbody side of Plant. Included only by model/ sources.
#include "bruce/model/plant.hpp"

#include <Simbody.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <map>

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
  int z_offset = 0;  ///< start of our z in the global z vector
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
