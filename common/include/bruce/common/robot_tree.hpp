#pragma once
// The robot's kinematic tree and mass distribution as plain numbers: what an on-board estimator
// needs to know of the model (no Simbody, no URDF parser). model/ fills it from the plant it built
// (model/plant_tree.hpp); estimation/ reads it.
//
// Frames: each body i hangs from its parent (-1 = the floating base) through a revolute joint.
// With the joint angle q_i, the body frame B_i in the parent frame P is
//   X_PB(q) = X_PF * Rz(q) * X_MB,
// where F (fixed in the parent) and M (fixed in the body) are the joint's frames and the joint
// turns about their common z axis. Bodies appear in the plant's joint order (Observation::joint_names),
// so body i is moved by joint i and every parent comes before its children.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "bruce/common/observation.hpp"

namespace bruce {

struct RigidFrame {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< rotation, child -> parent
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      ///< child origin in the parent [m]
};

struct TreeBody {
  int parent = -1;   ///< index of the parent body, -1 = the base
  int u_index = -1;  ///< index of this joint's rate in the generalised velocities u
  RigidFrame X_PF;   ///< joint frame F in the parent
  RigidFrame X_MB;   ///< body frame in the joint's moving frame M
  double mass = 0;   ///< [kg]
  Eigen::Vector3d com_B = Eigen::Vector3d::Zero();          ///< body's mass centre in its frame [m]
  Eigen::Matrix3d inertia_com_B = Eigen::Matrix3d::Zero();  ///< about the mass centre [kg m^2]
};

struct TreeContact {
  int body = -1;                                        ///< body the point is fixed to (-1 = base)
  Eigen::Vector3d station_B = Eigen::Vector3d::Zero();  ///< in that body's frame [m]
};

struct RobotTree {
  double base_mass = 0;                                          ///< [kg]
  Eigen::Vector3d base_com_B = Eigen::Vector3d::Zero();          ///< [m]
  Eigen::Matrix3d base_inertia_com_B = Eigen::Matrix3d::Zero();  ///< [kg m^2]
  std::vector<TreeBody> bodies;                                  ///< one per revolute joint
  std::array<TreeContact, kNumContacts> contacts;  ///< right toe, right heel, left toe, left heel
  std::vector<int> actuator_joint;                 ///< joint (body) index of each actuator
  double gravity = 9.80665;                        ///< [m/s^2] along -z
  double totalMass() const {
    double m = base_mass;
    for (const TreeBody& b : bodies) m += b.mass;
    return m;
  }
};

}  // namespace bruce
