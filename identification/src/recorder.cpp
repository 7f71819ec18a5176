#include "bruce/identification/recorder.hpp"

#include "bruce/common/error.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

namespace bruce::identification {

// --- Sensor model ------------------------------------------------------------------------------
SensorModel::SensorModel(const SensorOptions& options, int joints, unsigned long seed)
    : opt_(options), rng_(seed), motor_(options.actuator, joints, options.noise, options.quantise) {}

double SensorModel::noise(double sigma) { return opt_.noise ? sigma * n01_(rng_) : 0.0; }

void SensorModel::measure(const Eigen::VectorXd& theta, const Eigen::VectorXd& dtheta,
                          const Eigen::VectorXd& tau, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                          Eigen::VectorXd& m_theta, Eigen::VectorXd& m_dtheta, Eigen::VectorXd& m_tau,
                          Eigen::VectorXd& m_q, Eigen::VectorXd& m_dq) {
  const Eigen::Index n = theta.size();
  m_theta.resize(n), m_dtheta.resize(n), m_tau.resize(n), m_q.resize(n), m_dq.resize(n);
  auto quant = [&](double v, double step) {
    return opt_.quantise && step > 0 ? step * std::round(v / step) : v;
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    const int ii = static_cast<int>(i);
    motor_.measure(ii, theta[i], dtheta[i], tau[i], rng_, n01_);
    m_theta[i] = motor_.angle(ii), m_dtheta[i] = motor_.rate(ii), m_tau[i] = motor_.torque(ii);
    m_q[i] = quant(q[i] + noise(opt_.sigma_q), opt_.link_step);
    m_dq[i] = dq[i] + noise(opt_.sigma_dq);
  }
  motor_.endTick();
}

// --- Excitation --------------------------------------------------------------------------------
ExcitationController::ExcitationController(const ExcitationOptions& options, unsigned long seed,
                                           Controller* inner)
    : opt_(options), seed_(seed), inner_(inner) {}

void ExcitationController::reset(const Observation& first) {
  const Eigen::Index na = first.motor_pos.size();
  ref_ = first.motor_pos;
  t0_ = first.t;
  if (inner_) inner_->reset(first);
  const int m = std::max(1, opt_.components);
  freq_.resize(m);
  for (int k = 0; k < m; ++k) {
    const double f = m == 1
                         ? opt_.f_min
                         : opt_.f_min * std::pow(opt_.f_max / opt_.f_min, static_cast<double>(k) / (m - 1));
    freq_[k] = 2 * M_PI * f;
  }
  std::mt19937_64 rng(seed_ ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> u(0, 2 * M_PI);
  phase_.resize(na, m);
  for (Eigen::Index a = 0; a < na; ++a)
    for (int k = 0; k < m; ++k) phase_(a, k) = u(rng);
  // Normalise each joint's peak over a long sample of its signal.
  scale_ = Eigen::VectorXd::Ones(na);
  for (Eigen::Index a = 0; a < na; ++a) {
    double peak = 0;
    for (int s = 0; s < 20000; ++s) {
      const double t = s * 1e-3;
      double v = 0;
      for (int k = 0; k < m; ++k) v += std::sin(freq_[k] * t + phase_(a, k));
      peak = std::max(peak, std::abs(v));
    }
    scale_[a] = peak > 0 ? opt_.amplitude / peak : 0.0;
  }
  if (excited_.size() != static_cast<std::size_t>(na)) excited_.assign(static_cast<std::size_t>(na), true);
}

double ExcitationController::excitation(int a, double t) const {
  if (!excited_[static_cast<std::size_t>(a)]) return 0.0;
  double v = 0;
  for (Eigen::Index k = 0; k < freq_.size(); ++k) v += std::sin(freq_[k] * t + phase_(a, k));
  const double ramp = opt_.ramp > 0 && t < opt_.ramp ? 0.5 - 0.5 * std::cos(M_PI * t / opt_.ramp) : 1.0;
  return ramp * scale_[a] * v;
}

void ExcitationController::compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept {
  if (inner_)
    inner_->compute(obs, tau);
  else
    tau.noalias() = opt_.kp * (ref_ - obs.motor_pos) - opt_.kd * obs.motor_vel;
  const double t = obs.t - t0_;
  for (Eigen::Index a = 0; a < tau.size(); ++a) tau[a] += excitation(static_cast<int>(a), t);
}

// --- Recorder ----------------------------------------------------------------------------------
Eigen::VectorXd hangingPose(const std::vector<std::string>& jn, const model::PlantParams& pp) {
  const auto nj = static_cast<Eigen::Index>(jn.size());
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(nj);
  for (Eigen::Index j = 0; j < nj; ++j) {
    const std::string& n = jn[static_cast<std::size_t>(j)];
    const model::JointParams* jp = pp.find(n);
    if (jp && jp->mode == model::JointMode::Held) q0[j] = jp->hold_position;
    if (n.rfind("hip_pitch", 0) == 0) q0[j] = 0.2;
    if (n.rfind("knee_pitch", 0) == 0) q0[j] = -0.4;
    if (n.rfind("ankle_pitch", 0) == 0) q0[j] = 0.2;
  }
  return q0;
}

namespace {

// The recorded plant's parameters (the truth file): the configuration's or o.plant, on a fixed base
// with the contacts off for the hanging experiment, then o.modify.
model::PlantParams truthParams(const RecordOptions& o, const scenario::SimConfig& cfg) {
  model::PlantParams pp = o.experiment == Experiment::Standing && o.plant.empty()
                              ? cfg.plant_params
                              : model::loadPlantParams(o.plant);
  if (o.experiment == Experiment::Hanging) {
    pp.floating_base = false;
    pp.contact.enabled = false;
  }
  if (o.modify) o.modify(pp);
  return pp;
}

// The actuator indices of the logged joints (every actuator when `joints` is empty); each must be
// elastic in `pp`.
std::vector<int> loggedActuators(const model::Plant& plant, const model::PlantParams& pp,
                                 const std::vector<std::string>& joints) {
  const auto& an = plant.actuatorNames();
  std::vector<int> logged;
  if (joints.empty()) {
    for (int a = 0; a < plant.numActuators(); ++a) logged.push_back(a);
  } else {
    for (const auto& j : joints) {
      const auto it = std::find(an.begin(), an.end(), j);
      if (it == an.end())
        throw InputError("", "--joint", "'" + j + "' is not an actuated joint of the plant");
      logged.push_back(static_cast<int>(it - an.begin()));
    }
  }
  for (const int a : logged) {
    const model::JointParams* jp = pp.find(an[static_cast<std::size_t>(a)]);
    if (!jp || jp->mode != model::JointMode::Elastic)
      throw InputError(pp.source, "joints." + an[static_cast<std::size_t>(a)],
                       "logged joints must be elastic");
  }
  return logged;
}

// The log's comment lines (docs/logs.md: the experiment, the seed, the sensor model, the
// excitation) and its column header.
void writeLogHeader(std::ostream& csv, const RecordOptions& o, const SensorModel& sensor,
                    const ExcitationOptions& eo, const std::vector<int>& logged,
                    const std::vector<std::string>& an) {
  const model::ActuatorSensorParams& A = o.sensor.actuator;
  csv << "# bruce-log: 1\n# experiment: " << (o.experiment == Experiment::Hanging ? "hanging" : "standing")
      << "\n# seed: " << o.seed << "\n# onboard_filter: " << A.filter_alpha << "\n# sensor: noise "
      << (o.sensor.noise ? "on" : "off") << ", quantise " << (o.sensor.quantise ? "on" : "off")
      << ", motor_step " << sensor.motorStep() << " rad (" << A.encoder_bits << "-bit encoder, gear "
      << A.gear_ratio << "), link_step " << o.sensor.link_step << " rad, sigma_dtheta " << A.sigma_rate
      << " rad/s, sigma_current " << A.sigma_current << " A, torque_constant " << A.torque_constant
      << " N m/A, sigma_q " << o.sensor.sigma_q << " rad, sigma_dq " << o.sensor.sigma_dq << " rad/s\n"
      << (o.sensing.robot() ? "# sensing: robot, seed " + std::to_string(o.sensing.seed) + "\n"
                            : std::string())
      << "# excitation: multisine amplitude " << eo.amplitude << " N m, " << eo.f_min << "-" << eo.f_max
      << " Hz, " << eo.components << " components\n";
  csv << "time[s]";
  for (const int a : logged) {
    const std::string& n = an[static_cast<std::size_t>(a)];
    csv << ",theta_" << n << "[rad],dtheta_" << n << "[rad/s],tau_" << n << "[N m]";
    if (o.link_columns) csv << ",q_" << n << "[rad],dq_" << n << "[rad/s]";
  }
  csv << "\n";
}

}  // namespace

Recording record(const RecordOptions& o, const std::function<void(double)>& progress) {
  if (o.digits < 4 || o.digits > 17) throw InputError("", "digits", "must be in [4, 17]");
  const auto w0 = std::chrono::steady_clock::now();
  Recording rec;
  scenario::SimConfig cfg;
  if (o.experiment == Experiment::Standing) cfg = scenario::loadSimConfig(o.config);
  model::PlantParams pp = truthParams(o, cfg);
  rec.truth = pp;
  if (o.sensing.robot()) {
    if (o.experiment != Experiment::Standing)
      throw InputError("", "--sensing",
                       "robot sensing needs the standing experiment (the state estimator "
                       "assumes a floating base on the ground)");
    // The actuator model enforces the hip differential (the truth file keeps the plant's limits).
    scenario::liftDifferentialLimits(pp, model::loadSensingParams(o.sensing.params).actuators);
  }
  model::Plant plant(o.experiment == Experiment::Standing && o.urdf.empty() ? cfg.urdf : o.urdf, pp);
  const auto& an = plant.actuatorNames();
  const std::vector<int> logged = loggedActuators(plant, pp, o.joints);
  if (o.experiment == Experiment::Standing) {
    cfg.push.enabled = false;
    scenario::placeStanding(plant, cfg);
  } else {
    const Eigen::VectorXd q0 = hangingPose(plant.jointNames(), pp);
    plant.setTime(0.0);
    plant.setPose(q0, pp.fixed_base_position, Eigen::Vector3d::Zero());
  }
  model::Simulation sim(plant, o.integrator, 1e-3);
  std::unique_ptr<control::JointPd> pd;
  ExcitationOptions eo = o.excitation;
  if (o.experiment == Experiment::Standing) pd = std::make_unique<control::JointPd>(cfg.controller.pd);
  // Settle under the plain holding law first (no excitation), then excite.
  ExcitationOptions hold = eo;
  hold.amplitude = 0;
  ExcitationController settle_ctl(hold, o.seed, pd.get());
  sim.setController(&settle_ctl);
  sim.start();
  if (o.settle > 0) sim.settle(o.settle, 2.0);
  ExcitationController ctl(eo, o.seed, pd.get());
  if (o.excite_logged_only) {
    std::vector<bool> ex(static_cast<std::size_t>(plant.numActuators()), false);
    for (const int a : logged) ex[static_cast<std::size_t>(a)] = true;
    ctl.setExcited(ex);
  }
  // Keep the settled PD reference: reset the new controller on the settled observation, then
  // give it the original hold reference by construction (the pose at the end of settling).
  scenario::SensedController sensed(
      o.sensing, o.experiment == Experiment::Standing && o.urdf.empty() ? cfg.urdf : o.urdf, plant, &ctl);
  sim.setController(sensed.get());
  sim.restartIntegrator();
  sensed.get()->reset(sim.observation());

  const int nl = static_cast<int>(logged.size());
  SensorModel sensor(o.sensor, nl, o.seed);
  std::ostringstream csv;
  writeLogHeader(csv, o, sensor, eo, logged, an);
  Eigen::VectorXd th(nl), w(nl), tq(nl), q(nl), dq(nl), mth, mw, mt, mq, mdq;
  Observation prev = sim.observation();
  const double t_start = prev.t;
  char buf[64];
  int last_pct = -1;
  // The fall rule of every run (scenario/run.hpp), from the CoM height when recording starts.
  const bool standing = o.experiment == Experiment::Standing;
  const double com_z_start = sim.observation().com_W.z();
  auto row = [&](const Observation& ob, const Eigen::VectorXd& tau) {
    for (int i = 0; i < nl; ++i) {
      const int a = logged[static_cast<std::size_t>(i)];
      th[i] = ob.motor_pos[a];
      w[i] = ob.motor_vel[a];
      tq[i] = tau[a];
      const int j = ob.actuator_joint[a];
      q[i] = ob.joint_pos[j];
      dq[i] = ob.joint_vel[j];
    }
    sensor.measure(th, w, tq, q, dq, mth, mw, mt, mq, mdq);
    std::snprintf(buf, sizeof buf, "%.6f", ob.t - t_start);
    csv << buf;
    for (int i = 0; i < nl; ++i) {
      std::snprintf(buf, sizeof buf, ",%.*g,%.*g,%.*g", o.digits, mth[i], o.digits, mw[i], o.digits, mt[i]);
      csv << buf;
      if (o.link_columns) {
        std::snprintf(buf, sizeof buf, ",%.*g,%.*g", o.digits, mq[i], o.digits, mdq[i]);
        csv << buf;
      }
    }
    csv << "\n";
    if (standing && !rec.fell && scenario::hasFallen(ob, com_z_start)) {
      rec.fell = true;
      rec.fall_time = ob.t - t_start;
    }
  };
  // The callback sees the state at t_{k+1} and the torque held over [t_k, t_{k+1}): a row pairs
  // the state at t_k with the torque applied from t_k on.
  sim.runUntil(t_start + o.duration + 0.5e-3, [&](const Observation& ob, const Eigen::VectorXd& tau) {
    row(prev, tau);
    prev = ob;
    ++rec.ticks;
    if (progress) {
      const int pct = static_cast<int>(100.0 * (ob.t - t_start) / o.duration);
      if (pct != last_pct) progress(std::min(1.0, pct / 100.0)), last_pct = pct;
    }
  });
  rec.csv = csv.str();
  rec.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  return rec;
}

}  // namespace bruce::identification
