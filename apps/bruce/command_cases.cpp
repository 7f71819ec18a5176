// A command's own sweep run as a campaign (command_cases.hpp).
#include "command_cases.hpp"

#include "bruce/common/error.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <stdexcept>

namespace bruce::app {

namespace {

campaign::Plan emptyPlan(const CommandSweep& s) {
  campaign::Plan p;
  campaign::Campaign& c = p.campaign;
  c.name = s.name;
  c.command = s.command;
  c.axes = s.axes;
  for (const auto& a : c.axes)
    if (!a.unit.empty()) c.units[a.name] = a.unit;
  c.outcome_exit_codes = s.outcome_exit_codes;
  return p;
}

void addCase(campaign::Plan& p, const CommandCase& k) {
  campaign::Case c;
  c.index = p.cases.size();
  c.folder = fmt::format("cases/c{:04}", c.index);
  c.values = k.values;
  c.args = k.args;
  p.cases.push_back(std::move(c));
}

// Generated plans have no campaign file; their fingerprint is that of their case table.
void fingerprint(campaign::Plan& p) {
  p.campaign.fingerprint = campaign::fnv1a64Hex(campaign::casesCsv(p));
  for (auto& a : p.campaign.axes) a.values.clear();
  for (const auto& k : p.cases)
    for (std::size_t i = 0; i < k.values.size() && i < p.campaign.axes.size(); ++i)
      if (std::find(p.campaign.axes[i].values.begin(), p.campaign.axes[i].values.end(), k.values[i]) ==
          p.campaign.axes[i].values.end())
        p.campaign.axes[i].values.push_back(k.values[i]);
}

const campaign::ArgumentCheck kBuiltHere = [](const std::vector<std::string>&) { return std::string(); };

}  // namespace

std::string exactNumber(double v) { return fmt::format("{}", v); }

std::vector<std::string> runCommandCases(const std::string& dir, const CommandSweep& sweep,
                                         const std::vector<CommandCase>& cases, int jobs,
                                         const std::function<void(std::size_t, double)>& done) {
  campaign::Plan p = emptyPlan(sweep);
  for (const auto& k : cases) addCase(p, k);
  fingerprint(p);
  campaign::writePlan(p, dir, false, kBuiltHere);
  const auto results = campaign::runLocal(dir, p, jobs, campaign::currentExecutable(),
                                          [&](std::size_t i, const campaign::CaseResult& r) {
                                            if (done && r.status != campaign::CaseStatus::Failed)
                                              done(i, r.wall_s);
                                          });
  std::vector<std::string> folders;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (results[i].status == campaign::CaseStatus::Failed)
      throw std::runtime_error(fmt::format("{}: {}", sweep.name, results[i].message));
    folders.push_back(dir + "/" + p.cases[i].folder);
  }
  return folders;
}

SequentialCases::SequentialCases(std::string dir, const CommandSweep& sweep)
    : dir_(std::move(dir)), exe_(campaign::currentExecutable()), plan_(emptyPlan(sweep)) {
  campaign::writePlan(plan_, dir_, false, kBuiltHere);
}

std::string SequentialCases::run(const CommandCase& c, int& exit_code) {
  addCase(plan_, c);
  fingerprint(plan_);
  campaign::updatePlan(plan_, dir_);
  const std::size_t i = plan_.cases.size() - 1;
  const campaign::CaseResult r = campaign::runCase(dir_, plan_, i, exe_);
  if (r.status == campaign::CaseStatus::Failed)
    throw std::runtime_error(fmt::format("{}: {}", plan_.campaign.name, r.message));
  exit_code = r.exit_code;
  return dir_ + "/" + plan_.cases[i].folder;
}

}  // namespace bruce::app
