#include "trial_states.hpp"

#include "bruce/scenario/run.hpp"

#include <set>

namespace bruce::app {

void writeTrainStates(const std::string& out, const scenario::SimConfig& cfg, const ilc::TrainResult& r) {
  if (r.rows.empty()) return;
  const auto plant = scenario::makePlant(cfg);
  std::set<int> done;
  auto write = [&](int j, const ilc::TrialRecord& tr) {
    if (tr.obs.empty() || !done.insert(j).second) return;
    writeStates(out + "/iteration_" + std::to_string(j) + "_states.csv", *plant, cfg.plant, tr.obs,
                tr.push_force);
  };
  write(0, r.first);
  write(r.best, r.best_trial);
  write(r.rows.back().j, r.last);
}

void writeEvaluateStates(const std::string& out, const scenario::SimConfig& cfg, const ilc::PushEvaluation& e,
                         const std::string& prefix) {
  const auto plant = scenario::makePlant(cfg);
  const std::pair<const char*, const ilc::TrialRecord*> trials[] = {
      {"baseline", &e.baseline_trial}, {"time_indexed", &e.time_trial}, {"triggered", &e.triggered_trial}};
  for (const auto& [name, tr] : trials)
    if (!tr->obs.empty())
      writeStates(out + "/" + prefix + name + "_states.csv", *plant, cfg.plant, tr->obs, tr->push_force);
}

}  // namespace bruce::app
