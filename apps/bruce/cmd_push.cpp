// bruce push: the paper's standing experiment. Settle once, snapshot, then per controller:
// restore, let the controller take over, push, record the recovery; metrics of docs/theory.md
// section 6; --compare runs every controller from the same snapshot; --pushes N repeats the
// impact (the pendulum experiment); --max-impulse bisects the largest impulse recovered.
#include "bruce/common/error.hpp"
#include "bruce/control/cic.hpp"
#include "bruce/control/metrics.hpp"
#include "bruce/control/qp_balance.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/scenario/compensated_cic.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/controllers.hpp"
#include "bruce/scenario/robot_sensing.hpp"
#include "bruce/scenario/run.hpp"
#include "bruce/version.hpp"
#include "command_cases.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "push_options.hpp"
#include "run_folder.hpp"
#include "sim_options.hpp"
#include "states_file.hpp"
#include "svg_plot.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>

namespace bruce::app {

namespace {

struct PushArgs {
  SimOptions sim;
  std::string out;
  std::string controller = "cic";
  bool compare = false;
  bool max_impulse = false;
  int pushes = 1;
  double interval = 2.0;
  double settle = 8.0;
  double pre = 1.0;
  double window = 4.0;
  double force = 0;                 // override of the push amplitude along x [N]
  std::optional<double> direction;  // push direction in the ground plane [deg from +x towards +y]
  std::optional<double> impulse;    // push impulse [N s] (amplitude = impulse / duration)
  std::vector<double> push_force;   // the force vector [N] itself (--max-impulse's probes)
  std::string compensation;         // an export folder: the controller ilc (CF-IL-CIC, triggered)
};

struct Trial {
  std::string name;
  std::vector<double> t, com_e, zmp_e, com_x, com_y, com_z, zmp_x, zmp_y, tilt, margin;
  control::PushRecovery metrics;
  double zmp_rms_run = 0, zmp_peak_rms_run = 0;
  double wall = 0;
  bool fell = false;  // the fall rule (scenario/run.hpp) stopped the trial
  bool integration_failed = false;
  std::string failure;
  nlohmann::json failure_block;  ///< null, or fallFailureJson / integrationFailureJson (run_folder.hpp)
  nlohmann::json counters;
  std::string states;                 ///< trial_<name>_states.csv (states_file.hpp)
  std::vector<double> trigger_times;  ///< "ilc": when the player started a window [s]
  bool fellOver() const { return fell || integration_failed || metrics.fell; }
};

Trial runTrial(model::Plant& plant, const scenario::SimConfig& cfg, const model::Snapshot& snap,
               const std::string& type, const model::PushParams& push, double t_end,
               const ilc::CompensationExport* comp = nullptr) {
  Trial tr;
  tr.name = type;
  std::unique_ptr<Controller> ctrl;
  const scenario::CompensatedCic* ilc_ctrl = nullptr;
  if (type == "ilc" && comp) {  // CF-CIC with the export's triggered player (compensated_cic.hpp)
    // Armed 50 ms before the push, as in the training trials (the trainer's snapshot is 0.05 s
    // before its push, after 1 s of CF-CIC): the hand-over transient would fire it
    // (compensated_cic.hpp).
    const double arm_delay = std::max(0.0, push.start - snap.t - 0.05);
    control::CicOptions o;  // the CF-CIC the export was trained with (its integral rule)
    o.hold_integral_while_compensated = comp->trial.hold_integral;
    auto c = std::make_unique<scenario::CompensatedCic>(o, comp->player(), arm_delay);
    ilc_ctrl = c.get();
    ctrl = std::move(c);
  } else {
    ctrl = scenario::makeController(type, cfg);
  }
  long windows = 0;
  scenario::SensedController sensed(cfg, plant, ctrl.get());
  plant.setPush(push);
  StateLog states(plant, cfg.plant);
  model::Simulation sim(plant, cfg.integrator, cfg.control_dt);
  sim.setController(sensed.get());
  model::Snapshot s = snap;
  // The snapshot was settled under the PD: the PD keeps its reference (the stance it settled
  // to); any other controller starts fresh from the settled state.
  if (type != "pd") s.controller_state.clear();
  sim.restore(s);
  Eigen::Vector3d com_ref = sim.observation().com_W;
  Eigen::Vector2d zmp_ref = sim.observation().zmp_W;
  bool have_ref = false;
  const double t_push = push.start;
  const auto w0 = std::chrono::steady_clock::now();
  try {
    tr.failure = scenario::runUntilFall(sim, t_end, [&](const Observation& o, const Eigen::VectorXd&) {
      if (!have_ref && o.t >= t_push - 1e-12) {
        com_ref = o.com_W;
        if (o.zmp_valid) zmp_ref = o.zmp_W;
        have_ref = true;
      }
      states.add(o, push.forceAt(o.t));
      if (ilc_ctrl && ilc_ctrl->player().triggers() > windows) {
        windows = ilc_ctrl->player().triggers();
        tr.trigger_times.push_back(o.t);
      }
      tr.t.push_back(o.t);
      tr.com_x.push_back(o.com_W.x());
      tr.com_y.push_back(o.com_W.y());
      tr.com_z.push_back(o.com_W.z());
      tr.com_e.push_back(have_ref ? o.com_W.x() - com_ref.x() : 0.0);
      tr.zmp_x.push_back(o.zmp_valid ? o.zmp_W.x() : std::nan(""));
      tr.zmp_y.push_back(o.zmp_valid ? o.zmp_W.y() : std::nan(""));
      tr.zmp_e.push_back(have_ref && o.zmp_valid ? o.zmp_W.x() - zmp_ref.x()
                                                 : (have_ref ? std::nan("") : 0.0));
      tr.tilt.push_back(scenario::baseTilt(o.base_R_W));
      std::vector<Eigen::Vector2d> pts;
      for (int k = 0; k < kNumContacts; ++k)
        if (o.contact_force_W[static_cast<std::size_t>(k)].z() > 0.5)
          pts.push_back(o.contact_pos_W[static_cast<std::size_t>(k)].head<2>());
      tr.margin.push_back(o.zmp_valid && pts.size() >= 3 ? control::supportMargin(o.zmp_W, pts)
                                                         : std::nan(""));
    });
    tr.fell = !tr.failure.empty();
    if (tr.fell) tr.failure_block = fallFailureJson(tr.t.empty() ? push.start : tr.t.back(), tr.failure);
  } catch (const model::SimulationError& e) {
    tr.integration_failed = true;
    tr.failure = e.what();
    tr.failure_block = integrationFailureJson(e);
  }
  tr.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  tr.states = states.text();
  // Metrics from the push on; the ZMP error series with NaN (unloaded) replaced by 0 for RMS.
  std::vector<double> zmp_clean(tr.zmp_e.size());
  for (std::size_t i = 0; i < zmp_clean.size(); ++i)
    zmp_clean[i] = std::isfinite(tr.zmp_e[i]) ? tr.zmp_e[i] : 0.0;
  if (!tr.t.empty()) {
    tr.metrics = control::pushRecovery(tr.t, tr.com_e, zmp_clean, tr.com_z, t_push, 1.0);
    double mmin = INFINITY;
    for (std::size_t i = 0; i < tr.t.size(); ++i)
      if (tr.t[i] >= t_push && std::isfinite(tr.margin[i])) mmin = std::min(mmin, tr.margin[i]);
    tr.metrics.min_zmp_margin = std::isfinite(mmin) ? mmin : std::nan("");
    std::vector<double> after;
    for (std::size_t i = 0; i < tr.t.size(); ++i)
      if (tr.t[i] >= t_push) after.push_back(zmp_clean[i]);
    tr.zmp_rms_run = control::rms(after);
    tr.zmp_peak_rms_run = control::meanPeakRms(after, 1000, 10);
  }
  if (tr.metrics.fell && tr.failure_block.is_null()) {  // the metrics' own rule: the CoM dropped
    const long k = control::fallIndex(tr.com_z);
    const double t_drop =
        k >= 0 ? tr.t[static_cast<std::size_t>(k)] : (tr.t.empty() ? push.start : tr.t.back());
    tr.failure = "the CoM dropped more than 5 cm below its height at the start (control/metrics.hpp)";
    tr.failure_block = fallFailureJson(t_drop, tr.failure);
  }
  tr.counters = countersJson(sim.counters());
  const control::CicController* cic = dynamic_cast<control::CicController*>(ctrl.get());
  if (ilc_ctrl) {
    cic = &ilc_ctrl->cic();
    tr.counters["player_windows"] = ilc_ctrl->player().triggers();
  }
  if (cic) {
    tr.counters["cic_steps"] = cic->counters().steps;
    tr.counters["cic_pulling_steps"] = cic->counters().pulling_steps;
    tr.counters["cic_friction_steps"] = cic->counters().friction_steps;
    tr.counters["cic_integral_clamped_steps"] = cic->counters().integral_clamped_steps;
    tr.counters["cic_max_condition"] = cic->counters().max_condition;
  }
  if (auto* qp = dynamic_cast<control::QpBalance*>(ctrl.get()))
    tr.counters["qp_failures"] = qp->info().failures;
  return tr;
}

nlohmann::json metricsJson(const Trial& tr) {
  const auto& m = tr.metrics;
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"fell", tr.fellOver()},
          {"failure", tr.failure_block},
          {"peak_com_error_m", m.peak.value},
          {"peak_time_s", m.peak.time},
          {"steady_state_error_m", num(m.e_ss)},
          {"settling_time_s", num(m.settling_time)},
          {"zmp_rms_m", num(m.zmp_rms)},
          {"zmp_peak_rms_m", num(m.zmp_peak_rms)},
          {"min_zmp_margin_m", num(m.min_zmp_margin)},
          {"wall_time_s", tr.wall}};
}

