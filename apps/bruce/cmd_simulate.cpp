// bruce simulate: one run of a configuration (default: standing under the joint PD, pushed).
#include "bruce/common/error.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/controllers.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/run.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "run_folder.hpp"
#include "sim_options.hpp"
#include "states_file.hpp"
#include "svg_plot.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

namespace bruce::app {

namespace {

struct SimulateArgs {
  SimOptions sim;
  std::string out;
  double duration = 0;
  bool rigid = false;
  bool no_push = false;
  std::string controller;
};

// The command's overrides of the configuration (--rigid, --no-push, --duration, --controller);
// the duration must outlast the settling and the push.
void applySimulateArgs(const SimulateArgs& a, scenario::SimConfig& cfg) {
  if (a.rigid) cfg.rigid = true;
  if (a.no_push) cfg.push.enabled = false;
  if (a.duration > 0) {
    // The same relation the config's simulation.duration obeys: the run outlasts the settling and
    // (when enabled) the last push.
    cfg.duration = a.duration;
    const model::PushParams& p = cfg.push;
    const double need = cfg.settle + (p.enabled ? p.start + (p.count - 1) * p.interval + p.duration : 0.0);
    if (!(cfg.duration > need))
      throw InputError("", "--duration",
                       fmt::format("must be longer than the settling{} ({:g} s from {}), got {:g} s",
                                   p.enabled ? " and the push" : "", need, a.sim.config, cfg.duration));
  }
  if (!a.controller.empty()) cfg.controller.type = a.controller;
}

// trajectory.csv's header: the base, the CoM, the ZMP, the contact forces, the energy, then the
// joint angles, motor angles and torques by name.
void trajectoryHeader(std::ostream& csv, const model::Plant& plant) {
  const auto& jn = plant.jointNames();
  const auto& an = plant.actuatorNames();
  csv << "t[s],base_x[m],base_y[m],base_z[m],tilt[rad],com_x[m],com_y[m],com_z[m],com_vx[m/s],"
         "com_vy[m/s],com_vz[m/s],zmp_x[m],zmp_y[m],zmp_valid[-],fz_r_toe[N],fz_r_heel[N],"
         "fz_l_toe[N],fz_l_heel[N],energy[J]";
  for (const auto& n : jn) csv << ",q_" << n << "[rad]";
  for (const auto& n : an) csv << ",theta_" << n << "[rad]";
  for (const auto& n : an) csv << ",tau_" << n << "[N m]";
  csv << "\n";
}

// One row of trajectory.csv at the tick `o` (`tau` the torques held over it).
void trajectoryRow(std::ostream& csv, const Observation& o, double tilt, model::Plant& plant,
                   const Eigen::VectorXd& tau) {
  csv << o.t << ',' << o.base_pos_W.x() << ',' << o.base_pos_W.y() << ',' << o.base_pos_W.z() << ',' << tilt
      << ',' << o.com_W.x() << ',' << o.com_W.y() << ',' << o.com_W.z() << ',' << o.com_vel_W.x() << ','
      << o.com_vel_W.y() << ',' << o.com_vel_W.z() << ',' << (o.zmp_valid ? o.zmp_W.x() : std::nan("")) << ','
      << (o.zmp_valid ? o.zmp_W.y() : std::nan("")) << ',' << (o.zmp_valid ? 1 : 0);
  for (const auto& f : o.contact_force_W) csv << ',' << f.z();
  csv << ',' << plant.totalEnergy();
  for (Eigen::Index i = 0; i < o.joint_pos.size(); ++i) csv << ',' << o.joint_pos[i];
  for (Eigen::Index i = 0; i < o.motor_pos.size(); ++i) csv << ',' << o.motor_pos[i];
  for (Eigen::Index i = 0; i < tau.size(); ++i) csv << ',' << tau[i];
  csv << "\n";
}

// summary.json's inputs beyond summaryHead's: the model, the integrator, the timing, the
// controller, the push.
nlohmann::json simulateInputs(const scenario::SimConfig& cfg, double t_push) {
  return {{"urdf", cfg.urdf},
          {"urdf_fingerprint", fileFingerprint(cfg.urdf)},
          {"rigid", cfg.rigid},
          {"integrator", model::toString(cfg.integrator.type)},
          {"rtol", cfg.integrator.cvode.rtol},
          {"atol", cfg.integrator.cvode.atol},
          {"jacobian", cfg.integrator.cvode.use_system_jacobian ? "analytic" : "difference"},
          {"duration", cfg.duration},
          {"settle", cfg.settle},
          {"settle_damping", cfg.settle_damping},
          {"control_dt", cfg.control_dt},
          {"com_height", cfg.com_height},
          {"controller",
           {{"type", cfg.controller.type}, {"kp", cfg.controller.pd.kp}, {"kd", cfg.controller.pd.kd}}},
          {"push",
           {{"enabled", cfg.push.enabled},
            {"link", cfg.push.link},
            {"point", {cfg.push.point.x(), cfg.push.point.y(), cfg.push.point.z()}},
            {"force", {cfg.push.force_W.x(), cfg.push.force_W.y(), cfg.push.force_W.z()}},
            {"start_time", t_push},
            {"duration", cfg.push.duration},
            {"shape", cfg.push.shape == model::PushParams::Shape::Rectangular ? "rectangular" : "half_sine"},
            {"impulse", cfg.push.enabled ? cfg.push.force_W.norm() * cfg.push.duration : 0.0}}}};
}

// figure.svg: the CoM and the ZMP displacements from the settled stance, the pushes marked.
Figure simulateFigure(const scenario::SimConfig& cfg, double t_push, const Series& com_dx,
                      const Series& com_dy, const Series& zmp_x, const Series& zmp_y) {
  Figure fig;
  fig.title = std::string("bruce simulate: ") + (cfg.controller.type) + ", " +
              model::toString(cfg.integrator.type) +
              (cfg.push.enabled ? ", push at t = " + fmt::format("{:g}", t_push) + " s" : "");
  fig.x_label = "t [s]";
  if (cfg.push.enabled)
    for (int k = 0; k < cfg.push.count; ++k) fig.markers.push_back({t_push + k * cfg.push.interval, "push"});
  fig.panels.push_back({"CoM displacement from the settled stance", "[mm]", {com_dx, com_dy}});
  fig.panels.push_back({"ZMP displacement from the settled stance", "[mm]", {zmp_x, zmp_y}});
  return fig;
}

int runSimulate(const SimulateArgs& a) {
  scenario::SimConfig cfg = loadSimConfig(a.sim);
  applySimulateArgs(a, cfg);

  auto plant = scenario::makePlant(cfg);
  scenario::placeStanding(*plant, cfg);
  model::Simulation sim(*plant, cfg.integrator, cfg.control_dt);
  std::unique_ptr<Controller> controller;
  if (cfg.controller.type != "none") controller = scenario::makeController(cfg.controller.type, cfg);
  scenario::SensedController sensed(cfg, *plant, controller.get());
  sim.setController(sensed.get());
  sim.start();
  const auto ws = std::chrono::steady_clock::now();
  if (cfg.settle > 0) sim.settle(cfg.settle, cfg.settle_damping);
  const double settle_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - ws).count();

