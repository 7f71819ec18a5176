// Identification on logs of an independent rig generator (rig_log_generator.hpp: chirp with a
// PD hold, pendulum links, its own friction laws and sensors): two seeds of the 20-log check of
// test_scenario_ident_rig.cpp, for the default suite. Thresholds are issue 15's targets.
#include "rig_fit_check.hpp"

using namespace bruce::test;
using namespace bruce;

TEST(IdentRig, SmoothFrictionLogWithinTargets) {
  // Short segments: the rig's torque noise is process noise (docs/identification.md).
  RigTally t;
  identification::IdentifyOptions io;
  io.segment = 0.05;
  // The intervals of every fit, the hanging ankle's included: its spring's signature per sample (0.73
  // here) withholds its K by default (test_ident_stiffness_signature.cpp; docs/identification.md).
  io.max_sample_sigma = 0;
  fitRigLog(1, RigFriction::Smooth, RigOptions{}, io, t);
  EXPECT_EQ(t.converged, t.joints);
  EXPECT_LT(t.worst_k, 0.01);
  EXPECT_LT(t.worst_other, 0.10);
  EXPECT_GE(t.covered, t.params - 1);  // 3 sigma: one miss in 12 allowed (95 % over the 20 logs)
}

TEST(IdentRig, SharpFrictionLogConvergesAndSelectsSharpLaw) {
  // The sharp law is chosen on held-out data; hip and knee K within 3 %. The hanging ankle is
  // reported, not asserted: its K is biased on this rig (docs/identification.md).
  RigTally t;
  identification::IdentifyOptions io;
  io.friction = identification::FrictionLaw::Auto;
  io.segment = 0.05;
  fitRigLog(2, RigFriction::Sharp, RigOptions{}, io, t);
  EXPECT_EQ(t.converged, t.joints);
  EXPECT_LT(t.worst_k_hip_knee, 0.03);
}

TEST(IdentRig, DeadBandSpringLogRecoversStiffnessAndBand) {
  // A rig whose springs have a 3 mrad dead band (backlash; the generator's band is exact, the
  // fit's smoothed). The linear spring sees a softer secant; the dead-band law, chosen by the
  // held-out criterion, recovers K and the band. Hip and knee asserted; the hanging ankle is
  // reported (its K is not determined by this rig: docs/identification.md).
  namespace id = identification;
  std::vector<RigJoint> truth = rigJoints(3, RigFriction::Smooth);
  for (RigJoint& j : truth) j.backlash = 0.003;
  const RigLog rl = generateRigLog(truth, RigOptions{}, 3);
  const id::MotorLog log = rigLogThroughCsv(rl, "deadband");
  const model::PlantParams nominal = model::loadPlantParams(plantYaml());
  id::IdentifyOptions io;
  io.segment = 0.05;
  io.joints = {"hip_pitch_r", "knee_pitch_r"};
  const id::IdentifyResult lin = id::identify({log}, nominal, io);
  io.spring = id::SpringLaw::Auto;
  const id::IdentifyResult band = id::identify({log}, nominal, io);
  for (std::size_t k = 0; k < io.joints.size(); ++k) {
    const RigJoint& tj = truth[k];
    const id::JointResult& l = lin.joints[k];
    const id::JointResult& b = band.joints[k];
    std::printf("%s: K truth %.4g, linear %.4g, dead band %.4g (band %.4g mrad for 3), D %.4g for %.4g\n",
                tj.name.c_str(), tj.K, l.params[0].value, b.params[0].value, 1e3 * b.backlash,
                b.params[1].value, tj.D);
    EXPECT_LT(l.params[0].value, 0.95 * tj.K) << "the linear spring's secant is softer";
    ASSERT_TRUE(b.fitted && b.converged) << b.message;
    EXPECT_TRUE(b.dead_band) << "the held-out criterion chose the dead band";
    EXPECT_NEAR(b.params[0].value / tj.K, 1.0, 0.03) << "K within 3 %";
    EXPECT_NEAR(b.backlash / tj.backlash, 1.0, 0.1) << "the band within 10 %";
  }
}
