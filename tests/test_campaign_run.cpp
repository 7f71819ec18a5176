// bruce campaign run: one case into its own folder, atomically; a finished case is skipped; a robot
// that fell is a result (exit 1 recorded), bad input and crashes are not; a runner killed with
// SIGKILL mid-case leaves nothing collect reads, and the next attempt finishes the case. The
// command is a shell stand-in (campaign_fake_command.hpp), so what ran is known independently.
#include "bruce/campaign/campaign.hpp"
#include "bruce/common/atomic_file.hpp"
#include "campaign_fake_command.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

namespace fs = std::filesystem;
using namespace bruce::campaign;

namespace {

std::size_t lines(const fs::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  std::string l;
  while (std::getline(in, l)) ++n;
  return n;
}

std::vector<std::string> hiddenEntries(const fs::path& cases) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(cases))
    if (e.path().filename().string()[0] == '.') v.push_back(e.path().filename().string());
  return v;
}

struct RunTest : ::testing::Test {
  fs::path dir;
  std::string exe;
  void SetUp() override {
    dir = bruce::test::tempDir("campaign_run");
    exe = bruce::test::writeFakeCommand(dir);
    ::setenv("FAKE_LOG", (dir / "invocations.txt").c_str(), 1);
    ::unsetenv("FAKE_SLEEP");
  }
  void TearDown() override {
    ::unsetenv("FAKE_LOG");
    ::unsetenv("FAKE_SLEEP");
    fs::remove_all(dir);
  }
};

}  // namespace

TEST_F(RunTest, ACaseRunsIntoItsFolderOnceAndIsSkippedWhenFinished) {
  const Plan p =
      bruce::test::fakePlan(dir, "command: push\naxes: {impulse: [0.5, 1.5], direction: [0, 90]}\n");
  const std::string cdir = (dir / "plan").string();
  const CaseResult r = runCase(cdir, p, 1, exe);
  EXPECT_EQ(r.status, CaseStatus::Finished) << r.message;
  EXPECT_EQ(r.exit_code, 0);
  const fs::path folder = fs::path(cdir) / p.cases[1].folder;
  EXPECT_TRUE(fs::exists(folder / "summary.json"));
  EXPECT_TRUE(fs::exists(folder / "case.json"));
  EXPECT_TRUE(fs::exists(folder / "stderr.txt"));
  EXPECT_TRUE(caseFinished(cdir, p, 1));
  EXPECT_FALSE(caseFinished(cdir, p, 0));
  EXPECT_TRUE(hiddenEntries(fs::path(cdir) / "cases").empty());  // no staging folder or log left
  // The case's own command line reached the command (impulse 0.5, direction 90).
  std::ifstream log(dir / "invocations.txt");
  std::string line;
  std::getline(log, line);
  EXPECT_EQ(line, "0.5 90");
  // Re-submission: skipped without running the command again.
  const CaseResult again = runCase(cdir, p, 1, exe);
  EXPECT_EQ(again.status, CaseStatus::AlreadyFinished);
  EXPECT_EQ(lines(dir / "invocations.txt"), 1u);
}

TEST_F(RunTest, AFallIsAResultBadInputAndACrashAreNot) {
  const Plan p = bruce::test::fakePlan(dir, "command: push\naxes: {impulse: [1.5, bad, crash]}\n");
  const std::string cdir = (dir / "plan").string();
  const CaseResult fell = runCase(cdir, p, 0, exe);
  EXPECT_EQ(fell.status, CaseStatus::Finished);
  EXPECT_EQ(fell.exit_code, 1);
  std::ifstream cj(fs::path(cdir) / p.cases[0].folder / "case.json");
  std::stringstream s;
  s << cj.rdbuf();
  EXPECT_NE(s.str().find("\"exit_code\": 1"), std::string::npos) << s.str();

  const CaseResult bad = runCase(cdir, p, 1, exe);
  EXPECT_EQ(bad.status, CaseStatus::Failed);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.message.find("bad value"), std::string::npos) << bad.message;
  EXPECT_FALSE(fs::exists(fs::path(cdir) / p.cases[1].folder));
  EXPECT_TRUE(fs::exists(fs::path(cdir) / "cases" / ".c0001.failed" / "stderr.txt"));

  const CaseResult crash = runCase(cdir, p, 2, exe);
  EXPECT_EQ(crash.status, CaseStatus::Failed);
  EXPECT_EQ(crash.signal, SIGSEGV);
  EXPECT_FALSE(fs::exists(fs::path(cdir) / p.cases[2].folder));
  // collect reads the finished case only.
  const Table t = collectTable(cdir, p);
  EXPECT_EQ(t.rows, std::vector<std::size_t>{0});
  EXPECT_EQ(t.missing, (std::vector<std::size_t>{1, 2}));
}

