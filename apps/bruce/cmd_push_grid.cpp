// bruce adapt / bruce push-grid: pushes as they come (docs/ilc.md, "Pushes from other directions").
//   adapt      copies an export and adds the adaptation (format_version 2): the reference CoM-rate
//              change of the training push, measured on the training model's uncompensated trial,
//              and the validity range within which the player rotates and scales the series
//   push-grid  replays an export's trigger-activated player on pushes of several impulses from
//              several directions (ilc/push_grid.hpp), scored along and across the push against
//              no compensation: push_grid.csv, summary.json, figure.svg
#include "bruce/common/error.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/evaluate.hpp"
#include "bruce/ilc/plant_hash.hpp"
#include "bruce/ilc/push_grid.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "run_folder.hpp"
#include "sim_options.hpp"
#include "stages.hpp"
#include "svg_plot.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace bruce::app {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// The export and the run configuration of its training (or --config), sim options applied.
struct Loaded {
  ilc::CompensationExport c;
  scenario::SimConfig cfg;
  std::string config;
};

Loaded loadExport(const std::string& dir, const SimOptions& sim, const std::string& default_plant) {
  Loaded l;
  l.c = ilc::readCompensation(dir);
  requireCompleteRun(dir, "--compensation");
  l.config = sim.config.empty() ? l.c.config : sim.config;
  l.cfg = scenario::loadSimConfig(l.config);
  l.cfg.integrator.cvode.rtol = l.c.rtol;
  SimOptions o = sim;
  if (o.plant.empty()) o.plant = default_plant;
  applySimOptions(o, l.cfg);
  if (std::abs(l.c.dt - l.cfg.control_dt) > 1e-12)
    throw InputError(dir + "/compensation.json", "sample_time_s",
                     fmt::format("{} s differs from the config's control_dt {} s", l.c.dt, l.cfg.control_dt));
  if (!l.cfg.plant_params.floating_base)
    throw InputError(o.plant, "floating_base", "is false: a hanging plant; pushes need the standing robot");
  return l;
}

// ---- adapt -------------------------------------------------------------------------------------

struct AdaptRequest {
  std::string compensation, out;
  SimOptions sim = {"", "", {}, {}, {}, {}};  ///< plant "": the export's training model
  std::string mode = "rotate";
  double scale_min = 0.4, scale_max = 1.6, max_angle_deg = 180;
  int estimate_samples = 6;
  int baseline_samples = 0;  ///< 0: the training delay + 3
  bool keep_across = false;  ///< keep the series' part across the reference (default: removed)
};

