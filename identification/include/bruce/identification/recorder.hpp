#pragma once
// `bruce record`: identification logs (docs/logs.md) from the simulator through a sensor model.
//
// Sensor model (per joint, at every 1 kHz tick, seeded explicitly):
//   motor angle   raw = quantise(theta + n_theta, motor encoder step), motor rate raw = theta_dot + n_w,
//   torque        raw = tau_m + k_t n_i (current noise n_i [A], torque constant k_t [N m/A]),
//   link angle    raw = quantise(q + n_q, link encoder step), link rate raw = q_dot + n_dq,
// and the on-board low-pass new = (1 - a) old + a raw (a = 0.1, docs/robot.md) on the three motor
// columns (not on the link columns: they come from an external test-rig encoder, which BRUCE
// lacks). Noise is white and Gaussian (std::mt19937_64 seeded with `seed`).
//
// Excitation: a random-phase multisine per joint (frequencies log-spaced over [f_min, f_max],
// every joint its own phases), added to a motor-side PD (hanging: holds the initial pose;
// standing: the project's joint PD, kp 60, kd 0.6).
//
// Example:
//   RecordOptions o; o.experiment = Experiment::Hanging; o.duration = 10; o.seed = 7;
//   Recording r = record(o);     // r.csv: the log; r.truth: the plant.yaml that made it
#include "bruce/common/controller.hpp"
#include "bruce/common/data_paths.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/config.hpp"

#include <Eigen/Core>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace bruce::identification {

struct SensorOptions {
  bool noise = true;              ///< add the noises below
  bool quantise = true;           ///< encoder quantisation
  double filter_alpha = 0.1;      ///< on-board low-pass weight of the raw sample; 1 = none
  double motor_step = 4.2610e-5;  ///< [rad] at the joint: 2 pi / (2^14 counts x gear 9)
  double link_step = 4.7937e-5;   ///< [rad]: 2 pi / 2^17 (17-bit absolute test-rig encoder)
  double sigma_theta = 2e-5;      ///< [rad] motor angle noise
  double sigma_dtheta = 0.01;     ///< [rad/s] motor rate noise
  double sigma_current = 0.03;    ///< [A] current noise
  double torque_constant = 0.35;  ///< [N m/A] at the output (docs/robot.md)
  double sigma_q = 1e-5;          ///< [rad] link angle noise
  double sigma_dq = 0.005;        ///< [rad/s] link rate noise
};

/// One tick of true signals in, measured signals out (filter state kept inside).
class SensorModel {
 public:
  SensorModel(const SensorOptions& options, int joints, unsigned long seed);
  /// All vectors of size `joints`; outputs overwrite the last five.
  void measure(const Eigen::VectorXd& theta, const Eigen::VectorXd& dtheta, const Eigen::VectorXd& tau,
               const Eigen::VectorXd& q, const Eigen::VectorXd& dq, Eigen::VectorXd& m_theta,
               Eigen::VectorXd& m_dtheta, Eigen::VectorXd& m_tau, Eigen::VectorXd& m_q,
               Eigen::VectorXd& m_dq);

 private:
  SensorOptions opt_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  bool first_ = true;
  Eigen::VectorXd f_theta_, f_dtheta_, f_tau_;
  double noise(double sigma);
};

struct ExcitationOptions {
  double amplitude = 1.0;  ///< peak of each joint's multisine [N m]
  double f_min = 0.5;      ///< [Hz]
  double f_max = 80.0;     ///< [Hz]
  int components = 24;     ///< sines per joint
  double ramp = 0.2;       ///< [s] cosine fade-in
  double kp = 20.0;        ///< hold PD on the motor angle [N m/rad] (hanging)
  double kd = 0.2;         ///< [N m s/rad]
};

/// Multisine excitation on top of a motor-side PD (or on top of another controller).
/// Eigen only; no allocation in compute().
class ExcitationController final : public Controller {
 public:
  /// inner: nullptr = own PD holding the pose at reset(); else its torque plus the excitation.
  ExcitationController(const ExcitationOptions& options, unsigned long seed, Controller* inner = nullptr);
  void reset(const Observation& first) override;
  void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override;
  const char* name() const noexcept override { return "excitation"; }
  /// The excitation alone at time t (since the first reset) for actuator a.
  double excitation(int a, double t) const;
  /// Only these actuators are excited (default all).
  void setExcited(const std::vector<bool>& excited) { excited_ = excited; }

 private:
  ExcitationOptions opt_;
  unsigned long seed_;
  Controller* inner_;
  Eigen::VectorXd ref_;
  Eigen::VectorXd freq_;   ///< [rad/s]
  Eigen::MatrixXd phase_;  ///< actuators x components
  Eigen::VectorXd scale_;  ///< per actuator, so the peak is `amplitude`
  std::vector<bool> excited_;
  double t0_ = 0;
};

enum class Experiment { Hanging, Standing };

struct RecordOptions {
  Experiment experiment = Experiment::Hanging;
  std::string urdf = scenario::bundledUrdf();
  std::string plant = scenario::bundledPlant();    ///< nominal; hanging sets floating_base false
  std::string config = scenario::bundledConfig();  ///< standing: stance and PD gains
  double duration = 10.0;                          ///< recorded time [s] (after settling)
  double settle = 0.5;                             ///< [s] settling with damping 2 before recording
  unsigned long seed = 1;                          ///< sensor noise and excitation phases
  std::vector<std::string> joints;                 ///< logged joints (empty: all actuators)
  bool link_columns = true;                        ///< write q_, dq_ (external encoder)
  int digits = 9;                                  ///< significant digits of the CSV values (7: compact)
  /// The loop's integrator: the simulation's defaults but rtol 1e-6 (a log is a reference).
  model::IntegratorOptions integrator = [] {
    model::IntegratorOptions o;
    o.cvode.rtol = 1e-6;
    return o;
  }();
  SensorOptions sensor;
  ExcitationOptions excitation;    ///< `bruce record` standing: amplitude 0.8 N m
  bool excite_logged_only = true;  ///< excite only the logged joints
  /// What the standing experiment's controller sees (robot: the loop of scenario/robot_sensing.hpp;
  /// the log itself comes from `sensor` above either way).
  scenario::SensingConfig sensing;
  /// Optional change of the truth plant before simulating (tests: other stiffnesses).
  std::function<void(model::PlantParams&)> modify;
};

struct Recording {
  std::string csv;           ///< the log
  model::PlantParams truth;  ///< the plant that made it (save with savePlantParams)
  double wall_time = 0;      ///< [s]
  long ticks = 0;
  bool fell = false;        ///< standing: the fall rule of scenario/run.hpp
  double fall_time = -1.0;  ///< [s] from the log's start, the first tick the rule held; -1: none
};

/// The hanging experiment's initial pose (URDF joint order): legs slightly bent (hip pitch 0.2,
/// knee -0.4, ankle 0.2 rad), held joints at their hold position, the rest 0.
Eigen::VectorXd hangingPose(const std::vector<std::string>& joint_names, const model::PlantParams& params);

/// Run the experiment. progress(fraction) is called every 1 % (may be empty).
Recording record(const RecordOptions& options, const std::function<void(double)>& progress = {});

}  // namespace bruce::identification
