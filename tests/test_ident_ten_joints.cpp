// The size of issue 4's timing target (10 joints x 60 s at 1 kHz): every joint fitted and K within
// 5 % through the realistic sensor model. The wall time is printed only; it is measured by the
// benchmark program bench/bench_identify.cpp (BENCHMARKS.md), never asserted by a test.
#include "bruce/identification/identify.hpp"
#include "ident_synth.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

using namespace bruce::identification;

TEST(IdentSpeed, TenJointsSixtySeconds) {
  const std::vector<bruce::test::SynthJoint> js = bruce::test::tenLegJoints();
  const MotorLog log = bruce::test::synthLog(js, 60.0, SensorOptions{}, 5);
  const auto nominal = bruce::model::loadPlantParams(bruce::test::plantYaml());
  const auto t0 = std::chrono::steady_clock::now();
  const IdentifyResult r = identify({log}, nominal, {});
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("10 joints x 60 s: %.2f s wall\n", wall);
  for (std::size_t i = 0; i < r.joints.size(); ++i) {
    const auto& jr = r.joints[i];
    std::printf(
        "  %-14s K %.3f (truth %.1f) +- %.3f  D %.5f +- %.5f  J %.6f +- %.2g  Fc %.4f  %d it %.2f s\n",
        jr.joint.c_str(), jr.params[0].value, js[i].p.K, jr.params[0].sigma, jr.params[1].value,
        jr.params[1].sigma, jr.params[2].value, jr.params[2].sigma, jr.params[3].value, jr.iterations,
        jr.wall_time);
    EXPECT_TRUE(jr.fitted);
    EXPECT_NEAR(jr.params[0].value, js[i].p.K, 0.05 * js[i].p.K);
  }
}
