// The push adaptation of the CompensationPlayer (ilc/player.hpp, Adaptation) and its export field
// (format_version 2): closed-form rotation and scaling of the series into the push the player
// sees, silence outside the validity range, a version-1 export playing exactly as before, no
// allocation in step(). Synthetic CoM-rate inputs: the expected outputs are computed here from
// the push's direction and size, not from the player's own formula.
#include "alloc_counter.hpp"
#include "bruce/common/error.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/player.hpp"
#include "bruce/ilc/push_grid.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using bruce::ilc::Adaptation;
using bruce::ilc::CompensationPlayer;
using bruce::ilc::TriggerRule;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::MatrixXd series(int n) {
  Eigen::MatrixXd u(n, 3);
  for (int k = 0; k < n; ++k) u.row(k) << 1.0 + 0.1 * k, 0.3 - 0.02 * k, 0.0;
  return u;
}

/// CoM-rate input: a quiet drift v0, then from tick `push` a push that adds m (cos phi, sin phi)
/// over `ramp` ticks (linearly, as a rectangular force does) and stays.
std::vector<Eigen::Vector2d> pushRates(int n, int push, int ramp, double m, double phi,
                                       Eigen::Vector2d v0 = Eigen::Vector2d(0.0012, -0.0007)) {
  std::vector<Eigen::Vector2d> v(static_cast<std::size_t>(n), v0);
  for (int k = push; k < n; ++k) {
    const double f = std::min(1.0, (k - push + 1.0) / ramp);
    v[static_cast<std::size_t>(k)] = v0 + f * m * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  }
  return v;
}

Adaptation adaptation(Adaptation::Mode mode, double ref_norm, int K, int B) {
  Adaptation a;
  a.enabled = true;
  a.mode = mode;
  a.ref_x = ref_norm;  // the training push along +x
  a.ref_y = 0.0;
  a.estimate_samples = K;
  a.baseline_samples = B;
  a.scale_min = 0.4;
  a.scale_max = 1.6;
  return a;
}

}  // namespace

// A push of size m at angle phi with the ramp over before the estimate sample: d = m (cos, sin),
// so the played series is (m / |r|) R(phi) u from the estimate tick on, zero before it.
TEST(PushAdaptation, RotatesAndScalesTheSeriesIntoThePushClosedForm) {
  const int N = 200, delay = 2, K = 6, B = 5, push = 40, ramp = 4;
  const double ref = 0.045;
  for (const double deg : {0.0, 45.0, 90.0, 157.5, -120.0})
    for (const double m : {0.5 * ref, ref, 1.5 * ref}) {
      const double phi = deg * kPi / 180.0;
      CompensationPlayer p(series(N), TriggerRule{}, -delay, adaptation(Adaptation::Mode::Rotate, ref, K, B));
      const auto v = pushRates(400, push, ramp, m, phi);
      long T = -1;
      std::vector<Eigen::Vector3d> out;
      for (std::size_t k = 0; k < v.size(); ++k) {
        out.push_back(p.step(v[k]));
        if (T < 0 && p.triggers() > 0) T = static_cast<long>(k);
      }
      ASSERT_GE(T, push) << deg << " " << m;
      ASSERT_LT(T, push + ramp - 1);  // the trigger comes during the ramp: the estimate after it
      EXPECT_TRUE(p.adaptationKnown());
      EXPECT_TRUE(p.adaptationValid());
      EXPECT_NEAR(p.adaptationScale(), m / ref, 1e-12);
      EXPECT_NEAR(std::remainder(p.adaptationAngle() - phi, 2 * kPi), 0.0, 1e-12);
      const Eigen::MatrixXd u = series(N);
      const double s = m / ref, c = std::cos(phi), sn = std::sin(phi);
      for (long k = 0; k < static_cast<long>(out.size()); ++k) {
        const long i = k - T + delay;  // window sample played at tick k
        Eigen::Vector3d expect = Eigen::Vector3d::Zero();
        if (k >= T + K && i < N)
          expect << s * (c * u(i, 0) - sn * u(i, 1)), s * (sn * u(i, 0) + c * u(i, 1)), s * u(i, 2);
        ASSERT_NEAR((out[static_cast<std::size_t>(k)] - expect).norm(), 0.0, 1e-12)
            << "deg " << deg << " m " << m << " tick " << k;
      }
    }
}

