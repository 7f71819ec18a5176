#include "bruce/scenario/robot_sensing.hpp"

#include "bruce/common/state_buffer.hpp"
#include "bruce/model/articulated_dynamics.hpp"
#include "bruce/model/plant_tree.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace bruce::scenario {

using namespace bruce::model;

estimation::EstimatorOptions estimatorOptionsFor(const Plant& plant, const SensorParams& sensors) {
  estimation::EstimatorOptions o;
  o.dt = sensors.dt;
  o.onboard_filter_alpha = sensors.actuator.filter_alpha < 1 ? sensors.actuator.filter_alpha : 0.0;
  const PlantParams& pp = plant.params();
  for (int a = 0; a < estimation::kNumLegActuators && a < plant.numActuators(); ++a) {
    const JointParams* j = pp.find(plant.actuatorNames()[static_cast<std::size_t>(a)]);
    const bool elastic = j && j->mode == JointMode::Elastic;
    o.stiffness[static_cast<std::size_t>(a)] = elastic ? j->stiffness : 0.0;
    o.motor_inertia[static_cast<std::size_t>(a)] = elastic ? j->motor_inertia : 0.0;
    o.motor_damping[static_cast<std::size_t>(a)] = elastic ? j->motor_damping : 0.0;
  }
  o.fixed_joint_pos.assign(static_cast<std::size_t>(plant.numJoints()), 0.0);
  for (int i = 0; i < plant.numJoints(); ++i) {
    const JointParams* j = pp.find(plant.jointNames()[static_cast<std::size_t>(i)]);
    if (j && j->mode == JointMode::Held) o.fixed_joint_pos[static_cast<std::size_t>(i)] = j->hold_position;
  }
  o.kf.ground_height = pp.contact.ground_height;
  const double step = 2.0 * 3.14159265358979323846 / std::ldexp(1.0, sensors.actuator.encoder_bits) /
                      sensors.actuator.gear_ratio;
  o.spring.sigma_theta = step / std::sqrt(12.0);
  o.spring.sigma_omega = std::max(sensors.actuator.sigma_rate, 1e-4);
  o.spring.sigma_torque = std::max(sensors.actuator.torque_constant * sensors.actuator.sigma_current, 0.005);
  return o;
}

void liftDifferentialLimits(PlantParams& params, const ActuatorModelParams& actuators) {
  if (!actuators.hip_differential) return;
  for (JointParams& j : params.joints)
    if (j.name.rfind("hip_pitch_", 0) == 0 || j.name.rfind("hip_roll_", 0) == 0)
      j.torque_limit = 2.0 * actuators.current_limit * actuators.torque_constant;
}

void setStateFromObservation(Plant& model, const Observation& o, Eigen::VectorXd& y) {
  const int nq = model.nq(), nu = model.nu();
  if (y.size() != model.stateSize()) y = model.state();
  // Free mobilizer with body-fixed x-y-z Euler angles: q = [rx, ry, rz, p], R = Rx Ry Rz;
  // u = [omega_W, v_W]. The base's q are the six not taken by joints, in order.
  int base_q[6], nb = 0;
  for (int i = 0; i < nq && nb < 6; ++i) {
    bool joint = false;
    for (int j = 0; j < model.numJoints() && !joint; ++j) joint = model.jointQIndex(j) == i;
    if (!joint) base_q[nb++] = i;
  }
  const Eigen::Vector3d e = o.base_R_W.eulerAngles(0, 1, 2);
  for (int i = 0; i < 3; ++i) y[base_q[i]] = e[i], y[base_q[3 + i]] = o.base_pos_W[i];
  for (int j = 0; j < model.numJoints(); ++j) y[model.jointQIndex(j)] = o.joint_pos[j];
  for (int i = 0; i < nu; ++i) y[nq + i] = o.u[i];
  for (int a = 0; a < model.numActuators() && 2 * a + 1 < model.nz(); ++a) {
    const int j = o.actuator_joint[a];
    y[nq + nu + 2 * a] = o.joint_pos[j];
    y[nq + nu + 2 * a + 1] = o.joint_vel[j];
  }
  model.setState(y);
}

