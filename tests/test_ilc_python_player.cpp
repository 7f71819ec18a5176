// scripts/bruce_export.py (standard-library Python, for BRUCE's own Python software) against the
// C++ CompensationPlayer: the same export, written by the C++ writer, played on the same trigger
// input (quiet noise, pushes, too-short bursts, NaN, values exactly at the threshold, a push
// during the hold-off, hand-fired windows) must give the same states and the same forces, bit
// for bit. The two players were written separately from the contract in docs/ilc.md.
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/player.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

using bruce::ilc::CompensationExport;
using bruce::ilc::CompensationPlayer;

bool havePython() { return std::system("python3 -c 'import sys' >/dev/null 2>&1") == 0; }

CompensationExport makeExport(int n, std::uint32_t seed) {
  CompensationExport c;
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 2.0);
  c.u.resize(n, 3);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < 3; ++j) c.u(k, j) = g(rng) / 3.0;  // not short decimals: exercises %.17g and repr
  c.u(0, 0) = -0.0;
  c.u(1, 1) = 4.9e-324;  // a subnormal
  c.dt = 1e-3;
  c.window_start_relative_to_trigger = -2e-3;  // the trigger fires 2 samples after the push
  c.trigger.threshold = 0.006;
  c.trigger.debounce = 3;
  c.trigger.holdoff = 40;
  c.trigger.rearm_quiet = 4;
  c.trigger_delay = 2;
  c.P = Eigen::MatrixXd::Zero(3, 2);
  c.D = Eigen::MatrixXd::Zero(3, 2);
  c.trial.window = n * c.dt;
  c.model_hash = "fnv1a64:0123456789abcdef";
  c.version = "test";
  return c;
}

/// Trigger quantities [m/s]: noise under the threshold with bursts of different lengths.
std::vector<double> makeQuantities(double thr) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> quiet(0.0, 0.8 * thr);
  std::vector<double> q(2600);
  for (double& v : q) v = quiet(rng);
  auto burst = [&](int at, int len, double height) {
    for (int i = 0; i < len; ++i) q[static_cast<std::size_t>(at + i)] = height * std::exp(-0.01 * i);
  };
  // Window 300 samples from 2 before the trigger (298 played), hold-off 40, re-arm after 4 quiet.
  for (int i = 1; i <= 3; ++i) q[static_cast<std::size_t>(i)] = 2 * thr;  // before arming: no fire
  burst(100, 2, 3 * thr);   // shorter than the debounce (3): no fire
  burst(200, 60, 4 * thr);  // push 1: fires at 202, plays to 499, hold-off to 539
  burst(510, 20, 4 * thr);  // during the hold-off: no fire
  q[700] = std::nan("");    // neither above nor quiet
  for (int i = 701; i < 706; ++i) q[static_cast<std::size_t>(i)] = thr;  // at the threshold: quiet, no fire
  burst(900, 80, 5 * thr);                                               // push 2
  for (int i = 1500; i < 1510; ++i)
    q[static_cast<std::size_t>(i)] = (i % 2) ? 2 * thr : std::nan("");  // no fire
  burst(2000, 40, 3 * thr);                                             // push 3
  return q;
}

struct Played {
  std::vector<std::string> state;
  std::vector<Eigen::Vector3d> f;
};

const char* stateName(CompensationPlayer::State s) {
  switch (s) {
    case CompensationPlayer::State::Disarmed:
      return "disarmed";
    case CompensationPlayer::State::Armed:
      return "armed";
    case CompensationPlayer::State::Playing:
      return "playing";
    case CompensationPlayer::State::Holdoff:
      return "holdoff";
  }
  return "?";
}

Played playCpp(const std::string& dir, const std::vector<double>& q, const std::set<int>& fire,
               long& triggers) {
  const CompensationExport c = bruce::ilc::readCompensation(dir);
  CompensationPlayer p(c.u, c.trigger, c.startOffset());
  Played out;
  for (std::size_t k = 0; k < q.size(); ++k) {
    if (fire.count(static_cast<int>(k))) p.fire();
    out.f.push_back(p.step(q[k]));
    out.state.emplace_back(stateName(p.state()));
  }
  triggers = p.triggers();
  return out;
}

