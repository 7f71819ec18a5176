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
#include "bruce/model/sensor_model.hpp"

#include <memory>

namespace bruce::model {

/// The estimator's options for a plant: stiffness K of each elastic actuator (for the deflection
/// correction), servo goals of the held joints, the on-board filter of the sensors.
estimation::EstimatorOptions estimatorOptionsFor(const Plant& plant, const SensorParams& sensors = {});

/// With the hip differential modelled by the ActuatorModel, the plant's own per-joint limit on hip
/// pitch and roll becomes the two motors' combined 2 x limit (the model enforces the diamond).
void liftDifferentialLimits(PlantParams& params, const ActuatorModelParams& actuators);

/// Set `model` to the state an Observation describes (base pose and velocity, joint angles and
/// rates; motor states equal to the link's). Allocation-free.
void setStateFromObservation(Plant& model, const Observation& obs, Eigen::VectorXd& y_workspace);

class RobotSensingController final : public Controller {
 public:
  /// truth_plant: the simulated robot (read for its applied torques); inner: the controller;
  /// dynamics_model: required when inner.needsDynamics() (a plant of the controller's model).
  RobotSensingController(Plant& truth_plant, Controller& inner, const SensingParams& sensing,
                         const estimation::EstimatorOptions& estimator, unsigned long seed,
                         Plant* dynamics_model = nullptr);
  void reset(const Observation& truth_first) override;
  void compute(const Observation& truth, Eigen::Ref<Eigen::VectorXd> tau) noexcept override;
  const char* name() const noexcept override { return inner_.name(); }
  bool needsDynamics() const noexcept override { return false; }
  /// The estimator's latest Observation (what the controller saw) and its last command.
  const Observation& estimate() const { return est_obs_; }
  const Eigen::VectorXd& command() const { return cmd_; }
  const estimation::SensorPacket& packet() const { return packet_; }

 private:
  Plant& plant_;
  Controller& inner_;
  Plant* model_;
  SensorModel sensor_;
  estimation::StateEstimator estimator_;
  ActuatorModel actuator_;
  estimation::SensorPacket packet_;
  Observation est_obs_, model_obs_;
  Eigen::VectorXd cmd_, y_;
  void fillDynamics() noexcept;
};

}  // namespace bruce::model
