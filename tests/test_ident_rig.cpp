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

TEST(IdentRig, InputNoiseLevelsAndSpreadAlongTheHangingAnklesRidge) {
  // The input-noise bootstrap (IdentifyOptions::input_noise_replicates) on a smooth-law rig log.
  // Its noise levels come from the log's fourth differences: they must be the generator's, which
  // the fit never sees (torque: its measurement noise plus the PD's white response to the noisy
  // rate it is fed, sqrt(n_tau^2 + (kd n_dtheta)^2); link angle: noise plus the encoder's
  // quantisation step^2 / 12; tolerances a few times the MAD estimator's 1 % spread on 12 000
  // samples). The spread it gives follows the K-J ridge: the hanging ankle, whose spring barely
  // deflects, gets a K spread the residual-based segment bootstrap misses, the hip almost none.
  const unsigned long seed = 1;
  const std::vector<RigJoint> truth = rigJoints(seed, RigFriction::Smooth);
  const RigOptions ro;
  const RigLog rl = generateRigLog(truth, ro, seed);
  identification::IdentifyOptions io;
  io.segment = 0.05;
  io.input_noise_replicates = 16;
  // Every fit's interval is measured here, the hanging ankle's too, which the spring's signature
  // per sample (max_sample_sigma) would otherwise withhold as not determined by this log.
  io.max_sample_sigma = 0;
  const identification::IdentifyResult r = identification::identify({rigLogThroughCsv(rl, "input_noise")},
                                                                    model::loadPlantParams(plantYaml()), io);
  ASSERT_EQ(r.joints.size(), 3u);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const identification::JointResult& j = r.joints[k];
    ASSERT_TRUE(j.fitted && j.converged) << j.joint;
    const double s_tau = std::hypot(ro.n_tau, truth[k].kd * ro.n_dtheta);
    const double s_q = std::sqrt(ro.n_q * ro.n_q + ro.link_step * ro.link_step / 12.0);
    EXPECT_NEAR(j.sigma_tau / s_tau, 1.0, 0.05) << j.joint;
    EXPECT_NEAR(j.sigma_q / s_q, 1.0, 0.10) << j.joint;
    EXPECT_NEAR(j.sigma_dq / ro.n_dq, 1.0, 0.05) << j.joint;
    for (const identification::ParamEstimate& p : j.params) {
      if (p.identifiable) {
        EXPECT_GT(p.sigma_input, 0.0) << j.joint << " " << p.name;
      }
    }
  }
  const identification::ParamEstimate& hip_k = r.joints[0].params[0];
  const identification::ParamEstimate& ankle_k = r.joints[2].params[0];
  EXPECT_GT(ankle_k.sigma_input, ankle_k.sigma_bootstrap);
  EXPECT_GT(ankle_k.sigma_input / ankle_k.value, 10 * hip_k.sigma_input / hip_k.value);
  EXPECT_GE(ankle_k.sigma, ankle_k.sigma_input);
  // Off by default: the sigmas are those of before.
  EXPECT_EQ(identification::IdentifyOptions{}.input_noise_replicates, 0);
}