/// Runs `bruce_export.py play DIR FLAG FILE [--fire-at K ...]` and reads its states and forces.
int runPythonPlay(const std::string& dir, const std::string& flag, const std::string& input,
                  const std::set<int>& fire, Played& out, std::string& log) {
  const std::string ofile = dir + "/python.csv";
  std::string cmd = "python3 " + bruce::test::source("scripts/bruce_export.py") + " play " + dir + " " +
                    flag + " " + input + " --out " + ofile;
  for (int k : fire) cmd += " --fire-at " + std::to_string(k);
  cmd += " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) log += buf;
  const int st = p ? pclose(p) : -1;
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream in(ofile);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell[6];
    for (auto& c : cell) std::getline(ss, c, ',');
    out.state.push_back(cell[2]);
    out.f.emplace_back(std::strtod(cell[3].c_str(), nullptr), std::strtod(cell[4].c_str(), nullptr),
                       std::strtod(cell[5].c_str(), nullptr));
  }
  return 0;
}

int playPython(const std::string& dir, const std::vector<double>& q, const std::set<int>& fire, Played& out,
               std::string& log) {
  const std::string qfile = dir + "/quantity.csv";
  {
    std::ofstream f(qfile);
    f << "quantity[m/s]\n";
    char buf[64];
    for (double v : q) {
      std::snprintf(buf, sizeof buf, "%.17g\n", v);
      f << buf;
    }
  }
  return runPythonPlay(dir, "--quantity", qfile, fire, out, log);
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expectSame(const Played& cpp, const Played& py) {
  ASSERT_EQ(cpp.f.size(), py.f.size());
  int mismatches = 0;
  for (std::size_t k = 0; k < cpp.f.size() && mismatches < 5; ++k) {
    const bool same = cpp.state[k] == py.state[k] && sameBits(cpp.f[k].x(), py.f[k].x()) &&
                      sameBits(cpp.f[k].y(), py.f[k].y()) && sameBits(cpp.f[k].z(), py.f[k].z());
    if (!same) {
      ++mismatches;
      ADD_FAILURE() << "tick " << k << ": C++ " << cpp.state[k] << " " << cpp.f[k].transpose() << ", Python "
                    << py.state[k] << " " << py.f[k].transpose();
    }
  }
}

}  // namespace

TEST(IlcPythonPlayer, PlaysTheTriggeredSeriesBitForBit) {
  if (!havePython()) GTEST_SKIP() << "python3 not found";
  const std::string dir = bruce::test::tempDir("py_player");
  const CompensationExport c = makeExport(300, 11);
  bruce::ilc::writeCompensation(dir, c);
  const std::vector<double> q = makeQuantities(c.trigger.threshold);
  long triggers = 0;
  const Played cpp = playCpp(dir, q, {}, triggers);
  // The input exercises the machine: three pushes fire, the short burst, the pre-arm burst and the
  // hold-off burst do not.
  EXPECT_EQ(triggers, 3);
  Played py;
  std::string log;
  ASSERT_EQ(playPython(dir, q, {}, py, log), 0) << log;
  expectSame(cpp, py);
  // The window is really played: every sample of the series but the 2 lost ones appears.
  int nonzero = 0;
  for (const auto& f : py.f) nonzero += f.squaredNorm() > 0;
  EXPECT_GE(nonzero, 3 * (300 - 2) - 3);
}

TEST(IlcPythonPlayer, HandFiredTimeIndexedPlaybackMatches) {
  if (!havePython()) GTEST_SKIP() << "python3 not found";
  const std::string dir = bruce::test::tempDir("py_player_fire");
  CompensationExport c = makeExport(120, 12);
  c.window_start_relative_to_trigger = 0;  // time-indexed: fire() at the push tick
  bruce::ilc::writeCompensation(dir, c);
  const std::vector<double> q = makeQuantities(c.trigger.threshold);
  const std::set<int> fire{50, 205, 1200};  // 205: while the push at 200 is being debounced
  long triggers = 0;
  const Played cpp = playCpp(dir, q, fire, triggers);
  EXPECT_GE(triggers, 3);
  Played py;
  std::string log;
  ASSERT_EQ(playPython(dir, q, fire, py, log), 0) << log;
  expectSame(cpp, py);
}

