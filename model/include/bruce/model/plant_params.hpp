#pragma once
// Plant parameters: everything about BRUCE's dynamics that the URDF does not say. Loaded from
// data/bruce/plant.yaml (schema: docs/plant.md). SI units throughout.
//
// Leg joints are series-elastic (docs/theory.md section 3):
//   link side:   tau_link = K (theta - q) - N q_dot
//   motor side:  J theta_ddot + D theta_dot + F_c tanh(theta_dot / v_s) + K (theta - q) = tau_m
// (F_c, the motor-side Coulomb friction with its smooth sign, is 0 unless plant.yaml sets it).
// Any elastic joint can be made rigid (tau_link = tau_m, no motor states) for comparison with
// rigid-body simulators.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace bruce::model {

enum class JointMode { Elastic, Rigid, Held, Passive };

struct JointParams {
  std::string name;  ///< URDF joint name
  JointMode mode = JointMode::Passive;
  // Elastic / rigid (actuated) joints
  double stiffness = 0;                 ///< K [N m/rad] (elastic only)
  double link_damping = 0;              ///< N [N m s/rad], viscous on the link side
  double motor_inertia = 0;             ///< J [kg m^2], reflected to the joint (elastic only)
  double motor_damping = 0;             ///< D [N m s/rad] (elastic only)
  double motor_coulomb = 0;             ///< F_c [N m], motor-side Coulomb friction (elastic only), >= 0
  double motor_coulomb_velocity = 0.5;  ///< v_s [rad/s] of its smooth sign tanh(theta_dot / v_s)
  /// Stribeck law (elastic only): the Coulomb level rises to F_s at rest,
  ///   F(w) = (F_c + (F_s - F_c) exp(-(w / v_st)^2)) tanh(w / v_s);
  /// 0 = no Stribeck term (the smooth Coulomb law above, unchanged).
  double motor_static_friction = 0;      ///< F_s [N m], >= 0
  double motor_stribeck_velocity = 0.1;  ///< v_st [rad/s]
  /// Transmission backlash (elastic only): a dead band of total width b in the spring,
  ///   tau_s = K (d - b/2) for d > b/2, K (d + b/2) for d < -b/2, 0 between (d = theta - q).
  double backlash = 0;      ///< b [rad]; 0 = none
  double torque_limit = 0;  ///< |tau_m| limit [N m]; 0 = unlimited
  // Held joints (arms: a position servo holds a pose)
  double hold_position = 0;  ///< [rad]
  double hold_kp = 0;        ///< [N m/rad]
  double hold_kd = 0;        ///< [N m s/rad]
};

struct ContactPointParams {
  std::string name;                                    ///< e.g. "r_toe"
  std::string frame;                                   ///< URDF link the point is fixed to
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< in that link's frame [m]
};

/// Compliant point contact with a z-up ground plane at height ground_height.
///   normal:   f_n = max(0, k d^e (1 + 1.5 c d_dot)), d = penetration [m] (Hunt-Crossley)
///   friction: f_t = -mu f_n v_t / sqrt(|v_t|^2 + v_s^2)  (regularised Coulomb)
struct ContactParams {
  double stiffness = 2.0e6;     ///< k [N/m^e]
  double exponent = 1.5;        ///< e [-]
  double dissipation = 2.0;     ///< c [s/m]
  double friction = 0.8;        ///< mu [-]
  double slip_velocity = 1e-4;  ///< v_s [m/s]
  double ground_height = 0.0;   ///< [m]
  bool enabled = true;
  std::array<ContactPointParams, 4> points;  ///< right toe, right heel, left toe, left heel
};

/// A mass the URDF does not carry (electronics, battery, a payload), fixed to a link: a point mass.
struct Payload {
  std::string name;                                    ///< its key under `payloads`
  std::string link;                                    ///< URDF link it is fixed to
  double mass = 0;                                     ///< [kg], > 0
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< in that link's frame [m]
};

/// The spring of an elastic joint at deflection d = theta - q: torque on the link (and minus it on
/// the motor), its slope d tau / d d and its energy. Without backlash: K d, K, K d^2 / 2.
inline double springTorque(const JointParams& j, double d) {
  if (j.backlash <= 0) return j.stiffness * d;
  const double h = 0.5 * j.backlash;
  return d > h ? j.stiffness * (d - h) : d < -h ? j.stiffness * (d + h) : 0.0;
}
inline double springSlope(const JointParams& j, double d) {
  return j.backlash <= 0 || std::fabs(d) > 0.5 * j.backlash ? j.stiffness : 0.0;
}
inline double springEnergy(const JointParams& j, double d) {
  if (j.backlash <= 0) return 0.5 * j.stiffness * d * d;
  const double t = springTorque(j, d);
  return j.stiffness > 0 ? 0.5 * t * t / j.stiffness : 0.0;
}
/// Motor-side dry friction (the Coulomb or Stribeck part; the viscous D w is separate) at motor
/// rate w, and its slope d/dw.
inline double motorDryFriction(const JointParams& j, double w) {
  if (j.motor_coulomb <= 0 && j.motor_static_friction <= 0) return 0.0;
  double level = j.motor_coulomb;
  if (j.motor_static_friction > 0) {
    const double x = w / j.motor_stribeck_velocity;
    level += (j.motor_static_friction - j.motor_coulomb) * std::exp(-x * x);
  }
  return level * std::tanh(w / j.motor_coulomb_velocity);
}
inline double motorDryFrictionSlope(const JointParams& j, double w) {
  if (j.motor_coulomb <= 0 && j.motor_static_friction <= 0) return 0.0;
  const double vs = j.motor_coulomb_velocity, th = std::tanh(w / vs);
  double level = j.motor_coulomb, dlevel = 0;
  if (j.motor_static_friction > 0) {
    const double vst = j.motor_stribeck_velocity, x = w / vst, g = std::exp(-x * x);
    level += (j.motor_static_friction - j.motor_coulomb) * g;
    dlevel = (j.motor_static_friction - j.motor_coulomb) * g * (-2.0 * x / vst);
  }
  return dlevel * th + level * (1 - th * th) / vs;
}

struct PlantParams {
  std::string source;         ///< file it was read from (for messages and outputs)
  double gravity = 9.80665;   ///< [m/s^2], along -z
  bool floating_base = true;  ///< false: the root link is welded to the world (hanging robot)
  Eigen::Vector3d fixed_base_position = Eigen::Vector3d(0, 0, 1.0);  ///< [m], fixed base only
  std::vector<JointParams> joints;     ///< one entry per URDF revolute joint named
  std::vector<std::string> actuators;  ///< actuated joints in controller torque order
  ContactParams contact;
  std::vector<Payload> payloads;  ///< point masses the URDF does not carry (none by default)
  /// Every URDF link's mass and inertia times this factor (centres of mass unchanged; payloads are
  /// not scaled): a mass error of the simulated robot as one number a campaign can scale. 1 = the URDF.
  double link_mass_scale = 1.0;

  const JointParams* find(const std::string& joint) const;
  /// Every elastic joint becomes rigid (the motor torque acts on the link directly).
  void makeRigid();
  /// Switch off all damping (link, motor, motor Coulomb friction, contact dissipation) - for
  /// energy tests.
  void removeDamping();
};

/// Load and validate a plant.yaml. Throws bruce::InputError naming the file and the key.
PlantParams loadPlantParams(const std::string& path);

/// Write in the same schema (used by identification to hand its results to every command),
/// atomically (bruce::writeFileAtomic: a failed write leaves no file).
void savePlantParams(const PlantParams& p, const std::string& path);

const char* toString(JointMode m);

}  // namespace bruce::model
