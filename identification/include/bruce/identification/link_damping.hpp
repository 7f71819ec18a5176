#pragma once
// Link damping N from the link-side balance of a hanging (fixed-base) log
// (docs/identification.md). For every elastic joint j the plant says
//
//   M(q) q_dd + C(q, q_d) q_d + g(q) = K (theta - q) - N q_d        (row j)
//
// so with tau_ID = the left-hand side from the model's inverse dynamics (Plant::inverseDynamics,
// Simbody), the residual K (theta - q) - tau_ID = N q_d is linear in N. The fit:
//
// - q_d, q_dd by zero-phase smoothed differentiation of the logged link angles: a 2nd-order
//   Butterworth low-pass (cutoff `cutoff_hz`) run forward and backward (4th order, no phase),
//   then the 5-point central differences (error (w h)^4 / 30 of the derivative: 1e-5 at 20 Hz).
//   The motor angle (inverse on-board filtered, like the motor-side fit) goes through the same
//   zero-phase filter, so both sides of the balance carry the same filter. The first and last
//   `trim` seconds (filter transients) are dropped.
// - Regression per joint: tau_ID - K (theta - q) = c - N q_d with K from the motor-side fit
//   (when it converged; its sigma is propagated into sigma_N), an offset c per log (encoder
//   zeros, gravity model error) and N, by iteratively reweighted least squares with the Huber
//   weight (threshold `huber` x the MAD noise level). Without a motor-side K, K_l is fitted too
//   (tau_ID = K_l (theta - q) + c - N q_d); K_l is always reported as a link-side check of K. For a
//   light link (the hanging foot: spring deflection ~ the encoder noise) the fitted K_l is
//   attenuated by the noise in the deflection (errors in variables), hence the fixed K.
// - Covariance: the larger of the white-noise one and a cluster sandwich over `block`-second
//   blocks with a lag-1 Bartlett term (the filtered residuals are coloured).
// - N is identifiable when its sigma is at most `max_relative_sigma` x the nominal N (0.002) and
//   the estimate is not negative beyond 3 sigma; otherwise the message gives sigma against the
//   value. Joints of the plant that are not in the log are taken at rest at the recorder's
//   hanging pose. Standing logs (floating base, contacts) are refused: their link-side balance
//   needs the base motion and the contact forces, which the log does not carry.
//
// Example:
//   LinkDampingOptions o; o.urdf = "data/bruce/bruce.urdf";
//   std::vector<LinkDampingEstimate> n = identifyLinkDamping(logs, nominal, o);
#include "bruce/identification/motor_log.hpp"
#include "bruce/model/plant_params.hpp"

#include <string>
#include <vector>

namespace bruce::identification {

struct LinkDampingOptions {
  std::string urdf;                  ///< robot model for the inverse dynamics (empty: not attempted)
  double cutoff_hz = 20.0;           ///< zero-phase low-pass before differentiation
  double trim = 0.25;                ///< [s] dropped at both ends of each log
  int decimate = 2;                  ///< every n-th sample into the regression (band-limited data)
  double huber = 3.0;                ///< Huber threshold [noise std]
  double block = 0.25;               ///< [s] sandwich clusters
  double max_relative_sigma = 0.25;  ///< sigma / nominal N above which N is not identifiable
  double nominal_scale = 0.002;      ///< [N m s/rad] N scale when the nominal plant has N = 0
};

struct LinkDampingEstimate {
  std::string joint;
  bool attempted = false;     ///< the regression ran
  bool identifiable = false;  ///< N determined (then `value` is written to plant.yaml)
  double value = 0;           ///< N [N m s/rad] (>= 0; a slightly negative estimate is 0)
  double raw_value = 0;       ///< the unconstrained estimate
  double sigma = 0;           ///< reported standard deviation: max of the two below
  double sigma_model = 0, sigma_robust = 0;
  double link_stiffness = 0, link_stiffness_sigma = 0;  ///< K_l fitted with N (check of K)
  bool stiffness_fixed = false;  ///< N from the balance with the motor-side K (else with K_l)
  double stiffness_used = 0;     ///< that K [N m/rad]
  double rms_rate = 0;           ///< rms of the filtered q_d [rad/s]
  double rms_id_torque = 0;      ///< rms of tau_ID minus its mean [N m]
  double rms_residual = 0;       ///< rms of the regression residual [N m]
  long samples = 0;
  std::string message;  ///< why not attempted / not identifiable
};

/// One estimate per joint of `joints` (in that order). `known_stiffness` (empty, or one per
/// joint): (K, sigma_K) from the motor-side fit, which then fixes the spring torque K (theta - q)
/// (its sigma propagated into sigma_N); K <= 0: K_l is fitted with N. Throws InputError for a
/// URDF or plant that cannot be built.
std::vector<LinkDampingEstimate> identifyLinkDamping(
    const std::vector<MotorLog>& logs, const model::PlantParams& nominal,
    const std::vector<std::string>& joints, const LinkDampingOptions& options,
    const std::vector<std::pair<double, double>>& known_stiffness = {});

/// Zero-phase low-pass: 2nd-order Butterworth (cutoff fc, sample period h) forward and backward,
/// each pass started in the steady state of its first sample.
Eigen::VectorXd zeroPhaseLowPass(const Eigen::VectorXd& x, double fc, double h);

/// 5-point central first and second differences (the two samples at each end: 3-point / copies).
void centralDifferences(const Eigen::VectorXd& x, double h, Eigen::VectorXd& d1, Eigen::VectorXd& d2);

}  // namespace bruce::identification
