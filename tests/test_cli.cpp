// The `bruce` command line: outputs, exit codes, and one clear error with no partial output.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

using bruce::test::Result;
using bruce::test::run;

TEST(Cli, HelpOnEverySubcommand) {
  // Every command the binary registers (apps/bruce/commands.hpp), not a list kept here.
  const Result list = run("--list-commands");
  ASSERT_EQ(list.code, 0) << list.out;
  std::vector<std::string> names;
  std::istringstream in(list.out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) names.push_back(line);
  // The nine of today's README; a new command only adds to them.
  for (const char* known :
       {"evaluate", "identify", "inspect", "pipeline", "push", "record", "simulate", "train", "verify"})
    EXPECT_NE(std::find(names.begin(), names.end(), known), names.end()) << known << " not listed:\n"
                                                                         << list.out;
  const Result top = run("--help");
  for (const std::string& sub : names) {
    EXPECT_NE(top.out.find(sub), std::string::npos) << sub << " missing from bruce --help";
    const Result r = run(sub + " --help");
    EXPECT_EQ(r.code, 0) << sub << ": " << r.out;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub << ": " << r.out;
    EXPECT_NE(r.out.find(sub), std::string::npos) << sub << ": " << r.out;
  }
}

TEST(Cli, SimulateWritesSummaryAndTrajectory) {
  const std::string out = bruce::test::tempDir("cli_sim");
  const Result r = run("simulate --duration 1.6 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(out + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["metrics"]["fell"], false);
  EXPECT_GT(j["metrics"]["peak_com_deviation_m"].get<double>(), 1e-3);
  EXPECT_TRUE(j.contains("seed"));
  EXPECT_TRUE(j.contains("version"));
  EXPECT_GT(j["counters"]["steps"].get<long>(), 0);
  EXPECT_EQ(j["inputs"]["integrator"], "cvode");
  std::ifstream csv(out + "/trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t[s],", 0), 0u);
  long rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_GE(rows, 600);  // 0.6 s after settling at 1 kHz
}

TEST(Cli, BadInputOneErrorNoOutput) {
  const std::string dir = bruce::test::tempDir("cli_bad");
  const std::string cfg = dir + "/bad.yaml";
  std::ofstream(cfg) << "integrator: {type: cvode, rtol: -1}\n";
  const std::string out = dir + "/out";
  const Result r = run("simulate --config " + cfg + " --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(cfg), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("integrator.rtol"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  // A missing plant file named in the config.
  std::ofstream(cfg) << "model: {plant: nowhere.yaml}\n";
  const Result r2 = run("simulate --config " + cfg + " --out " + out);
  EXPECT_EQ(r2.code, 2);
  EXPECT_NE(r2.out.find("nowhere.yaml"), std::string::npos) << r2.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, InspectReportsMassComAndJacobians) {
  const Result r = run("inspect --q knee_pitch_r=-0.5");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["total_mass"].get<double>(), 4.4497, 1e-4);
  ASSERT_EQ(j["contacts"].size(), 4u);
  for (const auto& c : j["contacts"]) {
    ASSERT_EQ(c["jacobian"].size(), 3u);
    EXPECT_EQ(c["jacobian"][0].size(), j["state_layout"]["nu"].get<std::size_t>());
  }
  EXPECT_EQ(j["links"].size(), 21u);  // 17 bodies + 4 contact frames
  const Result bad = run("inspect --q kneee=1");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("kneee"), std::string::npos);
}

TEST(Cli, PushComparesControllersFromOneSnapshot) {
  const std::string out = bruce::test::tempDir("cli_push");
  const Result r = run("push --compare --settle 1 --pre 0.5 --window 1.5 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(out + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* c : {"pd", "qp", "cic"}) {
    ASSERT_TRUE(j["controllers"].contains(c)) << c;
    EXPECT_EQ(j["controllers"][c]["fell"], false) << c;
    const double peak = j["controllers"][c]["peak_com_error_m"].get<double>();
    EXPECT_GT(peak, 5e-4) << c;  // a 0.2 N s push moves the CoM by millimetres
    EXPECT_LT(peak, 3e-2) << c;
    EXPECT_TRUE(fs::exists(out + "/trial_" + std::string(c) + ".csv"));
  }
  EXPECT_TRUE(fs::exists(out + "/figure.svg"));
  EXPECT_NEAR(j["inputs"]["push"]["impulse_Ns"].get<double>(), 0.2, 1e-12);
}