std::string trialCsv(const Trial& tr) {
  std::ostringstream o;
  o.precision(10);
  o << "t[s],com_x[m],com_y[m],com_z[m],com_error_x[m],zmp_x[m],zmp_y[m],zmp_error_x[m],tilt[rad],zmp_margin["
       "m]\n";
  for (std::size_t i = 0; i < tr.t.size(); ++i)
    o << tr.t[i] << ',' << tr.com_x[i] << ',' << tr.com_y[i] << ',' << tr.com_z[i] << ',' << tr.com_e[i]
      << ',' << tr.zmp_x[i] << ',' << tr.zmp_y[i] << ',' << tr.zmp_e[i] << ',' << tr.tilt[i] << ','
      << tr.margin[i] << '\n';
  return o.str();
}

// The options push checks itself before it runs (exit 2 naming the option).
void checkPushArgs(const PushArgs& a) {
  if (a.pushes < 1) throw InputError("", "--pushes", "must be at least 1");
  if (!(a.settle >= 0) || !(a.pre > 0) || !(a.window > 0))
    throw InputError("", "--settle/--pre/--window", "must be positive");
  if (!a.push_force.empty()) {
    if (a.push_force.size() != 3) throw InputError("", "--push-force", "takes three numbers x,y,z [N]");
    for (double v : a.push_force)
      if (!std::isfinite(v) || std::abs(v) > 1e6)
        throw InputError("", "--push-force", "must be finite numbers within 1e6 N");
    if (a.force != 0 || a.direction || a.impulse)
      throw InputError("", "--push-force", "cannot be combined with --force, --direction or --impulse");
  }
}

