// Identification on synthetic motor-side logs: truth recovery without and with the sensor
// model, the bias of ignoring the on-board filter, and a constant input reported as not
// identifiable.
#include "bruce/identification/identify.hpp"
#include "bruce/model/plant_params.hpp"
#include "ident_synth.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace bruce::identification;

namespace {

bruce::model::PlantParams nominal() { return bruce::model::loadPlantParams(bruce::test::plantYaml()); }

double relErr(double est, double truth) { return std::abs(est - truth) / std::abs(truth); }

void print(const JointResult& r, const MotorParams<double>& t) {
  const double tv[5] = {t.K, t.D, t.J, t.Fc, t.delta};
  for (int i = 0; i < 5; ++i) {
    const auto& p = r.params[static_cast<std::size_t>(i)];
    std::printf("  %-16s truth %-10.6g est %-10.6g sigma %-10.3g (%s) err %.3g %%  z %.2f\n", p.name.c_str(),
                tv[i], p.value, p.sigma, p.identifiable ? "ident" : "NOT", 100 * relErr(p.value, tv[i]),
                p.sigma > 0 ? (p.value - tv[i]) / p.sigma : 0.0);
  }
  std::printf("  cond %.3g, nrmse deflection %.4f rate %.4f, %d it, %.2f s\n", r.condition_number,
              r.nrmse_deflection, r.nrmse_rate, r.iterations, r.wall_time);
}

}  // namespace

TEST(IdentFit, NoiseFreeRecoversTruth) {
  bruce::test::SynthJoint j;
  const MotorLog log = bruce::test::synthLog({j}, 4.0, bruce::test::noiseFree(), 1);
  const IdentifyResult r = identify({log}, nominal(), {});
  ASSERT_EQ(r.joints.size(), 1u);
  const JointResult& jr = r.joints[0];
  print(jr, j.p);
  ASSERT_TRUE(jr.fitted) << jr.message;
  EXPECT_LT(relErr(jr.params[0].value, j.p.K), 0.005);
  EXPECT_LT(relErr(jr.params[1].value, j.p.D), 0.005);
  EXPECT_LT(relErr(jr.params[2].value, j.p.J), 0.005);
  EXPECT_LT(relErr(jr.params[3].value, j.p.Fc), 0.005);
  EXPECT_LT(relErr(jr.params[4].value, j.p.delta), 0.005);
  for (const auto& p : jr.params) EXPECT_TRUE(p.identifiable) << p.name;
}

TEST(IdentFit, NoisyWithinFivePercentAndThreeSigma) {
  int inside = 0, total = 0;
  for (unsigned long seed : {11ul, 12ul, 13ul}) {
    bruce::test::SynthJoint j;
    j.p.K = 150.0 + 40.0 * static_cast<double>(seed - 11);
    const MotorLog log = bruce::test::synthLog({j}, 6.0, SensorOptions{}, seed);
    const IdentifyResult r = identify({log}, nominal(), {});
    const JointResult& jr = r.joints[0];
    std::printf("seed %lu\n", seed);
    print(jr, j.p);
    ASSERT_TRUE(jr.fitted) << jr.message;
    const double tv[5] = {j.p.K, j.p.D, j.p.J, j.p.Fc, j.p.delta};
    for (int i = 0; i < 3; ++i)
      EXPECT_LT(relErr(jr.params[static_cast<std::size_t>(i)].value, tv[i]), 0.05)
          << jr.params[static_cast<std::size_t>(i)].name;
    for (int i = 0; i < 5; ++i) {
      const auto& p = jr.params[static_cast<std::size_t>(i)];
      if (!p.identifiable) continue;
      ++total;
      if (std::abs(p.value - tv[i]) <= 3 * p.sigma) ++inside;
    }
  }
  std::printf("truth inside 3 sigma: %d / %d\n", inside, total);
  EXPECT_GE(inside, static_cast<int>(std::ceil(0.9 * total)));
}

TEST(IdentFit, IgnoringTheFilterBiasesTheEstimate) {
  bruce::test::SynthJoint j;
  const MotorLog log = bruce::test::synthLog({j}, 4.0, bruce::test::noiseFree(), 2);
  IdentifyOptions o;
  const JointResult with = identify({log}, nominal(), o).joints[0];
  o.use_filter = false;
  const JointResult without = identify({log}, nominal(), o).joints[0];
  std::printf("with the filter model:\n");
  print(with, j.p);
  std::printf("ignoring the filter:\n");
  print(without, j.p);
  const double e_with = relErr(with.params[0].value, j.p.K) + relErr(with.params[2].value, j.p.J) +
                        relErr(with.params[1].value, j.p.D);
  const double e_without = relErr(without.params[0].value, j.p.K) + relErr(without.params[2].value, j.p.J) +
                           relErr(without.params[1].value, j.p.D);
  EXPECT_GT(e_without, 0.05);
  EXPECT_GT(e_without, 10 * e_with);
}

TEST(IdentFit, ConstantInputIsNotIdentifiable) {
  bruce::test::SynthJoint j;
  j.constant = true;
  const MotorLog log = bruce::test::synthLog({j}, 2.0, SensorOptions{}, 3);
  const JointResult r = identify({log}, nominal(), {}).joints[0];
  print(r, j.p);
  EXPECT_FALSE(r.params[1].identifiable);
  EXPECT_FALSE(r.params[2].identifiable);
  EXPECT_NE(r.message.find("not identifiable"), std::string::npos);
  // Nothing unidentifiable reaches the plant file.
  IdentifyResult all;
  all.joints.push_back(r);
  const auto nom = nominal();
  const auto out = applyResult(nom, all);
  EXPECT_EQ(out.find("knee_pitch_r")->motor_inertia, nom.find("knee_pitch_r")->motor_inertia);
}

// The law chosen on first-pass fits (select_on_subsample): the final fits are tasks of their own,
// taken by whichever worker is free; the results must not depend on the worker count.
TEST(IdentFit, SubsampleSelectionDoesNotDependOnTheWorkers) {
  std::vector<bruce::test::SynthJoint> js = bruce::test::tenLegJoints();
  js.resize(4);
  const MotorLog log = bruce::test::synthLog(js, 3.0, bruce::test::noiseFree(), 5);
  IdentifyOptions o;
  o.friction = FrictionLaw::Auto;
  o.select_on_subsample = true;
  o.threads = 1;
  const IdentifyResult one = identify({log}, nominal(), o);
  o.threads = 3;
  const IdentifyResult three = identify({log}, nominal(), o);
  ASSERT_EQ(one.joints.size(), js.size());
  ASSERT_EQ(three.joints.size(), js.size());
  for (std::size_t k = 0; k < js.size(); ++k) {
    EXPECT_EQ(one.joints[k].joint, js[k].name);
    EXPECT_EQ(three.joints[k].joint, js[k].name);
    EXPECT_EQ(one.joints[k].friction_law, three.joints[k].friction_law);
    EXPECT_EQ(one.joints[k].iterations, three.joints[k].iterations);
    for (std::size_t i = 0; i < 5; ++i)
      EXPECT_EQ(one.joints[k].params[i].value, three.joints[k].params[i].value) << js[k].name << " " << i;
    EXPECT_LT(relErr(three.joints[k].params[0].value, js[k].p.K), 0.005) << js[k].name;
  }
}
