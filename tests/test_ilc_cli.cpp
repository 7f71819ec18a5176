// `bruce train` -> export -> `bruce evaluate` end to end on short trials (the default-suite
// version of the pipeline; the full-length run is tests/test_scenario_ilc_pipeline.cpp):
// --plant-elastic, the hanging-plant refusal, the exported trigger calibration, the exact replay
// of the export on the training model, the model-hash warning and the seeded random pushes.
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/evaluate.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;
using bruce::test::Result;
using bruce::test::run;
using bruce::test::source;

namespace {
nlohmann::json readJson(const std::string& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
const std::string kShort = " --window 0.4 --tail 0.3 ";
}  // namespace

TEST(IlcCli, TrainRefusesAHangingPlantAndMissingElasticJoints) {
  const std::string d = bruce::test::tempDir("ilc_cli_bad");
  const std::string hanging = source("data/logs/hanging_multisine.truth.yaml");
  Result r = run("train --plant " + hanging + " --out " + d + "/out");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("'floating_base'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--plant-elastic"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d + "/out"));
  // An identified file where hip_yaw_l is not elastic.
  const std::string bad = std::regex_replace(slurp(hanging), std::regex("hip_yaw_l: \\{mode: elastic"),
                                             "hip_yaw_l: {mode: rigid");
  std::ofstream(d + "/partial.yaml") << bad;
  r = run("train --plant-elastic " + d + "/partial.yaml --out " + d + "/out");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("partial.yaml: 'joints'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("hip_yaw_l"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d + "/out"));
  r = run("pipeline --truth " + hanging + " --out " + d + "/pipe");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("'floating_base'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d + "/pipe"));
  r = run("evaluate --compensation " + d + "/nothing --out " + d + "/ev");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("compensation.json"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d + "/ev"));
}

TEST(IlcCli, TrainExportEvaluateReplaysExactlyAndChecksTheModel) {
  const std::string d = bruce::test::tempDir("ilc_cli");
  // The hanging truth's elastic joints equal the bundled standing plant's: the merged model is
  // the standing plant itself (same hash), so the replay on data/bruce/plant.yaml is on the
  // training model.
  Result r = run("train --plant-elastic " + source("data/logs/hanging_multisine.truth.yaml") + kShort +
                 "--iterations 2 --out " + d + "/tr");
  ASSERT_EQ(r.code, 0) << r.out;
  const bruce::ilc::CompensationExport c = bruce::ilc::readCompensation(d + "/tr");
  EXPECT_EQ(c.u.rows(), 400);
  // 25 N on 4.45 kg: |c_dot| passes 0.006 m/s 1.07 ms after the push start, so the trigger
  // fires at the second tick after it.
  EXPECT_EQ(c.trigger_delay, 2);
  EXPECT_EQ(c.startOffset(), -2);
  EXPECT_EQ(c.trigger.threshold, 0.006);
  const nlohmann::json tr = readJson(d + "/tr/summary.json");
  EXPECT_EQ(tr["inputs"]["model_hash"], c.model_hash);

  r = run("evaluate --compensation " + d + "/tr --plant " + bruce::test::plantYaml() +
          " --skip-model --random-push 2 --seed 5 --out " + d + "/ev");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json ev = readJson(d + "/ev/summary.json");
  EXPECT_TRUE(ev["inputs"]["hash_match"].get<bool>());
  EXPECT_TRUE(ev["warnings"].empty());
  // Time-indexed replay of the imported series on the same model = the training's best trial.
  EXPECT_EQ(ev["truth"]["time_indexed"]["com_peak_m"].get<double>(),
            c.training["com_peak_best_m"].get<double>());
  EXPECT_EQ(ev["truth"]["baseline"]["com_peak_m"].get<double>(),
            c.training["com_peak_first_m"].get<double>());
  const double imp = ev["truth"]["improvement_time_indexed"].get<double>();
  EXPECT_GT(imp, 0.05) << "two iterations already cut the CoM peak";
  EXPECT_EQ(ev["truth"]["trigger_sample"].get<long>(), 2);
  // Seeded push times, recorded; each push fires the player once, 1 or 2 samples after the push
  // tick (the push starts between ticks).
  const auto delays = bruce::ilc::randomPushDelays(2, 5, 0.05, 0.55);
  const auto& rp = ev["random_push"];
  ASSERT_EQ(rp["pushes"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(rp["pushes"][i]["push_delay_s"].get<double>(), delays[i]);
    EXPECT_EQ(rp["pushes"][i]["player_windows"].get<long>(), 1);
    const long ts = rp["pushes"][i]["trigger_sample"].get<long>();
    EXPECT_TRUE(ts == 1 || ts == 2) << ts;
  }
  EXPECT_GE(rp["retention"].get<double>(), 0.8);
  // The standing robot is not at rest at the snapshot (|c_dot_xy| up to ~4 mm/s): with 3 mm/s of
  // estimator noise per axis the player (debounce 1) fires before the push.
  EXPECT_LT(rp["pushes"][0]["trigger_quantity_max_before_push_m_per_s"].get<double>(), 0.006);
  r = run("evaluate --compensation " + d + "/tr --plant " + bruce::test::plantYaml() +
          " --skip-model --random-push 1 --seed 5 --trigger-noise 0.003 --out " + d + "/evn");
  ASSERT_EQ(r.code, 1) << r.out;  // the check fails (exit 1), the outputs are written
  const nlohmann::json evn = readJson(d + "/evn/summary.json");
  EXPECT_EQ(evn["random_push"]["trigger_noise_m_per_s"].get<double>(), 0.003);
  EXPECT_LT(evn["random_push"]["pushes"][0]["trigger_sample"].get<long>(), 0) << r.out;
  EXPECT_TRUE(fs::exists(d + "/ev/figure.svg"));
  EXPECT_TRUE(fs::exists(d + "/ev/pushes.csv"));

  // Another plant (one stiffness 10 % up): a hash warning, and the evaluation still runs.
  const std::string other = std::regex_replace(
      slurp(bruce::test::plantYaml()), std::regex("knee_pitch_r:  \\{mode: elastic, stiffness: 250.0\\}"),
      "knee_pitch_r:  {mode: elastic, stiffness: 275.0}");
  ASSERT_NE(other, slurp(bruce::test::plantYaml()));
  std::ofstream(d + "/other.yaml") << other;
  r = run("evaluate --compensation " + d + "/tr --plant " + d + "/other.yaml --skip-model --out " + d +
          "/ev2");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("warning: the plant"), std::string::npos) << r.out;
  const nlohmann::json ev2 = readJson(d + "/ev2/summary.json");
  EXPECT_FALSE(ev2["inputs"]["hash_match"].get<bool>());
  EXPECT_EQ(ev2["warnings"].size(), 1u);
}
