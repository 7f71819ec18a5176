// The spring's signature per sample (identify.cpp stiffnessSignature, docs/identification.md "The
// hanging ankles"): a hanging link so light that it follows its motor does not determine K, although
// the white-noise interval of a long log is narrow; the fit must say so and keep the nominal value,
// while the hip and knee of the same log, and a light ankle excited above its coupled mode, stay
// identified. Logs from the independent rig generator (rig_log_generator.hpp), not the recorder.
#include "rig_fit_check.hpp"

using namespace bruce::test;
using namespace bruce;
namespace id = bruce::identification;

namespace {

/// The generator's three joints with BRUCE's hanging foot as the ankle's link: 27.6 g, about 3e-5 kg m^2
/// about the pitch axis (docs/identification.md), 60 times lighter than the reflected motor inertia.
std::vector<RigJoint> footRig(unsigned long seed) {
  std::vector<RigJoint> js = rigJoints(seed, RigFriction::Smooth);
  RigJoint& ankle = js.back();
  ankle.I = 3e-5;
  ankle.mgl = 0.0276 * 9.81 * 0.03;
  return js;
}

}  // namespace

TEST(IdentStiffnessSignature, HangingFootIsNotIdentifiable) {
  // Measured over seeds 1-6 (the ankle alone): K +43 % to +82 % with sigma 2.9-4.9 N m/rad (z 13-26),
  // signature 0.53-0.89. (With a 3 mrad dead band too the fit collapses K below 1/20 of the nominal and
  // the plausibility rule already rejects it.)
  const std::vector<RigJoint> truth = footRig(3);
  const RigLog rl = generateRigLog(truth, RigOptions{}, 3);
  const model::PlantParams nominal = model::loadPlantParams(plantYaml());
  id::IdentifyOptions io;
  io.segment = 0.05;
  const id::IdentifyResult r = id::identify({rigLogThroughCsv(rl, "foot")}, nominal, io);
  ASSERT_EQ(r.joints.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k)
    std::printf("%s: K %.4g (truth %.4g), signature %.3g, identifiable %d\n", truth[k].name.c_str(),
                r.joints[k].params[0].value, truth[k].K, r.joints[k].stiffness_sample_sigma,
                static_cast<int>(r.joints[k].params[0].identifiable));
  for (std::size_t k = 0; k < 2; ++k) {
    const id::JointResult& j = r.joints[k];
    ASSERT_TRUE(j.fitted && j.converged) << j.message;
    EXPECT_TRUE(j.params[0].identifiable) << j.message;
    // Hip and knee: their links load the springs; the signature is far below the limit (measured
    // 0.05-0.08 on the hardware-like truth's log).
    EXPECT_LT(j.stiffness_sample_sigma, 0.5 * io.max_sample_sigma);
    EXPECT_NEAR(j.params[0].value / truth[k].K, 1.0, 0.01) << "K within 1 % (the fit's friction law)";
  }
  const id::JointResult& ankle = r.joints[2];
  ASSERT_TRUE(ankle.fitted) << ankle.message;
  EXPECT_GT(ankle.stiffness_sample_sigma, io.max_sample_sigma);
  for (const id::ParamEstimate& p : ankle.params) EXPECT_FALSE(p.identifiable) << p.name;
  EXPECT_NE(ankle.message.find("stiffness not determined"), std::string::npos) << ankle.message;
  // The plant keeps the nominal values of that joint.
  const model::PlantParams out = id::applyResult(nominal, r);
  const model::JointParams* a0 = nominal.find("ankle_pitch_r");
  const model::JointParams* a1 = out.find("ankle_pitch_r");
  ASSERT_TRUE(a0 && a1);
  EXPECT_EQ(a1->stiffness, a0->stiffness);
  EXPECT_EQ(a1->backlash, a0->backlash);
  EXPECT_EQ(a1->motor_inertia, a0->motor_inertia);
  // Without the test the same fit is reported with an interval that excludes the truth: the case the
  // signature exists for (the value is the fit's, the interval its white-noise one).
  io.max_sample_sigma = 0;
  io.joints = {"ankle_pitch_r"};
  const id::IdentifyResult u = id::identify({rigLogThroughCsv(rl, "foot_band_untested")}, nominal, io);
  ASSERT_EQ(u.joints.size(), 1u);
  std::printf("ankle without the test: K %.4g +- %.3g (truth %.4g), identifiable %d\n",
              u.joints[0].params[0].value, u.joints[0].params[0].sigma, truth[2].K,
              static_cast<int>(u.joints[0].params[0].identifiable));
}

TEST(IdentStiffnessSignature, LightAnkleExcitedAboveItsCoupledModeStaysIdentified) {
  // The criterion can pass a light link: the generator's ankle (0.4 g m^2, coupled mode near 95 Hz)
  // with its chirp swept to 150 Hz deflects its spring well above the noise (K within 0.31 % over ten
  // seeds, test_scenario_ident_rig.cpp); linear spring.
  std::vector<RigJoint> js = rigJoints(4, RigFriction::Smooth);
  RigJoint ankle = js.back();
  ankle.f1 = 150.0;
  const RigLog rl = generateRigLog({ankle}, RigOptions{}, 4);
  id::IdentifyOptions io;
  io.segment = 0.05;
  const id::IdentifyResult r =
      id::identify({rigLogThroughCsv(rl, "ankle150")}, model::loadPlantParams(plantYaml()), io);
  ASSERT_EQ(r.joints.size(), 1u);
  const id::JointResult& j = r.joints[0];
  std::printf("ankle chirp to 150 Hz: K %.4g (truth %.4g), signature %.3g\n", j.params[0].value, ankle.K,
              j.stiffness_sample_sigma);
  ASSERT_TRUE(j.fitted && j.converged) << j.message;
  EXPECT_TRUE(j.params[0].identifiable) << j.message;
  EXPECT_GT(j.stiffness_sample_sigma, 0.0);
  EXPECT_LT(j.stiffness_sample_sigma, io.max_sample_sigma);
  EXPECT_NEAR(j.params[0].value / ankle.K, 1.0, 0.01);
}
