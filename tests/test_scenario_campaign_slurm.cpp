// A campaign on a real (single-node) Slurm cluster against the same campaign on local cores: a
// 40-case push campaign is submitted as a job array (throttled with %) with a dependent collect job
// (afterok), after three cases ran by hand and one was killed with SIGKILL mid-run; the array is
// then submitted a second time (every case skipped). The Slurm table must equal the --local table
// byte for byte (CSV and HDF5). Needs root and Debian's slurmctld, slurmd and munge
// (scripts/install-deps.sh --scenario); scripts/slurm-local.sh starts and stops the daemons.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace {

const std::string kBruce = BRUCE_BINARY_DIR "/bin/bruce";
const std::string kScripts = BRUCE_SOURCE_DIR "/scripts";

std::string sh(const std::string& cmd, int* rc = nullptr) {
  std::string out;
  FILE* p = ::popen(("cd " BRUCE_SOURCE_DIR " && " + cmd + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = ::pclose(p);
  if (rc) *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool have(const char* program) {
  return std::system((std::string("command -v ") + program + " >/dev/null 2>&1").c_str()) == 0;
}

struct SlurmCampaign : ::testing::Test {
  fs::path dir, cluster;
  std::string env;
  bool started = false;
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "the Slurm daemons are started as root";
    for (const char* p : {"slurmctld", "slurmd", "munged", "sbatch", "squeue"})
      if (!have(p)) GTEST_SKIP() << p << " missing: scripts/install-deps.sh --scenario";
    dir = bruce::test::tempDir("campaign_slurm");
    cluster = dir / "cluster";
    int rc = 0;
    const std::string out = sh(kScripts + "/slurm-local.sh start " + cluster.string(), &rc);
    ASSERT_EQ(rc, 0) << out;
    started = true;
    env = "SLURM_CONF=" + (cluster / "slurm.conf").string() + " BRUCE=" + kBruce + " ";
  }
  void TearDown() override {
    if (started) sh(kScripts + "/slurm-local.sh stop " + cluster.string());
    if (!dir.empty()) fs::remove_all(dir);
  }
  // Waits until none of the jobs is queued or running any more.
  void waitFor(const std::string& jobs, int seconds) {
    for (int i = 0; i < seconds * 2; ++i) {
      const std::string q = sh(env + "squeue -h -j " + jobs + " -o %i");
      if (q.find_first_not_of(" \n") == std::string::npos || q.find("Invalid job id") != std::string::npos)
        return;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    FAIL() << "jobs " << jobs << " still queued after " << seconds << " s:\n" << sh(env + "squeue");
  }
};

}  // namespace

TEST_F(SlurmCampaign, ArrayWithDependentCollectEqualsTheLocalRunByteForByte) {
  const fs::path file = dir / "push40.yaml";
  std::ofstream(file) << R"(name: push40
command: push
options: {settle: 3, pre: 0.2, window: 0.8}
axes:
  controller: [pd, cic]
  direction: {from: 0, to: 270, step: 90, unit: deg}
  impulse: {from: 0.2, to: 1.8, step: 0.4, unit: N s}
map: {x: direction, y: impulse, series: controller}
)";
  const fs::path local = dir / "local", slurm = dir / "slurm";
  int rc = 0;
  std::string out = sh(kBruce + " campaign plan " + file.string() + " --out " + local.string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  out = sh(kBruce + " campaign plan " + file.string() + " --out " + slurm.string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  ASSERT_NE(out.find("40 cases"), std::string::npos) << out;
  out = sh(kBruce + " campaign run " + local.string() + " --local -j 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  out = sh(kBruce + " campaign collect " + local.string(), &rc);
  ASSERT_EQ(rc, 0) << out;

  // Three cases by hand before the array (the array skips them).
  for (int k : {39, 0, 17}) {
    out = sh(kBruce + " campaign run " + slurm.string() + " --case " + std::to_string(k), &rc);
    ASSERT_EQ(rc, 0) << out;
  }
  // Case 7 killed with SIGKILL mid-run: nothing that collect reads is left behind.
  const pid_t runner = ::fork();
  ASSERT_GE(runner, 0);
  if (runner == 0) {
    ::execl(kBruce.c_str(), kBruce.c_str(), "campaign", "run", slurm.c_str(), "--case", "7", nullptr);
    ::_exit(127);
  }
  const fs::path cases = slurm / "cases";
  bool staged = false;
  for (int i = 0; i < 500 && !staged; ++i) {
    for (const auto& e : fs::directory_iterator(cases))
      if (e.path().filename().string().rfind(".c0007.", 0) == 0) staged = true;
    if (!staged) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(staged) << "case 7 never started";
  // Mid-run: a case (3 s of settling at about RTF 20 since the articulated observation) runs for
  // about 0.2 s after it stages; 150 ms was enough while a case took 0.5 s, not after.
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  ::kill(runner, SIGKILL);
  int status = 0;
  ::waitpid(runner, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "case 7 finished before it was killed: make it longer";
  EXPECT_FALSE(fs::exists(cases / "c0007"));
  out = sh(kBruce + " campaign collect " + slurm.string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("3 of 40 cases"), std::string::npos) << out;

  // The array (at most 2 tasks at once) and its dependent collect job.
  out = sh(env + kScripts + "/campaign-submit.sh " + slurm.string() + " 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  std::istringstream ids(out);
  std::string array, collect;
  ids >> array >> collect;
  ASSERT_FALSE(collect.empty()) << out;
  waitFor(array + "," + collect, 900);
  EXPECT_EQ(bytes(slurm / "table.csv"), bytes(local / "table.csv"));
  // Re-submission: every task skips its finished case; the collect job writes the same table.
  fs::remove(slurm / "table.csv");
  out = sh(env + kScripts + "/campaign-submit.sh " + slurm.string() + " 4", &rc);
  ASSERT_EQ(rc, 0) << out;
  std::istringstream ids2(out);
  ids2 >> array >> collect;
  waitFor(array + "," + collect, 300);
  const std::string table = bytes(slurm / "table.csv");
  ASSERT_FALSE(table.empty()) << "the collect job did not run:\n"
                              << sh("cat " + slurm.string() + "/slurm-*.out | tail -20");
  EXPECT_EQ(table, bytes(local / "table.csv"));
  EXPECT_TRUE(bytes(slurm / "table.h5") == bytes(local / "table.h5"));
  EXPECT_EQ(bytes(slurm / "map.csv"), bytes(local / "map.csv"));
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 41);
  // Every task of the second array found its case finished.
  const std::string logs = sh("cat " + slurm.string() + "/slurm-case-" + array + "_*.out");
  EXPECT_EQ(static_cast<int>(std::count(logs.begin(), logs.end(), '\n')), 40) << logs;
  EXPECT_EQ(logs.find("->"), std::string::npos) << "a case ran twice:\n" << logs;
  for (const auto& e : fs::directory_iterator(cases))
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
}
