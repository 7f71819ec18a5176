// bruce train: CF-IL-CIC, iterative learning of the CIC's force-rows compensation over repeated
// identical push trials (ilc/trainer.hpp, docs/theory.md section 5). Writes summary.json,
// iterations.csv, compensation.csv (+ compensation.json metadata) and figure.svg.
#include "bruce/common/error.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/evaluate.hpp"
#include "bruce/ilc/plant_hash.hpp"
#include "bruce/ilc/trainer.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "sim_options.hpp"
#include "stages.hpp"
#include "svg_plot.hpp"
#include "train_errors.hpp"
#include "trial_states.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

namespace bruce::app {

namespace {

nlohmann::json rowJson(const ilc::IterationRow& r) {
  return {{"iteration", r.j},
          {"e_norm2_m", jsonNumber(r.e_norm)},
          {"e_rms_m", jsonNumber(r.e_rms)},
          {"e_peak_m", jsonNumber(r.e_peak)},
          {"ratio", jsonNumber(r.ratio)},
          {"com_peak_m", jsonNumber(r.com_peak)},
          {"settling_time_s", jsonNumber(r.settling)},
          {"steady_state_error_m", jsonNumber(r.e_ss)},
          {"zmp_rms_m", jsonNumber(r.zmp_rms)},
          {"u_peak_N", jsonNumber(r.u_peak)},
          {"fell", r.fell},
          {"wall_s", r.wall}};
}

nlohmann::json qJson(const ilc::QFilter& q) {
  if (q.identity()) return {{"type", "identity"}};
  nlohmann::json s = nlohmann::json::array();
  for (const auto& b : q.sections()) s.push_back({b.b0, b.b1, b.b2, 1.0, b.a1, b.a2});
  return {{"type", "butterworth low-pass, forward-backward (zero phase)"},
          {"order", q.order()},
          {"cutoff_hz", q.cutoffHz()},
          {"sample_time_s", q.dt()},
          {"padding", "zero"},
          {"pad_samples", q.padLength()},
          {"sos_b0_b1_b2_a0_a1_a2", s}};
}

/// The options and their relations with the run configuration, checked before anything is written.
void checkRequest(const TrainRequest& a, const scenario::SimConfig& cfg) {
  const ilc::TrainerOptions& o = a.trainer;
  if (!(a.trigger.threshold >= 0)) throw InputError("", "--trigger-threshold", "must be positive");
  if (a.trigger.debounce < 0) throw InputError("", "--debounce", "must be >= 1");
  if (!(a.holdoff_s >= 0)) throw InputError("", "--holdoff", "must be >= 0");
  if (o.iterations < 0) throw InputError("", "--iterations", "must be >= 0");
  if (o.error != "tracking" && o.error != "regulation" && o.error != "reference" && o.error != "dcm")
    throw InputError("", "--error", "dcm | reference | tracking | regulation");
  if (o.law != "pd" && o.law != "gradient") throw InputError("", "--law", "pd | gradient");
  const double nyquist = 0.5 / cfg.control_dt;
  if (o.q_order > 0 && !(o.q_cutoff < nyquist))
    throw InputError(
        "", "--q-cutoff",
        fmt::format("must be below the Nyquist frequency {:g} Hz of control_dt {:g} s (or --q-order 0)",
                    nyquist, cfg.control_dt));
  const long window_samples = std::lround(o.trial.window / cfg.control_dt);
  if (window_samples < 1)
    throw InputError("", "--window",
                     fmt::format("must hold at least one control period ({:g} s)", cfg.control_dt));
  if (o.perturb_at >= window_samples)
    throw InputError(
        "", "--perturb-at",
        fmt::format("must be a sample inside the window (< {} samples of --window)", window_samples));
}

/// The model trained on: the configured plant, or the standing plant with the elastic joints of
/// --plant-elastic.
struct TrainedModel {
  model::PlantParams params;
  std::string source;  ///< where it came from (the export's model.source)
};

TrainedModel trainedModel(const TrainRequest& a, const scenario::SimConfig& cfg) {
  TrainedModel m{cfg.plant_params, cfg.plant};
  if (!a.plant_elastic.empty()) {
    m.params = ilc::withElasticJoints(m.params, model::loadPlantParams(a.plant_elastic), a.plant_elastic);
    m.source = cfg.plant + " with the elastic joints of " + a.plant_elastic;
  }
  if (!m.params.floating_base)
    throw InputError(
        cfg.plant, "floating_base",
        "is false: a hanging (fixed-base) plant, but training pushes the standing robot; give the "
        "standing plant (--plant) and take the identified joints from this file with --plant-elastic");
  return m;
}

/// What summary.json records of the inputs (plant_given: --plant or the config's).
nlohmann::json inputsJson(const TrainRequest& a, const scenario::SimConfig& cfg,
                          const std::string& plant_given, const std::string& model_hash) {
  const ilc::TrainerOptions& o = a.trainer;
  return {{"config", a.sim.config},
          {"config_fingerprint", fileFingerprint(a.sim.config)},
          {"plant", plant_given},
          {"plant_fingerprint", fileFingerprint(plant_given)},
          {"plant_elastic", a.plant_elastic},
          {"plant_elastic_fingerprint",
           a.plant_elastic.empty() ? std::string() : fileFingerprint(a.plant_elastic)},
          {"plant_trained", cfg.plant},
          {"model_hash", model_hash},
          {"integrator", model::toString(cfg.integrator.type)},
          {"rtol", cfg.integrator.cvode.rtol},
          {"control_dt_s", cfg.control_dt},
          {"settle_s", o.trial.settle},
          {"cic_warmup_s", o.trial.warmup},
          {"pre_push_s", o.trial.pre_push},
          {"window_s", o.trial.window},
          {"tail_s", o.trial.tail},
          {"cic_integral_held_while_compensated", o.trial.hold_integral},
          {"push",
           {{"force", {cfg.push.force_W.x(), cfg.push.force_W.y(), cfg.push.force_W.z()}},
            {"duration_s", cfg.push.duration},
            {"link", cfg.push.link}}},
          {"iterations", o.iterations},
          {"tol", o.tol},
          {"divergence", o.divergence}};
}

nlohmann::json errorSignalJson(const ilc::TrainerOptions& o, const ilc::TrainResult& r) {
  return {
      {"name", o.error},
      {"definition", o.error == "tracking"
                         ? "e = zmp_d,j - zmp_j: CIC desired ZMP of f_cd minus measured ZMP, same tick"
                     : o.error == "reference"
                         ? "e = zmp_d,0 - zmp_j: desired ZMP of the unperturbed trial 0 minus measured ZMP"
                     : o.error == "dcm" ? "e = p_d + (1 + k_dcm)(p_j - p_d) - zmp_j, p = c + b c_dot (x, y)"
                                        : "e = zmp(push) - zmp: measured ZMP against its value at the push"},
      {"lead_samples", r.lead},
      {"units", "m"},
      {"k_dcm", o.k_dcm}};
}

nlohmann::json lawJson(const ilc::TrainerOptions& o, const ilc::TrainResult& r) {
  return {{"form", "u_{j+1}(k) = Q[u_j(k) + P_l e_l(k) + D_l (e_l(k) - e_l(k-1))], e_l(k) = e(k + lead)"},
          {"P_l_N_per_m", ilc::matrixJson(r.law.P)},
          {"D_l_N_per_m", ilc::matrixJson(r.law.D)},
          {"gamma", r.gamma},
          {"gamma_selection", o.auto_gain
                                  ? nlohmann::json{{"automatic", true},
                                                   {"margin", o.gain_margin},
                                                   {"bound", r.selection.monotonic ? "monotonic (sigma_max)"
                                                                                   : "stability (rho)"},
                                                   {"rho", r.selection.analysis.rho},
                                                   {"sigma_max", r.selection.analysis.sigma_max},
                                                   {"rejected_gamma", r.selection.rejected},
                                                   {"analyses", r.selection.evaluations}}
                                  : nlohmann::json{{"automatic", false}}},
          {"d_fraction", o.d_fraction},
          {"type", r.law_type},
          {"gradient_step", r.gradient_step},
          {"gradient_form",
           "u_xy,{j+1} = Q[u_xy,j + (gamma / sigma_max(P)^2) P^T e_l,j], P the estimated lifted plant"}};
}

nlohmann::json estimateJson(const ilc::TrainerOptions& o, const ilc::TrainResult& r) {
  auto block = [](const std::vector<Eigen::MatrixXd>& m, std::size_t i) {
    return m.size() <= i ? nlohmann::json(nullptr) : ilc::matrixJson(m[i]);
  };
  nlohmann::json e = {{"delta_N", o.delta},
                      {"perturb_at_sample", o.perturb_at},
                      {"P1_m_per_N", ilc::matrixJson(r.markov.empty() ? Eigen::MatrixXd() : r.markov[0])},
                      {"zmp_measured_markov_0_m_per_N", block(r.markov_zmp, 0)},
                      {"zmp_measured_markov_1_m_per_N", block(r.markov_zmp, 1)},
                      {"zmp_desired_markov_0_m_per_N", block(r.markov_zmp_d, 0)},
                      {"markov_blocks", r.markov.size()}};
  nlohmann::json xx = nlohmann::json::array(), yy = nlohmann::json::array();
  for (const auto& m : r.markov_zmp) {
    xx.push_back(m(0, 0));
    yy.push_back(m(1, 1));
  }
  e["zmp_measured_response_xx_m_per_N"] = xx;  // d zmp_x(k) / d f_x(0), k = 0, 1, ...
  e["zmp_measured_response_yy_m_per_N"] = yy;
  return e;
}

nlohmann::json resultJson(const ilc::TrainResult& r, double wall_setup, double wall_total) {
  const auto& r1 = r.rows.front();
  const auto& rb = r.rows[static_cast<std::size_t>(r.best)];
  const double J = static_cast<double>(r.rows.size() - 1);
  nlohmann::json j = {
      {"stop_reason", r.stop_reason},
      {"converged", r.converged},
      {"diverged", r.diverged},
      {"best_iteration", r.best},
      {"improvement", jsonNumber(r.improvement)},
      {"improvement_definition",
       "(peak_1 - peak_best) / (peak_1 - e_ss_1), CoM x error, the paper's 16.85 %"},
      {"com_peak_first_m", r1.com_peak},
      {"com_peak_best_m", rb.com_peak},
      {"best_com_peak_iteration", r.best_com},
      {"improvement_at_best_com_peak", jsonNumber(r.improvement_com)},
      {"com_peak_at_best_com_iteration_m", r.rows[static_cast<std::size_t>(r.best_com)].com_peak},
      {"rate",
       J > 0 ? jsonNumber(std::pow(r.rows.back().e_norm / r1.e_norm, 1.0 / J)) : nlohmann::json(nullptr)},
      {"wall_setup_s", wall_setup},
      {"wall_estimation_s", r.wall_estimation},
      {"wall_analysis_s", r.wall_analysis},
      {"wall_learning_s", r.wall_learning},
      {"wall_total_s", wall_total}};
  double transient = 0;
  bool monotone = true;
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    transient = std::max(transient, r.rows[i].e_norm / r1.e_norm);
    if (i > 0 && r.rows[i].e_norm > r.rows[i - 1].e_norm) monotone = false;
  }
  j["monotone"] = monotone;
  j["learning_transient"] = transient;
  return j;
}

std::string iterationsCsv(const std::vector<ilc::IterationRow>& rows) {
  std::ostringstream s;
  s.precision(10);
  s << "iteration,e_norm2[m],e_rms[m],e_peak[m],ratio,com_peak[m],settling_time[s],steady_state_error[m],"
       "zmp_rms[m],u_peak[N],fell,wall[s]\n";
  for (const auto& row : rows)
    s << row.j << ',' << row.e_norm << ',' << row.e_rms << ',' << row.e_peak << ',' << row.ratio << ','
      << row.com_peak << ',' << row.settling << ',' << row.e_ss << ',' << row.zmp_rms << ',' << row.u_peak
      << ',' << (row.fell ? 1 : 0) << ',' << row.wall << '\n';
  return s.str();
}

/// The export of the best iteration (compensation_file.hpp), its trigger placed where it fires in
/// the unperturbed trial 0 (no compensation yet: on the robot the playback cannot start before the
/// trigger, so it cannot move it either).
ilc::CompensationExport exportOf(const TrainRequest& a, const scenario::SimConfig& cfg,
                                 const ilc::TrainResult& r, const TrainedModel& m,
                                 const std::string& model_hash) {
  const ilc::TrainerOptions& o = a.trainer;
  ilc::CompensationExport c;
  c.u = r.u_best;
  c.dt = r.dt;
  c.window_start_relative_to_push = 0.0;
  c.trigger = a.trigger;
  c.trigger.holdoff = static_cast<int>(std::lround(a.holdoff_s / r.dt));
  c.trigger.rearm_quiet = 1;
  const long delay = ilc::triggerSample(r.first, c.trigger);
  if (delay < 0)
    std::cerr << "train: warning: the trigger (|c_dot_xy| > " << a.trigger.threshold
              << " m/s) never fired in trial 0; the export's window start is the trigger itself\n";
  c.trigger_delay = delay < 0 ? 0 : static_cast<int>(delay);
  c.window_start_relative_to_trigger = -static_cast<double>(c.trigger_delay) * r.dt;
  c.law = r.law_type;
  c.error_signal = o.error;
  c.lead = r.lead;
  c.gamma = r.gamma;
  c.d_fraction = o.d_fraction;
  c.k_dcm = o.k_dcm;
  c.P = r.law.P;
  c.D = r.law.D;
  c.q_order = r.q.identity() ? 0 : r.q.order();
  c.q_cutoff = r.q.identity() ? 0.0 : r.q.cutoffHz();
  c.model_hash = model_hash;
  c.model_plant = "plant_trained.yaml";
  c.model_source = m.source;
  c.version = kVersion;
  c.seed = cfg.seed;
  c.config = a.sim.config;
  c.trial = o.trial;
  c.rtol = cfg.integrator.cvode.rtol;
  return c;
}

nlohmann::json trainingJson(const ilc::TrainResult& r, const nlohmann::json& push, double wall_total) {
  const auto& r1 = r.rows.front();
  const auto& rb = r.rows[static_cast<std::size_t>(r.best)];
  return {{"iteration", r.best},
          {"improvement", jsonNumber(r.improvement)},
          {"com_peak_first_m", jsonNumber(r1.com_peak)},
          {"com_peak_best_m", jsonNumber(rb.com_peak)},
          {"steady_state_error_first_m", jsonNumber(r1.e_ss)},
          {"settling_time_first_s", jsonNumber(r1.settling)},
          {"settling_time_best_s", jsonNumber(rb.settling)},
          {"stop_reason", r.stop_reason},
          {"push", push},
          {"wall_total_s", wall_total}};
}

Figure trainFigure(const ilc::TrainResult& r) {
  Figure fig;
  fig.title = fmt::format("bruce train: CoM error, iteration 0 vs best ({})", r.best);
  fig.x_label = "t from push [s]";
  const double tp = r.t_push_rel;
  auto series = [&](const std::string& label, const ilc::TrialRecord& tr) {
    Series s{label, {}, {}};
    if (tr.t.empty()) return s;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      s.x.push_back(tr.t[i] - tr.t.front() - tp);
      s.y.push_back(1e3 * tr.com_e[i]);
    }
    return s;
  };
  Panel pc{"CoM error x (CoM minus its value at the push)",
           "[mm]",
           {series("iteration 0", r.first), series(fmt::format("iteration {}", r.best), r.best_trial)}};
  fig.markers.push_back({0.0, "push"});
  Panel pe{"|e|_2 per iteration", "[mm]", {}, "iteration"};  // its own x axis
  Series se{"|e|_2", {}, {}};
  for (const auto& row : r.rows) {
    se.x.push_back(row.j);
    se.y.push_back(1e3 * row.e_norm);
  }
  pe.series.push_back(se);
  fig.panels = {pc, pe};
  return fig;
}

