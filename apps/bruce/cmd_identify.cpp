// bruce identify: joint stiffness, motor damping and inertia (plus Coulomb friction and a spring
// offset) from recorded logs, with Ceres (docs/identification.md). Writes plant.yaml (the
// nominal plant with the identified fields replaced), report.json and report.md.
#include "bruce/common/data_paths.hpp"
#include "bruce/common/error.hpp"
#include "bruce/identification/identify.hpp"
#include "bruce/identification/motor_log.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "identify_figure.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "stages.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

namespace bruce::app {

namespace {

/// --urdf and --out are checked before the fit (which may take seconds), not after it.
void checkOutputsBeforeFit(const IdentifyRequest& a) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!a.urdf.empty() && !fs::is_regular_file(a.urdf, ec))
    throw InputError(a.urdf, "--urdf", "no such robot model file");
  if (fs::exists(a.out, ec) && !fs::is_directory(a.out, ec))
    throw InputError(a.out, "--out", "exists and is not a folder");
  fs::path p = fs::absolute(a.out, ec);
  while (!p.empty() && !fs::exists(p, ec) && p != p.parent_path()) p = p.parent_path();
  if (!fs::is_directory(p, ec) || ::access(p.c_str(), W_OK) != 0)
    throw InputError(a.out, "--out", "cannot create or write the output folder (" + p.string() + ")");
}

}  // namespace

