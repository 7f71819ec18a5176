// bruce verify: the numerical Lyapunov-decrease audit of the PSC law (docs/theory.md section 4, docs/psc.md).
// Settle under the joint PD, snapshot, hand over to PSC, push, and audit every control step from
// the simulator's true state and parameters while the controller runs on its own model
// (--plant-controller). --sweep runs impulses, model mismatch and integrator tolerances on both
// cores and tabulates the largest running residual against the push energy.
#include "bruce/common/error.hpp"
#include "bruce/control/psc.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/evaluate.hpp"
#include "bruce/scenario/audit.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/scenario/controllers.hpp"
#include "bruce/scenario/psc_run.hpp"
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
#include "stages.hpp"
#include "states_file.hpp"
#include "svg_plot.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>

namespace bruce::app {

namespace {

struct VerifyArgs {
  SimOptions sim;  // --plant: the simulator's
  std::string out;
  std::string plant_controller;  // controller's model
  double settle = 2.0;
  double pre = 0.5;
  double window = 2.0;
  double force = 0;  // push amplitude along +x [N], 0 = the config's
  double tol_step = 0.01;
  double tol_trial = 0.01;
  double k_scale = 1, d_scale = 1, j_scale = 1;
  double inject = 0;                 // [J] added to r_k at inject_time (negative control)
  double inject_time = -1;           // [s] after the push start
  std::optional<double> audit_rtol;  // the integrator rtol after the hand-over (a --sweep case's)
  std::optional<double> direction;   // [deg from +x towards +y] in the ground plane (campaigns)
  std::optional<double> impulse;     // [N s]: the push amplitude is impulse / the config's duration
  bool no_improvement = false;       // --compensation: leave out the improvement trials (regions)
  int audit_substeps = 1;            // > 1: sample the contacts' power within each step (a measurement)
  bool sweep = false;
  int jobs = 2;
  std::string compensation;  // an export folder (bruce train / pipeline): CF-IL-CIC under PSC
  std::string formulation;   // "": the config's controller.psc.formulation
  std::string playback;      // "" or "triggered": the export's player; "time-indexed": from the push tick
  // Which options the command line gave (--compensation takes the others from the export).
  bool config_given = false, settle_given = false, pre_given = false, window_given = false;
};

struct Case {
  std::string group, label;
  double force_x = 0;  ///< [N]; every case is given one, and its rtol (the configuration's or the sweep's)
  double k_scale = 1, d_scale = 1, j_scale = 1;
  double rtol = 0;
  bool compensation = false;            ///< play Shared::play (CF-IL-CIC)
  std::optional<double> direction_deg;  ///< the push along (cos, sin, 0) instead of +x
};

struct CaseResult {
  Case c;
  scenario::AuditSummary s;
  std::vector<scenario::AuditRow> rows;
  control::PscCounters pc;
  bool fell = false, integration_failed = false;
  std::string failure;
  nlohmann::json failure_block;  // null, or the failure block of run_folder.hpp
  double impulse = 0, energy_ref = 0, wall = 0, t_push = 0, mass = 0;
  nlohmann::json result;         // a --sweep case: its resultJson(), read back from its summary.json
  std::vector<Observation> obs;  // with keep_rows: the replay (states.csv)
  std::vector<Eigen::Vector3d> push_force;
  long player_triggers = 0, trigger_tick = -1, push_tick = 0;
  control::PscFormulation formulation = control::PscFormulation::MinNorm;
  bool tank_spring = false;  // tank with the spring energy in the storage (docs/psc.md section 11)
  bool recovered() const { return !fell && !integration_failed; }
};

struct Shared {
  scenario::SimConfig cfg;
  model::PlantParams ctrl_params;  // the controller's own plant.yaml
  model::Snapshot snap;
  VerifyArgs a;
  scenario::CompensationPlayback play;  // --compensation
};

/// One audited PSC run from the shared snapshot, on `plant` (owned by the calling thread).
CaseResult runCase(model::Plant& plant, const Shared& sh, const Case& c, bool keep_rows) {
  CaseResult r;
  r.c = c;
  const auto w0 = std::chrono::steady_clock::now();
  scenario::AuditedPscSpec spec;
  spec.push = sh.cfg.push;
  spec.push.enabled = c.force_x != 0;
  spec.push.force_W = Eigen::Vector3d(c.force_x, 0, 0);
  if (c.direction_deg) spec.push.force_W = groundForce(c.force_x, *c.direction_deg);
  spec.push.start = sh.snap.t + sh.a.pre;
  spec.push.count = 1;
  r.t_push = spec.push.start;
  r.mass = plant.totalMass();
  r.impulse = spec.push.impulse().norm();
  // The tolerance scale: the push energy |impulse|^2 / (2 m); without a push, the paper's
  // 0.2 N s push on this robot.
  r.energy_ref = r.impulse > 0 ? r.impulse * r.impulse / (2 * r.mass) : 0.04 / (2 * r.mass);

  spec.actuators = scenario::pscActuators(sh.ctrl_params);
  spec.actuators.stiffness *= c.k_scale;
  spec.actuators.motor_damping *= c.d_scale;
  spec.actuators.motor_inertia *= c.j_scale;
  spec.options = sh.cfg.controller.psc.options;
  spec.integrator = sh.cfg.integrator;
  spec.integrator.cvode.rtol = c.rtol;
  spec.sensing = sh.cfg.sensing;
  spec.urdf = sh.cfg.urdf;
  spec.control_dt = sh.cfg.control_dt;
  spec.audit.energy_ref = r.energy_ref;
  spec.audit.tol_step = sh.a.tol_step;
  spec.audit.tol_trial = sh.a.tol_trial;
  spec.t_end = spec.push.start + sh.a.window;
  spec.inject = sh.a.inject;
  spec.inject_at = sh.a.inject != 0 && sh.a.inject_time >= 0 ? spec.push.start + sh.a.inject_time : -1;
  spec.keep_rows = keep_rows;
  spec.audit_substeps = sh.a.audit_substeps;
  if (c.compensation) spec.compensation = sh.play;
  scenario::AuditedPscRun run = scenario::runAuditedPsc(plant, sh.snap, spec);
  r.s = run.summary;
  r.rows = std::move(run.rows);
  r.pc = run.counters;
  r.fell = run.fell;
  r.integration_failed = run.integration_failed;
  r.failure = run.failure;
  if (run.error)
    r.failure_block = integrationFailureJson(*run.error);
  else if (run.fell)
    r.failure_block = fallFailureJson(run.failure_time, run.failure);
  r.obs = std::move(run.obs);
  r.push_force = std::move(run.push_force);
  r.formulation = spec.options.formulation;
  r.tank_spring = spec.options.tank_spring_storage;
  r.player_triggers = run.player_triggers;
  r.trigger_tick = run.trigger_tick;
  r.push_tick = run.push_tick;
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  return r;
}

/// The class outside the law's assumptions (slip) and the verdict inside them (docs/psc.md section 10):
/// written when a contact did not hold in the run (so the outputs of runs without it are unchanged).
void addAssumptionClasses(const scenario::AuditSummary& s, nlohmann::json& j) {
  if (s.flag_steps[3] == 0) return;  // kFlagSlip = 1 << 3
  j["outside_assumptions"]["slip"] = {
      {"violations", s.violations_slip},
      {"steps", s.flag_steps[3]},
      {"window_steps", s.slip_window_steps},
      {"worst_window_rho_J", s.violations_slip > 0 ? s.worst_rho_slip : 0.0},
      {"worst_window_time_s", s.violations_slip > 0 ? s.worst_rho_slip_time : 0.0},
      {"rho_on_window_steps_J", s.E_model_slip},
      {"contact_energy_on_window_steps_J", s.E_contact_slip},
      {"definition",
       "violating steps whose window holds a contact that does not hold (flag slip: a point loaded above 1 N "
       "moving tangentially faster than 1 mm/s, or a point loading or unloading over the step): the law "
       "assumes contacts that hold. steps: the flagged steps; window_steps: the steps whose window holds "
       "one, over which rho_on_window_steps sums the residual and contact_energy the trapezoid at the ticks "
       "of sum v_k^T f_k"}};
  if (s.contacts_sampled) {
    j["outside_assumptions"]["slip"]["contact_energy_subtick_on_window_steps_J"] = s.E_contact_subtick;
    j["subtick"] = {{"violations", s.violations_subtick_corrected},
                    {"worst_window_rho_J", s.worst_rho_subtick_corrected},
                    {"definition",
                     "--audit-substeps: the step criterion on rho less the sub-tick parts of the contact "
                     "power and of the "
                     "plant's dissipation (their trapezoid over the sub-steps minus the one at the ticks)"}};
  }
  j["inside_assumptions"] = {
      {"violated", s.violated_inside},
      {"violations", s.violations_inside},
      {"trial_violated_on_steps_outside_the_windows", s.trial_violated_inside},
      {"max_R_model_on_steps_outside_the_windows_J", s.max_R_model_inside},
      {"definition",
       "the step criterion without the slip class: violated when a violating step's window holds no slip "
       "flag. The trial criterion is not split (an impact's residual alternates in sign over the steps after "
       "it): the result's trial_violated is the whole run's; the running sum of rho over the steps whose "
       "window holds no flag is given for information"}};
}

nlohmann::json summaryJson(const CaseResult& r) {
  const auto& s = r.s;
  nlohmann::json flags, viol;
  for (int b = 0; b < scenario::kNumAuditFlags; ++b) {
    flags[scenario::auditFlagName(b)] = s.flag_steps[static_cast<std::size_t>(b)];
    viol[scenario::auditFlagName(b)] = s.violations_by_flag[static_cast<std::size_t>(b)];
  }
  viol["no_flag"] = s.violations_unflagged;
  nlohmann::json worst_flags = nlohmann::json::array();
  for (int b = 0; b < scenario::kNumAuditFlags; ++b)
    if (s.worst_flags & (1u << b)) worst_flags.push_back(scenario::auditFlagName(b));
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  const double E = r.energy_ref;
  return {
      {"verdict", s.verdict},
      {"violated", s.violated},
      {"steps", s.steps},
      {"fell", r.fell},
      {"integration_failed", r.integration_failed},
      {"failure", r.failure_block},
      {"tolerance",
       {{"energy_ref_J", E},
        {"step_J", s.tol_step_J},
        {"trial_J", s.tol_trial_J},
        {"definition",
         "a step violates when rho_k = r_k - e_deadzone - e_sat exceeds step_J; the trial when the running "
         "sum of rho exceeds trial_J; energy_ref is the push energy |impulse|^2 / (2 m)"}}},
      {"flag_steps", flags},
      {"violations", viol},
      {"trial_violated", s.trial_violated},
      {"worst_step",
       {{"index", s.worst_step}, {"time_s", s.worst_time}, {"rho_J", s.worst_rho}, {"flags", worst_flags}}},
      {"max_R_J", num(s.max_R)},
      {"max_R_time_s", num(s.max_R_time)},
      {"max_R_percent_of_push_energy", num(100 * s.max_R / E)},
      {"max_R_model_J", num(s.max_R_model)},
      {"max_R_model_percent_of_push_energy", num(100 * s.max_R_model / E)},
      {"sum_abs_rho_J", s.sum_abs_rho},
      {"energy_balance",
       {{"equation", "V_N - V_0 = -E_diss + E_ext + E_push_dcm + E_sat + E_deadzone + E_jump + E_model"},
        {"V_0", s.V0},
        {"V_N", s.VN},
        {"E_diss", s.E_diss},
        {"E_ext", s.E_ext},
        {"E_push_dcm", s.E_push_dcm},
        {"E_sat", s.E_sat},
        {"E_deadzone", s.E_deadzone},
        {"E_jump", s.E_jump},
        {"E_model", s.E_model},
        {"closure_J", (s.VN - s.V0) - (-s.E_diss + s.E_ext + s.E_push_dcm + s.E_sat + s.E_deadzone +
                                       s.E_comp + s.E_jump + s.E_model)},
        {"H_0", s.H0},
        {"H_N", s.HN}}},
      {"controller",
       {{"steps", r.pc.steps},
        {"dead_zone_steps", r.pc.dead_zone},
        {"saturated_steps", r.pc.saturated},
        {"p_vn_switches", r.pc.p_vn_switches},
        {"infeasible_force_steps", r.pc.infeasible_force},
        {"energy_demanded_J", r.pc.energy_demanded},
        {"energy_delivered_J", r.pc.energy_delivered}}},
      {"wall_time_s", r.wall}};
}

/// summaryJson() with the compensation's term in the balance (--compensation).
nlohmann::json resultJson(const CaseResult& r) {
  nlohmann::json j = summaryJson(r);
  addAssumptionClasses(r.s, j);
  const control::PscFormulation form = r.formulation;
  if (form != control::PscFormulation::MinNorm) {
    j["formulation"] = control::pscFormulationName(form);
    j["controller"]["limited_steps"] = r.pc.limited;
    j["controller"]["limited_definition"] =
        "steps with a cap or motor limit active (the min_norm meaning of saturated_steps)";
  }
  if (form == control::PscFormulation::Tank) {
    const auto& s = r.s;
    auto& b = j["energy_balance"];
    b["equation"] =
        "V_N - V_0 = -E_diss + E_ext + E_push_dcm + E_sat + E_deadzone + E_tank + E_comp + E_jump + "
        "E_model";
    b["E_tank"] = s.E_tank;
    b["closure_J"] = (s.VN - s.V0) - (-s.E_diss + s.E_ext + s.E_push_dcm + s.E_sat + s.E_deadzone + s.E_tank +
                                      s.E_comp + s.E_jump + s.E_model);
    j["tank"] = {
        {"min_J", s.tank_min},
        {"final_J", s.tank_final},
        {"filled_J", s.tank_filled},
        {"max_R_on_V_plus_T_J", s.max_R_tank},
        {"max_R_on_V_plus_T_percent_of_push_energy", 100 * s.max_R_tank / r.energy_ref},
        {"definition",
         "E_tank: what the tank paid for undelivered power (E_sat, E_deadzone: the unpaid rest, flagged); "
         "R on V + T: docs/theory.md's residual with the tank in the storage and its fill out of W"}};
    if (r.tank_spring)
      j["tank"]["storage"] =
          "V + U_spring + T: the springs' true energy in V, the tank books the motors' measured work (no "
          "model "
          "K)";
  }
  if (!r.c.compensation) return j;
  auto& b = j["energy_balance"];
  if (form != control::PscFormulation::Tank)
    b["equation"] =
        "V_N - V_0 = -E_diss + E_ext + E_push_dcm + E_sat + E_deadzone + E_comp + E_jump + E_model";
  b["E_comp"] = r.s.E_comp;
  return j;
}

std::string rowsCsv(const std::vector<scenario::AuditRow>& rows, bool compensation, bool contacts_sampled) {
  std::ostringstream o;
  o.precision(12);
  o << "t[s],V[J],W[W],r[J],R[J],rho[J],R_model[J],rho_window[J],H[J],P_ext[W],e_sat[J],e_deadzone[J],e_jump["
       "J],"
       "e_push_dcm[J],dead_zone,"
       "saturation,infeasible_force,slip,p_vn_switch,push,violation"
    << (compensation ? ",p_comp[W],e_comp[J],comp_drives_V_up" : "")
    << (contacts_sampled ? ",e_slip_tick[J],e_slip_fine[J],e_wphys_tick[J],e_wphys_fine[J]\n" : "\n");
  for (const auto& r : rows) {
    o << r.t << ',' << r.V << ',' << r.W << ',' << r.r << ',' << r.R << ',' << r.rho << ',' << r.R_model
      << ',' << r.rho_window << ',' << r.H << ',' << r.P_ext << ',' << r.e_sat << ',' << r.e_dz << ','
      << r.e_jump << ',' << r.e_pdcm;
    for (int b = 0; b < scenario::kNumAuditFlags; ++b) o << ',' << ((r.flags >> b) & 1u);
    o << ',' << (r.violation ? 1 : 0);
    if (compensation) o << ',' << r.p_comp << ',' << r.e_comp << ',' << (r.e_comp > 0 ? 1 : 0);
    if (contacts_sampled)
      o << ',' << r.e_slip_tick << ',' << r.e_slip_fine << ',' << r.e_wphys_tick << ',' << r.e_wphys_fine;
    o << '\n';
  }
  return o.str();
}

std::string figureOf(const CaseResult& r) {
  Figure fig;
  fig.title = fmt::format(
      "bruce verify: PSC, {:.3f} N s at t = {:g} s: {} ({} unflagged of {} violating steps)", r.impulse,
      r.t_push, r.s.violated ? "violated" : "no violation", r.s.violations_unflagged, r.s.violations);
  fig.x_label = "t [s]";
  Series v{"V", {}, {}}, w{"W", {}, {}}, R{"R (sum r)", {}, {}}, Rm{"R_model (sum rho)", {}, {}};
  Series tol{"tol_trial", {}, {}}, rw{"20 ms window of rho", {}, {}};
  for (const auto& row : r.rows) {
    v.x.push_back(row.t);
    v.y.push_back(1e3 * row.V);
    w.x.push_back(row.t);
    w.y.push_back(1e3 * row.W);
    R.x.push_back(row.t);
    R.y.push_back(1e3 * row.R);
    Rm.x.push_back(row.t);
    Rm.y.push_back(1e3 * row.R_model);
    rw.x.push_back(row.t);
    rw.y.push_back(1e3 * row.rho_window);
    tol.x.push_back(row.t);
    tol.y.push_back(1e3 * r.s.tol_trial_J);
  }
  fig.panels = {Panel{"storage V (26), gravity included", "[mJ]", {v}}, Panel{"dissipation W", "[mW]", {w}},
                Panel{"running residual with saturation, dead zone and the push on the DCM", "[mJ]", {R}},
                Panel{"unexplained residual", "[mJ]", {Rm, rw, tol}}};
  return renderSvg(fig);
}

void check(const VerifyArgs& a) {
  if (!(a.settle >= 0)) throw InputError("", "--settle", "must be >= 0");
  if (!(a.pre > 0)) throw InputError("", "--pre", "must be positive");
  if (!(a.window > 0) || a.window > 600) throw InputError("", "--window", "must be in (0, 600] s");
  if (!(a.tol_step > 0)) throw InputError("", "--tol-step", "must be positive");
  if (!(a.tol_trial > 0)) throw InputError("", "--tol-trial", "must be positive");
  if (!(a.k_scale > 0) || !(a.d_scale > 0) || !(a.j_scale > 0))
    throw InputError("", "--k-scale/--d-scale/--j-scale", "must be positive");
  if (a.jobs < 1 || a.jobs > 64) throw InputError("", "--jobs", "must be in 1..64");
  if (!std::isfinite(a.force)) throw InputError("", "--force", "must be finite");
  if (a.inject != 0 && !(a.inject_time >= 0))
    throw InputError("", "--inject-time", "must be >= 0 with --inject");
  if (a.no_improvement && a.compensation.empty())
    throw InputError("", "--no-improvement", "needs --compensation");
  if (!a.playback.empty() && a.compensation.empty())
    throw InputError("", "--playback", "needs --compensation");
  if (!a.compensation.empty() && a.sweep)
    throw InputError("", "--compensation", "cannot be combined with --sweep");
  if (a.audit_substeps > 1 && a.sweep)
    throw InputError("", "--audit-substeps", "cannot be combined with --sweep");
  if (a.audit_rtol && a.sweep) throw InputError("", "--audit-rtol", "cannot be combined with --sweep");
  if ((a.direction || a.impulse) && a.sweep)
    throw InputError("", "--direction/--impulse", "cannot be combined with --sweep");
  if (a.impulse && a.force != 0) throw InputError("", "--impulse", "cannot be combined with --force");
}

nlohmann::json inputsJson(const Shared& sh) {
  const auto& a = sh.a;
  const control::PscOptions& p = sh.cfg.controller.psc.options;
  const std::string ctrl_plant = a.plant_controller.empty() ? sh.cfg.plant : a.plant_controller;
  nlohmann::json j = {{"config", a.sim.config},
                      {"config_fingerprint", fileFingerprint(a.sim.config)},
                      {"plant", sh.cfg.plant},
                      {"plant_fingerprint", fileFingerprint(sh.cfg.plant)},
                      {"plant_controller", ctrl_plant},
                      {"plant_controller_fingerprint", fileFingerprint(ctrl_plant)},
                      {"integrator", model::toString(sh.cfg.integrator.type)},
                      {"control_dt_s", sh.cfg.control_dt},
                      {"settle_s", a.settle},
                      {"pre_push_s", a.pre},
                      {"window_s", a.window},
                      {"tol_step", a.tol_step},
                      {"tol_trial", a.tol_trial},
                      {"push_duration_s", sh.cfg.push.duration},
                      {"push_link", sh.cfg.push.link},
                      {"psc",
                       {{"k_dm", p.k_dm},
                        {"k_dj", p.k_dj},
                        {"k_cm", {p.k_cm(0, 0), p.k_cm(1, 1), p.k_cm(2, 2)}},
                        {"k_cd", {p.k_cd(0, 0), p.k_cd(1, 1), p.k_cd(2, 2)}},
                        {"dead_zone", p.dead_zone},
                        {"max_psc_torque", p.max_psc_torque},
                        {"max_psc_gain", p.max_psc_gain},
                        {"nominal_cic", p.nominal_cic}}}};
  if (p.formulation != control::PscFormulation::MinNorm) {  // the default's inputs stay as they were
    auto& q = j["psc"];
    q["formulation"] = control::pscFormulationName(p.formulation);
    if (p.formulation == control::PscFormulation::Tank) {
      q["tank_initial_J"] = p.tank_initial;
      q["tank_max_J"] = p.tank_max;
      q["tank_fill"] = p.tank_fill;
      if (p.tank_spring_storage) q["tank_spring_storage"] = true;
    }
  }
  return j;
}

std::vector<Case> sweepCases(const Shared& sh) {
  const double rtol = sh.cfg.integrator.cvode.rtol;
  const double f0 = sh.cfg.push.force_W.x() != 0 ? sh.cfg.push.force_W.x() : 25.0;
  std::vector<Case> cs;
  for (double f : {2.5, 6.25, 12.5, 25.0, 37.5, 50.0, 75.0, 100.0})
    cs.push_back({"impulse", fmt::format("{:.3f} N s", f * sh.cfg.push.duration), f, 1, 1, 1, rtol, false,
                  std::nullopt});
  for (double m : {0.9, 1.1, 1.2, 1.5}) {
    cs.push_back({"mismatch", fmt::format("K x {:.2f}", m), f0, m, 1, 1, rtol, false, std::nullopt});
    cs.push_back({"mismatch", fmt::format("D x {:.2f}", m), f0, 1, m, 1, rtol, false, std::nullopt});
    cs.push_back({"mismatch", fmt::format("J x {:.2f}", m), f0, 1, 1, m, rtol, false, std::nullopt});
  }
  for (double t : {1e-3, 1e-5, 1e-6})
    if (t != rtol) cs.push_back({"rtol", fmt::format("rtol {:.0e}", t), f0, 1, 1, 1, t, false, std::nullopt});
  return cs;
}

/// --compensation: the export, read and checked; the setup it was trained with replaces the
/// defaults of --config, --rtol, --settle, --pre and --window (not what the command line gave).
ilc::CompensationExport loadCompensation(VerifyArgs& a) {
  ilc::CompensationExport c = ilc::readCompensation(a.compensation);
  if (!a.config_given) a.sim.config = c.config;
  if (!a.sim.rtol) a.sim.rtol = c.rtol;
  if (!a.settle_given) a.settle = c.trial.settle;
  if (!a.pre_given) a.pre = c.trial.warmup + c.trial.pre_push;  // the trainer's CF-CIC warm-up, then the push
  if (!a.window_given) a.window = c.trial.window + c.trial.tail;
  if (a.playback != "" && a.playback != "triggered" && a.playback != "time-indexed")
    throw InputError("", "--playback", "must be triggered or time-indexed");
  return c;
}

std::string trainedLoop(const ilc::CompensationExport& c) {
  return c.training.contains("loop") && c.training["loop"].is_string() ? c.training["loop"].get<std::string>()
                                                                       : "cic";
}

/// The improvement of the compensation with and without PSC around it: bruce evaluate's three trials
/// (no compensation, time-indexed, triggered) on the export's training setup, once with CF-CIC alone
/// and once with PSC around it (TrainerOptions::psc).
nlohmann::json improvementJson(const scenario::SimConfig& cfg, const ilc::CompensationExport& c,
                               bool triggered, double& with_psc, double& without_psc) {
  nlohmann::json j;
  for (const bool psc : {false, true}) {
    ilc::TrainerOptions o = ilc::replayOptions(c);
    o.psc = psc;
    ilc::Trainer t(cfg, o);
    const ilc::PushEvaluation ev = ilc::evaluatePush(t, c, o.trial.pre_push);
    const double imp = triggered ? ev.improvement_triggered : ev.improvement_time;
    (psc ? with_psc : without_psc) = imp;
    j[psc ? "with_psc" : "without_psc"] = {
        {"com_peak_no_compensation_m", ev.baseline.com_peak},
        {"com_peak_time_indexed_m", ev.time_indexed.com_peak},
        {"com_peak_triggered_m", ev.triggered.com_peak},
        {"steady_state_error_no_compensation_m", ev.baseline.e_ss},
        {"improvement_time_indexed",
         std::isfinite(ev.improvement_time) ? nlohmann::json(ev.improvement_time) : nlohmann::json(nullptr)},
        {"improvement_triggered", std::isfinite(ev.improvement_triggered)
                                      ? nlohmann::json(ev.improvement_triggered)
                                      : nlohmann::json(nullptr)},
        {"fell", ev.baseline.fell || ev.time_indexed.fell || ev.triggered.fell}};
  }
  j["playback"] = triggered ? "triggered" : "time-indexed";
  j["retention"] = without_psc != 0 && std::isfinite(with_psc / without_psc)
                       ? nlohmann::json(with_psc / without_psc)
                       : nlohmann::json(nullptr);
  j["definition"] =
      "improvement = (peak_1 - peak) / (peak_1 - e_ss_1) of the CoM x error (bruce evaluate), on the "
      "export's "
      "training setup; retention = with_psc / without_psc for the playback of the audited run";
  return j;
}

/// The sweep's cases as a campaign (command_cases.hpp): each case runs `bruce verify` with the
/// sweep's options and its own push, model scales and post-hand-over rtol; what the table needs is
/// read back from its summary.json (the same resultJson) and verify.csv (the violating steps).
std::vector<CaseResult> verifySweep(const VerifyArgs& a, const std::vector<Case>& cases, int jobs, bool tty) {
  std::vector<std::string> fixed = {"verify"};
  const std::vector<std::string> sim = simOptionArgs(a.sim);
  fixed.insert(fixed.end(), sim.begin(), sim.end());
  fixed.insert(fixed.end(), {"--settle", exactNumber(a.settle), "--pre", exactNumber(a.pre), "--window",
                             exactNumber(a.window), "--tol-step", exactNumber(a.tol_step), "--tol-trial",
                             exactNumber(a.tol_trial)});
  if (!a.plant_controller.empty()) fixed.insert(fixed.end(), {"--plant-controller", a.plant_controller});
  if (!a.formulation.empty()) fixed.insert(fixed.end(), {"--formulation", a.formulation});
  if (a.inject != 0)
    fixed.insert(fixed.end(),
                 {"--inject", exactNumber(a.inject), "--inject-time", exactNumber(a.inject_time)});
  CommandSweep sweep;
  sweep.name = "verify --sweep";
  sweep.command = "verify";
  sweep.axes = {{"force", "list", "N", {}},
                {"k-scale", "list", "", {}},
                {"d-scale", "list", "", {}},
                {"j-scale", "list", "", {}},
                {"audit-rtol", "list", "", {}}};
  sweep.outcome_exit_codes = {0, 1, 3};  // violated, fell and an integration failure are results
  std::vector<CommandCase> planned;
  for (const Case& c : cases) {
    CommandCase k;
    k.values = {exactNumber(c.force_x), exactNumber(c.k_scale), exactNumber(c.d_scale),
                exactNumber(c.j_scale), exactNumber(c.rtol)};
    k.args = fixed;
    for (std::size_t i = 0; i < sweep.axes.size(); ++i)
      k.args.insert(k.args.end(), {"--" + sweep.axes[i].name, k.values[i]});
    planned.push_back(std::move(k));
  }
  const std::vector<std::string> folders =
      runCommandCases(a.out + "/campaign", sweep, planned, jobs, [&](std::size_t i, double wall) {
        if (tty) std::cerr << fmt::format("verify: {} {} ({:.1f} s)\n", cases[i].group, cases[i].label, wall);
      });
  std::vector<CaseResult> results(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string file = folders[i] + "/summary.json";
    CaseResult& r = results[i];
    r.c = cases[i];
    try {
      const nlohmann::json j = nlohmann::json::parse(readFile(file));
      r.result = j.at("result");
      const nlohmann::json& x = r.result;
      auto number = [](const nlohmann::json& v) { return v.is_null() ? std::nan("") : v.get<double>(); };
      r.impulse = j.at("push").at("impulse_Ns").get<double>();
      r.energy_ref = x.at("tolerance").at("energy_ref_J").get<double>();
      r.fell = x.at("fell").get<bool>();
      r.integration_failed = x.at("integration_failed").get<bool>();
      r.s.violated = x.at("violated").get<bool>();
      r.s.steps = x.at("steps").get<long>();
      r.s.max_R = number(x.at("max_R_J"));
      r.s.max_R_model = number(x.at("max_R_model_J"));
      r.s.E_model = x.at("energy_balance").at("E_model").get<double>();
      r.s.violations_unflagged = x.at("violations").at("no_flag").get<long>();
      for (int b = 0; b < scenario::kNumAuditFlags; ++b)
        r.s.violations_by_flag[static_cast<std::size_t>(b)] =
            x.at("violations").at(scenario::auditFlagName(b)).get<long>();
      r.wall = x.at("wall_time_s").get<double>();
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(fmt::format("verify --sweep: {}: {}", file, e.what()));
    }
    // The violating steps, as the verdict counts them ("violated: N of M steps ..."; the summary
    // counts them by class only, and an integration failure keeps summary.json alone).
    if (r.s.violated && std::sscanf(r.result.at("verdict").get<std::string>().c_str(), "violated: %ld of",
                                    &r.s.violations) != 1)
      throw std::runtime_error("verify --sweep: " + file + ": unexpected verdict");
  }
  return results;
}

// summary.json's "compensation" of a run with --compensation: the export, how it played, its energy.
nlohmann::json compensationSummary(const VerifyArgs& a, const Shared& sh, const ilc::CompensationExport& comp,
                                   const CaseResult& r) {
  const auto& s = r.s;
  return {{"folder", a.compensation},
          {"fingerprint", fileFingerprint(a.compensation + "/compensation.csv")},
          {"trained_in_loop", trainedLoop(comp)},
          {"samples", comp.u.rows()},
          {"playback", sh.play.triggered ? "triggered" : "time-indexed"},
          {"player_windows", r.player_triggers},
          {"trigger_sample_after_push",
           r.trigger_tick >= 0 ? nlohmann::json(r.trigger_tick - r.push_tick) : nlohmann::json(nullptr)},
          {"E_comp_J", s.E_comp},
          {"E_comp_injected_J", s.E_comp_injected},
          {"E_comp_through_motors_J", s.E_comp_gross},
          {"steps_driving_V_up", s.comp_up_steps},
          {"definition",
           "E_comp: the compensation's energy the law did not cancel (its share of the uncancelled part of "
           "tau_f "
           "per step), a term of the balance taken out of E_sat and E_deadzone; injected: its positive part; "
           "through_motors: sum theta_dot^T tau_c dt before the cancellation; a step drives V up when its "
           "share "
           "is positive"}};
}

// The single run's lines on stdout: the verdict, the largest residuals, the balance, the
// compensation and the formulation's figures, the flags.
void printSingle(const VerifyArgs& a, const Shared& sh, const std::optional<ilc::CompensationExport>& comp,
                 const CaseResult& r, double imp_psc, double imp_cic) {
  const auto& s = r.s;
  std::cout << fmt::format("verify: PSC, {:.3f} N s, {} steps, {}\n", r.impulse, s.steps,
                           r.recovered() ? "recovered" : ("did not recover: " + r.failure));
  std::cout << "  " << s.verdict << '\n';
  std::cout << fmt::format(
      "  max R {:.3g} J ({:.2f} % of the push energy {:.3g} J), max R_model {:.3g} J ({:.2f} %)\n", s.max_R,
      100 * s.max_R / r.energy_ref, r.energy_ref, s.max_R_model, 100 * s.max_R_model / r.energy_ref);
  std::cout << fmt::format(
      "  balance: V_N - V_0 = {:.4g} = -{:.4g} (W) + {:.4g} (ext) + {:.4g} (push on DCM) + {:.4g} (sat) + "
      "{:.4g} "
      "(dead zone) + {:.4g} (jump) + {:.4g} (model) J\n",
      s.VN - s.V0, s.E_diss, s.E_ext, s.E_push_dcm, s.E_sat, s.E_deadzone, s.E_jump, s.E_model);
  if (comp) std::cout << fmt::format("           + {:.4g} (compensation, E_comp) J\n", s.E_comp);
  if (comp) {
    std::cout << fmt::format(
        "  compensation ({}, trained with {}): {:.4g} J through the motors, {:.4g} J not cancelled "
        "(E_comp), "
        "{:.4g} J injected on {} steps driving V up\n",
        sh.play.triggered ? "triggered" : "time-indexed", trainedLoop(*comp), s.E_comp_gross, s.E_comp,
        s.E_comp_injected, s.comp_up_steps);
    if (!a.no_improvement)
      std::cout << fmt::format("  improvement: {} without PSC, {} with PSC (retention {})\n",
                               percent(imp_cic), percent(imp_psc),
                               imp_cic != 0 ? percent(imp_psc / imp_cic) : "n/a");
  }
  if (r.formulation != control::PscFormulation::MinNorm)
    std::cout << fmt::format("  formulation {}: {} steps with a cap or motor limit active\n",
                             control::pscFormulationName(r.formulation), r.pc.limited);
  if (r.formulation == control::PscFormulation::Tank)
    std::cout << fmt::format(
        "  tank: paid {:.4g} J (E_tank), lowest {:.4g} J, last {:.4g} J, filled {:.4g} J; max R on V + T "
        "{:.3g} J "
        "({:.2f} % of the push energy)\n",
        s.E_tank, s.tank_min, s.tank_final, s.tank_filled, s.max_R_tank, 100 * s.max_R_tank / r.energy_ref);
  std::cout << "  flags:";
  for (int b = 0; b < scenario::kNumAuditFlags; ++b)
    std::cout << ' ' << scenario::auditFlagName(b) << '=' << s.flag_steps[static_cast<std::size_t>(b)];
  std::cout << "\n  -> " << a.out << "/summary.json, verify.csv, figure.svg\n";
}

// One audited run from the settled snapshot (`f_cfg` the push amplitude): its folder and its lines.
int verifySingle(const VerifyArgs& a, const Shared& sh, model::Plant& plant,
                 const std::optional<ilc::CompensationExport>& comp, double f_cfg, nlohmann::json& j) {
  const Case c{"single",
               "single",
               f_cfg,
               a.k_scale,
               a.d_scale,
               a.j_scale,
               a.audit_rtol ? *a.audit_rtol : sh.cfg.integrator.cvode.rtol,
               comp.has_value(),
               a.direction};
  const CaseResult r = runCase(plant, sh, c, true);
  double imp_psc = 0, imp_cic = 0;
  if (comp) {
    j["compensation"] = compensationSummary(a, sh, *comp, r);
    if (!a.no_improvement)
      j["improvement"] = improvementJson(sh.cfg, *comp, sh.play.triggered, imp_psc, imp_cic);
  }
  j["push"] = {{"force_x_N", c.force_x}, {"impulse_Ns", r.impulse}, {"start_s", r.t_push}};
  if (a.direction) {  // the amplitude along the direction (force_x_N is then its size)
    j["push"]["direction_deg"] = *a.direction;
    const Eigen::Vector3d f = groundForce(c.force_x, *a.direction);
    j["push"]["force_N"] = {f.x(), f.y(), 0.0};
  }
  j["model_scale"] = {{"K", a.k_scale}, {"D", a.d_scale}, {"J", a.j_scale}};
  j["injected_J"] = a.inject;
  if (a.audit_rtol) j["inputs"]["audit_rtol"] = *a.audit_rtol;
  if (a.audit_substeps > 1) j["inputs"]["audit_substeps"] = a.audit_substeps;
  j["result"] = resultJson(r);
  if (!r.failure_block.is_null()) j["failure"] = r.failure_block;
  ensureDirectory(a.out);
  writeFileAtomic(a.out + "/verify.csv", rowsCsv(r.rows, comp.has_value(), a.audit_substeps > 1));
  writeStates(a.out + "/states.csv", plant, sh.cfg.plant, r.obs, r.push_force);  // for bruce view
  writeFileAtomic(a.out + "/figure.svg", figureOf(r));
  writeJsonAtomic(a.out + "/summary.json", j);
  printSingle(a, sh, comp, r, imp_psc, imp_cic);
  if (r.integration_failed) return 3;
  // A fall is not a pass: the audit's verdict covers the energy balance, not the recovery.
  if (r.fell) std::cout << "  the robot FELL: exit 1 whatever the audit says\n";
  return r.s.violated || r.fell ? 1 : 0;
}

// --sweep: the ladder of cases, each a run of its own; sweep.json, sweep.csv and the table.
int verifySweepRun(const VerifyArgs& a, const Shared& sh, bool tty, nlohmann::json& j) {
  // Every case is a `bruce verify` of its own, run by the campaign's runner into
  // OUT/campaign/cases/cNNNN (command_cases.hpp), jobs at a time; the table is read back from them.
  const std::vector<Case> cases = sweepCases(sh);
  const int jobs = std::min<int>(a.jobs, static_cast<int>(cases.size()));
  const auto w0 = std::chrono::steady_clock::now();
  const std::vector<CaseResult> results = verifySweep(a, cases, jobs, tty);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();

  double largest = 0;
  for (const auto& r : results)
    if (r.c.group == "impulse" && r.recovered()) largest = std::max(largest, r.impulse);
  std::ostringstream csv;
  csv.precision(10);
  csv << "group,case,impulse[Ns],rtol,K_scale,D_scale,J_scale,recovered,steps,energy_ref[J],max_R[J],max_R[%]"
         ","
         "max_R_model[J],max_R_model[%],E_model[J],violations,no_flag,dead_zone,saturation,infeasible_force,"
         "slip,"
         "p_vn_switch,push,wall[s]\n";
  std::string table = fmt::format(
      "{:<9} {:<14} {:>7} {:>5} {:>10} {:>12} {:>10} {:>7} {:>7} {:>5} {:>5} {:>5} {:>5} {:>5} {:>5}\n",
      "group", "case", "I[N s]", "rec", "max R[%]", "maxRmod[%]", "E_mod[mJ]", "viol", "noflag", "dz", "sat",
      "inf", "slip", "pvn", "push");
  nlohmann::json jr = nlohmann::json::array();
  for (const auto& r : results) {
    const auto& s = r.s;
    const auto& v = s.violations_by_flag;
    csv << r.c.group << ',' << r.c.label << ',' << r.impulse << ',' << r.c.rtol << ',' << r.c.k_scale << ','
        << r.c.d_scale << ',' << r.c.j_scale << ',' << (r.recovered() ? 1 : 0) << ',' << s.steps << ','
        << r.energy_ref << ',' << s.max_R << ',' << 100 * s.max_R / r.energy_ref << ',' << s.max_R_model
        << ',' << 100 * s.max_R_model / r.energy_ref << ',' << s.E_model << ',' << s.violations << ','
        << s.violations_unflagged;
    for (long x : v) csv << ',' << x;
    csv << ',' << r.wall << '\n';
    table += fmt::format(
        "{:<9} {:<14} {:>7.3f} {:>5} {:>10.3f} {:>12.3f} {:>10.4f} {:>7} {:>7} {:>5} {:>5} {:>5} {:>5} {:>5} "
        "{:>5}\n",
        r.c.group, r.c.label, r.impulse, r.recovered() ? "yes" : "no", 100 * s.max_R / r.energy_ref,
        100 * s.max_R_model / r.energy_ref, 1e3 * s.E_model, s.violations, s.violations_unflagged, v[0], v[1],
        v[2], v[3], v[4], v[5]);
    nlohmann::json e = r.result;
    e["group"] = r.c.group;
    e["case"] = r.c.label;
    e["impulse_Ns"] = r.impulse;
    e["rtol"] = r.c.rtol;
    e["model_scale"] = {{"K", r.c.k_scale}, {"D", r.c.d_scale}, {"J", r.c.j_scale}};
    jr.push_back(e);
  }
  j["cases"] = jr;
  j["largest_impulse_recovered_Ns"] = largest;
  j["jobs"] = jobs;
  j["wall_time_s"] = wall;
  ensureDirectory(a.out);
  writeFileAtomic(a.out + "/sweep.csv", csv.str());
  writeJsonAtomic(a.out + "/sweep.json", j);
  std::cout << fmt::format(
      "verify --sweep: {} runs on {} threads in {:.1f} s; columns: max R and max R_model as % of "
      "the push energy, violations (steps with rho > tol) by class\n",
      results.size(), jobs, wall);
  std::cout << table;
  std::cout << fmt::format("largest impulse recovered (of the ladder): {:.3f} N s\n", largest);
  std::cout << "  -> " << a.out << "/sweep.json, sweep.csv; every case's run in " << a.out
            << "/campaign/cases/ (bruce campaign collect " << a.out << "/campaign)\n";
  for (const auto& r : results)
    if (r.s.violated) return 1;
  return 0;
}

int runVerify(const VerifyArgs& given) {
  check(given);
  VerifyArgs a = given;
  std::optional<ilc::CompensationExport> comp;
  if (!a.compensation.empty()) comp = loadCompensation(a);
  Shared sh;
  sh.a = a;
  sh.cfg = loadSimConfig(a.sim);
  if (!a.formulation.empty()) {
    control::PscOptions& po = sh.cfg.controller.psc.options;
    control::setPscFormulation(po, a.formulation);  // checked by the option's IsMember
  }
  if (comp) {
    if (std::abs(comp->dt - sh.cfg.control_dt) > 1e-12)
      throw InputError(
          a.compensation + "/compensation.json", "sample_time_s",
          fmt::format("{} s differs from the config's control_dt {} s", comp->dt, sh.cfg.control_dt));
    sh.play.u = comp->u;
    sh.play.triggered = a.playback != "time-indexed";
    sh.play.rule = comp->trigger;
    sh.play.start_offset = comp->startOffset();
  }
  const std::string& own = a.plant_controller.empty() ? sh.cfg.controller.psc.plant : a.plant_controller;
  sh.ctrl_params = own.empty() ? sh.cfg.plant_params : model::loadPlantParams(own);
  if (!a.plant_controller.empty()) sh.cfg.controller.psc.plant = a.plant_controller;
  auto plant = scenario::makePlant(sh.cfg);
  if (static_cast<int>(sh.ctrl_params.actuators.size()) != plant->numActuators())
    throw InputError(sh.cfg.controller.psc.plant.empty() ? sh.cfg.plant : sh.cfg.controller.psc.plant,
                     "actuators",
                     "the controller's model has a different number of actuators than the simulator");
  // The sweep's cases settle in their own processes (verifySweep).
  if (!a.sweep) sh.snap = scenario::settledSnapshot(*plant, sh.cfg, a.settle);
  const double f_cfg =
      a.impulse ? *a.impulse / sh.cfg.push.duration : (a.force != 0 ? a.force : sh.cfg.push.force_W.x());
  const bool tty = stderrIsTerminal() || plainProgress();

  nlohmann::json j;
  j["command"] = a.sweep ? "verify --sweep" : "verify";
  j["version"] = kVersion;
  j["seed"] = sh.cfg.seed;
  j["sensing"] = sensingJson(sh.cfg);
  j["inputs"] = inputsJson(sh);
  j["wording"] = "results say 'no violation in N steps at tolerance t'; the audit is numerical, not a proof";

  if (!a.sweep) return verifySingle(a, sh, *plant, comp, f_cfg, j);
  return verifySweepRun(a, sh, tty, j);
}

}  // namespace

Action addVerify(CLI::App& app) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* sub =
      app.add_subcommand("verify", "Numerical Lyapunov-decrease audit of the PSC law (docs/psc.md)");
  const SimOptionHandles handles = addSimOptions(sub, args->sim);
  sub->add_option("--out,-o", args->out, "output folder")->required();
  sub->add_option(
      "--plant-controller", args->plant_controller,
      "the controller's own plant parameters (YAML; default: controller.psc.plant, else the simulator's)");
  CLI::Option* settle = sub->add_option("--settle", args->settle, "settling time under the joint PD [s]")
                            ->check(finiteIn(0, 3600))
                            ->capture_default_str();
  CLI::Option* pre = sub->add_option("--pre", args->pre, "time PSC runs before the push [s]")
                         ->check(finiteIn(0, 3600))
                         ->capture_default_str();
  CLI::Option* window = sub->add_option("--window", args->window, "audited window after the push [s]")
                            ->check(positiveAtMost(3600))
                            ->capture_default_str();
  addPushOverrides(sub, args->force, args->direction, args->impulse);
  sub->add_option("--tol-step", args->tol_step, "per-step tolerance on rho, fraction of the push energy")
      ->check(positiveAtMost(1e3))
      ->capture_default_str();
  sub->add_option("--tol-trial", args->tol_trial,
                  "tolerance on the running sum of rho, fraction of the push energy")
      ->check(positiveAtMost(1e3))
      ->capture_default_str();
  sub->add_option("--k-scale", args->k_scale, "the controller's stiffness times this (model mismatch)")
      ->check(positiveAtMost(100));
  sub->add_option("--d-scale", args->d_scale, "the controller's motor damping times this")
      ->check(positiveAtMost(100));
  sub->add_option("--j-scale", args->j_scale, "the controller's motor inertia times this")
      ->check(positiveAtMost(100));
  sub->add_option("--inject", args->inject, "negative control: add this energy [J] to one step's residual")
      ->check(finiteIn(-1e6, 1e6));
  sub->add_option("--inject-time", args->inject_time, "time of --inject after the push start [s]")
      ->check(finiteIn(-1, 3600));
  sub->add_option(
         "--compensation", args->compensation,
         "an export folder (bruce train/pipeline): audit CF-IL-CIC, the compensation playing inside PSC; "
         "--config, --rtol, --settle, --pre and --window default to its training setup")
      ->check(CLI::ExistingDirectory);
  sub->add_option(
         "--playback", args->playback,
         "with --compensation: triggered (the export's player, default) or time-indexed (from the push "
         "tick, as the trainer applied it)")
      ->check(CLI::IsMember({"triggered", "time-indexed"}));
  sub->add_flag(
      "--no-improvement", args->no_improvement,
      "with --compensation: leave out the six improvement trials (the audit alone; campaigns over a "
      "region)");
  sub->add_option(
         "--formulation", args->formulation,
         "the PSC's formulation (docs/psc.md section 7; tank_spring: the tank with the spring energy in its "
         "storage, section 11; default: controller.psc.formulation, min_norm)")
      ->check(CLI::IsMember(control::pscFormulationNames()));
  sub->add_option("--audit-rtol", args->audit_rtol,
                  "the integrator's rtol from the hand-over on (the settle keeps --rtol; --sweep's cases)")
      ->check(positiveAtMost(1));
  sub->add_option("--audit-substeps", args->audit_substeps,
                  "a measurement: step the simulator n times per control period (torques held) and sample "
                  "the contacts' power at each sub-step (verify.csv: e_slip_tick, e_slip_fine)")
      ->check(integerIn(1, 1000));
  sub->add_flag("--sweep", args->sweep,
                "impulses, model mismatch and integrator tolerances (sweep.csv/json)");
  sub->add_option("--jobs,-j", args->jobs, "parallel runs of --sweep")
      ->check(integerIn(1, 64))
      ->capture_default_str();
  sub->footer("Exit code: 0 no violation, 1 violated or the robot fell, 2 bad input, 3 integration failure.");
  return [args, handles, settle, pre, window] {
    args->config_given = handles.config->count() > 0;
    args->settle_given = settle->count() > 0;
    args->pre_given = pre->count() > 0;
    args->window_given = window->count() > 0;
    return runVerify(*args);
  };
}

namespace {
const CommandRegistrar kRegister{"verify", &addVerify};
}  // namespace

}  // namespace bruce::app
