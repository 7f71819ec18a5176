// The simulation options every loop-running command shares (--config, --plant, --integrator,
// --rtol, --sensing, --sensing-seed; apps/bruce/sim_options.hpp): present on each, checked by the same rule
// as the YAML (the same message for the same value), a bad value exits 2 with one line and writes nothing,
// and a good value reaches the run.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

using bruce::test::Result;
using bruce::test::run;

namespace {

const char* const kLoopCommands[] = {"simulate", "push", "record", "train", "evaluate", "verify", "pipeline"};

// Commands that need more than --out to get past their own required options.
std::string required(const std::string& cmd) { return cmd == "evaluate" ? " --compensation nowhere" : ""; }

long lineCount(const std::string& s) {
  long n = 0;
  for (const char c : s) n += c == '\n';
  return n;
}

// The text after "'KEY': " in an InputError message.
std::string after(const std::string& msg, const std::string& key) {
  const std::string tag = "'" + key + "': ";
  const auto p = msg.find(tag);
  if (p == std::string::npos) return "<no " + tag + "in " + msg + ">";
  std::string s = msg.substr(p + tag.size());
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

}  // namespace

TEST(SimOptions, EveryLoopCommandListsTheSharedSet) {
  for (const char* cmd : kLoopCommands) {
    const Result r = run(std::string(cmd) + " --help");
    ASSERT_EQ(r.code, 0) << cmd << "\n" << r.out;
    for (const char* opt : {"--config", "--plant", "--integrator", "--rtol", "--sensing", "--sensing-seed"})
      EXPECT_NE(r.out.find(opt), std::string::npos) << cmd << " lacks " << opt << "\n" << r.out;
  }
}

TEST(SimOptions, BadValueExitsTwoWithOneLineAndNoOutput) {
  const std::string dir = bruce::test::tempDir("simopt_bad");
  for (const char* cmd : kLoopCommands) {
    for (const std::string bad :
         {"--rtol -1", "--rtol 0", "--rtol nan", "--rtol 0.5", "--integrator euler", "--sensing truth"}) {
      const std::string out = dir + "/" + cmd;
      const Result r = run(std::string(cmd) + required(cmd) + " " + bad + " --out " + out);
      const std::string opt = bad.substr(0, bad.find(' '));
      EXPECT_EQ(r.code, 2) << cmd << " " << bad << "\n" << r.out;
      EXPECT_EQ(lineCount(r.out), 1) << cmd << " " << bad << "\n" << r.out;
      EXPECT_NE(r.out.find("'" + opt + "'"), std::string::npos) << cmd << " " << bad << "\n" << r.out;
      EXPECT_FALSE(fs::exists(out)) << cmd << " " << bad;
    }
  }
}

TEST(SimOptions, CommandLineAndYamlRejectAValueWithTheSameWords) {
  const std::string dir = bruce::test::tempDir("simopt_same");
  const std::string cfg = dir + "/c.yaml";
  for (const std::string v : {"-1", "0", "0.5"}) {
    std::ofstream(cfg) << "integrator: {rtol: " << v << "}\n";
    const Result y = run("simulate --config " + cfg + " --out " + dir + "/o");
    const Result c = run("simulate --rtol " + v + " --out " + dir + "/o");
    ASSERT_EQ(y.code, 2) << y.out;
    ASSERT_EQ(c.code, 2) << c.out;
    EXPECT_EQ(after(y.out, "integrator.rtol"), after(c.out, "--rtol")) << y.out << c.out;
  }
  std::ofstream(cfg) << "integrator: {type: euler}\n";
  const Result y = run("simulate --config " + cfg + " --out " + dir + "/o");
  const Result c = run("simulate --integrator euler --out " + dir + "/o");
  EXPECT_EQ(after(y.out, "integrator.type"), after(c.out, "--integrator")) << y.out << c.out;
  std::ofstream(cfg) << "sensing: {mode: truth}\n";
  const Result ys = run("simulate --config " + cfg + " --out " + dir + "/o");
  const Result cs = run("simulate --sensing truth --out " + dir + "/o");
  ASSERT_EQ(ys.code, 2) << ys.out;
  EXPECT_EQ(after(ys.out, "sensing.mode"), after(cs.out, "--sensing")) << ys.out << cs.out;
  EXPECT_FALSE(fs::exists(dir + "/o"));
}

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

// A robot-sensing run (sensor noises drawn from --sensing-seed) repeats bit for bit from its seed,
// differs with another seed, and its summary says which sensing ran with which seed.
TEST(SimOptions, RobotSensingRunRepeatsFromItsSeed) {
  const std::string dir = bruce::test::tempDir("simopt_sensing");
  const std::string cfg = dir + "/short.yaml";
  std::ofstream(cfg) << "simulation: {duration: 0.4, settle: 0.1}\npush: {enabled: false}\n";
  auto sim = [&](const std::string& name, const std::string& seed) {
    const Result r = run("simulate --config " + cfg + " --sensing robot --sensing-seed " + seed + " --out " +
                         dir + "/" + name);
    EXPECT_EQ(r.code, 0) << r.out;
    return slurp(dir + "/" + name + "/trajectory.csv");
  };
  const std::string a = sim("a", "7"), b = sim("b", "7"), c = sim("c", "8");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  const nlohmann::json j = nlohmann::json::parse(slurp(dir + "/a/summary.json"));
  EXPECT_EQ(j["sensing"]["mode"], "robot");
  EXPECT_EQ(j["sensing"]["seed"].get<unsigned long>(), 7u);
  // The oracle run of the same configuration is a different run and says so.
  const Result o = run("simulate --config " + cfg + " --out " + dir + "/o");
  ASSERT_EQ(o.code, 0) << o.out;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir + "/o/summary.json"))["sensing"]["mode"], "oracle");
  EXPECT_NE(slurp(dir + "/o/trajectory.csv"), a);
}

TEST(SimOptions, OverridesReachTheRun) {
  // The config asks for RungeKuttaMerson (minutes on this stiff system); the options say CVODE.
  const std::string dir = bruce::test::tempDir("simopt_ok");
  const std::string cfg = dir + "/rkm.yaml";
  std::ofstream(cfg) << "integrator: {type: rkm, rtol: 1.0e-2}\nsimulation: {duration: 1.2, settle: 0.1}\n"
                        "push: {enabled: false}\n";
  const std::string out = dir + "/sim";
  const Result r = run("simulate --config " + cfg + " --integrator cvode --rtol 1e-3 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(out + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["inputs"]["integrator"], "cvode");
  EXPECT_EQ(j["inputs"]["rtol"].get<double>(), 1e-3);
}