namespace {

// The fit's options from the request, validated (exit 2 naming the option).
identification::IdentifyOptions identifyOptions(const IdentifyRequest& a) {
  namespace id = bruce::identification;
  id::IdentifyOptions o = a.options;
  if (!(o.segment > 0)) throw InputError("", "--segment", "must be positive");
  if (!(o.holdout >= 0 && o.holdout < 0.9)) throw InputError("", "--holdout", "must be in [0, 0.9)");
  if (o.threads < 1) throw InputError("", "--jobs", "must be at least 1");
  o.use_filter = !a.ignore_filter;
  if (a.friction == "smooth")
    o.friction = id::FrictionLaw::Smooth;
  else if (a.friction == "sharp")
    o.friction = id::FrictionLaw::Sharp;
  else if (a.friction == "stribeck")
    o.friction = id::FrictionLaw::Stribeck;
  else if (a.friction == "auto")
    o.friction = id::FrictionLaw::Auto;
  else
    throw InputError("", "--friction", "must be smooth, sharp, stribeck or auto (got '" + a.friction + "')");
  if (a.backlash == "off")
    o.spring = id::SpringLaw::Linear;
  else if (a.backlash == "fit")
    o.spring = id::SpringLaw::DeadBand;
  else if (a.backlash == "auto")
    o.spring = id::SpringLaw::Auto;
  else
    throw InputError("", "--backlash", "must be off, fit or auto (got '" + a.backlash + "')");
  o.link.urdf = a.urdf;
  return o;
}

// The logs, read in order; at least one joint must have link-side columns.
std::vector<identification::MotorLog> readLogs(const IdentifyRequest& a) {
  namespace id = bruce::identification;
  const bool tty = stderrIsTerminal() || plainProgress();
  std::vector<id::MotorLog> logs;
  for (const std::string& f : a.logs) {
    if (tty) std::cerr << "identify: reading " << f << "\n";
    logs.push_back(id::readMotorLog(f));
  }
  bool any_link = false;
  for (const auto& l : logs)
    for (const auto& j : l.joints) any_link = any_link || j.has_link;
  if (!any_link)
    throw InputError(a.logs.front(), "q_<joint>",
                     "no joint has link-side columns (q_J[rad], dq_J[rad/s]); the motor-side fit needs q(t) "
                     "(docs/logs.md)");
  return logs;
}

// report.json's "inputs": every log with its fingerprint, the nominal and the truth plant.
nlohmann::json inputsJson(const IdentifyRequest& a, const std::vector<identification::MotorLog>& logs) {
  nlohmann::json in = nlohmann::json::array();
  for (std::size_t i = 0; i < logs.size(); ++i) {
    nlohmann::json li = {{"file", a.logs[i]},
                         {"fingerprint", fileFingerprint(a.logs[i])},
                         {"samples", logs[i].time.size()},
                         {"duration_s", logs[i].time(logs[i].time.size() - 1) - logs[i].time(0)},
                         {"onboard_filter", logs[i].filter_alpha}};
    if (auto it = logs[i].meta.find("seed"); it != logs[i].meta.end()) li["seed"] = it->second;
    in.push_back(li);
  }
  return {
      {"logs", in}, {"plant", a.plant}, {"plant_fingerprint", fileFingerprint(a.plant)}, {"truth", a.truth}};
}

// report.json's "options": the fit's settings as used.
nlohmann::json optionsJson(const identification::IdentifyOptions& o, const std::string& friction,
                           const std::string& backlash) {
  nlohmann::json j = {{"segment_s", o.segment},
                      {"holdout_fraction", o.holdout},
                      {"substeps", o.substeps},
                      {"smooth_sign_velocity", o.v_s},
                      {"use_onboard_filter", o.use_filter},
                      {"friction", friction},
                      {"huber_sigmas", o.huber},
                      {"continuity_weight", o.continuity_weight},
                      {"max_relative_sigma", o.max_relative_sigma},
                      {"max_sample_sigma", o.max_sample_sigma},
                      {"bootstrap",
                       {{"method", "linearised circular block bootstrap over segments"},
                        {"block_s", o.bootstrap_block},
                        {"replicates", o.bootstrap_replicates},
                        {"seed", o.bootstrap_seed}}},
                      {"threads", o.threads},
                      {"warm_start", o.warm_start},
                      {"select_law_on_subsample", o.select_on_subsample},
                      {"link_damping",
                       {{"urdf", o.link.urdf},
                        {"zero_phase_cutoff_hz", o.link.cutoff_hz},
                        {"filter", "2nd-order Butterworth forward-backward, 5-point central differences"},
                        {"trim_s", o.link.trim},
                        {"decimate", o.link.decimate},
                        {"max_relative_sigma", o.link.max_relative_sigma}}}};
  if (o.spring != identification::SpringLaw::Linear) j["backlash"] = backlash;  // (absent: off, as before)
  if (o.input_noise_replicates > 0)                                             // (absent: off, as before)
    j["input_noise"] = {{"method", "linearised parametric bootstrap of the torque and link-angle noise"},
                        {"replicates", o.input_noise_replicates},
                        {"seed", o.input_noise_seed}};
  return j;
}

// report.md's head: the logs, what the columns mean, the table's header.
void reportHead(std::ostream& md, const std::vector<std::string>& logs, bool input_noise) {
  md << "# Identification report\n\n"
     << "Logs: ";
  for (std::size_t i = 0; i < logs.size(); ++i) md << (i ? ", " : "") << "`" << logs[i] << "`";
  md << ". Estimates +- 2 sigma (sigma: the largest of the Ceres covariance, the segment sandwich and the "
        "segment block bootstrap"
     << (input_noise ? " (and the input-noise bootstrap)" : "")
     << ", with the spread over the friction laws added); "
        "\"n/i\": not identifiable from this excitation (the plant file keeps the nominal value; so does a "
        "joint whose fit "
        "did not converge, listed below). "
        "NRMSE: free-run model on the held-out end of each log (deflection theta - q, rate theta_dot). "
        "N: link damping from the link-side balance with the model's inverse dynamics (hanging logs only; "
        "written to plant.yaml when identified, whatever the motor-side fit did).\n\n"
     << "| joint | K [N m/rad] | D [N m s/rad] | J [kg m^2] | F_c [N m] | delta [rad] | N [N m s/rad] | "
        "NRMSE "
        "defl. | NRMSE rate | cond |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
}

// The motor-side parameters of one joint (value, sigmas, interval, truth and error when given),
// their cells appended to the report's row; a parameter of K, D, J not identified clears
// `all_identified`.
nlohmann::json motorParamsJson(const identification::JointResult& jr, const model::JointParams* tj,
                               std::ostream& md, bool& all_identified) {
  namespace id = bruce::identification;
  const double nan = std::nan("");
  const double tv[5] = {tj ? tj->stiffness : nan, tj ? tj->motor_damping : nan, tj ? tj->motor_inertia : nan,
                        tj ? tj->motor_coulomb : nan, tj ? 0.0 : nan};
  nlohmann::json params = nlohmann::json::object();
  for (int i = 0; i < 5; ++i) {
    const id::ParamEstimate& p = jr.params[static_cast<std::size_t>(i)];
    nlohmann::json pj = {{"unit", p.unit}, {"identifiable", jr.fitted && p.identifiable}};
    if (jr.fitted && p.identifiable) {
      pj["value"] = p.value;
      pj["sigma"] = p.sigma;
      pj["sigma_model"] = p.sigma_model;
      pj["sigma_robust"] = p.sigma_robust;
      pj["sigma_bootstrap"] = p.sigma_bootstrap;
      pj["sigma_friction_law"] = p.sigma_law;
      if (p.sigma_input > 0) pj["sigma_input"] = p.sigma_input;
      pj["ci_2sigma"] = {p.value - 2 * p.sigma, p.value + 2 * p.sigma};
      md << " | " << fmt::format("{:.5g} +- {:.2g}", p.value, 2 * p.sigma);
    } else {
      pj["value"] = nullptr;
      md << " | n/i";
      if (i <= 2) all_identified = false;
    }
    if (std::isfinite(tv[i])) {
      pj["truth"] = tv[i];
      if (jr.fitted && p.identifiable) {
        pj["error"] = p.value - tv[i];
        pj["z"] = p.sigma > 0 ? (p.value - tv[i]) / p.sigma : 0.0;
      }
    }
    params[p.name] = pj;
  }
  return params;
}

// The link damping N of one joint (attempted, value, sigmas, the balance's figures, truth).
nlohmann::json linkDampingJson(const identification::LinkDampingEstimate& n, const model::JointParams* tj) {
  nlohmann::json nj = {{"unit", "N m s/rad"}, {"identifiable", n.identifiable}, {"attempted", n.attempted}};
  nj["value"] = n.identifiable ? nlohmann::json(n.value) : nlohmann::json(nullptr);
  if (n.attempted) {
    nj["estimate_unconstrained"] = n.raw_value;
    nj["sigma"] = n.sigma;
    nj["sigma_model"] = n.sigma_model;
    nj["sigma_robust"] = n.sigma_robust;
    nj["stiffness_used"] = n.stiffness_fixed ? nlohmann::json(n.stiffness_used) : nlohmann::json(nullptr);
    nj["link_side_stiffness"] = n.link_stiffness;
    nj["link_side_stiffness_sigma"] = n.link_stiffness_sigma;
    nj["rms_link_rate"] = n.rms_rate;
    nj["rms_inverse_dynamics_torque"] = n.rms_id_torque;
    nj["rms_residual"] = n.rms_residual;
    nj["samples"] = n.samples;
  }
  if (tj) {
    nj["truth"] = tj->link_damping;
    if (n.attempted && n.sigma > 0) nj["z"] = (n.raw_value - tj->link_damping) / n.sigma;
  }
  if (!n.message.empty()) nj["message"] = n.message;
  return nj;
}

// What report.json says of a fitted joint beyond its parameters: correlations, conditioning,
// noise levels, held-out NRMSE, the friction laws tried, the solver.
void addFitJson(const identification::JointResult& jr, nlohmann::json& jj) {
  nlohmann::json corr = nlohmann::json::array();
  for (int x = 0; x < 5; ++x) {
    nlohmann::json row = nlohmann::json::array();
    for (int y = 0; y < 5; ++y)
      row.push_back(jr.params[static_cast<std::size_t>(x)].identifiable &&
                            jr.params[static_cast<std::size_t>(y)].identifiable
                        ? jsonNumber(jr.correlation(x, y))
                        : nlohmann::json(nullptr));
    corr.push_back(row);
  }
  jj["correlation"] = corr;
  jj["correlation_order"] = {"stiffness", "motor_damping", "motor_inertia", "coulomb_friction",
                             "spring_offset"};
  jj["condition_number"] = jr.condition_number;
  jj["stiffness_sample_sigma"] = jr.stiffness_sample_sigma;  // the spring's signature per sample
  jj["covariance_full_rank"] = jr.covariance_ok;
  jj["noise_sigma"] = {{"theta_rad", jr.sigma_theta}, {"dtheta_rad_s", jr.sigma_dtheta}};
  if (jr.sigma_tau > 0 || jr.sigma_q > 0)
    jj["noise_sigma"]["inputs"] = {
        {"tau_nm", jr.sigma_tau}, {"q_rad", jr.sigma_q}, {"dq_rad_s", jr.sigma_dq}};
  jj["holdout"] = {{"seconds", jr.holdout_seconds},
                   {"nrmse_deflection", jr.nrmse_deflection},
                   {"nrmse_rate", jr.nrmse_rate}};
  nlohmann::json cands = nlohmann::json::array();
  for (const auto& c : jr.friction_candidates) {
    cands.push_back({{"law", c.law},
                     {"converged", c.converged},
                     {"first_pass_only", c.subsample},
                     {"nrmse_deflection", c.nrmse_deflection},
                     {"nrmse_rate", c.nrmse_rate},
                     {"aic", c.aic},
                     {"stiffness", c.stiffness}});
    if (c.dead_band) cands.back()["backlash_rad"] = c.backlash;  // a dead-band spring's fit
  }
  jj["friction"] = {
      {"law", jr.friction_law}, {"smooth_sign_velocity", jr.smooth_sign_velocity}, {"candidates", cands}};
  if (jr.dead_band) jj["backlash_rad"] = jr.backlash;  // the kept fit's spring has a dead band
  if (jr.friction_law == "stribeck")
    jj["friction"]["stribeck"] = {{"breakaway_excess_N_m", jr.stribeck_excess},
                                  {"velocity_rad_s", jr.stribeck_velocity}};
  jj["solver"] = {{"converged", jr.converged},   {"termination", jr.termination},
                  {"iterations", jr.iterations}, {"final_cost", jr.final_cost},
                  {"segments", jr.segments},     {"samples", jr.samples},
                  {"wall_time_s", jr.wall_time}};
}

// report.md after the table: the friction law and the solver of each fitted joint, then every
// joint's messages.
void reportNotes(std::ostream& md, const identification::IdentifyResult& r) {
  namespace id = bruce::identification;
  md << "\nFriction law and solver per joint (held-out NRMSE deflection / rate and AIC of each law tried; "
        "the kept law is the converged one with the lowest AIC):\n";
  for (const id::JointResult& jr : r.joints) {
    if (!jr.fitted) continue;
    md << "\n- " << jr.joint << ": " << jr.friction_law << " (v_s " << jr.smooth_sign_velocity << " rad/s"
       << (jr.friction_law == "stribeck" ? fmt::format(", breakaway excess F_s {:.4g} N m, v_st {:.3g} rad/s",
                                                       jr.stribeck_excess, jr.stribeck_velocity)
                                         : std::string())
       << ")"
       << (jr.dead_band ? fmt::format(", spring dead band {:.4g} mrad", 1e3 * jr.backlash) : std::string())
       << "; " << (jr.converged ? "converged" : "not converged") << " by " << jr.termination << " in "
       << jr.iterations << " iterations";
    for (const auto& c : jr.friction_candidates)
      md << fmt::format(
          "; {}{} {:.4f} / {:.4f}, AIC {:.6g}{}", c.law,
          c.dead_band ? fmt::format(" + dead band {:.3g} mrad", 1e3 * c.backlash) : std::string(),
          c.nrmse_deflection, c.nrmse_rate, c.aic, c.converged ? "" : " (not converged)");
  }
  md << "\n";
  for (const id::JointResult& jr : r.joints) {
    if (!jr.message.empty()) md << "\n- " << jr.joint << ": " << jr.message;
    if (!jr.link_damping.message.empty()) md << "\n- " << jr.joint << ": " << jr.link_damping.message;
  }
}

}  // namespace

