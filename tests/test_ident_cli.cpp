// `bruce identify` end to end on the bundled sample log: exit codes, outputs, and the identified
// plant.yaml read back by the model's loader (so every --plant takes it).
#include "bruce/model/plant_params.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

using bruce::test::Result;
using bruce::test::run;

TEST(IdentCli, SampleLogToPlantFile) {
  const std::string out = bruce::test::tempDir("ident_cli") + "/id";
  const std::string log = bruce::test::source("data/logs/hanging_multisine.csv");
  const Result r = run("identify --log " + log + " --joint knee_pitch_r --truth " +
                       bruce::test::source("data/logs/hanging_multisine.truth.yaml") + " --plant " +
                       bruce::test::plantYaml() + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto p = bruce::model::loadPlantParams(out + "/plant.yaml");
  EXPECT_NEAR(p.find("knee_pitch_r")->stiffness, 250.0, 2.5);
  EXPECT_NEAR(p.find("knee_pitch_r")->motor_inertia, 0.00182, 0.02 * 0.00182);
  EXPECT_TRUE(p.floating_base);  // the nominal plant's, not the experiment's
  std::ifstream in(out + "/report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const auto& k = j["joints"][0]["parameters"]["stiffness"];
  EXPECT_TRUE(k["identifiable"].get<bool>());
  EXPECT_LT(std::abs(k["z"].get<double>()), 3.0);
  // Link damping N from the link-side balance (hanging log): identified, truth within 3 sigma,
  // and written to the plant file.
  const auto& n = j["joints"][0]["parameters"]["link_damping"];
  ASSERT_TRUE(n["identifiable"].get<bool>()) << n.dump();
  EXPECT_LT(std::abs(n["z"].get<double>()), 3.0);
  EXPECT_EQ(p.find("knee_pitch_r")->link_damping, n["value"].get<double>());
  EXPECT_TRUE(fs::exists(out + "/report.md"));
}

TEST(IdentCli, BadInputIsOneErrorAndExitTwo) {
  const std::string d = bruce::test::tempDir("ident_cli_bad");
  std::ofstream(d + "/nan.csv") << "time[s],theta_k[rad],dtheta_k[rad/s],tau_k[N "
                                   "m],q_k[rad],dq_k[rad/s]\n0,0,0,0,0,0\n0.001,0,nan,0,0,0\n";
  Result r = run("identify --log " + d + "/nan.csv --out " + d + "/out");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("'dtheta_k'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d + "/out"));
  std::ofstream(d + "/motor.csv")
      << "time[s],theta_k[rad],dtheta_k[rad/s],tau_k[N m]\n0,0,0,0\n0.001,0,0,0\n";
  r = run("identify --log " + d + "/motor.csv --out " + d + "/out");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("link-side"), std::string::npos) << r.out;
}
