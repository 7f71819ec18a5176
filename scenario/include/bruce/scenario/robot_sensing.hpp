#pragma once
// The closed loop as BRUCE runs it (`--sensing robot`), as one bruce::Controller that the 1 kHz
// Simulation drives like any other: it receives the simulator's truth, but only to feed the sensor
// model; the inner controller sees nothing but the state estimator's Observation; its command
// reaches the plant through the actuator model.
//
//   truth --SensorModel--> SensorPacket --StateEstimator--> Observation --inner--> command
//                                                                                    |
//   plant <-------------------------------- ActuatorModel (delay, limits, differential)
//
// A controller that needs the rigid-body dynamics (QP, PSC) gets them from a second plant, the
// controller's model, evaluated at the estimated state (the robot's computer would use its own
// model library the same way).
#include "bruce/common/controller.hpp"
#include "bruce/estimation/state_estimator.hpp"
#include "bruce/model/actuator_model.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/sensing_params.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/sensor_model.hpp"

#include <memory>

namespace bruce::scenario {

/// The estimator's options for a plant: stiffness K of each elastic actuator (for the deflection
/// correction), servo goals of the held joints, the on-board filter of the sensors.
estimation::EstimatorOptions estimatorOptionsFor(const model::Plant& plant,
                                                 const model::SensorParams& sensors = {});

/// With the hip differential modelled by the ActuatorModel, the plant's own per-joint limit on hip
/// pitch and roll becomes the two motors' combined 2 x limit (the model enforces the diamond).
void liftDifferentialLimits(model::PlantParams& params, const model::ActuatorModelParams& actuators);

/// Set `model` to the state an Observation describes (base pose and velocity, joint angles and
/// rates; motor states equal to the link's). Allocation-free.
void setStateFromObservation(model::Plant& model, const Observation& obs, Eigen::VectorXd& y_workspace);

class RobotSensingController final : public Controller {
 public:
  /// truth_plant: the simulated robot (read for its applied torques); inner: the controller;
  /// dynamics_model: required when inner.needsDynamics() (a plant of the controller's model);
  /// articulated_dynamics: evaluate that model's mass matrix, bias and J_dot u on its
  /// articulated-body model (model/articulated_dynamics.hpp: equal to Simbody's to rounding, a
  /// fraction of the cost) instead of Simbody's realisation - what a run whose configuration asks
  /// for the articulated RHS (integrator.rhs: articulated) gets.
  RobotSensingController(model::Plant& truth_plant, Controller& inner, const model::SensingParams& sensing,
                         const estimation::EstimatorOptions& estimator, unsigned long seed,
                         model::Plant* dynamics_model = nullptr, bool articulated_dynamics = false);
  /// Starts the sensors (re-seeded: every reset of a run draws the same noises), the estimator
  /// (from this packet) and the actuator model (its delay line filled with the applied torques),
  /// then resets the inner controller on the first estimate.
  void reset(const Observation& truth_first) override;
  void compute(const Observation& truth, Eigen::Ref<Eigen::VectorXd> tau) noexcept override;
  const char* name() const noexcept override { return inner_.name(); }
  bool needsDynamics() const noexcept override { return false; }
  /// A snapshot holds the whole sensed loop: the inner controller's state, the sensor model's
  /// (its filters, biases, IMU filter, chatter and random generator), the estimator's (filter
  /// states and covariances, debouncers, last readings and commands), the actuator model's delay
  /// line, the last command and the last estimate. A restore continues the saved run bit for bit,
  /// so every trial restored from one snapshot is the same run, without a restart transient.
  std::vector<double> saveState() const override;
  /// A state this class saved: all of the above. Any other list (e.g. the settling controller's
  /// state in a snapshot taken before the loop took over): handed to the inner controller, and the
  /// sensors and the estimator keep their restart from the restored truth (reset()). Throws
  /// std::invalid_argument on a state this class saved for another loop (sizes differ).
  void restoreState(const std::vector<double>& s) override;
  /// The estimator's latest Observation (what the controller saw) and its last command.
  const Observation& estimate() const { return est_obs_; }
  const Eigen::VectorXd& command() const { return cmd_; }
  const estimation::SensorPacket& packet() const { return packet_; }

 private:
  model::Plant& plant_;
  Controller& inner_;
  model::Plant* model_;
  bool articulated_dynamics_;
  SensorModel sensor_;
  unsigned long seed_;
  estimation::StateEstimator estimator_;
  model::ActuatorModel actuator_;
  estimation::SensorPacket packet_;
  Observation est_obs_, model_obs_;
  Eigen::VectorXd cmd_, applied_, y_;  ///< command, torques sent for the last tick, model state
  void fillDynamics() noexcept;
};

/// The controller a run hands to its Simulation, from the run configuration's `sensing`: the
/// inner controller itself (oracle, or no controller), or the robot-sensing loop around it (robot: the
/// models' figures from sensing.params, the noises from sensing.seed, the estimator's options from the plant,
/// and - when the inner controller needs the rigid-body dynamics - a second plant of the same URDF and
/// parameters as the controller's model, its dynamics on the articulated-body model when the run's
/// integrator.rhs is articulated). `plant` must outlive this object; build it with makePlant(cfg),
/// which lifts the hip limits the actuator model takes over.
class SensedController {
 public:
  SensedController(const SimConfig& cfg, model::Plant& plant, Controller* inner);
  SensedController(const SensingConfig& sensing, const std::string& urdf, model::Plant& plant,
                   Controller* inner, bool articulated_dynamics = false);
  ~SensedController();
  SensedController(const SensedController&) = delete;
  SensedController& operator=(const SensedController&) = delete;
  /// What Simulation::setController takes (nullptr when `inner` was).
  Controller* get() noexcept { return loop_ ? static_cast<Controller*>(loop_.get()) : inner_; }
  /// The robot-sensing loop, or nullptr under oracle sensing.
  const RobotSensingController* robot() const noexcept { return loop_.get(); }

 private:
  Controller* inner_;
  std::unique_ptr<model::Plant> model_;
  std::unique_ptr<RobotSensingController> loop_;
};

}  // namespace bruce::scenario