RobotSensingController::RobotSensingController(Plant& truth_plant, Controller& inner,
                                               const SensingParams& sensing,
                                               const estimation::EstimatorOptions& estimator,
                                               unsigned long seed, Plant* dynamics_model,
                                               bool articulated_dynamics)
    : plant_(truth_plant),
      inner_(inner),
      model_(dynamics_model),
      articulated_dynamics_(articulated_dynamics),
      sensor_(sensing.sensors, seed),
      seed_(seed),
      estimator_(describeTree(truth_plant), estimator),
      actuator_(sensing.actuators, truth_plant.actuatorNames()) {
  if (inner.needsDynamics() && !model_)
    throw std::invalid_argument("robot sensing: controller '" + std::string(inner.name()) +
                                "' needs the dynamics: give it a model plant");
  est_obs_ = estimator_.makeObservation();
  if (model_) {
    model_obs_ = model_->makeObservation();
    y_ = model_->state();
  }
  cmd_ = applied_ = Eigen::VectorXd::Zero(truth_plant.numActuators());
}

void RobotSensingController::fillDynamics() noexcept {
  if (!model_) return;
  setStateFromObservation(*model_, est_obs_, y_);
  if (articulated_dynamics_)
    observeDynamicsArticulated(*model_, model_obs_);
  else
    model_->observeDynamics(model_obs_);
  est_obs_.mass_matrix = model_obs_.mass_matrix;
  est_obs_.bias = model_obs_.bias;
  est_obs_.contact_bias_acc_W = model_obs_.contact_bias_acc_W;
  est_obs_.has_dynamics = true;
}

void RobotSensingController::reset(const Observation& truth) {
  sensor_ = SensorModel(sensor_.params(), seed_);
  sensor_.measure(truth, plant_.motorTorques(), packet_);
  estimator_.reset(packet_, truth.base_pos_W.head<2>());
  estimator_.step(packet_, est_obs_);
  if (inner_.needsDynamics()) fillDynamics();
  inner_.reset(est_obs_);
  actuator_.reset(plant_.motorTorques());
  applied_ = plant_.motorTorques();  // what was sent before the loop took over
}

namespace {

// Marks a state that RobotSensingController::saveState wrote (a controller's own state does not
// start with this value), then a layout version.
constexpr double kLoopStateTag = -0x1.b5e7c0ffeep+900;
constexpr double kLoopStateVersion = 1;

// The fields of an Observation that the estimator and fillDynamics write (the layout fields,
// mass and actuator indices, are fixed by makeObservation).
void putObservation(StateWriter& w, const Observation& o) {
  w.put(o.t);
  w.put(o.base_pos_W);
  w.put(o.base_quat_W.coeffs());
  w.put(o.base_R_W);
  w.put(o.base_omega_W);
  w.put(o.base_vel_W);
  w.put(o.com_W);
  w.put(o.com_vel_W);
  w.put(o.joint_pos);
  w.put(o.joint_vel);
  w.put(o.motor_pos);
  w.put(o.motor_vel);
  w.put(o.u);
  w.put(o.contact_pos_W);
  w.put(o.contact_vel_W);
  w.put(o.contact_force_W);
  w.put(o.contact_jacobian);
  w.put(o.has_dynamics);
  w.put(o.mass_matrix);
  w.put(o.bias);
  w.put(o.contact_bias_acc_W);
  w.put(o.zmp_W);
  w.put(o.zmp_valid);
  w.put(o.normal_force_total);
}

bool getObservation(StateReader& r, Observation& o) {
  return r.get(o.t) && r.get(o.base_pos_W) && r.get(o.base_quat_W.coeffs()) && r.get(o.base_R_W) &&
         r.get(o.base_omega_W) && r.get(o.base_vel_W) && r.get(o.com_W) && r.get(o.com_vel_W) &&
         r.get(o.joint_pos) && r.get(o.joint_vel) && r.get(o.motor_pos) && r.get(o.motor_vel) && r.get(o.u) &&
         r.get(o.contact_pos_W) && r.get(o.contact_vel_W) && r.get(o.contact_force_W) &&
         r.get(o.contact_jacobian) && r.get(o.has_dynamics) && r.get(o.mass_matrix) && r.get(o.bias) &&
         r.get(o.contact_bias_acc_W) && r.get(o.zmp_W) && r.get(o.zmp_valid) && r.get(o.normal_force_total);
}

}  // namespace

