// bench_integrators: cost and accuracy of the three integrators on the project's standard trial.
//
// One run of this program measures, on the configuration given (default: the standing + push run
// of data/configs/stand_push.yaml, elastic legs):
//   1. The standard trial: the robot is settled once (CVODE, tight tolerance, settle damping),
//      snapshotted, and every (integrator, rtol) pair then restores that snapshot into a fresh
//      Simulation on the same plant and runs 2 s that contain the default push. Reported per
//      trial: wall time, real-time factor, solver counters, peak CoM deviation after the push and
//      the CoM error against a CVODE rtol 1e-8 reference run of the same 2 s. CVODE is also run
//      with its difference-quotient Jacobian and with SUNDIALS' dense LU as baselines.
//   2. Energy drift of a passive run: contacts and damping off, no controller, gravity on, springs
//      deflected: max |E(t) - E(0)| over 2 s, per integrator and rtol.
// Every trial runs tick by tick under a wall-time budget; a trial that exceeds it stops and is
// reported on the simulated time it reached ("budget hit at t = ..").
//
// Output: a markdown report on stdout and (--json PATH) the same figures as JSON.
// This is a program, not a test: BENCHMARKS.md records the figures of one run.
#include "bench_machine.hpp"
#include "bruce/common/atomic_file.hpp"
#include "bruce/common/error.hpp"
#include "bruce/control/joint_pd.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/version.hpp"

#include <fmt/core.h>
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <sched.h>

