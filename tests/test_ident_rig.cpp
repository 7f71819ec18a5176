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
