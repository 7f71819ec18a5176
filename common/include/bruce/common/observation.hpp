#pragma once
// What a controller sees of the robot at one control tick: plain Eigen types only, so control/
// builds without Simbody and can run on the robot's own computer.
//
// Generalised velocities u (size nu) are laid out as: for a floating base, the base angular
// velocity in the world frame (3), then the base-origin linear velocity in the world frame (3);
// then one entry per revolute joint in URDF tree order (Observation::joint_names order).
// Contact Jacobians map u to world-frame point velocities: v_k = J_k u.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace bruce {

inline constexpr int kNumContacts = 4;  ///< right toe, right heel, left toe, left heel

struct Observation {
  double t = 0;  ///< time [s]
  // Base (the root link) -------------------------------------------------------------------
  Eigen::Vector3d base_pos_W = Eigen::Vector3d::Zero();             ///< base origin in world [m]
  Eigen::Quaterniond base_quat_W = Eigen::Quaterniond::Identity();  ///< base orientation
  Eigen::Matrix3d base_R_W = Eigen::Matrix3d::Identity();           ///< base rotation, body -> world
  Eigen::Vector3d base_omega_W = Eigen::Vector3d::Zero();           ///< angular velocity, world [rad/s]
  Eigen::Vector3d base_vel_W = Eigen::Vector3d::Zero();             ///< base origin velocity [m/s]
  // Centre of mass -------------------------------------------------------------------------
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();      ///< [m]
  Eigen::Vector3d com_vel_W = Eigen::Vector3d::Zero();  ///< [m/s]
  double mass = 0;                                      ///< total mass [kg]
  // Joints (all revolute joints, URDF tree order) ----------------------------------------
  Eigen::VectorXd joint_pos;  ///< link-side joint angles q [rad]
  Eigen::VectorXd joint_vel;  ///< link-side joint rates [rad/s]
  // Actuators (the controller's torque vector, in plant actuator order) ------------------
  Eigen::VectorXd motor_pos;       ///< motor angle theta [rad] (= q for a rigid joint)
  Eigen::VectorXd motor_vel;       ///< motor rate [rad/s]
  Eigen::VectorXi actuator_joint;  ///< joint index of each actuator
  Eigen::VectorXi actuator_u;      ///< index into u of each actuator's joint
  // Full generalised velocity ---------------------------------------------------------------
  Eigen::VectorXd u;  ///< generalised velocities (layout above)
  // Contacts: right toe, right heel, left toe, left heel -----------------------------------
  std::array<Eigen::Vector3d, kNumContacts> contact_pos_W;     ///< point positions [m]
  std::array<Eigen::Vector3d, kNumContacts> contact_vel_W;     ///< point velocities [m/s]
  std::array<Eigen::Vector3d, kNumContacts> contact_force_W;   ///< ground force ON the robot [N]
  std::array<Eigen::MatrixXd, kNumContacts> contact_jacobian;  ///< 3 x nu, v_k = J_k u
  // Rigid-body dynamics, filled only for controllers whose needsDynamics() is true -------
  //   M(q) u_dot + bias(q, u) = tau_joints + sum_k J_k^T f_k   (f_k: ground force on the robot)
  bool has_dynamics = false;
  Eigen::MatrixXd mass_matrix;  ///< M(q), nu x nu [kg, kg m, kg m^2]
  Eigen::VectorXd bias;         ///< Coriolis/centrifugal minus gravity generalised forces (nu)
  std::array<Eigen::Vector3d, kNumContacts> contact_bias_acc_W;  ///< J_dot_k u [m/s^2]
  // ZMP from the measured contact forces (eq. 15 of the paper, flat ground z = 0) ----------
  Eigen::Vector2d zmp_W = Eigen::Vector2d::Zero();  ///< [m]
  bool zmp_valid = false;                           ///< false when the feet carry (almost) no normal force
  double normal_force_total = 0;                    ///< sum of contact normal forces [N]
};

/// ZMP of point forces on flat ground (z = 0): zmp = sum(p_xy f_z - p_z f_xy) / sum(f_z).
/// Returns false (and leaves zmp untouched) when sum(f_z) < min_fz.
inline bool zmpFromContactForces(const std::array<Eigen::Vector3d, kNumContacts>& p,
                                 const std::array<Eigen::Vector3d, kNumContacts>& f, Eigen::Vector2d& zmp,
                                 double min_fz = 1e-3) {
  double fz = 0, mx = 0, my = 0;
  for (int k = 0; k < kNumContacts; ++k) {
    fz += f[k].z();
    mx += p[k].x() * f[k].z() - p[k].z() * f[k].x();
    my += p[k].y() * f[k].z() - p[k].z() * f[k].y();
  }
  if (fz < min_fz) return false;
  zmp = Eigen::Vector2d(mx / fz, my / fz);
  return true;
}

}  // namespace bruce
