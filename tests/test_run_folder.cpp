// A run folder is written as a unit (issue 12, apps/bruce/run_folder.hpp): a finished run ends with
// manifest.json listing every file it wrote; a run that started and failed (exit 3) leaves its
// summary.json with the failure and nothing else; a bad option leaves nothing; readers (bruce view,
// evaluate --compensation) refuse a folder without a complete manifest. The folder listings here
// are made by the test itself (std::filesystem), not taken from the manifest under test.
#include "bruce/common/atomic_file.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using bruce::test::Result;
using bruce::test::run;

namespace {

std::string readText(const std::string& path) { return bruce::readFile(path); }

nlohmann::json readJson(const std::string& path) { return nlohmann::json::parse(readText(path)); }

std::set<std::string> filesBelow(const std::string& dir) {
  std::set<std::string> s;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) s.insert(e.path().lexically_relative(dir).generic_string());
  return s;
}

// The bundled configuration with its model paths made absolute and `extra` lines appended to the
// integrator section (every key there is one the validator accepts).
std::string writeConfig(const std::string& dir, const std::string& name, const std::string& integrator_extra,
                        const std::string& initial_extra = "") {
  std::string text = readText(bruce::test::standConfig());
  const std::string data = bruce::test::source("data/bruce/");
  for (std::size_t at; (at = text.find("../bruce/")) != std::string::npos;) text.replace(at, 9, data);
  if (!integrator_extra.empty()) {
    const std::size_t at = text.find("integrator:\n");
    EXPECT_NE(at, std::string::npos);
    text.insert(at + 12, integrator_extra);
  }
  if (!initial_extra.empty()) {
    const std::size_t at = text.find("initial:\n");
    EXPECT_NE(at, std::string::npos);
    text.insert(at + 9, initial_extra);
  }
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// `bruce ARGS` refused as bad input: exit 2, the output naming `what` (the option or the file).
// Returns the run's result.
Result expectRefused(const std::string& args, const std::string& what) {
  Result r = run(args);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(what), std::string::npos) << r.out;
  return r;
}

// `bruce ARGS --out OUT` that finishes: exit 0, manifest.json written. Returns the summary.
nlohmann::json finishedRun(const std::string& args, const std::string& out) {
  const Result r = run(args + " --out " + out);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(out + "/manifest.json"));
  return readJson(out + "/summary.json");
}

// `bruce ARGS --out OUT` that ends in a fall: exit 1, a result and not an error (the folder is
// complete: manifest.json), summary.json's failure block of kind "fall". Returns the summary.
nlohmann::json fallenRun(const std::string& args, const std::string& out) {
  const Result r = run(args + " --out " + out);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(fs::exists(out + "/manifest.json"));
  nlohmann::json s = readJson(out + "/summary.json");
  EXPECT_EQ(s.at("failure").at("kind"), "fall");
  return s;
}

TEST(RunFolder, IntegrationFailureLeavesOnlyItsSummaryWithTheFailure) {
  const std::string d = bruce::test::tempDir("run_folder_exit3");
  // 20 internal steps of at most 1 us cannot cover one 1 ms control tick: CVODE gives up
  // (CV_TOO_MUCH_WORK, flag -1) within the first tick of the settling.
  const std::string cfg = writeConfig(d, "too_few_steps.yaml", "  max_step: 1.0e-6\n  max_steps: 20\n");
  for (const bool existed : {false, true}) {
    const std::string out = d + (existed ? "/existing" : "/fresh");
    if (existed) fs::create_directories(out);
    const Result r = run("simulate -c " + cfg + " --out " + out);
    ASSERT_EQ(r.code, 3) << r.out;
    EXPECT_NE(r.out.find("simulation failed"), std::string::npos) << r.out;
    ASSERT_EQ(filesBelow(out), std::set<std::string>{"summary.json"}) << r.out;
    const nlohmann::json s = readJson(out + "/summary.json");
    EXPECT_EQ(s.at("command"), "simulate");
    EXPECT_EQ(s.at("exit_code"), 3);
    const nlohmann::json& f = s.at("failure");
    EXPECT_EQ(f.at("kind"), "integration");
    EXPECT_EQ(f.at("integrator"), "cvode");
    EXPECT_EQ(f.at("flag").get<int>(), -1);  // CV_TOO_MUCH_WORK
    // 20 steps of <= 1 us: the failure is reported before 20 us of simulated time.
    EXPECT_GE(f.at("time_s").get<double>(), 0.0);
    EXPECT_LE(f.at("time_s").get<double>(), 20e-6 + 1e-12);
    EXPECT_NE(f.at("message").get<std::string>().find("CVODE"), std::string::npos);
    // A reader refuses the failed run's folder and writes nothing into it.
    const Result v = expectRefused("view " + out + " --html", "manifest.json");
    EXPECT_NE(v.out.find("the run failed"), std::string::npos) << v.out;
    EXPECT_EQ(filesBelow(out), std::set<std::string>{"summary.json"});
  }
}

TEST(RunFolder, BadOptionLeavesNothing) {
  const std::string d = bruce::test::tempDir("run_folder_exit2");
  expectRefused("simulate --duration -1 --out " + d + "/fresh", "--duration");
  EXPECT_FALSE(fs::exists(d + "/fresh"));
  // Refused after parsing (the duration shorter than the settling and the push): still nothing.
  fs::create_directories(d + "/existing");
  expectRefused("simulate --duration 1.2 --out " + d + "/existing", "--duration");
  EXPECT_TRUE(fs::is_directory(d + "/existing"));
  EXPECT_TRUE(fs::is_empty(d + "/existing"));
}