void printTrain(const TrainRequest& a, const scenario::SimConfig& cfg, const ilc::TrainResult& r,
                double wall_setup, double wall_total) {
  const auto& r1 = r.rows.front();
  const auto& rb = r.rows[static_cast<std::size_t>(r.best)];
  std::cout << fmt::format(
      "train: {} ({}), best iteration {}: CoM peak {:.3f} -> {:.3f} mm, improvement {:.2f} %\n",
      r.stop_reason, a.trainer.error, r.best, 1e3 * r1.com_peak, 1e3 * rb.com_peak, 100 * r.improvement);
  std::cout << fmt::format(
      "train: smallest CoM peak at iteration {}: {:.3f} mm, improvement {:.2f} % (not the learning "
      "objective)\n",
      r.best_com, 1e3 * r.rows[static_cast<std::size_t>(r.best_com)].com_peak, 100 * r.improvement_com);
  std::cout << fmt::format(
      "train: wall {:.1f} s (setup {:.1f}, estimation {:.1f}, learning {:.1f}) at rtol {:g}\n", wall_total,
      wall_setup, r.wall_estimation, r.wall_learning, cfg.integrator.cvode.rtol);
  std::cout << "  -> " << a.out
            << "/summary.json, iterations.csv, compensation.csv/.json (the export), plant_trained.yaml, "
               "figure.svg\n";
}

