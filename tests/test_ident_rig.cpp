// Identification on logs of an independent rig generator (rig_log_generator.hpp: chirp with a
// PD hold, pendulum links, its own friction laws and sensors): a few seeds of the 20-log check
// of test_scenario_ident_rig.cpp, for the default suite.
#include "rig_fit_check.hpp"

using namespace bruce::test;
using namespace bruce;

TEST(IdentRig, SmoothFrictionLog) {
  RigTally t;
  identification::IdentifyOptions io;
  fitRigLog(1, RigFriction::Smooth, RigOptions{}, io, t);
  EXPECT_EQ(t.converged, t.joints);
  EXPECT_LT(t.worst_k, 0.01);
  EXPECT_LT(t.worst_other, 0.10);
  std::printf("coverage %d / %d\n", t.covered, t.params);
}

TEST(IdentRig, SharpFrictionLog) {
  RigTally t;
  identification::IdentifyOptions io;
  fitRigLog(2, RigFriction::Sharp, RigOptions{}, io, t);
  EXPECT_EQ(t.converged, t.joints);
  EXPECT_LT(t.worst_k, 0.03);
  EXPECT_LT(t.worst_other, 0.10);
  std::printf("coverage %d / %d\n", t.covered, t.params);
}

TEST(IdentRig, DISABLED_Explore) {
  RigTally t;
  for (int c = 0; c < 2; ++c) {
    identification::IdentifyOptions io;
    io.v_s = c == 0 ? 0.01 : 0.02;
    io.substeps = c == 0 ? 6 : 4;
    fitRigLog(2, RigFriction::Sharp, RigOptions{}, io, t);
  }
}