  const Observation o0 = sim.observation();  // after settling (a copy: the reference moves)
  StateLog states(*plant, cfg.plant);        // states.csv: every tick, for `bruce view`
  const double com_z0 = o0.com_W.z();
  std::ostringstream csv;
  csv.precision(10);
  trajectoryHeader(csv, *plant);

  const double t_push = plant->push().start;
  bool fell = false;
  double fell_time = -1;
  double peak_dev = 0, peak_dev_x = 0, peak_time = -1;
  Eigen::Vector3d com_at_push = o0.com_W;
  bool have_push_ref = false;
  double max_tilt = 0;
  double drift_before_push = 0;
  Series com_dx{"CoM x", {}, {}}, com_dy{"CoM y", {}, {}}, zmp_x{"ZMP x", {}, {}}, zmp_y{"ZMP y", {}, {}};
  long row = 0;
  Progress progress("simulate", cfg.duration - cfg.settle, "s");  // the recorded run
  auto write_row = [&](const Observation& o, const Eigen::VectorXd& tau) {
    const double tilt = scenario::baseTilt(o.base_R_W);
    max_tilt = std::max(max_tilt, tilt);
    if (!fell && scenario::hasFallen(o, com_z0)) {
      fell = true;
      fell_time = o.t;
    }
    if (!cfg.push.enabled || o.t < t_push - 1e-12)
      drift_before_push = std::max(drift_before_push, (o.com_W - o0.com_W).norm());
    if (cfg.push.enabled) {
      if (!have_push_ref && o.t >= t_push - 1e-12) {
        com_at_push = o.com_W;
        have_push_ref = true;
      }
      if (have_push_ref) {
        const double d = (o.com_W - com_at_push).head<2>().norm();
        if (d > peak_dev) {
          peak_dev = d;
          peak_dev_x = o.com_W.x() - com_at_push.x();
          peak_time = o.t;
        }
      }
    }
    com_dx.x.push_back(o.t);
    com_dx.y.push_back(1e3 * (o.com_W.x() - o0.com_W.x()));
    com_dy.x.push_back(o.t);
    com_dy.y.push_back(1e3 * (o.com_W.y() - o0.com_W.y()));
    zmp_x.x.push_back(o.t);
    zmp_x.y.push_back(o.zmp_valid ? 1e3 * (o.zmp_W.x() - o0.zmp_W.x()) : std::nan(""));
    zmp_y.x.push_back(o.t);
    zmp_y.y.push_back(o.zmp_valid ? 1e3 * (o.zmp_W.y() - o0.zmp_W.y()) : std::nan(""));
    states.add(o, plant->push().forceAt(o.t));
    if (row++ % cfg.decimate == 0) {
      trajectoryRow(csv, o, tilt, *plant, tau);
    }
    progress.update(o.t - cfg.settle);
  };
  write_row(o0, Eigen::VectorXd::Zero(plant->numActuators()));
  const auto w0 = std::chrono::steady_clock::now();
  const model::SimulationCounters c_settle = sim.counters();
  sim.runUntil(cfg.duration, write_row);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  progress.finish();
  const Observation& of = sim.observation();
  // Counters of the recorded run only (settling is reported apart).
  const model::SimulationCounters c = sim.counters().since(c_settle);
  const double run_time = cfg.duration - cfg.settle;

