// bruce campaign: a sweep of one command as independent cases for a scheduler (docs/campaigns.md).
//   plan FILE --out DIR          the case table
//   run DIR --case N | --local   one case (or SLURM_ARRAY_TASK_ID's), or all on local cores
//   collect DIR                  the table (CSV, HDF5) and the map (SVG)
// The cases run as child processes of this binary (campaign/src/run.cpp); the campaign file's
// options are checked against the command's own CLI, so a wrong name or value exits 2 at plan time.
#include "bruce/campaign/campaign.hpp"
#include "bruce/common/error.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "svg_plot.hpp"

#include <unistd.h>

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>

namespace bruce::app {

namespace {

namespace fs = std::filesystem;
using namespace bruce::campaign;

struct CampaignArgs {
  std::string file, dir;
  bool overwrite = false;
  std::optional<long long> case_index;
  long long offset = 0;
  bool local = false;
  int jobs = 1;
};

// The command's CLI as main() builds it (one registry entry), to ask it about its options. The
// options are bound to the arguments the returned action owns: keep `action` alive while `app` is.
CLI::App* addCommand(CLI::App& app, const std::string& command, Action& action) {
  for (const auto& entry : commandRegistry())
    if (entry.name == command) {
      action = entry.add(app);
      return app.get_subcommand(command);
    }
  return nullptr;
}

OptionKind lookupOption(const std::string& command, const std::string& option) {
  Action action;
  CLI::App app;
  CLI::App* sub = addCommand(app, command, action);
  if (!sub) return OptionKind::Unknown;
  const CLI::Option* o = sub->get_option_no_throw("--" + option);
  if (!o) return OptionKind::Unknown;
  // A flag expects no argument (CLI11 keeps type_size 1 for a flag bound to a bool, so ask the
  // expected count: with the type size, `skip-model: true` became `--skip-model true`, refused).
  return o->get_expected_max() == 0 ? OptionKind::Flag : OptionKind::Value;
}

std::string checkArguments(const std::vector<std::string>& args) {
  Action action;  // declared before app: destroyed after it
  CLI::App app;
  if (args.empty() || !addCommand(app, args.front(), action)) return "unknown command";
  std::vector<std::string> rev(args.rbegin(), args.rend());  // CLI11 takes the vector reversed
  try {
    app.parse(rev);
  } catch (const CLI::ParseError& e) {
    return e.what();
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

int runPlan(const CampaignArgs& a) {
  const Campaign c = loadCampaign(a.file, lookupOption);
  const Plan p = writePlan(c, a.dir, a.overwrite, checkArguments);
  std::cout << fmt::format("campaign plan: '{}', {} cases of `bruce {}` -> {}/cases.csv\n", c.name,
                           p.cases.size(), c.command, a.dir);
  std::cout << fmt::format("  run: bruce campaign run {} --case N (N = 0..{}), or --local -j J\n", a.dir,
                           p.cases.size() - 1);
  return 0;
}

// One case (--case N or the array task's index): reads the plan's header and that case alone.
int runOneCase(const CampaignArgs& a) {
  long long index = 0;
  if (a.case_index) {
    index = *a.case_index;
  } else {
    const char* env = std::getenv("SLURM_ARRAY_TASK_ID");
    if (!env) throw InputError("", "--case", "give --case N, --local, or run inside a Slurm array job");
    char* end = nullptr;
    index = std::strtoll(env, &end, 10);
    if (*env == '\0' || *end != '\0' || index < 0)
      throw InputError("", "SLURM_ARRAY_TASK_ID", fmt::format("is not a case index: '{}'", env));
  }
  index += a.offset;
  const Plan p = readPlanForCase(a.dir, index < 0 ? 0 : static_cast<std::size_t>(index));
  const std::string exe = currentExecutable();
  if (index < 0 || static_cast<std::size_t>(index) >= p.cases.size())
    throw InputError("", "--case",
                     fmt::format("case {} is not in the plan (0 to {})", index, p.cases.size() - 1));
  const CaseResult r = runCase(a.dir, p, static_cast<std::size_t>(index), exe);
  switch (r.status) {
    case CaseStatus::AlreadyFinished:
      std::cout << fmt::format("campaign run: case {} finished before, skipped\n", index);
      return 0;
    case CaseStatus::Finished:
      std::cout << fmt::format("campaign run: case {} -> {} (exit {}, {:.2f} s)\n", index,
                               p.cases[static_cast<std::size_t>(index)].folder, r.exit_code, r.wall_s);
      return 0;
    case CaseStatus::Failed:
      break;
  }
  std::cerr << "bruce: campaign: " << r.message << "\n";
  return r.exit_code == 2 ? 2 : 3;
}

int runCases(const CampaignArgs& a) {
  if (!a.local) return runOneCase(a);
  const Plan p = readPlan(a.dir);
  const std::string exe = currentExecutable();
  {
    if (a.case_index) throw InputError("", "--case", "cannot be combined with --local");
    const bool tty = stderrIsTerminal();
    std::size_t done = 0;
    const auto results = runLocal(a.dir, p, a.jobs, exe, [&](std::size_t i, const CaseResult& r) {
      ++done;
      if (r.status == CaseStatus::Failed)
        std::cerr << fmt::format("campaign: {}\n", r.message);
      else if (tty)
        std::cerr << fmt::format("\rcampaign: {}/{} (case {}: {})", done, p.cases.size(), i,
                                 r.status == CaseStatus::AlreadyFinished
                                     ? "finished before"
                                     : fmt::format("exit {}", r.exit_code));
    });
    if (tty) std::cerr << "\n";
    std::size_t ran = 0, skipped = 0, failed = 0;
    bool bad_input = false;
    for (const auto& r : results) {
      ran += r.status == CaseStatus::Finished;
      skipped += r.status == CaseStatus::AlreadyFinished;
      failed += r.status == CaseStatus::Failed;
      bad_input = bad_input || (r.status == CaseStatus::Failed && r.exit_code == 2);
    }
    std::cout << fmt::format("campaign run: {} ran, {} finished before, {} failed (of {})\n", ran, skipped,
                             failed, p.cases.size());
    return failed == 0 ? 0 : (bad_input ? 2 : 3);
  }
}

int runCollect(const CampaignArgs& a) {
  const Plan p = readPlan(a.dir);
  const Table t = collectTable(a.dir, p);
  const fs::path d(a.dir);
  writeFileAtomic((d / "table.csv").string(), tableCsv(t));
  writeFileAtomic((d / "table.columns.csv").string(), columnsCsv(t));
  writeHdf5(t, p, (d / "table.h5").string());
  std::string maps;
  if (p.campaign.map.enabled()) {
    const auto m = largestRecovered(p, t);
    writeFileAtomic((d / "map.csv").string(), mapCsv(p, m));
    const MapSpec& s = p.campaign.map;
    auto unitOf = [&](const std::string& axis) {
      for (const auto& ax : p.campaign.axes)
        if (ax.name == axis && !ax.unit.empty()) return "[" + ax.unit + "]";
      return std::string();
    };
    Figure fig;
    fig.title = s.title;
    fig.x_label = s.x + " " + unitOf(s.x);
    Panel panel{s.valueMap() ? s.y + " (mean over the cases of each point)"
                             : "largest " + s.y + " recovered (exit 0), below the first that was not",
                unitOf(s.y),
                {}};
    for (const auto& pt : m) {
      if (panel.series.empty() || panel.series.back().label != pt.series)
        panel.series.push_back({pt.series.empty() ? s.y : pt.series, {}, {}});
      panel.series.back().x.push_back(pt.x);
      panel.series.back().y.push_back(std::isfinite(pt.largest_ok) ? pt.largest_ok
                                                                   : (s.valueMap() ? std::nan("") : 0.0));
    }
    fig.panels = {panel};
    writeFileAtomic((d / "map.svg").string(), renderSvg(fig));
    maps = ", map.csv, map.svg";
  }
  std::cout << fmt::format(
      "campaign collect: {} of {} cases -> {}/table.csv, table.columns.csv, table.h5{}\n", t.rows.size(),
      p.cases.size(), a.dir, maps);
  if (!t.missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < t.missing.size() && i < 20; ++i) list += fmt::format(" {}", t.missing[i]);
    std::cerr << fmt::format("campaign collect: {} cases not finished:{}{}\n", t.missing.size(), list,
                             t.missing.size() > 20 ? " ..." : "");
  }
  return 0;
}

}  // namespace

Action addCampaign(CLI::App& app) {
  auto args = std::make_shared<CampaignArgs>();
  CLI::App* sub = app.add_subcommand(
      "campaign", "Sweeps of one command as cases for Slurm arrays, GNU parallel or local cores");
  sub->require_subcommand(1);
  CLI::App* plan = sub->add_subcommand("plan", "Expand a campaign file (YAML) into the case table");
  plan->add_option("FILE", args->file, "campaign file (docs/campaigns.md)")->required();
  plan->add_option("--out,-o", args->dir, "campaign folder")->required();
  plan->add_flag("--overwrite", args->overwrite, "replace a previous plan in --out (and its cases)");
  CLI::App* run =
      sub->add_subcommand("run", "Run one case (--case N or SLURM_ARRAY_TASK_ID), or all with --local");
  run->add_option("DIR", args->dir, "campaign folder (from plan)")->required();
  run->add_option("--case", args->case_index, "the case index (default: SLURM_ARRAY_TASK_ID)")
      ->check(integerIn(0, 1LL << 40));
  run->add_option("--offset", args->offset, "added to the case index (arrays longer than MaxArraySize)")
      ->check(integerIn(0, 1LL << 40))
      ->capture_default_str();
  run->add_flag("--local", args->local, "run every case not finished yet on this machine");
  run->add_option("--jobs,-j", args->jobs, "cases at a time with --local")
      ->check(integerIn(1, 1024))
      ->capture_default_str();
  CLI::App* collect =
      sub->add_subcommand("collect", "Merge the finished cases into table.csv, table.h5 and the map");
  collect->add_option("DIR", args->dir, "campaign folder")->required();
  sub->footer(
      "Exit code: 0 done (a case whose robot fell is a result, not a failure), 2 bad input, 3 a case "
      "crashed.");
  return [args, plan, run, collect] {
    if (plan->parsed()) return runPlan(*args);
    if (run->parsed()) return runCases(*args);
    if (collect->parsed()) return runCollect(*args);
    return 2;
  };
}

namespace {
const CommandRegistrar kRegister{"campaign", &addCampaign};
}  // namespace

}  // namespace bruce::app