int runAdapt(const AdaptRequest& a) {
  const auto w0 = std::chrono::steady_clock::now();
  if (!(a.scale_min <= a.scale_max)) throw InputError("", "--scale-min/--scale-max", "need min <= max");
  ilc::CompensationExport probe = ilc::readCompensation(a.compensation);
  const std::string model = a.compensation + "/" + probe.model_plant;
  if (a.sim.plant.empty() && (probe.model_plant.empty() || !std::filesystem::exists(model)))
    throw InputError(a.compensation, "model.plant_file", "the training model is missing: give --plant");
  const Loaded l = loadExport(a.compensation, a.sim, model);
  ilc::CompensationExport c = l.c;
  ilc::Adaptation p;
  p.mode = a.mode == "project" ? ilc::Adaptation::Mode::Project : ilc::Adaptation::Mode::Rotate;
  p.scale_min = a.scale_min;
  p.scale_max = a.scale_max;
  p.max_angle = a.max_angle_deg * kPi / 180.0;
  p.estimate_samples = a.estimate_samples;
  p.baseline_samples = a.baseline_samples > 0 ? a.baseline_samples : std::min(c.trigger_delay + 3, 60);
  std::cout << "adapt: the training push's uncompensated trial on "
            << (a.sim.plant.empty() ? model : a.sim.plant) << "\n"
            << std::flush;
  ilc::Trainer t(l.cfg, ilc::replayOptions(c));
  const ilc::TrialRecord tr0 =
      t.trialWith([](long, const Observation&) { return Eigen::Vector3d::Zero(); }, t.prePush());
  if (tr0.failed) throw std::runtime_error("adapt: the training push's trial failed: " + tr0.failure);
  c.adaptation = ilc::measureAdaptation(tr0, c, p);
  if (!a.keep_across) {  // u_xy <- (u_xy . r^) r^: the learned part along the training push only
    c.u = ilc::alongReference(c.u, c.adaptation.ref_x, c.adaptation.ref_y);
    c.adaptation.along_only = true;
  }
  ensureDirectory(a.out);
  if (!c.model_plant.empty() && std::filesystem::exists(model))
    writeFileAtomic(a.out + "/" + c.model_plant, [&] {
      std::ifstream in(model, std::ios::binary);
      std::ostringstream s;
      s << in.rdbuf();
      return s.str();
    }());
  ilc::writeCompensation(a.out, c);
  const ilc::Adaptation& r = c.adaptation;
  nlohmann::json j;
  j["command"] = "adapt";
  j["version"] = kVersion;
  j["seed"] = c.seed;
  j["sensing"] = sensingJson(l.cfg);
  j["inputs"] = {{"compensation", a.compensation},
                 {"compensation_fingerprint", fileFingerprint(a.compensation + "/compensation.csv")},
                 {"plant", a.sim.plant.empty() ? model : a.sim.plant},
                 {"config", l.config}};
  j["adaptation"] = ilc::compensationJson(c)["adaptation"];
  j["series_along_reference_only"] = c.adaptation.along_only;
  j["reference_norm_m_per_s"] = std::hypot(r.ref_x, r.ref_y);
  j["reference_direction_deg"] = std::atan2(r.ref_y, r.ref_x) * 180.0 / kPi;
  j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  writeJsonAtomic(a.out + "/summary.json", j);
  std::cout << fmt::format(
      "adapt: reference CoM-rate change ({:.6f}, {:.6f}) m/s ({:.2f} mm/s at {:.2f} deg), measured "
      "{} samples before to {} after the trigger; mode {}, scale range [{}, {}], max angle {} deg\n"
      "  -> {}/compensation.json (format_version 2), compensation.csv\n",
      r.ref_x, r.ref_y, 1e3 * std::hypot(r.ref_x, r.ref_y), std::atan2(r.ref_y, r.ref_x) * 180.0 / kPi,
      r.baseline_samples, r.estimate_samples, a.mode, r.scale_min, r.scale_max, a.max_angle_deg, a.out);
  return 0;
}

Action addAdapt(CLI::App& app) {
  auto args = std::make_shared<AdaptRequest>();
  CLI::App* sub = app.add_subcommand(
      "adapt", "Add the push adaptation (rotate and scale into the push the player sees) to an export");
  sub->add_option("--compensation", args->compensation, "bruce train's folder")->required();
  sub->add_option("--out,-o", args->out, "output folder (the adapted export)")->required();
  const SimOptionHandles h = addSimOptions(sub, args->sim);
  h.plant->description("plant of the reference trial (default: the export's training model)");
  h.config->description("run configuration (default: the one trained with)");
  sub->add_option("--mode", args->mode, "rotate: s R(theta) u; project: the along-training-push part a u")
      ->check(CLI::IsMember({"rotate", "project"}))
      ->capture_default_str();
  sub->add_option("--scale-min", args->scale_min, "smallest impulse ratio played")
      ->check(finiteIn(0, 100))
      ->capture_default_str();
  sub->add_option("--scale-max", args->scale_max, "largest impulse ratio played")
      ->check(finiteIn(0, 100))
      ->capture_default_str();
  sub->add_option("--max-angle", args->max_angle_deg, "largest rotation played [deg] (rotate)")
      ->check(finiteIn(0, 180))
      ->capture_default_str();
  sub->add_option("--estimate-samples", args->estimate_samples,
                  "the push is read this many ticks after the trigger (nothing plays before)")
      ->check(integerIn(0, 1000))
      ->capture_default_str();
  sub->add_option("--baseline-samples", args->baseline_samples,
                  "the pre-push CoM rate, ticks before the trigger (0: the training delay + 3)")
      ->check(integerIn(0, ilc::Adaptation::kMaxBaseline))
      ->capture_default_str();
  sub->add_flag("--keep-across", args->keep_across,
                "keep the series' force across the training push (default: removed, see docs/ilc.md)");
  return [args] { return runAdapt(*args); };
}