// The push of every trial: the configuration's, with the command's force, direction, impulse
// overrides, `a.pre` after the snapshot, a.pushes of them a.interval apart.
model::PushParams pushOf(const PushArgs& a, const scenario::SimConfig& cfg, const model::Snapshot& snap) {
  model::PushParams push = cfg.push;
  push.enabled = true;
  if (a.force != 0) push.force_W = Eigen::Vector3d(a.force, 0, 0);
  if (!a.push_force.empty()) {
    push.force_W = Eigen::Vector3d(a.push_force[0], a.push_force[1], a.push_force[2]);
  }
  if (a.direction || a.impulse) {  // campaigns: the push as a direction and an impulse
    const double amp = a.impulse ? *a.impulse / push.duration : push.force_W.norm();
    push.force_W = groundForce(amp, a.direction ? *a.direction : 0.0);
  }
  push.start = snap.t + a.pre;
  push.count = a.pushes;
  push.interval = a.interval;
  return push;
}

// The summary's failure block: the first trial in time that fell or failed, with every one's name.
nlohmann::json firstFailureJson(const std::vector<Trial>& trials) {
  const Trial* first_failed = nullptr;
  for (const auto& tr : trials)
    if (!tr.failure_block.is_null() &&
        (first_failed == nullptr ||
         tr.failure_block.value("time_s", 0.0) < first_failed->failure_block.value("time_s", 0.0)))
      first_failed = &tr;
  if (first_failed == nullptr) return nullptr;
  nlohmann::json f = first_failed->failure_block;
  f["controller"] = first_failed->name;
  nlohmann::json which = nlohmann::json::array();
  for (const auto& tr : trials)
    if (!tr.failure_block.is_null()) which.push_back(tr.name);
  f["controllers"] = which;
  return f;
}