// Layout: tag, version, n, the inner controller's n values, the sensor model, the estimator, the
// actuator model, the last command and the torques sent, the last estimate, and the total size.
std::vector<double> RobotSensingController::saveState() const {
  std::vector<double> s;
  StateWriter w(s);
  w.put(kLoopStateTag);
  w.put(kLoopStateVersion);
  const std::vector<double> inner = inner_.saveState();
  w.put(static_cast<double>(inner.size()));
  s.insert(s.end(), inner.begin(), inner.end());
  sensor_.saveState(w);
  estimator_.saveState(w);
  actuator_.saveState(w);
  w.put(cmd_);
  w.put(applied_);
  putObservation(w, est_obs_);
  w.put(static_cast<double>(s.size() + 1));
  return s;
}

void RobotSensingController::restoreState(const std::vector<double>& s) {
  if (s.size() < 3 || !(s[0] == kLoopStateTag)) {
    inner_.restoreState(s);
    return;
  }
  const auto bad = [](const char* what) {
    return std::invalid_argument(std::string("robot sensing: snapshot state does not fit this loop (") +
                                 what + ")");
  };
  if (s[1] != kLoopStateVersion) throw bad("layout version");
  if (s.back() != static_cast<double>(s.size())) throw bad("size");
  const double n_inner = s[2];
  if (!(n_inner >= 0) || n_inner > static_cast<double>(s.size() - 3)) throw bad("inner controller");
  const auto ni = static_cast<std::size_t>(n_inner);
  StateReader r(s.data() + 3 + ni, s.data() + s.size() - 1);
  if (!sensor_.restoreState(r)) throw bad("sensor model");
  if (!estimator_.restoreState(r)) throw bad("estimator");
  if (!actuator_.restoreState(r)) throw bad("actuator model");
  if (!r.get(cmd_) || !r.get(applied_) || !getObservation(r, est_obs_)) throw bad("estimate");
  if (r.remaining() != 0) throw bad("size");
  inner_.restoreState(std::vector<double>(s.begin() + 3, s.begin() + 3 + static_cast<std::ptrdiff_t>(ni)));
}

void RobotSensingController::compute(const Observation& truth, Eigen::Ref<Eigen::VectorXd> tau) noexcept {
  sensor_.measure(truth, plant_.motorTorques(), packet_);
  estimator_.commandAhead(actuator_.ahead());
  estimator_.commandApplied(applied_);
  estimator_.step(packet_, est_obs_);
  if (inner_.needsDynamics()) fillDynamics();
  inner_.compute(est_obs_, cmd_);
  actuator_.apply(cmd_, tau);
  applied_ = tau;
}

SensedController::SensedController(const SimConfig& cfg, Plant& plant, Controller* inner)
    : SensedController(cfg.sensing, cfg.urdf, plant, inner, cfg.integrator.articulated_rhs) {}

SensedController::SensedController(const SensingConfig& cfg, const std::string& urdf, Plant& plant,
                                   Controller* inner, bool articulated_dynamics)
    : inner_(inner) {
  if (!cfg.robot() || !inner) return;
  const SensingParams sensing = loadSensingParams(cfg.params);
  if (inner->needsDynamics()) model_ = std::make_unique<Plant>(urdf, plant.params());
  loop_ = std::make_unique<RobotSensingController>(plant, *inner, sensing,
                                                   estimatorOptionsFor(plant, sensing.sensors), cfg.seed,
                                                   model_.get(), articulated_dynamics);
}

SensedController::~SensedController() = default;

}  // namespace bruce::scenario