// ---- push-grid ---------------------------------------------------------------------------------

struct GridRequest {
  std::string compensation, out;
  SimOptions sim = {"", scenario::bundledPlant(), {}, {}, {}, {}};
  std::vector<double> impulses = {0.1, 0.2, 0.3};
  int directions = 16;
  double tolerance = 0.02;  ///< "worse": more than tolerance x the push's own peak along (worse())
};

std::string gridCsv(const std::vector<ilc::GridCase>& g) {
  std::ostringstream s;
  s.precision(10);
  s << "impulse[N s],direction[deg],com_along_peak_none[m],com_along_peak_played[m],com_along_ess_none[m],"
       "improvement_along,com_across_peak_none[m],com_across_peak_played[m],zmp_along_peak_none[m],"
       "zmp_along_peak_played[m],zmp_across_peak_none[m],zmp_across_peak_played[m],settling_none[s],"
       "settling_played[s],fired,trigger_sample,played,scale,angle[deg],u_peak_played[N],fell\n";
  for (const auto& c : g)
    s << c.impulse << ',' << c.direction_deg << ',' << c.none.com_along_peak << ',' << c.played.com_along_peak
      << ',' << c.none.com_along_ess << ',' << c.improvement_along << ',' << c.none.com_across_peak << ','
      << c.played.com_across_peak << ',' << c.none.zmp_along_peak << ',' << c.played.zmp_along_peak << ','
      << c.none.zmp_across_peak << ',' << c.played.zmp_across_peak << ',' << c.none.com_along_settling << ','
      << c.played.com_along_settling << ',' << c.fired << ',' << c.trigger_sample << ',' << c.adaptation_valid
      << ',' << c.adaptation_scale << ',' << c.adaptation_angle_deg << ',' << c.u_peak_played << ','
      << (c.none.fell || c.played.fell) << '\n';
  return s.str();
}

/// A peak of the played trial is worse than no compensation's when it exceeds it by more than
/// `tol` times the uncompensated peak along the push of the same quantity (the size of the push's
/// effect: across-push peaks of a push along an axis are micrometres, and a relative test on them
/// would judge the integrator's noise).
bool worse(double played, double none, double none_along, double tol) {
  return played - none > tol * none_along;
}