TEST_F(RunTest, ARunnerKilledMidCaseLeavesNothingCollectReadsAndTheNextAttemptFinishes) {
  const Plan p = bruce::test::fakePlan(dir, "command: push\naxes: {impulse: [0.25, 0.75]}\n");
  const std::string cdir = (dir / "plan").string();
  const fs::path cases = fs::path(cdir) / "cases";
  ::setenv("FAKE_SLEEP", "2", 1);
  const pid_t runner = ::fork();
  ASSERT_GE(runner, 0);
  if (runner == 0) {
    runCase(cdir, p, 1, exe);
    ::_exit(0);
  }
  // Wait until the command runs (its invocation is logged), then SIGKILL the runner mid-case.
  for (int i = 0; i < 200 && lines(dir / "invocations.txt") == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(lines(dir / "invocations.txt"), 1u);
  ::kill(runner, SIGKILL);
  int status = 0;
  ::waitpid(runner, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  // Longer than the command's sleep: had it survived its runner it would have written its summary.
  std::this_thread::sleep_for(std::chrono::milliseconds(2600));
  EXPECT_FALSE(fs::exists(fs::path(cdir) / p.cases[1].folder));
  const auto hidden = hiddenEntries(cases);
  ASSERT_FALSE(hidden.empty());  // the abandoned staging folder (and its logs), hidden
  for (const auto& h : hidden) {
    EXPECT_EQ(h.rfind(".c0001.", 0), 0u) << h;
    EXPECT_FALSE(fs::exists(cases / h / "summary.json")) << "the command outlived its runner: " << h;
  }
  Table t = collectTable(cdir, p);
  EXPECT_TRUE(t.rows.empty());
  EXPECT_EQ(t.missing, (std::vector<std::size_t>{0, 1}));
  // The next attempt (a re-submission) clears the dead runner's staging folder and finishes.
  ::unsetenv("FAKE_SLEEP");
  const CaseResult r = runCase(cdir, p, 1, exe);
  EXPECT_EQ(r.status, CaseStatus::Finished) << r.message;
  EXPECT_TRUE(hiddenEntries(cases).empty());
  t = collectTable(cdir, p);
  EXPECT_EQ(t.rows, std::vector<std::size_t>{1});
}

TEST_F(RunTest, LocalRunsEveryCaseNotFinishedThroughTheSameRunner) {
  const Plan p = bruce::test::fakePlan(
      dir, "command: push\naxes: {impulse: {from: 0.25, to: 1.5, step: 0.25}, direction: [0, 180]}\n");
  const std::string cdir = (dir / "plan").string();
  ASSERT_EQ(p.cases.size(), 12u);
  runCase(cdir, p, 4, exe);
  std::vector<std::size_t> seen;
  const auto results =
      runLocal(cdir, p, 3, exe, [&](std::size_t i, const CaseResult&) { seen.push_back(i); });
  EXPECT_EQ(seen.size(), 12u);
  for (std::size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(results[i].status, i == 4 ? CaseStatus::AlreadyFinished : CaseStatus::Finished) << i;
    EXPECT_TRUE(caseFinished(cdir, p, i));
    // The stand-in's rule, evaluated here: exit 1 above an impulse of 1.
    if (i != 4) {
      EXPECT_EQ(results[i].exit_code, std::stod(p.cases[i].values[0]) > 1.0 ? 1 : 0) << i;
    }
  }
  EXPECT_EQ(lines(dir / "invocations.txt"), 12u);  // 1 + 11: nothing ran twice
}

namespace {

// The in-process command of the tests below: writes summary.json with its own PID into --out, exits
// with the integer of --code (default 0). What it sees is the case's full command line.
int inProcessCommand(int argc, char** argv) {
  std::string out;
  int code = 0;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--out") out = argv[i + 1];
    if (std::string(argv[i]) == "--code") code = std::atoi(argv[i + 1]);
  }
  std::ofstream(out + "/summary.json") << "{\"pid\": " << ::getpid() << ", \"code\": " << code << "}\n";
  std::cout << "buffered, flushed by the runner before _exit\n";
  return code;
}

struct InProcess {
  InProcess() { setInProcessCommand(&inProcessCommand); }
  ~InProcess() { setInProcessCommand(nullptr); }
};

}  // namespace

TEST_F(RunTest, AnInProcessCommandRunsInAForkedChildNotInTheRunner) {
  const Plan p =
      bruce::test::fakePlan(dir, "command: push\naxes: {code: [0, 1, 0, 1], direction: [0, 90]}\n");
  const std::string cdir = (dir / "plan").string();
  const InProcess hook;
  std::cout << "the runner's own unflushed output\n";
  const auto results = runLocal(cdir, p, 2, exe, {});
  ASSERT_EQ(results.size(), 8u);
  for (std::size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(results[i].status, CaseStatus::Finished) << results[i].message;
    EXPECT_EQ(results[i].exit_code, i / 2 % 2 == 0 ? 0 : 1) << i;  // the axes: code slow, direction fast
    const fs::path c = fs::path(cdir) / p.cases[i].folder;
    const std::string text = bruce::readFile((c / "summary.json").string());
    EXPECT_EQ(text.find("\"pid\": " + std::to_string(::getpid()) + ","), std::string::npos)
        << "ran in the runner itself: " << text;
    const std::string log = bruce::readFile((c / "stdout.txt").string());
    EXPECT_EQ(log, "buffered, flushed by the runner before _exit\n")
        << "the child repeated the runner's buffer";
  }
  EXPECT_FALSE(fs::exists(dir / "invocations.txt")) << "the fake binary was exec'd";
}

TEST_F(RunTest, AGeneratedPlanKeepsItsCasesAndItsOutcomeExitCodes) {
  Plan p;
  p.campaign.name = "generated";
  p.campaign.command = "push";
  p.campaign.axes = {{"code", "list", "", {"0", "3", "4"}}};
  p.campaign.outcome_exit_codes = {0, 1, 3};
  for (const char* code : {"0", "3", "4"}) {
    Case k;
    k.index = p.cases.size();
    k.folder = "cases/c" + std::to_string(k.index);
    k.values = {code};
    k.args = {"push", "--code", code};
    p.cases.push_back(k);
  }
  const std::string cdir = (dir / "generated").string();
  writePlan(p, cdir, false, [](const std::vector<std::string>&) { return std::string(); });
  EXPECT_FALSE(fs::exists(fs::path(cdir) / "campaign.yaml"));  // no campaign file to copy
  const Plan back = readPlan(cdir);
  EXPECT_EQ(back.campaign.outcome_exit_codes, (std::vector<int>{0, 1, 3}));
  ASSERT_EQ(back.cases.size(), 3u);
  EXPECT_EQ(back.cases[1].args, (std::vector<std::string>{"push", "--code", "3"}));
  const InProcess hook;
  const auto r = runLocal(cdir, back, 3, exe, {});
  EXPECT_EQ(r[0].status, CaseStatus::Finished);
  EXPECT_EQ(r[1].status, CaseStatus::Finished);  // 3 is a result of this plan
  EXPECT_EQ(r[1].exit_code, 3);
  EXPECT_EQ(r[2].status, CaseStatus::Failed);  // 4 is not
  EXPECT_TRUE(fs::exists(fs::path(cdir) / "cases/.c2.failed"));
  // A campaign file's plan does not carry the default list (its plan.json is unchanged).
  bruce::test::fakePlan(dir, "command: push\naxes: {impulse: [0.5]}\n", "plain");
  const std::string text = bruce::readFile((dir / "plain" / "plan.json").string());
  EXPECT_EQ(text.find("outcome_exit_codes"), std::string::npos);
  EXPECT_EQ(readPlan((dir / "plain").string()).campaign.outcome_exit_codes, (std::vector<int>{0, 1}));
}

TEST_F(RunTest, AnArrayTaskReadsItsOwnCaseAsTheWholePlanHasIt) {
  const Plan p = bruce::test::fakePlan(
      dir,
      "command: push\nseed: 7\naxes: {impulse: [0.5, 1.5, 2.5], direction: {from: 0, to: 90, step: 45}}\n");
  const std::string cdir = (dir / "plan").string();
  const Plan whole = readPlan(cdir);
  for (std::size_t i = 0; i < whole.cases.size(); ++i) {
    const Plan one = readPlanForCase(cdir, i);
    ASSERT_EQ(one.cases.size(), whole.cases.size());
    EXPECT_EQ(one.campaign.name, whole.campaign.name);
    EXPECT_EQ(one.campaign.command, whole.campaign.command);
    EXPECT_EQ(one.campaign.fingerprint, whole.campaign.fingerprint);
    ASSERT_EQ(one.campaign.axes.size(), whole.campaign.axes.size());
    EXPECT_EQ(one.campaign.axes[1].values, whole.campaign.axes[1].values);
    EXPECT_EQ(one.cases[i].seed, whole.cases[i].seed) << i;
    EXPECT_EQ(one.cases[i].folder, whole.cases[i].folder) << i;
    EXPECT_EQ(one.cases[i].values, whole.cases[i].values) << i;
    EXPECT_EQ(one.cases[i].args, whole.cases[i].args) << i;
  }
  // A plan written before cases.jsonl existed: the whole plan.
  fs::remove(fs::path(cdir) / "cases.jsonl");
  EXPECT_EQ(readPlanForCase(cdir, 4).cases[2].args, whole.cases[2].args);
}