IdentifyOutcome identifyStage(const IdentifyRequest& a) {
  namespace id = bruce::identification;
  const auto w0 = std::chrono::steady_clock::now();
  const model::PlantParams nominal = model::loadPlantParams(a.plant);
  std::optional<model::PlantParams> truth;
  if (!a.truth.empty()) truth = model::loadPlantParams(a.truth);
  const id::IdentifyOptions o = identifyOptions(a);
  const std::vector<id::MotorLog> logs = readLogs(a);
  checkOutputsBeforeFit(a);
  const double read_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  Progress progress("identify", 0, "");
  const id::IdentifyResult r =
      id::identify(logs, nominal, o, [&](int done, int total, const std::string& joint) {
        progress.setTotal(total);
        progress.update(done, joint);
      });
  progress.finish();

  nlohmann::json j;
  j["command"] = "identify";
  j["version"] = kVersion;
  j["inputs"] = inputsJson(a, logs);
  j["options"] = optionsJson(o, a.friction, a.backlash);
  std::ostringstream md;
  reportHead(md, a.logs, a.options.input_noise_replicates > 0);
  nlohmann::json joints = nlohmann::json::array();
  bool all_identified = true;
  int fitted = 0;
  for (const id::JointResult& jr : r.joints) {
    nlohmann::json jj = {{"joint", jr.joint}, {"fitted", jr.fitted}, {"message", jr.message}};
    md << "| " << jr.joint;
    if (jr.fitted) ++fitted;
    const model::JointParams* tj = truth ? truth->find(jr.joint) : nullptr;
    nlohmann::json params = motorParamsJson(jr, tj, md, all_identified);
    md << " | "
       << (jr.link_damping.identifiable
               ? fmt::format("{:.3g} +- {:.2g}", jr.link_damping.value, 2 * jr.link_damping.sigma)
               : std::string("n/i"));
    params["link_damping"] = linkDampingJson(jr.link_damping, tj);
    jj["parameters"] = params;
    if (jr.fitted) {
      addFitJson(jr, jj);
      md << fmt::format(" | {:.4f} | {:.4f} | {:.3g} |\n", jr.nrmse_deflection, jr.nrmse_rate,
                        jr.condition_number);
      if (!jr.converged) all_identified = false;
    } else {
      md << " | - | - | - |\n";
      all_identified = false;
    }
    joints.push_back(jj);
  }
  reportNotes(md, r);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  md << fmt::format(
      "\n\nTiming: reading {:.2f} s, fit {:.2f} s (of which link damping {:.2f} s), total {:.2f} s wall.\n",
      read_wall, r.wall_time, r.link_damping_wall_time, total);
  j["joints"] = joints;
  j["timing"] = {{"read_s", read_wall},
                 {"fit_s", r.wall_time},
                 {"link_damping_s", r.link_damping_wall_time},
                 {"total_s", total}};
  if (fitted == 0)
    throw InputError(a.logs.front(), "",
                     "no joint could be fitted: " + r.joints.front().joint + ": " + r.joints.front().message);

  ensureDirectory(a.out);
  const model::PlantParams out = id::applyResult(nominal, r);
  const std::string plant_path = a.out + "/plant.yaml";
  model::savePlantParams(out, plant_path);  // atomic
  const std::vector<std::string> figures = writeValidationFigures(a.out, r);
  j["validation_figures"] = figures;
  writeJsonAtomic(a.out + "/report.json", j);
  if (!figures.empty()) {
    md << "\nValidation figures (measured against the model's free run on the held-out part):";
    for (const std::string& f : figures) md << " [" << f << "](" << f << ")";
    md << "\n";
  }
  writeFileAtomic(a.out + "/report.md", md.str());
  std::cout << fmt::format(
      "identify: {} of {} joints fitted from {} log(s) in {:.2f} s wall (fit {:.2f} s){}\n  -> "
      "{}/plant.yaml, "
      "report.json, report.md\n",
      fitted, r.joints.size(), logs.size(), total, r.wall_time,
      all_identified ? "" : "; some parameters are NOT identifiable (see report.md)", a.out);
  IdentifyOutcome res;
  res.exit_code = all_identified ? 0 : 1;
  res.result = r;
  res.plant = out;
  res.plant_file = plant_path;
  return res;
}