// When the ilc trial's player started its windows, each against the push before it.
nlohmann::json playerWindowsJson(const Trial& tr, const model::PushParams& push, int pushes) {
  nlohmann::json after = nlohmann::json::array();  // each window's start after the push before it
  for (double t : tr.trigger_times) {
    const double k = std::floor((t - push.start) / push.interval + 1e-9);
    after.push_back(
        {{"time_s", t},
         {"push", k >= 0 && k < pushes ? nlohmann::json(static_cast<int>(k)) : nlohmann::json(nullptr)},
         {"after_push_s",
          k >= 0 ? nlohmann::json(t - push.start - k * push.interval) : nlohmann::json(nullptr)}});
  }
  return after;
}

// summary.json without the largest impulses: the inputs, the definitions, the failure, each
// controller's metrics and counters.
nlohmann::json pushSummary(const PushArgs& a, const scenario::SimConfig& cfg, const model::PushParams& push,
                           const std::optional<ilc::CompensationExport>& comp,
                           const std::vector<Trial>& trials) {
  nlohmann::json j = summaryHead("push", a.sim, cfg);
  j["inputs"].update(
      {{"settle_s", a.settle},
       {"pre_push_s", a.pre},
       {"window_s", a.window},
       {"push",
        {{"force", {push.force_W.x(), push.force_W.y(), push.force_W.z()}},
         {"duration", push.duration},
         {"impulse_Ns", push.impulse().norm()},
         {"start_time", push.start},
         {"count", push.count},
         {"interval", push.interval},
         {"shape", push.shape == model::PushParams::Shape::Rectangular ? "rectangular" : "half_sine"},
         {"link", push.link}}}});
  if (comp)
    j["inputs"]["compensation"] = {{"folder", a.compensation},
                                   {"fingerprint", fileFingerprint(a.compensation + "/compensation.csv")},
                                   {"playback", "triggered"}};
  j["metrics_definitions"] =
      "com error: CoM x minus its value at the push; peak after the push; e_ss: mean over the last 1 s; "
      "settling: last time |e - e_ss| exceeds 5 % of |peak - e_ss| (after the push); zmp_rms: RMS of the "
      "ZMP x error (ZMP minus its value at the push) after the push; zmp_peak_rms: mean over 1000-sample "
      "windows of the RMS of each window's 10 largest local peaks of |ZMP error|; margin: signed distance "
      "of the ZMP to the edge of the loaded contact points' hull";
  // A trial that fell or failed: the summary's own failure block names it (the first in time).
  if (const nlohmann::json f = firstFailureJson(trials); !f.is_null()) j["failure"] = f;
  for (const auto& tr : trials) {
    j["controllers"][tr.name] = metricsJson(tr);
    j["controllers"][tr.name]["counters"] = tr.counters;
    if (a.pushes > 1) {
      j["controllers"][tr.name]["zmp_rms_all_pushes_m"] = tr.zmp_rms_run;
      j["controllers"][tr.name]["zmp_peak_rms_all_pushes_m"] = tr.zmp_peak_rms_run;
    }
    if (tr.name == "ilc") j["controllers"][tr.name]["player_windows"] = playerWindowsJson(tr, push, a.pushes);
  }
  return j;
}

