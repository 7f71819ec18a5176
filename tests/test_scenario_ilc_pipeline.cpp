// Scenario (label "scenario", ~35 s): the README's main job, `bruce pipeline`, on the bundled data:
// identify from the hanging sample log, train 20 iterations on the identified model, evaluate on
// the truth plant, and the hardware-like check (5 pushes at seeded random times the
// trigger-activated player is not told). Asserts the targets: improvement on the truth
// plant at least the paper's 16.85 %, random-push retention at least 80 % of time-indexed.
#include "bruce/ilc/compensation_file.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace {
nlohmann::json readJson(const std::string& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// The first time [s] in a states file (apps/bruce/states_file.hpp) at which the push force is
// non-zero; NaN when the file is missing or no row has a push.
double firstPushTime(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(cell.empty() ? 0.0 : std::stod(cell));
    if (v.size() >= 4 && (v[v.size() - 3] != 0 || v[v.size() - 2] != 0 || v[v.size() - 1] != 0)) return v[0];
  }
  return std::nan("");
}
}  // namespace

TEST(ScenarioIlcPipeline, IdentifyTrainEvaluateRandomPushes) {
  const std::string d = bruce::test::tempDir("ilc_pipeline");
  const std::string s = bruce::test::source("");
  const bruce::test::Result r =
      bruce::test::run("pipeline --log " + s + "data/logs/hanging_multisine.csv --standing " + s +
                       "data/bruce/plant.yaml --truth " + s + "data/bruce/plant.yaml --config " + s +
                       "data/configs/stand_push.yaml --random-push 5 --seed 1 --out " + d);
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json p = readJson(d + "/summary.json");
  const auto& res = p["result"];
  EXPECT_GE(res["improvement_truth_time_indexed"].get<double>(), 0.1685) << r.out;
  EXPECT_GE(res["improvement_truth_triggered"].get<double>(), 0.1685) << r.out;
  EXPECT_GE(res["random_push_retention"].get<double>(), 0.8) << r.out;
  // The identified model is not the truth: the hash differs and evaluate says so.
  const nlohmann::json ev = readJson(d + "/evaluate/summary.json");
  EXPECT_FALSE(ev["inputs"]["hash_match"].get<bool>());
  EXPECT_FALSE(ev["warnings"].empty());
  EXPECT_EQ(ev["random_push"]["pushes"].size(), 5u);
  // Every trial evaluate ran can be replayed: the paper's push on the truth, on the training model,
  // and each random push, whose states file shows its own push at its own time (to a tick).
  const double t_paper = ev["truth"]["push_time_s"].get<double>();
  for (const char* trial : {"baseline", "time_indexed", "triggered"}) {
    EXPECT_NEAR(firstPushTime(d + "/evaluate/" + trial + "_states.csv"), t_paper, 1.5e-3) << trial;
    EXPECT_NEAR(firstPushTime(d + "/evaluate/model_" + trial + "_states.csv"),
                ev["model"]["push_time_s"].get<double>(), 1.5e-3)
        << trial;
    for (std::size_t k = 0; k < 5; ++k) {
      const double t_k = ev["random_push"]["pushes"][k]["push_time_s"].get<double>();
      const std::string f = d + "/evaluate/random_" + std::to_string(k + 1) + "_" + trial + "_states.csv";
      EXPECT_NEAR(firstPushTime(f), t_k, 1.5e-3) << f;
      EXPECT_GT(std::abs(t_k - t_paper), 1e-3) << f;  // a random time, not the paper's push
    }
  }
  // The export imports.
  const bruce::ilc::CompensationExport c = bruce::ilc::readCompensation(d + "/train");
  EXPECT_EQ(c.u.rows(), 1500);
  EXPECT_EQ(c.model_hash, ev["inputs"]["model_hash"].get<std::string>());
}