int runGrid(const GridRequest& a) {
  const auto w0 = std::chrono::steady_clock::now();
  if (a.impulses.empty()) throw InputError("", "--impulses", "needs at least one impulse");
  for (double J : a.impulses)
    if (!(J > 0) || !std::isfinite(J)) throw InputError("", "--impulses", "every impulse must be positive");
  const Loaded l = loadExport(a.compensation, a.sim, a.sim.plant);
  ilc::TrainerOptions opt = ilc::replayOptions(l.c);
  opt.keep_states = true;  // the directional scores read the truth's observations
  std::vector<double> dirs;
  for (int k = 0; k < a.directions; ++k) dirs.push_back(360.0 * k / a.directions);
  std::cout << fmt::format("push-grid: {} impulses x {} directions on {} ({} sensing)\n", a.impulses.size(),
                           dirs.size(), a.sim.plant, l.cfg.sensing.mode)
            << std::flush;
  ilc::Trainer t(l.cfg, opt);
  Progress progress("push-grid", static_cast<double>(a.impulses.size() * dirs.size()), "");
  const std::vector<ilc::GridCase> g = ilc::evaluatePushGrid(
      t, l.c, a.impulses, dirs,
      [&progress](std::size_t done, std::size_t) { progress.update(static_cast<double>(done)); });
  progress.finish();

  // Aggregates: per impulse and over all; the must-reach (issue 16 item 5).
  nlohmann::json cases = nlohmann::json::array();
  double sum = 0, min_imp = INFINITY;
  int n_worse = 0, n_worse_zmp = 0, n_fell = 0;
  for (const auto& c : g) {
    const double tol = a.tolerance;
    const bool w = worse(c.played.com_along_peak, c.none.com_along_peak, c.none.com_along_peak, tol) ||
                   worse(c.played.com_across_peak, c.none.com_across_peak, c.none.com_along_peak, tol);
    const bool wz = worse(c.played.zmp_along_peak, c.none.zmp_along_peak, c.none.zmp_along_peak, tol) ||
                    worse(c.played.zmp_across_peak, c.none.zmp_across_peak, c.none.zmp_along_peak, tol);
    n_worse += w;
    n_worse_zmp += wz;
    n_fell += c.none.fell || c.played.fell;
    sum += c.improvement_along;
    min_imp = std::min(min_imp, c.improvement_along);
    cases.push_back({{"impulse_Ns", c.impulse},
                     {"direction_deg", c.direction_deg},
                     {"com_along_peak_none_m", c.none.com_along_peak},
                     {"com_along_peak_played_m", c.played.com_along_peak},
                     {"com_along_ess_none_m", c.none.com_along_ess},
                     {"improvement_along", jsonNumber(c.improvement_along)},
                     {"com_across_peak_none_m", c.none.com_across_peak},
                     {"com_across_peak_played_m", c.played.com_across_peak},
                     {"zmp_along_peak_none_m", c.none.zmp_along_peak},
                     {"zmp_along_peak_played_m", c.played.zmp_along_peak},
                     {"zmp_across_peak_none_m", c.none.zmp_across_peak},
                     {"zmp_across_peak_played_m", c.played.zmp_across_peak},
                     {"settling_none_s", jsonNumber(c.none.com_along_settling)},
                     {"settling_played_s", jsonNumber(c.played.com_along_settling)},
                     {"fired", c.fired},
                     {"trigger_sample", c.trigger_sample},
                     {"played", c.adaptation_valid},
                     {"scale", c.adaptation_scale},
                     {"angle_deg", c.adaptation_angle_deg},
                     {"com_worse_on_some_axis", w},
                     {"zmp_worse_on_some_axis", wz},
                     {"fell", c.none.fell || c.played.fell}});
  }
  const double mean = sum / static_cast<double>(g.size());
  nlohmann::json j = summaryHead("push-grid", a.sim, l.cfg);
  j["inputs"]["compensation"] = a.compensation;
  j["inputs"]["compensation_fingerprint"] = fileFingerprint(a.compensation + "/compensation.csv");
  j["inputs"]["adapting"] = l.c.adaptation.enabled;
  j["impulses_Ns"] = a.impulses;
  j["directions_deg"] = dirs;
  j["push_duration_s"] = t.pushDuration();
  j["scores_definition"] =
      "CoM and measured ZMP relative to their values at the push tick, along the push direction and across "
      "it (+90 deg); improvement_along = (peak_1 - peak) / (peak_1 - e_ss_1) of the CoM along the push, "
      "peak_1 and e_ss_1 without compensation";
  j["worse_definition"] = fmt::format(
      "a played peak along or across the push above the uncompensated one by more than {} x the "
      "uncompensated peak along the push (of the same quantity, CoM or ZMP)",
      a.tolerance);
  j["tolerance"] = a.tolerance;
  j["mean_improvement_along"] = jsonNumber(mean);
  j["min_improvement_along"] = jsonNumber(min_imp);
  j["cases_com_worse_on_some_axis"] = n_worse;
  j["cases_zmp_worse_on_some_axis"] = n_worse_zmp;
  j["cases_fell"] = n_fell;
  j["pass"] = n_worse == 0 && n_fell == 0 && mean >= 0.10;
  j["pass_definition"] =
      "no case with a CoM peak worse along or across the push, no fall, mean CoM improvement along >= 10 % "
      "(issue 16); the ZMP counts are reported, not required";
  j["cases"] = cases;
  j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();

  Figure fig;
  fig.title = fmt::format("bruce push-grid: {} on {}", a.compensation, a.sim.plant);
  fig.x_label = "push direction [deg from +x]";
  Panel imp{"CoM peak improvement along the push (0: no compensation)", "[%]", {}};
  Panel across{"CoM peak across the push, played / none", "[-]", {}};
  Panel zmp{"ZMP peak along the push, played / none", "[-]", {}};
  for (double J : a.impulses) {
    Series s{fmt::format("{:g} N s", J), {}, {}}, r = s, z = s;
    for (const auto& c : g)
      if (c.impulse == J) {
        s.x.push_back(c.direction_deg);
        s.y.push_back(100 * c.improvement_along);
        r.x.push_back(c.direction_deg);
        r.y.push_back(c.com_across_ratio);
        z.x.push_back(c.direction_deg);
        z.y.push_back(c.zmp_along_ratio);
      }
    imp.series.push_back(s);
    across.series.push_back(r);
    zmp.series.push_back(z);
  }
  fig.panels = {imp, across, zmp};

  ensureDirectory(a.out);
  writeFileAtomic(a.out + "/push_grid.csv", gridCsv(g));
  writeFileAtomic(a.out + "/figure.svg", renderSvg(fig));
  writeJsonAtomic(a.out + "/summary.json", j);

  std::cout << fmt::format("  {:>8} {:>9} {:>10} {:>10} {:>10} {:>10} {:>7} {:>7} {:>8}\n", "J [N s]",
                           "dir [deg]", "along 1", "along", "improv.", "across", "zmp al.", "zmp ac.",
                           "played");
  for (const auto& c : g)
    std::cout << fmt::format(
        "  {:>8.2f} {:>9.1f} {:>7.3f} mm {:>7.3f} mm {:>10} {:>10.3f} {:>7.3f} {:>7.3f} {:>8}\n", c.impulse,
        c.direction_deg, 1e3 * c.none.com_along_peak, 1e3 * c.played.com_along_peak,
        percent(c.improvement_along), c.com_across_ratio, c.zmp_along_ratio, c.zmp_across_ratio,
        c.adaptation_valid ? fmt::format("{:.2f}@{:.0f}", c.adaptation_scale, c.adaptation_angle_deg)
                           : std::string("silent"));
  std::cout << fmt::format(
      "push-grid: mean improvement along {}, min {}; cases worse on some axis (tolerance {:.0f} % of the "
      "peak along): CoM {} of {}, ZMP {}; {} fell: {}\n  -> {}/summary.json, push_grid.csv, figure.svg\n",
      percent(mean), percent(min_imp), 100 * a.tolerance, n_worse, g.size(), n_worse_zmp, n_fell,
      j["pass"].get<bool>() ? "pass" : "FAIL", a.out);
  return n_fell > 0 ? 1 : 0;
}

