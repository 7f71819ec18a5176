#pragma once
// Contact map and force distribution of CF-CIC (docs/theory.md section 2, paper (6), (12)-(13)).
//
//   Phi_c (6 x 12) = [ I         I         I         I        ]    phi_k = contact_k - CoM
//                    [ hat(phi_1) hat(phi_2) hat(phi_3) hat(phi_4) ]
//   Phi_c f = [sum f_k ; sum phi_k x f_k]: the total force and the moment about the CoM of the
//   four point forces f_k (ground force ON the robot, like Observation::contact_force_W).
//   f_cd = Phi_c^# f_GD,  Phi_c^# = Phi_c^T (Phi_c Phi_c^T + mu^2 I)^-1
//
// The inverse goes through the eigen-decomposition of the 6 x 6 A = Phi_c Phi_c^T = Q L Q^T
// (fixed size: no allocation): Phi_c^# = Phi_c^T Q diag(1 / (l_i + mu^2)) Q^T, which is the SVD
// pseudo-inverse with Tikhonov damping sigma / (sigma^2 + mu^2) on each singular value. The
// damping mu^2 = damping^2 * l_max is relative, so it only touches directions with
// sigma < damping * sigma_max (condition above 1 / damping); below that the result is the exact
// minimum-norm solution and reproduces the demanded wrench. condition() is
// sigma_max / sigma_min of Phi_c (the square root of A's): about 27 for BRUCE standing (singular
// values 0.08, 0.15, 0.18 for the moments about y, z, x, whose lever arms are the 4-8 cm of the
// toe/heel line and the stance width, against 2.0-2.13 for the forces), so cond(A) ~ 700 and the
// default damping changes the weakest direction by (1e-3 * 27)^2 ~ 7e-4 (relative). Rank is lost
// only if all four points are collinear (or a foot's two points are the only ones used).
//
// Example:
//   ContactMap Phi; contactMap(obs.contact_pos_W, obs.com_W, Phi);
//   ContactPinv pinv; pinv.update(Phi); Vector12d f = pinv.matrix() * f_GD;
#include "bruce/common/observation.hpp"

#include <Eigen/Core>
#include <array>

namespace bruce::control {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector12d = Eigen::Matrix<double, 12, 1>;
using ContactMap = Eigen::Matrix<double, 6, 12>;
using ContactMapPinv = Eigen::Matrix<double, 12, 6>;

/// Cross-product matrix: hat(a) b = a x b.
inline Eigen::Matrix3d hat(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

/// Phi_c for contact points p_k and CoM c.
void contactMap(const std::array<Eigen::Vector3d, kNumContacts>& p, const Eigen::Vector3d& c,
                ContactMap& Phi);

/// Damped pseudo-inverse of Phi_c with its condition number; no allocation.
class ContactPinv {
 public:
  /// damping: relative Tikhonov factor (mu = damping * sigma_max). Default 1e-3.
  explicit ContactPinv(double damping = 1e-3) : damping_(damping) {}
  /// Recompute from Phi. Returns false (and a zero matrix) when Phi is zero or not finite.
  bool update(const ContactMap& Phi);
  const ContactMapPinv& matrix() const { return pinv_; }
  /// sigma_max / sigma_min of Phi_c (inf when rank deficient).
  double condition() const { return condition_; }
  /// Singular values of Phi_c, ascending.
  const Vector6d& singularValues() const { return sigma_; }
  double damping() const { return damping_; }

 private:
  double damping_;
  ContactMapPinv pinv_ = ContactMapPinv::Zero();
  Vector6d sigma_ = Vector6d::Zero();
  double condition_ = 0;
};

/// Violations of a distributed force set (the pseudo-inverse ignores both constraints).
struct ForceViolations {
  int pulling = 0;   ///< points with fz < 0 (the ground would have to pull)
  int friction = 0;  ///< points with fz >= 0 and |f_xy| > mu fz (outside the friction cone)
};
ForceViolations checkContactForces(const Vector12d& f, double mu);

}  // namespace bruce::control