Action addIdentify(CLI::App& app) {
  auto args = std::make_shared<IdentifyRequest>();
  CLI::App* sub = app.add_subcommand(
      "identify", "Identify joint stiffness and damping from logs (Ceres); write plant.yaml and a report");
  sub->add_option("--log,-l", args->logs,
                  "a log (docs/logs.md); repeatable, the joints share their parameters")
      ->required();
  sub->add_option("--out,-o", args->out, "output folder")->required();
  sub->add_option("--plant", args->plant,
                  "nominal plant (starting values; copied with the identified fields replaced)")
      ->capture_default_str();
  sub->add_option("--urdf", args->urdf, "robot model for the link-side inverse dynamics (link damping N)")
      ->capture_default_str();
  sub->add_option("--truth", args->truth,
                  "a truth plant.yaml (simulated logs): errors and z-scores in the report");
  sub->add_option("--joint", args->options.joints, "only this joint; repeatable");
  sub->add_option("--segment", args->options.segment, "multiple-shooting segment length [s]")
      ->check(positiveAtMost(3600))
      ->capture_default_str();
  sub->add_option("--holdout", args->options.holdout, "fraction of each log held out for the NRMSE")
      ->check(finiteIn(0, 0.9))
      ->capture_default_str();
  sub->add_option("--jobs,-j", args->options.threads, "joints fitted in parallel")
      ->check(integerIn(1, 64))
      ->capture_default_str();
  CLI::deprecate_option(sub->add_option("--threads", args->options.threads)->check(integerIn(1, 64)),
                        "--jobs");
  sub->add_option(
         "--friction", args->friction,
         "motor Coulomb friction law: smooth, sharp, stribeck or auto (all three, kept by held-out NRMSE)")
      ->capture_default_str();
  sub->add_option(
         "--backlash", args->backlash,
         "the spring's law: off (linear), fit (a dead band of fitted width: transmission backlash) or "
         "auto (both, with every friction law; kept by the held-out AIC), docs/identification.md")
      ->capture_default_str();
  sub->add_flag("--warm-start", args->options.warm_start,
                "--friction auto: start the sharp and Stribeck fits from the smooth fit's solution (faster; "
                "moves their optima, docs/identification.md)");
  sub->add_flag("--select-on-subsample", args->options.select_on_subsample,
                "--friction auto: choose the law on first-pass fits and fit only the chosen one on the whole "
                "log (about 3x faster on a 60 s log; lower interval coverage under a friction mismatch, "
                "docs/identification.md; default: every law fitted on the whole log)");
  sub->add_option(
         "--input-noise-replicates", args->options.input_noise_replicates,
         "replicates of the input-noise parametric bootstrap (sigma_input: the torque and link-angle "
         "noise's spread of the estimate, docs/identification.md \"Input noise\"); 0: off, else at least 2")
      ->check(integerIn(0, 1000))
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            return s == "1" ? "must be 0 (off) or at least 2 (a spread needs two replicates), got 1" : "";
          },
          ""))
      ->capture_default_str();
  sub->add_flag("--ignore-filter", args->ignore_filter,
                "treat the on-board filtered columns as raw (ablation: biased)");
  sub->footer(
      "Exit code: 0 every K, D, J identified; 1 some not identifiable (report.md says which); 2 bad input.");
  return [args] { return identifyStage(*args).exit_code; };
}

namespace {
const CommandRegistrar kRegister{"identify", &addIdentify};
}  // namespace

}  // namespace bruce::app