TEST(IlcPythonPlayer, BadExportNamesTheFileAndTheField) {
  if (!havePython()) GTEST_SKIP() << "python3 not found";
  const std::string dir = bruce::test::tempDir("py_player_bad");
  bruce::ilc::writeCompensation(dir, makeExport(10, 13));
  std::string text;
  {
    std::ifstream in(dir + "/compensation.json");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const std::string key = "\"debounce_samples\": 3";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "\"debounce_samples\": 0");
  std::ofstream(dir + "/compensation.json") << text;
  Played py;
  std::string log;
  EXPECT_EQ(playPython(dir, {0.0}, {}, py, log), 2) << log;
  EXPECT_NE(log.find("compensation.json"), std::string::npos) << log;
  EXPECT_NE(log.find("trigger.debounce_samples"), std::string::npos) << log;
}

// The push adaptation (format_version 2): both players fed the same CoM-rate vectors (pushes of
// three sizes from several directions, some outside the validity range, a NaN) rotate, scale or
// stay silent alike, bit for bit.
TEST(IlcPythonPlayer, AdaptedExportPlaysTheSameOnCoMRateVectors) {
  if (!havePython()) GTEST_SKIP() << "python3 not found";
  for (const auto mode : {bruce::ilc::Adaptation::Mode::Rotate, bruce::ilc::Adaptation::Mode::Project}) {
    const std::string dir = bruce::test::tempDir("py_player_adapt");
    CompensationExport c = makeExport(300, 14);
    c.trigger.debounce = 2;
    c.adaptation.enabled = true;
    c.adaptation.mode = mode;
    c.adaptation.baseline_samples = 5;
    c.adaptation.estimate_samples = 6;
    c.adaptation.ref_x = 0.0448;
    c.adaptation.ref_y = 0.0011;
    c.adaptation.scale_min = 0.4;
    c.adaptation.scale_max = 1.6;
    c.adaptation.max_angle = 2.5;
    bruce::ilc::writeCompensation(dir, c);
    // Quiet noise, then a push every 600 ticks: sizes 0.02-0.09 m/s, directions 0-337.5 deg.
    std::mt19937 rng(21);
    std::uniform_real_distribution<double> quiet(-0.002, 0.002);
    std::vector<Eigen::Vector2d> v(5000);
    for (auto& x : v) x = Eigen::Vector2d(quiet(rng), quiet(rng));
    for (int p = 0; p < 8; ++p) {
      const double m = 0.02 + 0.01 * p, phi = p * 2.0 * 3.14159265358979323846 * 7.0 / 16.0;
      for (int i = 0; i < 400; ++i) {
        const double f = std::min(1.0, (i + 1) / 8.0) * std::exp(-0.005 * i);
        v[static_cast<std::size_t>(300 + 600 * p + i)] +=
            f * m * Eigen::Vector2d(std::cos(phi), std::sin(phi));
      }
    }
    v[4000] = Eigen::Vector2d(std::nan(""), 0.0);
    CompensationPlayer cp = bruce::ilc::readCompensation(dir).player();
    Played cpp;
    int played = 0, silent = 0;
    for (const auto& x : v) {
      cpp.f.push_back(cp.step(x));
      cpp.state.emplace_back(stateName(cp.state()));
      if (cp.adaptationKnown() && cpp.f.back().squaredNorm() > 0) ++played;
      if (cp.adaptationKnown() && !cp.adaptationValid()) ++silent;
    }
    EXPECT_GE(cp.triggers(), 8);
    EXPECT_GT(played, 0);
    EXPECT_GT(silent, 0);  // some pushes are outside the range
    const std::string vfile = dir + "/rates.csv";
    {
      std::ofstream f(vfile);
      f << "c_dot_x[m/s],c_dot_y[m/s]\n";
      char buf[96];
      for (const auto& x : v) {
        std::snprintf(buf, sizeof buf, "%.17g,%.17g\n", x.x(), x.y());
        f << buf;
      }
    }
    Played py;
    std::string log;
    ASSERT_EQ(runPythonPlay(dir, "--rates", vfile, {}, py, log), 0) << log;
    expectSame(cpp, py);
  }
}