// The largest impulse recovered, by bisection on the amplitude (duration fixed). Every probe is a
// `bruce push` case of its own, run by the campaign's runner into OUT/max_impulse/<controller>/
// (command_cases.hpp). Adds each controller's max_impulse_recovered_Ns and max_impulse_first_failure_Ns to
// `j`.
void addMaxImpulses(const PushArgs& a, const std::vector<std::string>& types, const model::PushParams& push,
                    const std::optional<ilc::CompensationExport>& comp, bool tty, nlohmann::json& j) {
  std::vector<std::string> fixed = {"push"};
  const std::vector<std::string> sim = simOptionArgs(a.sim);
  fixed.insert(fixed.end(), sim.begin(), sim.end());
  fixed.insert(fixed.end(),
               {"--settle", exactNumber(a.settle), "--pre", exactNumber(a.pre), "--window", "3"});
  struct Bisection {
    double lo = 0, hi = 0;
    std::string error;
  };
  std::vector<Bisection> found(types.size());
  auto bisect = [&](std::size_t t) {
    const std::string& type = types[t];
    Bisection& b = found[t];
    try {
      CommandSweep sweep;
      sweep.name = "push --max-impulse " + type;
      sweep.command = "push";
      sweep.axes = {{"push-force", "list", "N", {}}};
      sweep.outcome_exit_codes = {0, 1, 3};  // fell and an integration failure are "not recovered"
      SequentialCases probes(a.out + "/max_impulse/" + type, sweep);
      double amp = push.force_W.norm();
      const Eigen::Vector3d dir = push.force_W.normalized();
      auto recovers = [&](double f) {
        const Eigen::Vector3d force = f * dir;
        CommandCase k;
        k.values = {exactNumber(force.x()) + "," + exactNumber(force.y()) + "," + exactNumber(force.z())};
        k.args = fixed;
        k.args.insert(k.args.end(), {"--controller", type, "--push-force", k.values[0]});
        if (comp) k.args.insert(k.args.end(), {"--compensation", a.compensation});
        int code = 0;
        probes.run(k, code);
        return code == 0;
      };
      // Bracket: double until it falls (at most 2^6 times the default).
      for (int i = 0; i < 7; ++i, amp *= 2) {
        if (recovers(amp))
          b.lo = amp;
        else {
          b.hi = amp;
          break;
        }
      }
      if (b.hi > 0)
        for (int iters = 0; iters < 8; ++iters) {
          const double mid = 0.5 * (b.lo + b.hi);
          (recovers(mid) ? b.lo : b.hi) = mid;
        }
    } catch (const std::exception& e) {
      b.error = e.what();
    }
  };
  for (std::size_t t = 0; t < types.size(); ++t) bisect(t);
  for (std::size_t t = 0; t < types.size(); ++t) {
    const Bisection& b = found[t];
    if (!b.error.empty()) throw std::runtime_error("push --max-impulse: " + b.error);
    j["controllers"][types[t]]["max_impulse_recovered_Ns"] = b.lo * push.duration;
    j["controllers"][types[t]]["max_impulse_first_failure_Ns"] =
        b.hi > 0 ? nlohmann::json(b.hi * push.duration) : nlohmann::json(nullptr);
    if (tty) std::cerr << fmt::format("push: {} recovers up to {:.3f} N s\n", types[t], b.lo * push.duration);
  }
}