// Project mode plays a u, a = the impulse along the training push / the training impulse; a push
// from the side (+y) has a = 0, outside the range: the player stays silent (nothing along x).
TEST(PushAdaptation, ASidePushPlaysNothingAndOutOfRangeIsSilent) {
  const int N = 100, K = 6, B = 5;
  const double ref = 0.045;
  struct Case {
    Adaptation::Mode mode;
    double deg, m, max_angle_deg;
    bool plays;
    double a;  // expected played scale along x
  };
  const std::vector<Case> cases = {
      {Adaptation::Mode::Project, 90.0, ref, 180, false, 0},              // from the side: silent
      {Adaptation::Mode::Project, 45.0, ref, 180, true, std::sqrt(0.5)},  // cos 45 deg of it
      {Adaptation::Mode::Project, 180.0, ref, 180, false, 0},             // from behind: a = -1
      {Adaptation::Mode::Rotate, 90.0, ref, 45, false, 0},                // beyond the angle range
      {Adaptation::Mode::Rotate, 0.0, 0.2 * ref, 180, false, 0},          // too small a push
      {Adaptation::Mode::Rotate, 0.0, 2.0 * ref, 180, false, 0},          // too large
  };
  for (const Case& cs : cases) {
    Adaptation a = adaptation(cs.mode, ref, K, B);
    a.max_angle = cs.max_angle_deg * kPi / 180.0;
    CompensationPlayer p(series(N), TriggerRule{}, -2, a);
    const auto v = pushRates(300, 30, 3, cs.m, cs.deg * kPi / 180.0);
    double max_x = 0, max_y = 0;
    for (const auto& vk : v) {
      const Eigen::Vector3d f = p.step(vk);
      max_x = std::max(max_x, std::abs(f.x()));
      max_y = std::max(max_y, std::abs(f.y()));
    }
    EXPECT_EQ(p.triggers(), 1) << cs.deg;
    EXPECT_TRUE(p.adaptationKnown());
    EXPECT_EQ(p.adaptationValid(), cs.plays) << cs.deg << " " << cs.m;
    if (!cs.plays) {
      EXPECT_EQ(max_x, 0.0) << cs.deg;
      EXPECT_EQ(max_y, 0.0) << cs.deg;
    } else {
      EXPECT_NEAR(p.adaptationScale(), cs.a, 1e-12);
      EXPECT_NEAR(max_x, cs.a * series(N).col(0).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// Without an adaptation, step(v) is step(|v|) bit for bit (old exports play as before).
TEST(PushAdaptation, DisabledAdaptationIsThePlainPlayerBitForBit) {
  const Eigen::MatrixXd u = Eigen::MatrixXd::Random(300, 3);
  TriggerRule r;
  r.holdoff = 30;
  CompensationPlayer plain(u, r, -2), vec(u, r, -2, Adaptation{});
  std::mt19937 g(3);
  std::uniform_real_distribution<double> q(-0.02, 0.02);
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector2d v(q(g), q(g));
    const Eigen::Vector3d a = plain.step(v.norm());
    const Eigen::Vector3d b = vec.step(v);
    ASSERT_EQ(a, b) << k;
  }
  EXPECT_GT(plain.triggers(), 3);
}

TEST(PushAdaptation, RejectsImpossibleAdaptations) {
  Adaptation a = adaptation(Adaptation::Mode::Rotate, 0.045, 6, 5);
  a.ref_x = 0;
  EXPECT_THROW(CompensationPlayer(series(5), TriggerRule{}, 0, a), std::invalid_argument);
  a = adaptation(Adaptation::Mode::Rotate, 0.045, 6, 0);
  EXPECT_THROW(CompensationPlayer(series(5), TriggerRule{}, 0, a), std::invalid_argument);
  a = adaptation(Adaptation::Mode::Rotate, 0.045, 6, 61);
  EXPECT_THROW(CompensationPlayer(series(5), TriggerRule{}, 0, a), std::invalid_argument);
  a = adaptation(Adaptation::Mode::Rotate, 0.045, 6, 5);
  a.scale_min = 2;
  EXPECT_THROW(CompensationPlayer(series(5), TriggerRule{}, 0, a), std::invalid_argument);
}

TEST(PushAdaptation, StepAllocatesNothing) {
  if (!bruce::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is off under ASan";
  TriggerRule r;
  r.holdoff = 20;
  CompensationPlayer p(Eigen::MatrixXd::Random(1500, 3), r, -2,
                       adaptation(Adaptation::Mode::Rotate, 0.045, 6, 5));
  std::vector<Eigen::Vector2d> v;
  for (int w = 0; w < 5; ++w) {
    const auto part = pushRates(4000, 100, 8, 0.03 + 0.01 * w, 0.7 * w);
    v.insert(v.end(), part.begin(), part.end());
    v.insert(v.end(), 200, Eigen::Vector2d(0.001, 0.0));  // quiet: re-arm
  }
  double sink = 0;
  const long a0 = bruce::test::allocations();
  for (const auto& vk : v) sink += p.step(vk).sum();
  const long a1 = bruce::test::allocations();
  EXPECT_EQ(a1 - a0, 0);
  EXPECT_EQ(p.triggers(), 5);
  EXPECT_TRUE(std::isfinite(sink));
}

namespace {

bruce::ilc::CompensationExport exportOf(int n) {
  bruce::ilc::CompensationExport c;
  c.u = Eigen::MatrixXd::Random(n, 3);
  c.dt = 1e-3;
  c.window_start_relative_to_trigger = -2e-3;
  c.trigger_delay = 2;
  c.P = Eigen::MatrixXd::Zero(3, 2);
  c.D = Eigen::MatrixXd::Zero(3, 2);
  c.trial.window = n * c.dt;
  c.model_hash = "fnv1a64:0123456789abcdef";
  c.version = "test";
  return c;
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

// Version 1 stays version 1 (no "adaptation" key) and plays as the plain player; version 2
// round-trips the adaptation exactly; a mismatch between version and field is refused by name.
TEST(PushAdaptationExport, VersionOneUnchangedVersionTwoRoundTrips) {
  const std::string dir = bruce::test::tempDir("push_adaptation_export");
  bruce::ilc::CompensationExport c = exportOf(40);
  bruce::ilc::writeCompensation(dir, c);
  const std::string v1 = slurp(dir + "/compensation.json");
  EXPECT_NE(v1.find("\"format_version\": 1"), std::string::npos);
  EXPECT_EQ(v1.find("adaptation"), std::string::npos);
  const auto r1 = bruce::ilc::readCompensation(dir);
  EXPECT_FALSE(r1.adaptation.enabled);
  {
    CompensationPlayer a = r1.player(), b(c.u, c.trigger, c.startOffset());
    std::mt19937 g(5);
    std::uniform_real_distribution<double> q(-0.02, 0.02);
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector2d v(q(g), q(g));
      ASSERT_EQ(a.step(v), b.step(v.norm())) << k;
    }
  }
  c.adaptation = adaptation(Adaptation::Mode::Project, 1.0 / 3.0, 7, 4);
  c.adaptation.ref_y = -1e-310;  // a subnormal: exact through %.17g-free JSON numbers too
  c.adaptation.max_angle = 0.1;
  c.adaptation.along_only = true;
  bruce::ilc::writeCompensation(dir, c);
  const std::string v2 = slurp(dir + "/compensation.json");
  EXPECT_NE(v2.find("\"format_version\": 2"), std::string::npos);
  const auto r2 = bruce::ilc::readCompensation(dir);
  ASSERT_TRUE(r2.adaptation.enabled);
  EXPECT_EQ(r2.adaptation.mode, Adaptation::Mode::Project);
  EXPECT_EQ(r2.adaptation.ref_x, c.adaptation.ref_x);
  EXPECT_EQ(r2.adaptation.ref_y, c.adaptation.ref_y);
  EXPECT_EQ(r2.adaptation.estimate_samples, 7);
  EXPECT_EQ(r2.adaptation.baseline_samples, 4);
  EXPECT_EQ(r2.adaptation.scale_min, 0.4);
  EXPECT_EQ(r2.adaptation.scale_max, 1.6);
  EXPECT_EQ(r2.adaptation.max_angle, 0.1);
  EXPECT_TRUE(r2.adaptation.along_only);
  bruce::ilc::writeCompensation(dir, r2);
  EXPECT_EQ(slurp(dir + "/compensation.json"), v2);  // export -> import -> export: the same bytes

  auto expectError = [&](const std::string& text, const std::string& field) {
    {
      std::ofstream out(dir + "/compensation.json", std::ios::binary);
      out << text;
    }
    try {
      (void)bruce::ilc::readCompensation(dir);
      ADD_FAILURE() << "accepted: " << field;
    } catch (const bruce::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  auto replaced = [](std::string s, const std::string& a, const std::string& b) {
    const auto at = s.find(a);
    EXPECT_NE(at, std::string::npos) << a;
    if (at != std::string::npos) s.replace(at, a.size(), b);
    return s;
  };
  expectError(replaced(v2, "\"format_version\": 2", "\"format_version\": 1"), "'adaptation'");
  expectError(replaced(v1, "\"format_version\": 1", "\"format_version\": 2"), "'adaptation'");
  expectError(replaced(v2, "\"mode\": \"project\"", "\"mode\": \"spin\""), "'adaptation.mode'");
  expectError(replaced(v2, "\"baseline_samples\": 4", "\"baseline_samples\": 0"),
              "'adaptation.baseline_samples'");
  std::filesystem::remove_all(dir);
}

// bruce adapt's default removes the series' force across the training push: the projection on
// the reference direction, closed form on a 3-4-5 direction.
TEST(PushAdaptation, AlongReferenceKeepsOnlyThePartAlongThePush) {
  Eigen::MatrixXd u(3, 3);
  u << 5.0, 0.0, 1.0,  //
      0.0, 5.0, -2.0,  //
      -4.0, 3.0, 0.5;
  const Eigen::MatrixXd p = bruce::ilc::alongReference(u, 0.3, 0.4);  // direction (0.6, 0.8)
  EXPECT_NEAR(p(0, 0), 1.8, 1e-15);                                   // (5, 0) . (0.6, 0.8) = 3 -> (1.8, 2.4)
  EXPECT_NEAR(p(0, 1), 2.4, 1e-15);
  EXPECT_NEAR(p(1, 0), 2.4, 1e-15);  // 4 -> (2.4, 3.2)
  EXPECT_NEAR(p(1, 1), 3.2, 1e-15);
  EXPECT_NEAR(p(2, 0), 0.0, 1e-15);  // (-4, 3) is across: removed
  EXPECT_NEAR(p(2, 1), 0.0, 1e-15);
  EXPECT_EQ(p.col(2), u.col(2));
  EXPECT_THROW(bruce::ilc::alongReference(u, 0.0, 0.0), std::invalid_argument);
}
