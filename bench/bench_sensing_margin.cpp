// Which part of the robot-sensing loop costs the elastic plant's controllers their margin: one
// closed-loop run per call, one factor changed at a time (docs/sensing.md, "QP and CF-CIC under
// robot sensing"). Usage (from the source folder):
//   bench_sensing_margin CONTROLLER [key=value ...]
// keys: seconds (standing after the settle, default 2), push (1: the 0.2 N s push 0.5 s in),
//   delay (actuator delay ticks), rate (motor-rate noise [rad/s]), current (current noise [A]),
//   imu (0: no IMU noise or bias), filter (driver low-pass alpha; 1 = none), dm (the controller's
//   motor damping d_m [N m s/rad]), link (rigid | deflection | observer), predict (1: the
//   estimator's one-tick prediction), ratelp (the estimator's low-pass on the CoM and base rates
//   [Hz], 0 = off), oracle (1: the controller reads the truth), seed. Prints the first fall
//   (the rule of scenario/run.hpp) or the peak CoM excursion, and the maximal tilt.
#include "bruce/control/cic.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/control/qp_balance.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/run.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

using namespace bruce;

namespace {
// Diagnosis only: hands the inner controller the estimate with some fields replaced by the truth
// (truth=joints,dm,base,contacts,com), to find the channel that costs the margin.
struct Mixer final : Controller {
  Controller* inner = nullptr;
  const model::Simulation* sim = nullptr;
  std::string what;
  Observation o;
  void reset(const Observation& f) override { inner->reset(mix(f)); }
  void compute(const Observation& e, Eigen::Ref<Eigen::VectorXd> tau) noexcept override {
    inner->compute(mix(e), tau);
  }
  const char* name() const noexcept override { return inner->name(); }
  bool needsDynamics() const noexcept override { return inner->needsDynamics(); }
  const Observation& mix(const Observation& e) {
    o = e;
    const Observation& t = sim->observation();
    const bool all = what.find("joints") != std::string::npos;
    if (all)
      o.joint_pos = t.joint_pos, o.joint_vel = t.joint_vel, o.motor_pos = t.motor_pos,
      o.motor_vel = t.motor_vel;
    if (what.find("dm") != std::string::npos)  // only the deflection rate: motor rate - link rate
      for (Eigen::Index a = 0; a < o.motor_vel.size(); ++a) {
        const int j = o.actuator_joint[a];
        o.motor_vel[a] = o.joint_vel[j] + (t.motor_vel[a] - t.joint_vel[j]);
      }
    if (what.find("base") != std::string::npos)
      o.base_pos_W = t.base_pos_W, o.base_quat_W = t.base_quat_W, o.base_R_W = t.base_R_W,
      o.base_omega_W = t.base_omega_W, o.base_vel_W = t.base_vel_W;
    if (what.find("contacts") != std::string::npos)
      o.contact_force_W = t.contact_force_W, o.zmp_W = t.zmp_W, o.zmp_valid = t.zmp_valid;
    if (what.find("com") != std::string::npos) o.com_W = t.com_W, o.com_vel_W = t.com_vel_W;
    if (what.find("u") != std::string::npos) o.u = t.u;
    return o;
  }
};
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_sensing_margin pd|qp|cic [key=value ...]\n");
    return 2;
  }
  const std::string type = argv[1];
  std::map<std::string, std::string> kv;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const auto e = a.find('=');
    if (e == std::string::npos) return 2;
    kv[a.substr(0, e)] = a.substr(e + 1);
  }
  auto num = [&](const char* k, double d) { return kv.count(k) ? std::atof(kv[k].c_str()) : d; };
  scenario::SimConfig cfg =
      scenario::loadSimConfig(kv.count("config") ? kv["config"] : "data/configs/stand_push.yaml");
  if (kv.count("restart"))
    cfg.integrator.tick_restart = kv["restart"] == "always"  ? model::TickRestart::Always
                                  : kv["restart"] == "never" ? model::TickRestart::Never
                                                             : model::TickRestart::Auto;
  if (kv.count("integrator")) scenario::setIntegrator(cfg.integrator, kv["integrator"], "", "integrator");
  model::SensingParams sensing;
  sensing.actuators.delay_ticks = static_cast<int>(num("delay", sensing.actuators.delay_ticks));
  sensing.sensors.actuator.sigma_rate = num("rate", sensing.sensors.actuator.sigma_rate);
  sensing.sensors.actuator.sigma_current = num("current", sensing.sensors.actuator.sigma_current);
  sensing.sensors.actuator.filter_alpha = num("filter", sensing.sensors.actuator.filter_alpha);
  if (num("imu", 1) == 0) {
    auto& m = sensing.sensors.imu;
    m.gyro_noise_density = m.gyro_bias_initial = m.gyro_bias_walk = 0;
    m.accel_noise_density = m.accel_bias_initial = m.accel_bias_walk = 0;
  }
  model::PlantParams pp = model::loadPlantParams(cfg.plant);
  if (cfg.rigid) pp.makeRigid();
  scenario::liftDifferentialLimits(pp, sensing.actuators);
  model::Plant plant(cfg.urdf, pp), dyn(cfg.urdf, pp);
  std::unique_ptr<Controller> inner;
  if (type == "pd") inner = std::make_unique<control::JointPd>();
  if (type == "qp") {
    control::QpBalanceOptions o;
    o.motor_damping = num("dm", o.motor_damping);
    inner = std::make_unique<control::QpBalance>(o);
  }
  if (type == "cic") {
    control::CicOptions o;
    o.motor_damping = num("dm", o.motor_damping);
    inner = std::make_unique<control::CicController>(o);
  }
  if (!inner) return 2;
  Mixer mixer;
  if (kv.count("truth")) {
    mixer.inner = inner.get();
    mixer.what = kv["truth"];
  }
  Controller& seen = kv.count("truth") ? static_cast<Controller&>(mixer) : *inner;
  estimation::EstimatorOptions eo = scenario::estimatorOptionsFor(plant, sensing.sensors);
  const std::string link = kv.count("link") ? kv["link"] : "observer";
  eo.link_angles = link == "rigid"        ? estimation::LinkAngleModel::Rigid
                   : link == "deflection" ? estimation::LinkAngleModel::Deflection
                                          : estimation::LinkAngleModel::Observer;
  eo.spring.link_random_walk = num("lrw", 1) != 0;
  eo.spring.sigma_dacc = num("dacc", eo.spring.sigma_dacc);
  eo.observer_uses_command = num("cmdin", 1) != 0;
  eo.predict_ticks = static_cast<int>(num("predict", eo.predict_ticks));
  eo.balance_rate_cutoff_hz = num("ratelp", eo.balance_rate_cutoff_hz);
  scenario::RobotSensingController loop(plant, seen, sensing, eo, static_cast<unsigned long>(num("seed", 1)),
                                        &dyn);
  // Settled under the oracle PD (as `bruce push` does), then the sensed loop takes over.
  model::Snapshot snap = scenario::settledSnapshot(plant, cfg, num("settle", 2.0));
  snap.controller_state.clear();
  model::Simulation sim(plant, cfg.integrator);
  mixer.sim = &sim;
  if (kv.count("oracle") && kv["oracle"] == "1")
    sim.setController(inner.get());
  else
    sim.setController(&loop);
  sim.restore(snap);
  const double t0 = sim.time();
  if (num("push", 0) != 0) {
    model::PushParams p = scenario::SimConfig::defaultPush();
    p.start = t0 + 0.5;
    plant.setPush(p);
    sim.restartIntegrator();
  }
  const Eigen::Vector3d c0 = sim.observation().com_W;
  double peak = 0, tilt = 0, t_fall = -1;
  const model::SimulationCounters n0 = sim.counters();
  const auto w0 = std::chrono::steady_clock::now();
  const std::string why = scenario::runUntilFall(sim, t0 + num("seconds", 2.0),
                                                 [&](const Observation& o, const Eigen::VectorXd&) {
                                                   peak = std::max(peak, (o.com_W - c0).head<2>().norm());
                                                   tilt = std::max(tilt, scenario::baseTilt(o.base_R_W));
                                                   t_fall = o.t - t0;
                                                 });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const model::SimulationCounters n1 = sim.counters();
  std::printf("%s", type.c_str());
  for (const auto& [k, v] : kv) std::printf(" %s=%s", k.c_str(), v.c_str());
  if (!why.empty())
    std::printf(": FELL at %.3f s (%s)\n", t_fall, why.c_str());
  else
    std::printf(": stood, peak CoM %.2f mm, max tilt %.4f rad, end CoM %.2f mm\n", 1e3 * peak, tilt,
                1e3 * (sim.observation().com_W - c0).head<2>().norm());
  std::printf("  loop: %.3f s wall, %ld steps, %ld RHS, %ld Jacobians, %ld error-test failures\n", wall,
              n1.steps - n0.steps, n1.rhs_evals - n0.rhs_evals, n1.jacobian_evals - n0.jacobian_evals,
              n1.error_test_failures - n0.error_test_failures);
  return 0;
}