/// The request with the trigger's unset fields (0) at the default of the run's sensing.
TrainRequest withTriggerDefaults(const TrainRequest& r, const scenario::SimConfig& cfg) {
  TrainRequest a = r;
  const ilc::TriggerRule d = defaultTrigger(cfg.sensing.robot());
  if (a.trigger.threshold == 0) a.trigger.threshold = d.threshold;
  if (a.trigger.debounce == 0) a.trigger.debounce = d.debounce;
  return a;
}

}  // namespace

TrainOutcome trainStage(const TrainRequest& request) {
  scenario::SimConfig cfg = loadSimConfig(request.sim);
  checkRequest(request, cfg);
  const TrainRequest a = withTriggerDefaults(request, cfg);
  const TrainedModel m = trainedModel(a, cfg);
  // The trained plant goes into the output folder (savePlantParams prints every number with 17
  // digits: the file holds the same doubles) and, as parameters, to the trainer.
  ensureDirectory(a.out);
  const std::string plant_given = cfg.plant;
  cfg.plant = a.out + "/plant_trained.yaml";
  cfg.plant_params = m.params;
  model::savePlantParams(m.params, cfg.plant);
  const std::string model_hash = ilc::plantHash(m.params);
  const auto w0 = std::chrono::steady_clock::now();
  ilc::TrainerOptions topt = a.trainer;
  topt.keep_states = true;  // the replay files of iterations 0, best and last (bruce view)
  ilc::Trainer trainer(cfg, topt);
  const double wall_setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  trainer.setProgress([](const std::string& s) { std::cout << s << '\n' << std::flush; });
  Progress progress("train", static_cast<double>(topt.iterations + 1), "");
  trainer.setTrialProgress([&progress](int done, int total) {
    progress.update(static_cast<double>(done),
                    fmt::format("trials, iteration {} of {}", done - 1, total - 1));
  });
  TrainOutcome out;
  out.result = trainer.run();
  progress.finish();
  const ilc::TrainResult& r = out.result;
  out.wall_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();

  nlohmann::json j;
  j["command"] = "train";
  j["version"] = kVersion;
  j["seed"] = cfg.seed;
  j["sensing"] = sensingJson(cfg);
  j["inputs"] = inputsJson(a, cfg, plant_given, model_hash);
  j["error_signal"] = errorSignalJson(a.trainer, r);
  j["law"] = lawJson(a.trainer, r);
  j["q_filter"] = qJson(r.q);
  j["estimate"] = estimateJson(a.trainer, r);
  j["predicted"] = {{"horizon_samples", r.markov.size()}, {"rho", r.predicted.rho},
                    {"sigma_max", r.predicted.sigma_max}, {"rho_I_minus_L0P1", r.predicted.rho_first},
                    {"stable", r.predicted.stable()},     {"monotonic", r.predicted.monotonic()}};
  j["iterations"] = nlohmann::json::array();
  for (const auto& row : r.rows) j["iterations"].push_back(rowJson(row));
  j["result"] = resultJson(r, wall_setup, out.wall_total);
  writeFileAtomic(a.out + "/iterations.csv", iterationsCsv(r.rows));
  ilc::CompensationExport c = exportOf(a, cfg, r, m, model_hash);
  c.training = trainingJson(r, j["inputs"]["push"], out.wall_total);
  if (a.trainer.psc) {  // learned inside the power-shaping law (bruce verify --compensation plays it so)
    c.training["loop"] = "psc";
    j["loop"] = "psc";
  }
  j["export"] = {{"trigger_delay_samples", c.trigger_delay},
                 {"window_start_relative_to_trigger_s", c.window_start_relative_to_trigger}};
  ilc::writeCompensation(a.out, c);
  writeTrainStates(a.out, cfg, r);
  writeFileAtomic(a.out + "/figure.svg", renderSvg(trainFigure(r)));
  writeJsonAtomic(a.out + "/summary.json", j);
  printTrain(a, cfg, r, wall_setup, out.wall_total);
  out.exit_code = r.diverged ? 1 : 0;
  return out;
}