// Optional: instruction counts of one trial under `valgrind --tool=callgrind --instr-atstart=no`.
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define BRUCE_HAVE_CALLGRIND 1
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#define CALLGRIND_DUMP_STATS_AT(name)
#define BRUCE_HAVE_CALLGRIND 0
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {
using bruce::bench::cpuModel;
using bruce::bench::loadAverage;
using bruce::bench::nproc;
using bruce::bench::threadCpuTime;
using bruce::bench::utcNow;

using bruce::model::IntegratorOptions;
using bruce::model::IntegratorType;
using bruce::model::Plant;
using bruce::model::Simulation;
using bruce::model::SimulationCounters;
using Clock = std::chrono::steady_clock;

constexpr double kTrialDuration = 2.0;  // [s] of simulated time per trial (the standard)
constexpr double kPushDelay = 0.5;      // [s] after the snapshot, if the config's push is outside

// ---------------------------------------------------------------------------------------------
// Counters
// ---------------------------------------------------------------------------------------------
SimulationCounters minus(const SimulationCounters& a, const SimulationCounters& b) { return a.since(b); }

nlohmann::json toJson(const SimulationCounters& c) {
  nlohmann::json j;
  c.forEach([&](const char* name, long v) { j[name] = v; });
  return j;
}

// ---------------------------------------------------------------------------------------------
// One trial: tick by tick under a wall-time budget
// ---------------------------------------------------------------------------------------------
struct Variant {
  std::string name;  ///< row label
  IntegratorOptions opt;
};

struct TickLoopResult {
  double t_begin = 0, t_reached = 0;
  double wall = 0;  ///< [s] spent inside Simulation::step() only
  double cpu = 0;   ///< [s] this thread's CPU time inside Simulation::step() (load-robust)
  bool budget_hit = false;
  bool failed = false;
  std::string error;
  SimulationCounters counters;  ///< of this trial only
  double max_time_lead = 0;     ///< max (plant time - tick time) after a tick [s]
  double simulated() const { return t_reached - t_begin; }
  double rtf() const { return wall > 0 ? simulated() / wall : 0.0; }
  double rtfCpu() const { return cpu > 0 ? simulated() / cpu : 0.0; }
};

/// Ticks from the current state until t_end (or until the budget is spent). on_tick runs after
/// each tick, outside the timed region. t0 is the time of tick 0 of this Simulation.
template <class OnTick>
TickLoopResult tickLoop(Simulation& sim, double t0, double t_end, double budget, OnTick&& on_tick) {
  TickLoopResult r;
  r.t_begin = sim.time();
  const SimulationCounters c0 = sim.counters();
  const auto start = Clock::now();
  const double dt = sim.controlDt();
  try {
    while (t0 + static_cast<double>(sim.tick()) * dt < t_end - 1e-9 * dt) {
      const auto a = Clock::now();
      const double c = threadCpuTime();
      sim.step();
      r.cpu += threadCpuTime() - c;
      r.wall += std::chrono::duration<double>(Clock::now() - a).count();
      const double t_tick = t0 + static_cast<double>(sim.tick()) * dt;
      r.max_time_lead = std::max(r.max_time_lead, sim.time() - t_tick);
      on_tick();
      if (std::chrono::duration<double>(Clock::now() - start).count() > budget) {
        r.budget_hit = t0 + static_cast<double>(sim.tick()) * dt < t_end - 1e-9 * dt;
        break;
      }
    }
  } catch (const std::exception& e) {
    r.failed = true;
    r.error = e.what();
  }
  r.t_reached = t0 + static_cast<double>(sim.tick()) * dt;
  r.counters = minus(sim.counters(), c0);
  return r;
}

std::string noteOf(const TickLoopResult& r) {
  if (r.failed) return fmt::format("FAILED at t = {:.3f} s: {}", r.t_reached, r.error);
  if (r.budget_hit) return fmt::format("budget hit at t = {:.3f} s", r.t_reached);
  return "";
}

// ---------------------------------------------------------------------------------------------
// Standard trial: settled robot, default push, elastic legs
// ---------------------------------------------------------------------------------------------
struct PushTrial {
  Variant v;
  TickLoopResult run;
  double wall_min = 0, wall_max = 0;  ///< over repeats (equal to run.wall if one)
  double cpu_min = 0;                 ///< CPU time inside step(), minimum over repeats
  int repeats = 1;
  bool push_reached = false;
  double peak_dev = std::numeric_limits<double>::quiet_NaN();       ///< [m] horizontal, after the push
  double final_com_err = std::numeric_limits<double>::quiet_NaN();  ///< [m] at the last tick reached
  double max_com_err = std::numeric_limits<double>::quiet_NaN();    ///< [m] over the trial
  double max_zmp_err = std::numeric_limits<double>::quiet_NaN();    ///< [m] over the trial
  Eigen::Vector3d final_com = Eigen::Vector3d::Zero();
};

struct Setup {
  bruce::scenario::SimConfig cfg;
  std::unique_ptr<Plant> plant;
  bruce::model::Snapshot snap;
  Eigen::VectorXd pd_ref;  ///< the PD reference of the settling run (the initial stance)
  double t_push = 0;
  double settle_wall = 0;
  double settle_rtol = 1e-8;
};

/// The per-tick CoM and ZMP of a trial (the reference's, against which the rows are scored).
struct Track {
  std::vector<Eigen::Vector3d> com;
  std::vector<Eigen::Vector2d> zmp;  ///< NaN where the observation has no valid ZMP
};

PushTrial runPushTrial(Setup& S, const Variant& v, double budget, const Track* ref, Track* out,
                       bool instrument = false) {
  PushTrial T;
  T.v = v;
  Plant& plant = *S.plant;
  bruce::control::JointPd pd(S.cfg.controller.pd);
  pd.setReference(S.pd_ref);
  Simulation sim(plant, v.opt, S.cfg.control_dt);
  sim.setController(&pd);
  sim.restore(S.snap);
  Eigen::Vector3d com_at_push = plant.com();
  double peak = 0;
  double max_err = 0, final_err = std::numeric_limits<double>::quiet_NaN();
  std::size_t i = 0;
  if (out) *out = Track{};
  double max_zmp_err = 0;
  if (instrument) {
    CALLGRIND_START_INSTRUMENTATION;
  }
  T.run = tickLoop(sim, S.snap.t0, S.snap.t + kTrialDuration, budget, [&] {
    const Eigen::Vector3d c = plant.com();
    const double t = plant.time();
    if (!T.push_reached && t >= S.t_push - 1e-12) {
      com_at_push = c;
      T.push_reached = true;
    }
    if (T.push_reached) peak = std::max(peak, (c - com_at_push).head<2>().norm());
    // The ZMP of the observation the controller was given at this tick (the state at its start;
    // the same lag in every row and the reference), from the contact forces.
    const bruce::Observation& o = sim.observation();
    const Eigen::Vector2d z = o.zmp_valid
                                  ? Eigen::Vector2d(o.zmp_W)
                                  : Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
    if (out) {
      out->com.push_back(c);
      out->zmp.push_back(z);
    }
    if (ref && i < ref->zmp.size() && z.allFinite() && ref->zmp[i].allFinite())
      max_zmp_err = std::max(max_zmp_err, (z - ref->zmp[i]).norm());
    if (ref && i < ref->com.size()) {
      final_err = (c - ref->com[i]).norm();
      max_err = std::max(max_err, final_err);
    }
    T.final_com = c;
    ++i;
  });
  if (instrument) {
    CALLGRIND_DUMP_STATS_AT("trial");
    CALLGRIND_STOP_INSTRUMENTATION;
  }
  if (T.push_reached) T.peak_dev = peak;
  if (ref && i > 0) {
    T.final_com_err = final_err;
    T.max_com_err = max_err;
    T.max_zmp_err = max_zmp_err;
  }
  T.wall_min = T.wall_max = T.run.wall;
  T.cpu_min = T.run.cpu;
  return T;
}

// ---------------------------------------------------------------------------------------------
// Energy drift of a passive run
// ---------------------------------------------------------------------------------------------
struct EnergyTrial {
  Variant v;
  TickLoopResult run;
  double e0 = 0;         ///< [J]
  double e_int0 = 0;     ///< [J] E(0) - m g z_com(0): kinetic + elastic + servo at t = 0
  double scale = 0;      ///< [J] max(|E0|, 1/2 m (g T)^2): the kinetic energy of 2 s of free fall
  double max_drift = 0;  ///< [J] max |E(t) - E(0)| over the ticks reached
  double rel() const { return max_drift / scale; }
};

void perturbPassive(Plant& p, const bruce::scenario::SimConfig& cfg) {
  bruce::scenario::placeStanding(p, cfg);
  Eigen::VectorXd y = p.state();
  const int nq = p.nq(), nu = p.nu(), nz = p.nz();
  // Motor angles off the link angles by 0.05 rad (alternating signs): springs deflected.
  for (int i = 0; i < nz; i += 2) y[nq + nu + i] += 0.05 * ((i / 2) % 2 == 0 ? 1.0 : -1.0);
  // And the joints moving.
  for (int j = 0; j < p.numJoints(); ++j) y[nq + p.jointUIndex(j)] = 0.3 * std::sin(1.7 * j);
  p.setState(y);
}

EnergyTrial runEnergyTrial(Plant& p, const bruce::scenario::SimConfig& cfg, const Eigen::VectorXd& y0,
                           const Variant& v, double budget) {
  EnergyTrial E;
  E.v = v;
  p.setTime(0.0);
  p.setState(y0);
  const double g = p.params().gravity, m = p.totalMass();
  E.e0 = p.totalEnergy();
  E.e_int0 = E.e0 - m * g * p.com().z();
  E.scale = std::max(std::abs(E.e0), 0.5 * m * std::pow(g * kTrialDuration, 2));
  Simulation sim(p, v.opt, cfg.control_dt);
  sim.setController(nullptr);
  sim.start();
  E.run = tickLoop(sim, 0.0, kTrialDuration, budget,
                   [&] { E.max_drift = std::max(E.max_drift, std::abs(p.totalEnergy() - E.e0)); });
  return E;
}

// ---------------------------------------------------------------------------------------------
// Formatting
// ---------------------------------------------------------------------------------------------
std::string fmtOrDash(double x, const char* f) {
  if (!std::isfinite(x)) return "-";
  return fmt::format(fmt::runtime(f), x);
}

std::string jacName(const IntegratorOptions& o) {
  if (o.type == IntegratorType::Ros34pw2 || o.type == IntegratorType::Ros2 ||
      o.type == IntegratorType::LinearlyImplicitEuler)
    return "analytic";
  if (o.type != IntegratorType::Cvode) return "internal";
  return o.cvode.use_system_jacobian ? "analytic" : "diff-quot";
}
std::string luName(const IntegratorOptions& o) {
  if (o.type == IntegratorType::Cvode) return o.cvode.eigen_lu ? "Eigen" : "SUNDIALS";
  if (o.type == IntegratorType::CPodes) return "LAPACK";
  if (o.type == IntegratorType::Ros34pw2 || o.type == IntegratorType::Ros2 ||
      o.type == IntegratorType::LinearlyImplicitEuler)
    return o.cvode.schur ? "Eigen (Schur)" : "Eigen";
  return "-";
}
bool isSimbody(const IntegratorOptions& o) {
  return o.type == IntegratorType::RungeKuttaMerson || o.type == IntegratorType::CPodes;
}

std::string cnt(long v, bool available) { return available ? std::to_string(v) : std::string("n/a"); }

nlohmann::json toJson(const TickLoopResult& r) {
  return {{"t_begin_s", r.t_begin},
          {"t_reached_s", r.t_reached},
          {"simulated_s", r.simulated()},
          {"wall_time_s", r.wall},
          {"real_time_factor", r.rtf()},
          {"cpu_time_s", r.cpu},
          {"real_time_factor_cpu", r.rtfCpu()},
          {"budget_hit", r.budget_hit},
          {"failed", r.failed},
          {"error", r.error},
          {"max_time_lead_s", r.max_time_lead},
          {"counters", toJson(r.counters)}};
}

nlohmann::json variantJson(const Variant& v) {
  return {{"name", v.name},
          {"integrator", bruce::model::toString(v.opt.type)},
          {"rtol", v.opt.cvode.rtol},
          {"atol", v.opt.cvode.atol > 0 ? v.opt.cvode.atol : v.opt.cvode.rtol / 100.0},
          {"jacobian", jacName(v.opt)},
          {"linear_solver", luName(v.opt)}};
}

double jsonNum(double x) { return std::isfinite(x) ? x : -1.0; }

Variant makeVariant(IntegratorType type, double rtol, bool analytic = true, bool eigen = true) {
  Variant v;
  v.opt.type = type;
  v.opt.cvode.rtol = rtol;
  v.opt.cvode.use_system_jacobian = analytic;
  v.opt.cvode.eigen_lu = eigen;
  v.name = bruce::model::toString(type);
  if (type == IntegratorType::Cvode && !analytic) v.name += " (DQ Jacobian)";
  if (type == IntegratorType::Cvode && !eigen) v.name += " (SUNDIALS LU)";
  return v;
}

struct Args {
  std::string config = bruce::scenario::bundledConfig();
  double budget = 60.0;
  std::string json;
  std::vector<std::string> only;
  int repeat = 3;
  double ref_rtol = 1e-8;
  bool no_energy = false;
  bool no_baselines = false;
  bool no_reference = false;
  std::vector<double> rtols = {1e-4, 1e-6};
  std::vector<double> ros_rtols = {1e-4, 1e-5};  ///< ROS34PW2's own settings
  std::vector<double> ros2_rtols;                ///< ROS2's (none by default)
  std::string callgrind;                         ///< "integrator:rtol[:aba]" of the trial to instrument
  bool articulated = false;                      ///< also CVODE and ROS34PW2 with Plant::rhsArticulated
  std::vector<double> nonlin_coefs;              ///< also CVODE with these Newton convergence coefficients
  bool interleave = false;                       ///< repeats in rounds over all rows (a loaded machine)
  std::vector<double> lie_dts;                   ///< fixed steps of the linearly implicit Euler rows [s]
};

bool wanted(const Args& a, IntegratorType t) {
  if (a.only.empty()) return true;
  return std::find(a.only.begin(), a.only.end(), bruce::model::toString(t)) != a.only.end();
}

/// One run of the benchmark: the settled snapshot, the trials, the energy runs and the report,
/// in the order run() calls them.
struct BenchRun {
  const Args& a;
  Setup S;
  int ncpu = 0;
  std::string load_start, load_end;
  bruce::model::PushParams push;
  std::string push_note;
  Track ref_track;  ///< CoM and ZMP of the reference at every tick
  std::optional<PushTrial> ref;
  std::vector<PushTrial> trials;
  std::vector<EnergyTrial> energy;
  std::unique_ptr<Plant> passive;
  nlohmann::json jratios = nlohmann::json::array();
  nlohmann::json jtargets = nlohmann::json::array();
  std::ostringstream ratios_md, targets_md;

  explicit BenchRun(const Args& args) : a(args) {}

  /// The plant standing in its initial stance; the machine and inputs header.
  void loadAndPrintHeader() {
    load_start = loadAverage();
    S.cfg = bruce::scenario::loadSimConfig(a.config);
    S.settle_rtol = a.ref_rtol;
    S.plant = bruce::scenario::makePlant(S.cfg);
    Plant& plant = *S.plant;
    bruce::scenario::placeStanding(plant, S.cfg);

    ncpu = nproc();
    std::cout << "# bench_integrators\n\n"
              << fmt::format(
                     "- version: {}\n- machine: {} CPUs (nproc), {}; load average at start {}\n- date: {}\n",
                     bruce::kVersion, ncpu, cpuModel(), load_start, utcNow())
              << fmt::format("- config: {} (elastic legs: {}, {} states, {} actuators, mass {:.3f} kg)\n",
                             a.config, S.cfg.rigid ? "no" : "yes", plant.stateSize(), plant.numActuators(),
                             plant.totalMass())
              << fmt::format(
                     "- budget: {:g} s wall per trial; CVODE trials repeated {} x (min wall reported)\n\n",
                     a.budget, a.repeat)
              << std::flush;
  }

  /// Settles once (CVODE at the reference rtol) and moves the push into the trial window if needed.
  void settleAndPlacePush() {
    Plant& plant = *S.plant;
    // --- Settle once ---------------------------------------------------------------------------
    {
      IntegratorOptions so;
      so.type = IntegratorType::Cvode;
      so.cvode.rtol = S.settle_rtol;
      bruce::control::JointPd pd(S.cfg.controller.pd);
      Simulation sim(plant, so, S.cfg.control_dt);
      sim.setController(&pd);
      sim.start();
      const auto w = Clock::now();
      if (S.cfg.settle > 0) sim.settle(S.cfg.settle, S.cfg.settle_damping);
      S.settle_wall = std::chrono::duration<double>(Clock::now() - w).count();
      S.pd_ref = pd.reference();
      S.snap = sim.snapshot();
    }
    // The push must fall inside the trial window.
    push = plant.push();
    push_note = "config";
    if (!push.enabled || push.start <= S.snap.t || push.start + push.duration >= S.snap.t + kTrialDuration) {
      push.enabled = true;
      push.start = S.snap.t + kPushDelay;
      plant.setPush(push);
      push_note = "moved to snapshot + 0.5 s";
    }
    S.t_push = push.start;
    std::cout
        << fmt::format(
               "Settled {:g} s (damping {:g}) with CVODE rtol {:g} in {:.2f} s wall; snapshot at t = {:g} s. "
               "Push: {:g} N x {:g} ms at t = {:g} s ({}), trial window [{:g}, {:g}] s.\n\n",
               S.cfg.settle, S.cfg.settle_damping, S.settle_rtol, S.settle_wall, S.snap.t,
               push.force_W.norm(), 1e3 * push.duration, push.start, push_note, S.snap.t,
               S.snap.t + kTrialDuration)
        << std::flush;
  }

  /// The reference row: CVODE at --ref-rtol over the same window.
  void runReference() {
    // --- Reference -----------------------------------------------------------------------------
    const Variant ref_v = [&] {
      Variant v = makeVariant(IntegratorType::Cvode, a.ref_rtol);
      v.name = "cvode reference";
      return v;
    }();
    if (!a.no_reference) {
      std::cerr << "bench: reference (cvode rtol " << a.ref_rtol << ") ..." << std::endl;
      // The reference gets a larger budget: every other row's accuracy depends on it.
      ref = runPushTrial(S, ref_v, 5.0 * a.budget, nullptr, &ref_track);
    }
  }

  /// Every variant on the standard trial; cheap CVODE trials repeated (minimum wall).
  void runTrials() {
    // --- The trials ----------------------------------------------------------------------------
    const std::vector<double>& rtols = a.rtols;
    std::vector<Variant> variants;
    for (double rt : rtols)
      for (IntegratorType t :
           {IntegratorType::Cvode, IntegratorType::RungeKuttaMerson, IntegratorType::CPodes})
        if (wanted(a, t)) variants.push_back(makeVariant(t, rt));
    if (wanted(a, IntegratorType::Ros34pw2))
      for (double rt : a.ros_rtols) variants.push_back(makeVariant(IntegratorType::Ros34pw2, rt));
    if (wanted(a, IntegratorType::Ros2))
      for (double rt : a.ros2_rtols) variants.push_back(makeVariant(IntegratorType::Ros2, rt));
    if (a.articulated) {
      auto aba = [](Variant v) {
        v.opt.articulated_rhs = true;
        v.name += " (ABA RHS)";
        return v;
      };
      if (wanted(a, IntegratorType::Cvode))
        for (double rt : rtols) variants.push_back(aba(makeVariant(IntegratorType::Cvode, rt)));
      if (wanted(a, IntegratorType::Ros34pw2))
        for (double rt : a.ros_rtols) variants.push_back(aba(makeVariant(IntegratorType::Ros34pw2, rt)));
      if (wanted(a, IntegratorType::Ros2))
        for (double rt : a.ros2_rtols) variants.push_back(aba(makeVariant(IntegratorType::Ros2, rt)));
    }
    // The fixed-step linearly implicit Euler (the semi-implicit scheme of MuJoCo-class engines)
    // on the articulated-body RHS: the baseline rows of the work-precision figure (rtol unused:
    // the rows carry their step there, as bench_vs_mujoco's do).
    for (double h : a.lie_dts) {
      Variant v = makeVariant(IntegratorType::LinearlyImplicitEuler, h);  // the rtol column: the step
      v.opt.cvode.max_step = h;
      v.opt.articulated_rhs = true;
      v.name = "lieuler (ABA RHS)";
      variants.push_back(v);
    }
    if (wanted(a, IntegratorType::Cvode))
      for (double c : a.nonlin_coefs)
        for (double rt : rtols) {
          Variant v = makeVariant(IntegratorType::Cvode, rt);
          v.opt.cvode.nonlin_conv_coef = c;
          v.name += fmt::format(" (conv. coef. {:g})", c);
          variants.push_back(v);
        }
    if (wanted(a, IntegratorType::Cvode) && !a.no_baselines)
      for (double rt : rtols) {
        variants.push_back(makeVariant(IntegratorType::Cvode, rt, false, true));
        variants.push_back(makeVariant(IntegratorType::Cvode, rt, true, false));
      }

    std::vector<bool> repeatable;
    for (const Variant& v : variants) {
      std::cerr << fmt::format("bench: {} rtol {:g} ...", v.name, v.opt.cvode.rtol) << std::flush;
      const bool instrument =
          !a.callgrind.empty() &&
          a.callgrind == fmt::format("{}:{:g}{}", bruce::model::toString(v.opt.type), v.opt.cvode.rtol,
                                     v.opt.articulated_rhs ? ":aba" : "") &&
          v.opt.cvode.use_system_jacobian && v.opt.cvode.eigen_lu && v.opt.cvode.nonlin_conv_coef == 0;
      PushTrial T = runPushTrial(S, v, a.budget, &ref_track, nullptr, instrument);
      // Cheap trials are repeated: the machine is shared, the minimum is the least disturbed.
      repeatable.push_back(!isSimbody(v.opt) && !T.run.budget_hit && !T.run.failed && T.run.wall < 20.0);
      if (repeatable.back() && !a.interleave)
        for (int k = 1; k < a.repeat; ++k) repeatOnce(T);
      std::cerr << fmt::format(" {:.2f} s wall, x{:.3f} real time {}\n", T.run.wall, T.run.rtf(),
                               noteOf(T.run));
      trials.push_back(std::move(T));
    }
    // --interleave: the repeats in rounds over all rows, so that a change of the machine's load
    // during the run reaches every row alike rather than the rows that happened to run then.
    if (a.interleave)
      for (int k = 1; k < a.repeat; ++k) {
        std::cerr << fmt::format("bench: round {} of {} ...", k + 1, a.repeat) << std::flush;
        for (std::size_t i = 0; i < trials.size(); ++i)
          if (repeatable[i]) repeatOnce(trials[i]);
        std::cerr << "\n";
      }
  }

  /// One more run of a repeatable trial: its wall and CPU times become the minima (the counters and
  /// errors are the same: every run is deterministic).
  void repeatOnce(PushTrial& T) {
    PushTrial T2 = runPushTrial(S, T.v, a.budget, &ref_track, nullptr);
    T.wall_min = std::min(T.wall_min, T2.run.wall);
    T.wall_max = std::max(T.wall_max, T2.run.wall);
    T.cpu_min = std::min(T.cpu_min, T2.run.cpu);
    ++T.repeats;
    T.run.wall = T.wall_min;
    T.run.cpu = T.cpu_min;
  }

  /// Energy drift of the passive robot for every integrator and rtol.
  void runEnergyTrials() {
    const std::vector<double>& rtols = a.rtols;
    // --- Energy drift --------------------------------------------------------------------------
    if (!a.no_energy) {
      bruce::model::PlantParams pp = S.cfg.plant_params;
      if (S.cfg.rigid) pp.makeRigid();
      pp.removeDamping();
      pp.contact.enabled = false;
      passive = std::make_unique<Plant>(S.cfg.urdf, pp);
      bruce::model::PushParams nopush = passive->push();
      nopush.enabled = false;
      passive->setPush(nopush);
      perturbPassive(*passive, S.cfg);
      const Eigen::VectorXd y0 = passive->state();
      for (double rt : rtols)
        for (IntegratorType t :
             {IntegratorType::Cvode, IntegratorType::RungeKuttaMerson, IntegratorType::CPodes})
          if (wanted(a, t)) {
            const Variant v = makeVariant(t, rt);
            std::cerr << fmt::format("bench: energy {} rtol {:g} ...", v.name, rt) << std::flush;
            energy.push_back(runEnergyTrial(*passive, S.cfg, y0, v, a.budget));
            const EnergyTrial& E = energy.back();
            std::cerr << fmt::format(" {:.2f} s wall, drift {:.3g} J {}\n", E.run.wall, E.max_drift,
                                     noteOf(E.run));
          }
    }
  }

  /// Ratios of real-time factors at equal tolerance and the targets they meet.
  void computeRatios() {
    const std::vector<double>& rtols = a.rtols;
    // --- Ratios --------------------------------------------------------------------------------
    auto find = [&](IntegratorType t, double rt, bool an, bool eig) -> const PushTrial* {
      for (const PushTrial& T : trials)
        if (T.v.opt.type == t && T.v.opt.cvode.rtol == rt && T.v.opt.cvode.use_system_jacobian == an &&
            T.v.opt.cvode.eigen_lu == eig && !T.run.failed && T.run.simulated() > 0)
          return &T;
      return nullptr;
    };
    for (double rt : rtols) {
      const PushTrial* cv = find(IntegratorType::Cvode, rt, true, true);
      const PushTrial* rk = find(IntegratorType::RungeKuttaMerson, rt, true, true);
      const PushTrial* cp = find(IntegratorType::CPodes, rt, true, true);
      const PushTrial* dq = find(IntegratorType::Cvode, rt, false, true);
      const PushTrial* sl = find(IntegratorType::Cvode, rt, true, false);
      nlohmann::json r = {{"rtol", rt}};
      if (cv && (rk || cp)) {
        const PushTrial* best = (rk && (!cp || rk->run.rtf() > cp->run.rtf())) ? rk : cp;
        const double s = cv->run.rtf() / best->run.rtf();
        r["cvode_over_best_simbody"] = s;
        r["best_simbody"] = best->v.name;
        r["best_simbody_partial"] = best->run.budget_hit;
        ratios_md << fmt::format("- rtol {:g}: CVODE / best Simbody integrator ({}{}) = **{:.1f}x**\n", rt,
                                 best->v.name, best->run.budget_hit ? ", partial run" : "", s);
        jtargets.push_back(
            {{"target",
              fmt::format("CVODE >= 3x faster than the better Simbody integrator at rtol {:g}", rt)},
             {"measured", s},
             {"met", s >= 3.0}});
        targets_md << fmt::format(
            "- CVODE >= 3x the better of RKM/CPodes at rtol {:g}: measured {:.1f}x -> **{}**\n", rt, s,
            s >= 3.0 ? "met" : "NOT met");
      }
      if (cv && dq) {
        const double s = cv->run.rtf() / dq->run.rtf();
        r["analytic_over_dq_jacobian"] = s;
        ratios_md << fmt::format("- rtol {:g}: CVODE analytic / difference-quotient Jacobian = **{:.2f}x**\n",
                                 rt, s);
      }
      if (cv && sl) {
        const double s = cv->run.rtf() / sl->run.rtf();
        r["eigen_lu_over_sundials_lu"] = s;
        ratios_md << fmt::format("- rtol {:g}: CVODE Eigen LU / SUNDIALS dense LU = **{:.2f}x**\n", rt, s);
      }
      if (cv && (rt == 1e-4 || rt == 1e-6)) {
        const double need = rt == 1e-4 ? 4.0 : 2.0;
        jtargets.push_back({{"target", fmt::format("CVODE real-time factor >= {:g} at rtol {:g}", need, rt)},
                            {"measured", cv->run.rtf()},
                            {"met", cv->run.rtf() >= need}});
        targets_md << fmt::format(
            "- CVODE real-time factor >= {:g} at rtol {:g}: measured {:.2f} -> **{}**\n", need, rt,
            cv->run.rtf(), cv->run.rtf() >= need ? "met" : "NOT met");
      }
      jratios.push_back(r);
    }
    rosenbrockTarget(find);
  }

  /// Issue 18's target: the fastest ROS34PW2 row whose max CoM error is no larger than CVODE's at
  /// rtol 1e-6 must reach RTF >= 10 and >= 5x that CVODE row (same run).
  template <class Find>
  void rosenbrockTarget(Find&& find) {
    const PushTrial* cv6 = find(IntegratorType::Cvode, 1e-6, true, true);
    if (!cv6 || !(cv6->max_com_err >= 0)) return;
    const PushTrial* best = nullptr;
    for (const PushTrial& T : trials)
      if (T.v.opt.type == IntegratorType::Ros34pw2 && !T.run.failed && !T.run.budget_hit &&
          T.max_com_err <= cv6->max_com_err && (!best || T.run.rtf() > best->run.rtf()))
        best = &T;
    if (!best) {
      targets_md << fmt::format(
          "- ROS34PW2 at CVODE 1e-6's max CoM error ({:.2e} mm): no ROS34PW2 row reaches it\n",
          1e3 * cv6->max_com_err);
      return;
    }
    const double ratio = best->run.rtf() / cv6->run.rtf();
    const bool met = best->run.rtf() >= 10.0 && ratio >= 5.0;
    const double ratio_cpu = best->run.rtfCpu() / cv6->run.rtfCpu();
    ratios_md << fmt::format(
        "- {} rtol {:g} (max CoM err {:.2e} mm) / CVODE rtol 1e-6 ({:.2e} mm) = **{:.2f}x** (CPU time: "
        "{:.2f}x)\n",
        best->v.name, best->v.opt.cvode.rtol, 1e3 * best->max_com_err, 1e3 * cv6->max_com_err, ratio,
        ratio_cpu);
    jtargets.push_back(
        {{"target", "ROS34PW2 at CoM error <= CVODE rtol 1e-6: RTF >= 10 and >= 5x CVODE 1e-6"},
         {"ros_rtol", best->v.opt.cvode.rtol},
         {"row", best->v.name},
         {"rtf", best->run.rtf()},
         {"rtf_cpu", best->run.rtfCpu()},
         {"over_cvode_1e-6", ratio},
         {"over_cvode_1e-6_cpu", ratio_cpu},
         {"met", met}});
    targets_md << fmt::format(
        "- ROS34PW2 at a CoM error <= CVODE rtol 1e-6's: RTF >= 10 and >= 5x CVODE: measured RTF {:.2f}, "
        "{:.2f}x ({}, rtol {:g}) -> **{}** (CPU time: RTF {:.2f}, {:.2f}x)\n",
        best->run.rtf(), ratio, best->v.name, best->v.opt.cvode.rtol, met ? "met" : "NOT met",
        best->run.rtfCpu(), ratio_cpu);
  }

  /// The Markdown report on stdout.
  void printMarkdown() const {
    // --- Markdown ------------------------------------------------------------------------------
    std::cout
        << "## Standard trial (2 s, settled robot, default push, elastic legs)\n\n"
        << "| run | rtol | Jacobian | LU | sim. t [s] | wall [s] | RTF | CPU [s] | RTF (CPU) | steps | RHS | "
           "RHS (Jac) | Jac | lin. setups | Newton it. | Newton fail | err. fail | peak dev. [mm] | final "
           "CoM "
           "err [mm] | max CoM err [mm] | max ZMP err [mm] | note |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    auto row = [&](const PushTrial& T) {
      const bool sb = isSimbody(T.v.opt);
      const SimulationCounters& c = T.run.counters;
      std::string note = noteOf(T.run);
      if (T.repeats > 1)
        note += fmt::format("{}wall min of {} ({:.2f}-{:.2f} s)", note.empty() ? "" : "; ", T.repeats,
                            T.wall_min, T.wall_max);
      if (T.run.max_time_lead > 1e-9)
        note += fmt::format("{}state up to {:.3g} ms past the tick", note.empty() ? "" : "; ",
                            1e3 * T.run.max_time_lead);
      std::cout << fmt::format(
          "| {} | {:g} | {} | {} | {:.3f} | {:.2f} | {:.3f} | {:.2f} | {:.3f} | {} | {} | {} | {} | {} | {} "
          "| "
          "{} | {} | {} | {} | {} | {} | {} |\n",
          T.v.name, T.v.opt.cvode.rtol, jacName(T.v.opt), luName(T.v.opt), T.run.simulated(), T.run.wall,
          T.run.rtf(), T.run.cpu, T.run.rtfCpu(), c.steps, c.rhs_evals, cnt(c.rhs_evals_jacobian, !sb),
          cnt(c.jacobian_evals, !sb), cnt(c.linear_setups, !sb), c.newton_iterations, c.newton_failures,
          c.error_test_failures, fmtOrDash(1e3 * T.peak_dev, "{:.3f}"),
          fmtOrDash(1e3 * T.final_com_err, "{:.2e}"), fmtOrDash(1e3 * T.max_com_err, "{:.2e}"),
          fmtOrDash(1e3 * T.max_zmp_err, "{:.2e}"), note);
    };
    if (ref) row(*ref);
    for (const PushTrial& T : trials) row(T);
    std::cout << "\nRTF = simulated time / wall time inside Simulation::step(); RTF (CPU) the same over "
                 "the thread's CPU time there (what the row costs without the other processes' time "
                 "slices; equal to RTF on an idle machine). lieuler rows: the rtol column is the fixed step "
                 "[s]. CoM errors are against the "
                 "reference "
                 "at the same tick. n/a: Simbody's Integrator interface does not expose the count.\n\n";

    std::cout << "## Ratios (real-time factors at equal tolerance)\n\n" << ratios_md.str() << "\n";
    std::cout << "## Targets\n\n" << targets_md.str() << "\n";

    if (!energy.empty()) {
      std::cout << "## Energy drift (passive: no contacts, no damping, no controller, gravity on, 2 s)\n\n"
                << fmt::format(
                       "E(0) = {:.4f} J, of which {:.4f} J kinetic + elastic + servo (E(0) - m g z_com); "
                       "scale = max(|E(0)|, 1/2 m (g 2 s)^2) = {:.2f} J (the robot falls freely).\n\n",
                       energy.front().e0, energy.front().e_int0, energy.front().scale)
                << "| integrator | rtol | sim. t [s] | wall [s] | RTF | steps | RHS | max abs(E - E0) [J] | "
                   "drift / scale | drift / (E0 - m g z) | note |\n"
                << "|---|---|---|---|---|---|---|---|---|---|---|\n";
      for (const EnergyTrial& E : energy)
        std::cout << fmt::format(
            "| {} | {:g} | {:.3f} | {:.2f} | {:.3f} | {} | {} | {:.3e} | {:.2e} | {:.2e} | {} |\n", E.v.name,
            E.v.opt.cvode.rtol, E.run.simulated(), E.run.wall, E.run.rtf(), E.run.counters.steps,
            E.run.counters.rhs_evals, E.max_drift, E.rel(), E.max_drift / std::abs(E.e_int0), noteOf(E.run));
      std::cout << "\n";
    }
    std::cout << fmt::format("Load average at start {}, at end {} ({} logical CPUs).\n", load_start, load_end,
                             ncpu);
  }

  /// The JSON report (--json), written atomically.
  void writeJson() const {
    // --- JSON ----------------------------------------------------------------------------------
    if (!a.json.empty()) {
      nlohmann::json j;
      j["program"] = "bench_integrators";
      j["version"] = bruce::kVersion;
      j["machine"] = {{"nproc", ncpu},
                      {"cpu_model", cpuModel()},
                      {"date_utc", utcNow()},
                      {"load_average_start", load_start},
                      {"load_average_end", load_end}};
      j["inputs"] = {
          {"config", a.config},
          {"urdf", S.cfg.urdf},
          {"plant", S.cfg.plant},
          {"rigid", S.cfg.rigid},
          {"budget_s", a.budget},
          {"repeat", a.repeat},
          {"only", a.only},
          {"trial_duration_s", kTrialDuration},
          {"control_dt_s", S.cfg.control_dt},
          {"controller", {{"type", "pd"}, {"kp", S.cfg.controller.pd.kp}, {"kd", S.cfg.controller.pd.kd}}},
          {"settle",
           {{"duration_s", S.cfg.settle},
            {"damping", S.cfg.settle_damping},
            {"rtol", S.settle_rtol},
            {"wall_time_s", S.settle_wall}}},
          {"snapshot_time_s", S.snap.t},
          {"push",
           {{"start_s", push.start},
            {"duration_s", push.duration},
            {"force_N", {push.force_W.x(), push.force_W.y(), push.force_W.z()}},
            {"source", push_note}}}};
      auto trialJson = [&](const PushTrial& T) {
        nlohmann::json t = variantJson(T.v);
        t["run"] = toJson(T.run);
        if (isSimbody(T.v.opt))  // not exposed by Simbody's Integrator interface
          for (const char* k : {"rhs_evals_jacobian", "jacobian_evals", "linear_setups"})
            t["run"]["counters"][k] = nullptr;
        t["repeats"] = T.repeats;
        t["wall_time_min_s"] = T.wall_min;
        t["wall_time_max_s"] = T.wall_max;
        t["push_reached"] = T.push_reached;
        t["peak_com_deviation_m"] = jsonNum(T.peak_dev);
        t["final_com_error_m"] = jsonNum(T.final_com_err);
        t["max_com_error_m"] = jsonNum(T.max_com_err);
        t["max_zmp_error_m"] = jsonNum(T.max_zmp_err);
        t["final_com_m"] = {T.final_com.x(), T.final_com.y(), T.final_com.z()};
        t["note"] = noteOf(T.run);
        return t;
      };
      if (ref) j["reference"] = trialJson(*ref);
      j["trials"] = nlohmann::json::array();
      for (const PushTrial& T : trials) j["trials"].push_back(trialJson(T));
      j["energy"] = nlohmann::json::array();
      for (const EnergyTrial& E : energy) {
        nlohmann::json e = variantJson(E.v);
        e["run"] = toJson(E.run);
        e["e0_J"] = E.e0;
        e["e_internal0_J"] = E.e_int0;
        e["scale_J"] = E.scale;
        e["max_drift_J"] = E.max_drift;
        e["relative_drift"] = E.rel();
        e["note"] = noteOf(E.run);
        j["energy"].push_back(e);
      }
      j["ratios"] = jratios;
      j["targets"] = jtargets;
      bruce::writeFileAtomic(a.json, j.dump(2) + "\n");
      std::cerr << "bench: -> " << a.json << "\n";
    }
  }
};

