#pragma once
// Joint stiffness and damping from recorded logs (`bruce identify`, docs/identification.md).
//
// Per elastic joint, an output-error fit of the motor side
//   J theta_dd + D theta_d + F_c tanh(theta_d / v_s) + K (theta - q - delta) = tau_m
// driven by the measured link angle q(t) (Hermite-interpolated with dq) and the motor torque
// tau_m(t) (zero-order hold), predicting theta and theta_dot. Multiple shooting: the fitted part
// of every log is cut into segments, each with its own initial state (theta, theta_dot); a
// continuity residual ties each segment's end to the next one's start. Parameters are scaled by
// their nominal values; K, D, J > 0 and F_c >= 0 are bounds. Residuals are normalised by the
// noise level of each channel (re-estimated after a first pass) and passed through a Huber
// function per sample (robust loss). Derivatives: the forward sensitivities of the RK4
// integrator of motor_model.hpp (rk4SampleSens).
//
// On-board filter: the motor columns are y_k = (1 - a) y_{k-1} + a x_k of the raw signal x. The
// measurement model is y = F(x_model) + F(noise); with white raw noise the exact whitened
// residual is F^-1(y) - x_model, so the fit applies F^-1 (x_k = (y_k - (1 - a) y_{k-1}) / a) to
// the measured theta, theta_dot and to tau (the input), and compares with the raw model output.
// `use_filter = false` is the ablation that takes the filtered columns as raw.
//
// Uncertainty: the Fisher information of the five joint parameters with the segment states
// marginalised (Schur complement of J^T J) goes through ceres::Covariance (DENSE_SVD); a
// parameter whose standard deviation exceeds `max_relative_sigma` of its scale, or that lies in
// the numerical null space, is reported as not identifiable.
//
// Example:
//   std::vector<MotorLog> logs{readMotorLog("data/logs/hanging_multisine.csv")};
//   IdentifyResult r = identify(logs, model::loadPlantParams("data/bruce/plant.yaml"), {});
#include "bruce/identification/link_damping.hpp"
#include "bruce/identification/motor_log.hpp"
#include "bruce/model/plant_params.hpp"

#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>
#include <vector>

