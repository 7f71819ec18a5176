#pragma once
// Centroidal quantities of the linear inverted pendulum (docs/theory.md section 1), Eigen only.
//
//   b   = sqrt(z_vc / g)                      LIPM time constant [s]
//   p   = c + b c_dot                         divergent component of motion (DCM) (1)
//   p_dot = -(1/b) c + (1/b) p + (b/m) F      with m c_ddot = F (gravity included); the paper's
//                                             (3) writes -(1/b) c_dot: a slip, corrected here
//   zmp = c_xy - b^2 c_ddot_xy                flat ground, no angular-momentum rate
//   c_d = p_d - b c_dot                       (10), with the MEASURED c_dot, so
//   c_E = c_d - c = p_d - p                   the CoM error is the DCM error (kept on purpose:
//                                             Kp then acts with an effective damping Kp b)
// Example:
//   const double b = lipmTimeConstant(0.365, 9.80665);
//   const Eigen::Vector3d p_d = standingDcmReference(obs.contact_pos_W, 0.365);
//   const ComError e = comError(p_d, obs.com_W, obs.com_vel_W, b);
#include "bruce/common/observation.hpp"

#include <Eigen/Core>
#include <array>

namespace bruce::control {

/// b = sqrt(z_vc / g) [s]; z_vc the CoM height above the sole plane [m], g [m/s^2].
double lipmTimeConstant(double z_vc, double g);

/// DCM p = c + b c_dot [m].
inline Eigen::Vector3d dcm(const Eigen::Vector3d& c, const Eigen::Vector3d& c_dot, double b) {
  return c + b * c_dot;
}

/// DCM rate p_dot = -(1/b) c + (1/b) p + (b/m) F [m/s], F = m c_ddot the total force on the
/// robot, gravity included [N] (corrected (3)).
inline Eigen::Vector3d dcmRate(const Eigen::Vector3d& c, const Eigen::Vector3d& p, const Eigen::Vector3d& F,
                               double m, double b) {
  return (p - c) / b + (b / m) * F;
}

/// LIPM ZMP on flat ground: c_xy - b^2 c_ddot_xy [m].
inline Eigen::Vector2d lipmZmp(const Eigen::Vector3d& c, const Eigen::Vector3d& c_ddot, double b) {
  return c.head<2>() - b * b * c_ddot.head<2>();
}

/// Centre of the support polygon: the mean of the four contact points [m] (their z included:
/// the sole plane height).
Eigen::Vector3d supportCentre(const std::array<Eigen::Vector3d, kNumContacts>& contact_pos_W);

/// Standing reference: the desired DCM above the support centre, z_vc above the sole plane.
/// At rest p_d = c_d, so this is also the desired CoM.
Eigen::Vector3d standingDcmReference(const std::array<Eigen::Vector3d, kNumContacts>& contact_pos_W,
                                     double z_vc);

/// The CoM errors of CF-CIC.
struct ComError {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();        ///< measured DCM [m]
  Eigen::Vector3d c_d = Eigen::Vector3d::Zero();      ///< desired CoM from (10) [m]
  Eigen::Vector3d c_E = Eigen::Vector3d::Zero();      ///< c_d - c = p_d - p [m]
  Eigen::Vector3d c_E_dot = Eigen::Vector3d::Zero();  ///< error rate [m/s], see comError()
};

/// c_d = p_d - b c_dot (measured c_dot), c_E = c_d - c, and c_E_dot = p_d_dot - c_dot with the
/// reference at rest (p_d_dot = 0): the exact derivative of c_d also holds -b c_ddot, which
/// needs an acceleration the robot does not measure; with the paper's Kd (1-5 N s/m) that term
/// would change the force by under 0.25 N per m/s^2 and is dropped.
ComError comError(const Eigen::Vector3d& p_d, const Eigen::Vector3d& c, const Eigen::Vector3d& c_dot,
                  double b);

}  // namespace bruce::control