  nlohmann::json j = summaryHead("simulate", a.sim, cfg);
  j["inputs"].update(simulateInputs(cfg, t_push));
  j["counters"] = countersJson(c);
  j["metrics"] = {
      {"fell", fell},
      {"fell_time", fell_time},
      {"max_tilt_rad", max_tilt},
      {"peak_com_deviation_m", peak_dev},
      {"peak_com_deviation_x_m", peak_dev_x},
      {"peak_time_s", peak_time},
      {"final_com_offset_from_push_m", have_push_ref ? (of.com_W - com_at_push).head<2>().norm() : 0.0},
      {"com_height_initial_m", com_z0},
      {"com_height_final_m", of.com_W.z()},
      {"mass_kg", plant->totalMass()},
      {"com_drift_before_push_m", drift_before_push},
      {"settle_wall_time_s", settle_wall},
      {"wall_time_s", wall},
      {"real_time_factor", run_time / wall}};
  if (fell) j["failure"] = fallFailureJson(fell_time, "the robot fell (scenario/run.hpp's fall rule)");
  ensureDirectory(a.out);
  writeFileAtomic(a.out + "/trajectory.csv", csv.str());
  states.write(a.out + "/states.csv");
  writeJsonAtomic(a.out + "/summary.json", j);
  const Figure fig = simulateFigure(cfg, t_push, com_dx, com_dy, zmp_x, zmp_y);
  writeFileAtomic(a.out + "/figure.svg", renderSvg(fig));
  std::cout << fmt::format(
      "simulate: {:g} s (after {:g} s settling) with {} (rtol {:g}) in {:.2f} s wall (x{:.1f} real time); "
      "{}; "
      "peak CoM deviation after the push {:.2f} mm; {} steps, {} RHS, {} Jacobians\n  -> {}/summary.json, "
      "trajectory.csv, figure.svg\n",
      run_time, cfg.settle, model::toString(cfg.integrator.type), cfg.integrator.cvode.rtol, wall,
      run_time / wall, fell ? "FELL" : "did not fall", 1e3 * peak_dev, c.steps, c.rhs_evals, c.jacobian_evals,
      a.out);
  return fell ? 1 : 0;
}

}  // namespace

Action addSimulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub =
      app.add_subcommand("simulate", "Run one configuration and write trajectory.csv and summary.json");
  addSimOptions(sub, args->sim);
  sub->add_option("--out,-o", args->out, "output folder")->required();
  sub->add_option("--duration", args->duration, "simulated time [s]")->check(positiveAtMost(3600));
  sub->add_flag("--rigid", args->rigid, "make every elastic joint rigid");
  sub->add_flag("--no-push", args->no_push, "no disturbance");
  sub->add_option("--controller", args->controller, "pd | cic | qp | none, overriding the config's");
  sub->footer("Exit code: 0 stood, 1 fell, 2 bad input, 3 integration failure.");
  return [args] { return runSimulate(*args); };
}

namespace {
const CommandRegistrar kRegister{"simulate", &addSimulate};
}  // namespace

}  // namespace bruce::app