// figure.svg: every trial's CoM and ZMP error from the (first) push on.
Figure pushFigure(const PushArgs& a, const model::PushParams& push, const std::vector<Trial>& trials) {
  Figure fig;
  fig.title = fmt::format("bruce push: {:.2f} N s at t = {:g} s{}", push.impulse().norm(), push.start,
                          a.pushes > 1 ? fmt::format(" (x{} every {:g} s)", a.pushes, a.interval) : "");
  fig.x_label = "t from push [s]";  // like train and evaluate
  for (int k = 0; k < a.pushes; ++k) fig.markers.push_back({k * a.interval, "push"});
  Panel pc{"CoM error x (CoM minus its value at the push)", "[mm]", {}};
  Panel pz{"ZMP error x (ZMP minus its value at the push)", "[mm]", {}};
  for (const auto& tr : trials) {
    Series sc{tr.name, tr.t, tr.com_e}, sz{tr.name, tr.t, tr.zmp_e};
    for (auto& v : sc.x) v -= push.start;
    for (auto& v : sz.x) v -= push.start;
    for (auto& v : sc.y) v *= 1e3;
    for (auto& v : sz.y) v *= 1e3;
    pc.series.push_back(sc);
    pz.series.push_back(sz);
  }
  fig.panels = {pc, pz};
  return fig;
}

// The table on stdout: one row per controller.
void printPush(const PushArgs& a, const model::PushParams& push, const std::vector<Trial>& trials,
               const nlohmann::json& j) {
  std::cout << fmt::format("push: {:.3f} N s on {} (settled {:g} s, controller takes over {:g} s before)\n",
                           push.impulse().norm(), push.link, a.settle, a.pre);
  std::cout << fmt::format("{:<6} {:>6} {:>12} {:>12} {:>11} {:>12} {:>14} {:>12}{}\n", "ctrl", "fell",
                           "peak CoM [mm]", "e_ss [mm]", "settle [s]", "ZMP RMS [mm]", "ZMP pk-RMS [mm]",
                           "margin [mm]", a.max_impulse ? "  max impulse [N s]" : "");
  for (const auto& tr : trials) {
    const auto& m = tr.metrics;
    std::string mi;
    if (a.max_impulse)
      mi = fmt::format("  {:.3f}", j["controllers"][tr.name]["max_impulse_recovered_Ns"].get<double>());
    // A trial that never settles prints "not settled", not nan.
    const std::string settle =
        std::isfinite(m.settling_time) ? fmt::format("{:.2f}", m.settling_time) : std::string("not settled");
    std::cout << fmt::format("{:<6} {:>6} {:>12.2f} {:>12.2f} {:>11} {:>12.2f} {:>14.2f} {:>12.1f}{}\n",
                             tr.name, tr.fellOver() ? "yes" : "no", 1e3 * m.peak.value, 1e3 * m.e_ss, settle,
                             1e3 * (a.pushes > 1 ? tr.zmp_rms_run : m.zmp_rms),
                             1e3 * (a.pushes > 1 ? tr.zmp_peak_rms_run : m.zmp_peak_rms),
                             1e3 * m.min_zmp_margin, mi);
  }
  std::cout << "  -> " << a.out << "/summary.json, trial_*.csv, figure.svg\n";
}