Action addGrid(CLI::App& app) {
  auto args = std::make_shared<GridRequest>();
  CLI::App* sub = app.add_subcommand(
      "push-grid", "Replay an export's player on pushes of several sizes from several directions");
  sub->add_option("--compensation", args->compensation, "bruce train's (or adapt's) folder")->required();
  sub->add_option("--out,-o", args->out, "output folder")->required();
  const SimOptionHandles h = addSimOptions(sub, args->sim);
  h.plant->description("the plant to evaluate on (the truth)");
  h.config->description("run configuration (default: the one trained with)");
  sub->add_option("--impulses", args->impulses, "push impulses [N s] (duration the config's)")
      ->delimiter(',')
      ->check(finiteIn(0, 100, true))
      ->capture_default_str();
  sub->add_option("--directions", args->directions, "directions, evenly spaced from +x towards +y")
      ->check(integerIn(1, 360))
      ->capture_default_str();
  sub->add_option("--tolerance", args->tolerance,
                  "a played peak is worse when above none's by more than tolerance x the uncompensated peak "
                  "along the push")
      ->check(finiteIn(0, 10))
      ->capture_default_str();
  sub->footer("Exit code: 0 done, 1 a trial fell, 2 bad input, 3 integration failure.");
  return [args] { return runGrid(*args); };
}

const CommandRegistrar kRegisterAdapt{"adapt", &addAdapt};
const CommandRegistrar kRegisterGrid{"push-grid", &addGrid};

}  // namespace

}  // namespace bruce::app