int run(const Args& a) {
  BenchRun B(a);
  B.loadAndPrintHeader();
  B.settleAndPlacePush();
  B.runReference();
  B.runTrials();
  B.runEnergyTrials();
  B.load_end = loadAverage();
  B.computeRatios();
  B.printMarkdown();
  B.writeJson();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Cost and accuracy of CVODE, RungeKuttaMerson and CPodes on the standard 2 s push trial, "
      "and energy drift of a passive run"};
  Args a;
  app.add_option("--config,-c", a.config, "run configuration (YAML)")->capture_default_str();
  app.add_option("--budget", a.budget, "wall-time budget per trial [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--json", a.json, "write the figures as JSON to this file");
  app.add_option("--only", a.only, "integrators to run (cvode, rkm, cpodes); default all")
      ->delimiter(',')
      ->check(CLI::IsMember({"cvode", "rkm", "cpodes", "ros34pw2", "ros2"}));
  app.add_option("--repeat", a.repeat, "repeats of each cheap CVODE trial (min wall reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_option("--ref-rtol", a.ref_rtol, "rtol of the settling and reference CVODE runs")
      ->capture_default_str();
  app.add_flag("--no-energy", a.no_energy, "skip the passive energy-drift runs");
  app.add_option("--rtols", a.rtols, "relative tolerances of the trials")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--ros-rtols", a.ros_rtols, "relative tolerances of the ROS34PW2 trials")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--ros2-rtols", a.ros2_rtols, "relative tolerances of the ROS2 trials (none by default)")
      ->delimiter(',');
  app.add_flag("--no-baselines", a.no_baselines,
               "skip CVODE's difference-quotient Jacobian and SUNDIALS-LU runs");
  app.add_flag("--no-reference", a.no_reference, "skip the reference run (no accuracy columns)");
  app.add_flag(
      "--articulated", a.articulated,
      "also run CVODE and ROS34PW2 with the articulated-body right-hand side (Plant::rhsArticulated)");
  app.add_option("--nonlin-conv-coefs", a.nonlin_coefs,
                 "also run CVODE with these Newton convergence coefficients (CVODE's default 0.1)")
      ->delimiter(',');
  app.add_option("--lie-dts", a.lie_dts,
                 "also run the fixed-step linearly implicit Euler method with these steps [s] (each divides "
                 "the control period), on the articulated-body RHS")
      ->delimiter(',')
      ->check(CLI::Range(1e-7, 1e-3));
  app.add_flag("--interleave", a.interleave,
               "run the repeats in rounds over all rows instead of back to back per row (a machine "
               "whose load changes during the run)");
  app.add_option("--callgrind", a.callgrind,
                 "instrument this trial only, e.g. cvode:1e-06 (run under valgrind --tool=callgrind "
                 "--instr-atstart=no)");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(a);
  } catch (const bruce::InputError& e) {
    std::cerr << "bench_integrators: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench_integrators: " << e.what() << "\n";
    return 3;
  }
}