Action addTrain(CLI::App& app) {
  auto args = std::make_shared<TrainRequest>();
  ilc::TrainerOptions& o = args->trainer;
  CLI::App* sub =
      app.add_subcommand("train", "CF-IL-CIC: learn the CIC compensation over repeated push trials");
  sub->add_option("--out,-o", args->out, "output folder")->required();
  addSimOptions(sub, args->sim);
  sub->add_option("--plant-elastic", args->plant_elastic,
                  "take every elastic joint's parameters from this plant.yaml (e.g. bruce identify's, from a "
                  "hanging log) onto the standing plant");
  sub->add_option("--trigger-threshold", args->trigger.threshold,
                  "export: the player fires when |c_dot_xy| exceeds this [m/s] (default 0.006; under "
                  "--sensing robot 0.015)")
      ->check(positiveAtMost(10));
  sub->add_option("--debounce", args->trigger.debounce,
                  "export: samples above the threshold to fire (default 1; under --sensing robot 2)")
      ->check(integerIn(1, 1000000));
  sub->add_option("--holdoff", args->holdoff_s, "export: zero output after the window before re-arming [s]")
      ->check(finiteIn(0, 3600))
      ->capture_default_str();
  sub->add_option("--iterations,-n", o.iterations, "learning iterations")
      ->check(integerIn(0, 10000))
      ->capture_default_str();
  sub->add_option(
         "--error", o.error,
         "reference (zmp_d,0 - zmp_j) | tracking (zmp_d,j - zmp_j) | regulation (zmp_push - zmp_j) | dcm")
      ->capture_default_str();
  sub->add_option("--lead", o.lead, "relative degree used by the law (-1: auto; 0 tracking, 1 regulation)")
      ->check(integerIn(-1, 100))
      ->capture_default_str();
  sub->add_option("--window", o.trial.window, "learning window from the push [s]")
      ->check(positiveAtMost(60))
      ->capture_default_str();
  sub->add_option("--tail", o.trial.tail, "recorded after the window, for the metrics [s]")
      ->check(finiteIn(0.1, 3600))
      ->capture_default_str();
  sub->add_flag_callback(
      "--free-integral", [args] { args->trainer.trial.hold_integral = false; },
      "let CF-CIC's integral run while the compensation plays (before: the learned window then fights the "
      "integral's wind-up and settling is longer; default: held, docs/ilc.md \"Settling\")");
  sub->add_option("--pre", o.trial.pre_push, "snapshot to push [s]")
      ->check(finiteIn(0, 3600))
      ->capture_default_str();
  sub->add_option("--settle", o.trial.settle, "PD settling before the CIC takes over [s]")
      ->check(finiteIn(0, 3600))
      ->capture_default_str();
  sub->add_option("--warmup", o.trial.warmup, "CIC time before the snapshot [s]")
      ->check(finiteIn(0, 3600))
      ->capture_default_str();
  sub->add_option("--law", o.law, "pd (the paper's (18)) | gradient (P^T e with the estimated P)")
      ->capture_default_str();
  sub->add_option("--k-dcm", o.k_dcm, "error dcm: DCM convergence gain")
      ->check(positiveAtMost(1000))
      ->capture_default_str();
  sub->add_option("--gamma", o.gamma, "L_0 = gamma P_1^-1 (x, y)")
      ->check(positiveAtMost(100))
      ->capture_default_str();
  sub->add_flag("--psc", o.psc,
                "learn with the power-shaping law (controller.psc) around the CF-CIC, the loop that bruce "
                "verify --compensation audits");
  sub->add_flag("--auto-gain", o.auto_gain,
                "choose gamma: the largest in [0.001, 1] keeping --gain-margin under the monotonic bound "
                "sigma_max < 1 (hence under rho < 1) on the estimated plant");
  sub->add_option("--gain-margin", o.gain_margin, "margin of --auto-gain under sigma_max or rho = 1")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  sub->add_option("--d-fraction", o.d_fraction, "D_l = d_fraction L_0, P_l = the rest")
      ->check(finiteIn(0, 1))
      ->capture_default_str();
  sub->add_option("--q-order", o.q_order, "Butterworth order of the Q-filter (0: none)")
      ->check(integerIn(0, 8))
      ->capture_default_str();
  sub->add_option("--q-cutoff", o.q_cutoff, "Q-filter cutoff [Hz]")
      ->check(positiveAtMost(1e6))
      ->capture_default_str();
  sub->add_option("--tol", o.tol, "convergence: relative change of |e|_2")
      ->check(positiveAtMost(1))
      ->capture_default_str();
  sub->add_option("--divergence", o.divergence, "stop when |e|_2 exceeds this times |e_0|_2")
      ->check(finiteIn(1, 1e6, true))
      ->capture_default_str();
  sub->add_option("--delta", o.delta, "perturbation for the P_1 estimate [N]")
      ->check(positiveAtMost(1e4))
      ->capture_default_str();
  sub->add_option("--perturb-at", o.perturb_at, "window sample of the P_1 perturbation (0: the push)")
      ->check(integerIn(0, 10000000))
      ->capture_default_str();
  sub->add_option("--markov-length", o.markov_length, "Markov blocks estimated = analysis horizon")
      ->check(integerIn(1, 10000000))
      ->capture_default_str();
  sub->footer("Exit code: 0 learned, 1 diverged (best iteration kept), 2 bad input, 3 integration failure.");
  return [args] { return withTrainOptionNames([&] { return trainStage(*args).exit_code; }); };
}

namespace {
const CommandRegistrar kRegister{"train", &addTrain};
}  // namespace

}  // namespace bruce::app
