// Scenario (label "scenario"; about 2 min on an idle 2-core machine): `bruce pipeline --hardware`,
// the whole job across the hardware-like truth (docs/hardware_truth.md): record the hanging
// experiment on data/bruce/plant_hardware.yaml through the sensor model, identify, train on the
// identified model under robot sensing, export, evaluate on the truth with robot sensing, the IMU
// mounted 1 deg off, the trigger and 5 random push times. Asserts issue 16's must-reach figures
// that this job measures, each of which could fail:
//   - the improvement of the peak CoM error on the truth, time-indexed and triggered, at least the
//     paper's 16.85 %;
//   - the random-push retention (triggered / time-indexed) at least 80 %;
//   - no fall in any trial evaluate ran (the paper's push and the 5 random ones, each without
//     compensation, time-indexed and triggered);
//   - no fall in 20 pushes of random impulse (0.1-0.3 N s) at random times (`--impulse-pushes 20`),
//     with or without compensation.
// --hardware pushes the robot at rest (CF-CIC's 20 s warm-up, docs/hardware_truth.md "At rest
// before the push"). Not asserted, reported in RESULTS.md ("Across the reality gap"): settling on
// this truth (the compensated robot's slow return under CF-CIC's integral, 5 s time constant, does
// not fit the 5 % band of its smaller peak within the 2.5 s record) and the wall time (a benchmark,
// not a test).
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bruce/model/plant_params.hpp"

#include <fstream>
#include <string>

namespace {
nlohmann::json readJson(const std::string& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}
}  // namespace

TEST(ScenarioPipelineHardware, AcrossTheRealityGapReachesTheMustReachFigures) {
  const std::string d = bruce::test::tempDir("pipeline_hardware");
  const std::string s = bruce::test::source("");
  // Every path explicit (the test runs from the source folder; --hardware fills the rest).
  const bruce::test::Result r = bruce::test::run(
      "pipeline --hardware --standing " + s + "data/bruce/plant.yaml --truth " + s +
      "data/bruce/plant_hardware.yaml --config " + s + "data/configs/stand_push.yaml --truth-config " + s +
      "data/configs/stand_push_hardware.yaml --random-push 5 --seed 1 --impulse-pushes 20 --out " + d);
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json p = readJson(d + "/summary.json");
  const auto& res = p["result"];
  EXPECT_GE(res["improvement_truth_time_indexed"].get<double>(), 0.1685) << r.out;
  EXPECT_GE(res["improvement_truth_triggered"].get<double>(), 0.1685) << r.out;
  EXPECT_GE(res["random_push_retention"].get<double>(), 0.8) << r.out;
  // The hanging ankles' K is not determined by the hanging log (their spring's signature per sample is
  // about 1, docs/identification.md): reported not identifiable, the nominal value kept; every hip
  // and knee identified through the dead band within 3 % of the truth (measured +0.6 to +1.9 %).
  for (const auto& j : p["identified_vs_truth"]) {
    const std::string name = j["joint"].get<std::string>();
    if (name.rfind("ankle", 0) == 0) {
      EXPECT_TRUE(j["stiffness"]["value"].is_null()) << name;
    } else {
      ASSERT_TRUE(j["stiffness"]["value"].is_number()) << name;
      EXPECT_NEAR(j["stiffness"]["error"].get<double>(), 0.0, 0.03) << name;
    }
  }
  // Where the Stribeck law is kept (the truth's friction has a breakaway), the model gets its static
  // friction and Stribeck velocity.
  const nlohmann::json report = readJson(d + "/identify/report.json");
  const bruce::model::PlantParams model = bruce::model::loadPlantParams(d + "/identify/plant.yaml");
  int stribeck = 0;
  for (const auto& j : report["joints"]) {
    const bool kept =
        j["friction"]["law"] == "stribeck" && j["parameters"]["coulomb_friction"]["identifiable"];
    const bruce::model::JointParams* jp = model.find(j["joint"].get<std::string>());
    ASSERT_TRUE(jp);
    stribeck += kept ? 1 : 0;
    EXPECT_EQ(jp->motor_static_friction > jp->motor_coulomb, kept) << jp->name;
  }
  EXPECT_GT(stribeck, 0);
  // The job is the one across the truth: recorded on it, evaluated on it under robot sensing.
  ASSERT_TRUE(p["stages"].contains("record")) << r.out;
  EXPECT_EQ(p["stages"]["record"]["logs"].size(), 1u);
  const nlohmann::json ev = readJson(d + "/evaluate/summary.json");
  EXPECT_EQ(ev["sensing"]["mode"].get<std::string>(), "robot");
  EXPECT_FALSE(ev["inputs"]["hash_match"].get<bool>());
  // No fall in any trial on the truth.
  for (const char* trial : {"baseline", "time_indexed", "triggered"}) {
    EXPECT_FALSE(ev["truth"][trial]["fell"].get<bool>()) << trial;
    ASSERT_EQ(ev["random_push"]["pushes"].size(), 5u);
    for (const auto& push : ev["random_push"]["pushes"])
      EXPECT_FALSE(push[trial]["fell"].get<bool>()) << trial << " at " << push["push_time_s"];
  }
  // No fall in the 20 pushes of 0.1-0.3 N s, each without compensation, time-indexed and triggered.
  const auto& imp = p["impulse_pushes"];
  ASSERT_EQ(imp["pushes"].size(), 20u) << r.out;
  EXPECT_EQ(imp["falls_compensated"].get<int>(), 0) << r.out;
  EXPECT_EQ(imp["falls_baseline"].get<int>(), 0) << r.out;
  for (const auto& push : imp["pushes"]) {
    EXPECT_GE(push["impulse_Ns"].get<double>(), 0.1);
    EXPECT_LT(push["impulse_Ns"].get<double>(), 0.3);
  }
}