namespace bruce::identification {

/// Motor-side Coulomb friction law of the fit (docs/identification.md).
enum class FrictionLaw {
  Smooth,    ///< F_c tanh(theta_d / 0.5 rad/s): smooth sign (today's law)
  Sharp,     ///< F_c tanh(theta_d / 0.02 rad/s) with 4 RK4 sub-steps a sample: a sharp sign
  Stribeck,  ///< (F_c + F_s exp(-(theta_d / v_st)^2)) tanh(theta_d / 0.02 rad/s): breakaway, sharp sign
  Auto       ///< all three fitted; the converged one with the lowest held-out information criterion kept
};

/// Spring law of the fit (docs/identification.md, "Backlash"): K (theta - q - delta), or K times the
/// deflection through a dead band of fitted total width b (transmission backlash).
enum class SpringLaw {
  Linear,    ///< K d (today's law)
  DeadBand,  ///< K phi_b(d): no torque inside |d| < b / 2 (smoothed over 0.1 mrad), b fitted
  Auto       ///< both fitted (with every friction law asked); the held-out information criterion chooses
};

struct IdentifyOptions {
  /// Multiple-shooting segment length [s]. Shorter (0.05) removes the bias that torque-from-current
  /// noise (process noise) gives long free runs, at ~3x the time (docs/identification.md).
  double segment = 0.25;
  double holdout = 0.15;  ///< fraction of each log held out at its end (NRMSE)
  int substeps = 2;       ///< RK4 steps per millisecond of sample period (at least one a sample)
  /// [s] longest gap of the link stream (q_, dq_ missing) bridged by Hermite interpolation; a
  /// longer one splits the log (docs/logs.md).
  double max_link_gap = 0.05;
  double v_s = 0.5;        ///< smooth-sign velocity of the Coulomb term [rad/s] (docs/identification.md)
  bool use_filter = true;  ///< false: ignore the on-board filter (ablation)
  FrictionLaw friction = FrictionLaw::Smooth;  ///< Sharp / Stribeck / Auto override v_s, substeps
  SpringLaw spring = SpringLaw::Linear;        ///< the spring's law (a dead band: backlash)
  /// [s] segment length of the dead-band fits (at most `segment`; 0: `segment`): inside the band the
  /// motor is held by no spring and integrates the torque noise, which long free runs do not model
  /// (docs/identification.md, "Backlash"). The held-out criterion predicts over `segment` for every law.
  double band_segment = 0.05;
  /// [s] horizon of the held-out predictions that rank the laws (0: `segment`, or with
  /// SpringLaw::Auto the shorter of `segment` and `band_segment`, the same for every law: over a
  /// longer horizon the torque noise a free motor integrates inside its band, which no model
  /// predicts, would count against the dead band).
  double prediction_segment = 0;
  double huber = 3.0;                 ///< Huber threshold in noise standard deviations; 0 = none
  double continuity_weight = 3.0;     ///< continuity residual std = channel noise std / weight
  int max_iterations = 200;           ///< per pass (a safety net: fits end by a tolerance first)
  double function_tolerance = 1e-6;   ///< Ceres: stop when the cost changes by less (relative)
  double gradient_tolerance = 1e-10;  ///< Ceres: stop when the projected gradient is below (max norm)
  double parameter_tolerance = 1e-8;  ///< Ceres: stop when the step is below this times |x|
  int threads = 2;                    ///< joints fitted in parallel (one Ceres thread each)
  bool two_pass = true;               ///< re-estimate the noise levels and solve again
  /// FrictionLaw::Auto: the sharp and Stribeck fits start from the smooth fit's solution (its
  /// parameters, segment states and noise levels: no first pass) when it converged; false (the
  /// default): each law from its own start. Off by default because it moves the sharp and Stribeck
  /// optima and with them the kept law (docs/identification.md, "Wall time").
  bool warm_start = false;
  /// FrictionLaw::Auto: choose the law by the held-out information criterion of first-pass fits
  /// (each law on the spread subset of segments of the first pass) and fit only the chosen law on
  /// the whole log (about a third of the time, `--select-on-subsample`); false (the default): every
  /// law fitted fully and the choice made on the full fits. Off by default: on mismatched rig logs
  /// it lowers the 3-sigma coverage (docs/identification.md, "Wall time").
  bool select_on_subsample = false;
  double max_relative_sigma = 0.25;  ///< sigma / scale above which a parameter is not identifiable
  /// The spring's signature per sample (JointResult::stiffness_sample_sigma) above which K, and with it
  /// every parameter of the joint, is not identifiable (docs/identification.md, "The hanging ankles");
  /// 0: no such test.
  double max_sample_sigma = 0.25;
  double friction_scale = 0.05;  ///< [N m] scale of F_c (and its starting value = 0)
  double offset_scale = 0.01;    ///< [rad] scale of delta
  /// Block bootstrap over segments (sigma_bootstrap, docs/identification.md): block length [s],
  /// replicates and the seed of its draws (recorded in report.json).
  double bootstrap_block = 1.0;
  int bootstrap_replicates = 400;
  unsigned long bootstrap_seed = 15;
  /// Input-noise spread (sigma_input, docs/identification.md "Input noise"): the measured torque
  /// and link angle are inputs of the output-error model, and their noise moves the estimate in a
  /// way the residual-based sigmas do not see (through the model's noise gain: along the K-J ridge
  /// of a joint whose spring barely deflects). A parametric bootstrap of that noise: replicates
  /// that each add one more realisation (white, levels from the log's fourth differences) and take
  /// the Gauss-Newton step of the refit; the spread of the steps is sigma_input. 0: off.
  int input_noise_replicates = 0;
  unsigned long input_noise_seed = 15;
  std::vector<std::string> joints;  ///< only these joints (empty: every joint in the logs)
  /// Link damping N from the link-side balance (link_damping.hpp); `link.urdf` empty: not attempted.
  LinkDampingOptions link;
};

struct ParamEstimate {
  std::string name;  ///< stiffness, motor_damping, motor_inertia, coulomb_friction, spring_offset
  std::string unit;
  double value = 0;
  /// Standard deviation reported: the largest of sigma_model, sigma_robust, sigma_bootstrap and
  /// sigma_input, with sigma_law added in quadrature.
  double sigma = 0;
  double sigma_model = 0;      ///< from ceres::Covariance (white residuals assumed)
  double sigma_robust = 0;     ///< sandwich over segments (coloured residuals), 0 if not computed
  double sigma_bootstrap = 0;  ///< linearised circular block bootstrap over segments, 0 if not computed
  double sigma_law = 0;        ///< spread over the friction laws by their Akaike weights (FrictionLaw::Auto)
  /// Spread of the estimate over replicates of the input noise (IdentifyOptions::
  /// input_noise_replicates), 0 if not computed.
  double sigma_input = 0;
  bool identifiable = false;
};

struct JointResult {
  std::string joint;
  bool fitted = false;
  bool converged = false;  ///< Ceres reported convergence on the final pass
  /// What ended the final solve: "function tolerance", "gradient tolerance", "parameter
  /// tolerance", "iteration limit" or "failure" (then `message` says why).
  std::string termination;
  std::string message;                  ///< why not fitted / not identifiable
  std::array<ParamEstimate, 5> params;  ///< K, D, J, F_c, delta
  Eigen::Matrix<double, 5, 5> correlation = Eigen::Matrix<double, 5, 5>::Identity();
  double condition_number = 0;  ///< of the correlation matrix (identifiable subset)
  /// The spring's signature per sample: the white-noise sigma of K times the square root of the number
  /// of measurement residuals, over K (the relative sigma one sample would give). A model error that
  /// leaves a systematic residual of one noise standard deviation in every sample can move K by about
  /// this fraction; above IdentifyOptions::max_sample_sigma K is not identifiable (0: not computed).
  double stiffness_sample_sigma = 0;
  bool covariance_ok = false;                ///< ceres::Covariance::Compute succeeded on all five
  double sigma_theta = 0, sigma_dtheta = 0;  ///< estimated raw noise std [rad, rad/s]
  /// Input noise levels estimated from the log (IdentifyOptions::input_noise_replicates > 0):
  /// raw torque [N m], link angle [rad] and rate [rad/s]; 0 when not estimated.
  double sigma_tau = 0, sigma_q = 0, sigma_dq = 0;
  double nrmse_deflection = 0;  ///< held-out NRMSE of theta - q (free-run model, filtered as logged)
  double nrmse_rate = 0;        ///< held-out NRMSE of theta_dot
  double holdout_seconds = 0;
  int iterations = 0;
  double final_cost = 0;
  int segments = 0;
  long samples = 0;
  double wall_time = 0;                 ///< [s]
  double smooth_sign_velocity = 0.5;    ///< v_s of the F_c term [rad/s] (written with F_c to plant.yaml)
  LinkDampingEstimate link_damping;     ///< N (link side)
  std::string friction_law = "smooth";  ///< the law of the kept fit
  /// Stribeck law only: breakaway excess F_s [N m] and Stribeck velocity v_st [rad/s] (nuisance
  /// parameters: marginalised in the covariance of the five; written to plant.yaml with an identifiable
  /// F_c as `motor_static_friction` F_c + F_s and `motor_stribeck_velocity` v_st).
  double stribeck_excess = 0, stribeck_velocity = 0;
  /// SpringLaw::DeadBand: the kept fit has a dead band, of total width `backlash` [rad] (a nuisance
  /// parameter like F_s: marginalised in the covariance of the five; written to plant.yaml's
  /// `backlash` with K).
  bool dead_band = false;
  double backlash = 0;
  long holdout_samples = 0;
  /// Held-out information criterion: sum over theta and theta_dot of n ln(SSE / n) + 2 k, the SSE
  /// of predictions over the segment length from the measured state (k = 5; Stribeck 7; +1 with a
  /// dead band).
  double aic = 0;
  /// Every law tried (FrictionLaw::Auto: both), in the order tried.
  struct Candidate {
    std::string law;
    bool dead_band = false;  ///< this fit's spring has a dead band, of width `backlash` [rad]
    double backlash = 0;
    bool converged = false;
    bool subsample = false;  ///< a first-pass fit (IdentifyOptions::select_on_subsample), not a full one
    double nrmse_deflection = 0, nrmse_rate = 0, aic = 0, stiffness = 0;
    std::array<double, 5> values{};      ///< K, D, J, F_c, delta of this law's fit
    std::array<bool, 5> identifiable{};  ///< of this law's fit
  };
  std::vector<Candidate> friction_candidates;
  /// The held-out free run of the kept fit, one per log (empty when a log has < 10 held-out
  /// samples): time [s], measured and model deflection theta - q [rad] and motor rate [rad/s],
  /// the model output through the on-board filter as the columns are logged.
  struct Trace {
    std::vector<double> t, deflection_measured, deflection_model, rate_measured, rate_model;
  };
  std::vector<Trace> validation;
};

struct IdentifyResult {
  std::vector<JointResult> joints;
  double wall_time = 0;
  double link_damping_wall_time = 0;  ///< [s] of wall_time spent on N (after the joint fits)
};

/// Identify every joint with link-side columns. The nominal plant gives the starting values'
/// fallback and the scales. progress(done, total, joint) after each joint (may be empty).
IdentifyResult identify(const std::vector<MotorLog>& logs, const model::PlantParams& nominal,
                        const IdentifyOptions& options = {},
                        const std::function<void(int, int, const std::string&)>& progress = {});

/// The nominal plant with every identifiable stiffness, motor damping, motor inertia, motor
/// Coulomb friction (with its smooth-sign velocity and, for the Stribeck law, its static friction and
/// Stribeck velocity), dead band (with an identifiable K) and link
/// damping replaced (converged fits only).
model::PlantParams applyResult(const model::PlantParams& nominal, const IdentifyResult& result);

}  // namespace bruce::identification