TEST(RunFolder, FinishedRunListsEveryFileAndReadersRequireIt) {
  const std::string d = bruce::test::tempDir("run_folder_ok");
  const std::string out = d + "/ok";
  const nlohmann::json s = finishedRun("simulate --no-push --duration 1.3", out);
  EXPECT_FALSE(s.contains("failure"));  // it stood
  const nlohmann::json m = readJson(out + "/manifest.json");
  EXPECT_EQ(m.at("command"), "simulate");
  EXPECT_EQ(m.at("exit_code"), 0);
  EXPECT_TRUE(m.at("complete").get<bool>());
  std::set<std::string> listed;
  for (const auto& f : m.at("files")) listed.insert(f.get<std::string>());
  std::set<std::string> present = filesBelow(out);
  present.erase("manifest.json");
  EXPECT_EQ(listed, present);
  EXPECT_TRUE(present.count("summary.json") && present.count("states.csv"));

  // The complete folder is read.
  const Result ok = run("view " + out + " --html --out " + d + "/replay.html");
  EXPECT_EQ(ok.code, 0) << ok.out;
  // An interrupted run: no manifest -> refused.
  fs::copy(out, d + "/interrupted", fs::copy_options::recursive);
  fs::remove(d + "/interrupted/manifest.json");
  expectRefused("view " + d + "/interrupted --html", "manifest.json");
  EXPECT_FALSE(fs::exists(d + "/interrupted/replay.html"));
  // A listed file gone -> refused, naming it.
  fs::copy(out, d + "/truncated", fs::copy_options::recursive);
  fs::remove(d + "/truncated/trajectory.csv");
  expectRefused("view " + d + "/truncated --html", "trajectory.csv");
}

TEST(RunFolder, FallIsAResultWithItsFailureInTheSummary) {
  const std::string d = bruce::test::tempDir("run_folder_fall");
  // Started pitched 0.6 rad forward with the PD holding the joints: the robot falls.
  const std::string cfg = writeConfig(d, "pitched.yaml", "", "  base_rpy: [0, 0.6, 0]\n");
  const nlohmann::json s = fallenRun("simulate -c " + cfg + " --no-push --duration 2.5", d + "/fall");
  ASSERT_TRUE(s.at("metrics").at("fell").get<bool>());
  const nlohmann::json& f = s.at("failure");
  EXPECT_DOUBLE_EQ(f.at("time_s").get<double>(), s.at("metrics").at("fell_time").get<double>());
}

// The last time of a CSV's first column (the trial's rows end at the tick the fall rule stopped it).
double lastTime(const std::string& csv) {
  std::istringstream in(readText(csv));
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && line[0] != 't') last = line;
  return std::stod(last.substr(0, last.find(',')));
}

TEST(RunFolder, PushFallNamesTheControllerAndTheTimeInTheSummary) {
  const std::string d = bruce::test::tempDir("run_folder_push_fall");
  const std::string out = d + "/push";
  // 2000 N for the default 8 ms (16 N s, 80 times the paper's push): no controller recovers.
  const nlohmann::json s = fallenRun("push --controller qp --force 2000", out);
  const nlohmann::json& f = s.at("failure");
  EXPECT_EQ(f.at("controller"), "qp");
  EXPECT_EQ(f.at("controllers"), nlohmann::json::array({"qp"}));
  nlohmann::json trial = f;  // the trial's own block: the same, without the names
  trial.erase("controller");
  trial.erase("controllers");
  EXPECT_EQ(s.at("controllers").at("qp").at("failure"), trial);
  const double t_push = s.at("inputs").at("push").at("start_time").get<double>();
  const double t_fall = f.at("time_s").get<double>();
  EXPECT_GT(t_fall, t_push);
  EXPECT_DOUBLE_EQ(t_fall, lastTime(out + "/trial_qp.csv"));  // the trial stops at the fall
}

TEST(RunFolder, VerifyFallIsAFailureBlockNotAString) {
  const std::string d = bruce::test::tempDir("run_folder_verify_fall");
  const nlohmann::json s = fallenRun("verify --force 10000", d + "/verify");
  ASSERT_TRUE(s.at("result").at("fell").get<bool>());
  const nlohmann::json& f = s.at("failure");
  EXPECT_EQ(s.at("result").at("failure"), f);
  EXPECT_GT(f.at("time_s").get<double>(), s.at("push").at("start_s").get<double>());
}

TEST(RunFolder, RecordWritesASummaryAndItsFall) {
  const std::string d = bruce::test::tempDir("run_folder_record_fall");
  const std::string ok = d + "/hanging";
  const nlohmann::json hs = finishedRun("record -e hanging --duration 0.3", ok);
  EXPECT_FALSE(hs.at("fell").get<bool>());
  EXPECT_TRUE(hs.at("failure").is_null());
  EXPECT_EQ(hs.at("outputs").at("log"), "hanging.csv");
  // A 60 N m multisine on every leg joint of the standing robot throws it over.
  const std::string out = d + "/standing";
  const nlohmann::json s = fallenRun("record -e standing --amplitude 60 --duration 0.8 --seed 3", out);
  EXPECT_EQ(s.at("seed"), 3);
  ASSERT_TRUE(s.at("fell").get<bool>());
  const nlohmann::json& f = s.at("failure");
  EXPECT_GT(f.at("time_s").get<double>(), 0.0);
  EXPECT_LT(f.at("time_s").get<double>(), 0.8);
  EXPECT_TRUE(fs::exists(out + "/standing.csv"));  // the log is the result, fall included
}

}  // namespace
