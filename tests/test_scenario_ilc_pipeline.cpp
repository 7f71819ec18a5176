// Scenario (label "scenario", ~35 s): the README's main job, `bruce pipeline`, on the bundled data:
// identify from the hanging sample log, train 20 iterations on the identified model, evaluate on
// the truth plant, and the hardware-like check (5 pushes at seeded random times the
// trigger-activated player is not told). Asserts the targets: improvement on the truth
// plant at least the paper's 16.85 %, random-push retention at least 80 % of time-indexed.
#include "bruce/ilc/compensation_file.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace {
nlohmann::json readJson(const std::string& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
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
  // The export imports.
  const bruce::ilc::CompensationExport c = bruce::ilc::readCompensation(d + "/train");
  EXPECT_EQ(c.u.rows(), 1500);
  EXPECT_EQ(c.model_hash, ev["inputs"]["model_hash"].get<std::string>());
}