int runPush(const PushArgs& a) {
  scenario::SimConfig cfg = loadSimConfig(a.sim);
  checkPushArgs(a);
  std::vector<std::string> types;
  std::vector<std::string> names = scenario::controllerNames();
  std::optional<ilc::CompensationExport> comp;
  if (!a.compensation.empty()) {  // CF-IL-CIC: the export, played by the triggered player
    comp = ilc::readCompensation(a.compensation);
    if (std::abs(comp->dt - cfg.control_dt) > 1e-12)
      throw InputError(
          a.compensation + "/compensation.json", "sample_time_s",
          fmt::format("{} s differs from the config's control_dt {} s", comp->dt, cfg.control_dt));
    names.push_back("ilc");
  }
  if (a.compare)
    types = names;
  else {
    if (std::find(names.begin(), names.end(), a.controller) == names.end())
      throw InputError("", "--controller",
                       "unknown controller '" + a.controller + "' (pd, qp, cic; ilc with --compensation)");
    types = {a.controller};
  }
  auto plant = scenario::makePlant(cfg);
  // Settle once under the joint PD with the settling damping; every trial restores this.
  const model::Snapshot snap = scenario::settledSnapshot(*plant, cfg, a.settle);
  const model::PushParams push = pushOf(a, cfg, snap);
  const double t_end = push.start + (a.pushes - 1) * a.interval + a.window;

  const bool tty = stderrIsTerminal() || plainProgress();
  std::vector<Trial> trials;
  Progress progress("push", static_cast<double>(types.size()), "");
  for (const auto& type : types) {
    progress.update(static_cast<double>(trials.size()), "trial " + type);
    trials.push_back(runTrial(*plant, cfg, snap, type, push, t_end, comp ? &*comp : nullptr));
  }
  progress.update(static_cast<double>(trials.size()));
  progress.finish();

  nlohmann::json j = pushSummary(a, cfg, push, comp, trials);
  if (a.max_impulse) addMaxImpulses(a, types, push, comp, tty, j);
  ensureDirectory(a.out);
  for (const auto& tr : trials) {
    writeFileAtomic(a.out + "/trial_" + tr.name + ".csv", trialCsv(tr));
    writeFileAtomic(a.out + "/trial_" + tr.name + "_states.csv", tr.states);
  }
  const Figure fig = pushFigure(a, push, trials);
  writeFileAtomic(a.out + "/figure.svg", renderSvg(fig));
  writeJsonAtomic(a.out + "/summary.json", j);

  printPush(a, push, trials, j);
  for (const auto& tr : trials)
    if (tr.integration_failed) return 3;  // the summary (with its failure block) stays
  for (const auto& tr : trials)
    if (tr.fellOver()) return 1;
  return 0;
}

}  // namespace

Action addPush(CLI::App& app) {
  auto args = std::make_shared<PushArgs>();
  CLI::App* sub = app.add_subcommand("push", "The standing push-recovery experiment: metrics per controller");
  addSimOptions(sub, args->sim);
  sub->add_option("--out,-o", args->out, "output folder")->required();
  sub->add_option("--controller", args->controller, "pd | qp | cic | ilc (CF-IL-CIC, needs --compensation)")
      ->capture_default_str();
  sub->add_option("--compensation", args->compensation,
                  "an export folder (bruce train/pipeline): adds the controller ilc, CF-CIC with the export "
                  "played by its trigger-activated player (with --compare: a fourth trial)")
      ->check(CLI::ExistingDirectory);
  sub->add_flag("--compare", args->compare, "every controller from the same settled snapshot");
  sub->add_option("--pushes", args->pushes, "number of impacts (repeated like the pendulum experiment)")
      ->check(integerIn(1, 1000))
      ->capture_default_str();
  sub->add_option("--interval", args->interval, "time between impacts [s]")
      ->check(positiveAtMost(3600))
      ->capture_default_str();
  sub->add_flag("--max-impulse", args->max_impulse,
                "bisect the largest impulse each controller recovers from");
  sub->add_option("--settle", args->settle, "settling time before the snapshot [s]")
      ->check(finiteIn(0, 3600))
      ->capture_default_str();
  sub->add_option("--pre", args->pre, "time the controller runs before the push [s]")
      ->check(finiteIn(0, 3600))
      ->capture_default_str();
  sub->add_option("--window", args->window, "recovery window after the (last) push [s]")
      ->check(positiveAtMost(3600))
      ->capture_default_str();
  addPushOverrides(sub, args->force, args->direction, args->impulse);
  sub->add_option("--push-force", args->push_force,
                  "the push force x,y,z [N] itself, its duration the config's (--max-impulse's probes)")
      ->delimiter(',')
      ->expected(3);
  sub->footer("Exit code: 0 all recovered, 1 a controller fell, 2 bad input, 3 integration failure.");
  return [args] { return runPush(*args); };
}

namespace {
const CommandRegistrar kRegister{"push", &addPush};
}  // namespace

}  // namespace bruce::app
