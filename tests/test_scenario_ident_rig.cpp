// Issue 15's acceptance check on 20 seeded logs of the independent rig generator
// (rig_log_generator.hpp), 3 joints each (hip pitch, knee, ankle of the right leg): seeds 1-10
// with the fit's smooth friction law, 11-15 sharp Coulomb, 16-20 Stribeck; the fit chooses its
// friction law on held-out data (FrictionLaw::Auto). Prints the table summarised in RESULTS.md.
#include "rig_fit_check.hpp"

using namespace bruce::test;
using namespace bruce;

TEST(IdentRigScenario, TwentySeededLogs) {
  identification::IdentifyOptions io;
  io.friction = identification::FrictionLaw::Auto;
  io.segment = 0.05;
  RigTally matched, mismatched;
  for (unsigned long seed = 1; seed <= 20; ++seed) {
    const RigFriction f = seed <= 10   ? RigFriction::Smooth
                          : seed <= 15 ? RigFriction::Sharp
                                       : RigFriction::Stribeck;
    fitRigLog(seed, f, RigOptions{}, io, seed <= 10 ? matched : mismatched);
  }
  for (const RigTally* t : {&matched, &mismatched})
    std::printf(
        "%s: converged %d / %d, worst K %.2f %% (hip/knee %.2f %%), worst D/J/F_c %.1f %%, 3-sigma "
        "coverage %d / %d\n",
        t == &matched ? "matched friction" : "mismatched friction", t->converged, t->joints, 100 * t->worst_k,
        100 * t->worst_k_hip_knee, 100 * t->worst_other, t->covered, t->params);
  EXPECT_EQ(matched.converged, matched.joints);
  EXPECT_EQ(mismatched.converged, mismatched.joints);
  EXPECT_LT(matched.worst_k, 0.01);
  EXPECT_LT(mismatched.worst_k, 0.03);
  EXPECT_LT(std::max(matched.worst_other, mismatched.worst_other), 0.10);
  EXPECT_GE(matched.covered + mismatched.covered, 0.95 * (matched.params + mismatched.params));
}
