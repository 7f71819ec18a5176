#pragma once
// Fit logs of the independent rig generator (rig_log_generator.hpp) through the CSV file and
// compare with its truth: the shared body of test_ident_rig.cpp (a few logs, default suite) and
// test_scenario_ident_rig.cpp (the 20 seeded logs of issue 15).
#include "bruce/identification/identify.hpp"
#include "bruce/identification/motor_log.hpp"
#include "bruce/model/plant_params.hpp"
#include "rig_log_generator.hpp"
#include "test_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace bruce::test {

struct RigTally {
  int joints = 0, converged = 0;
  int params = 0, covered = 0;  ///< truth within 3 sigma
  double worst_k = 0;           ///< worst relative K error
  double worst_other = 0;       ///< worst relative D, J, F_c error
  double worst_k_hip_knee = 0;  ///< worst relative K error without the ankle
};

/// Generate, write, read, identify one log; accumulate the figures into `t`. The fit's friction
/// law matching the generator's (smooth) is `matched`.
inline void fitRigLog(unsigned long seed, RigFriction friction, const RigOptions& ro,
                      const identification::IdentifyOptions& io, RigTally& t, bool verbose = true) {
  namespace id = bruce::identification;
  const RigLog rl = generateRigLog(rigJoints(seed, friction), ro, seed);
  const std::string dir = std::filesystem::temp_directory_path().string();
  const std::string path = fmt::format("{}/bruce_rig_{}_{}_{}.csv", dir, seed, rigFrictionName(friction),
                                       static_cast<int>(ro.rate));
  writeRigCsv(rl, path);
  const id::MotorLog log = id::readMotorLog(path);
  std::remove(path.c_str());
  const model::PlantParams nominal = model::loadPlantParams(plantYaml());
  const id::IdentifyResult r = id::identify({log}, nominal, io);
  ASSERT_EQ(r.joints.size(), rl.joints.size());
  for (std::size_t k = 0; k < rl.joints.size(); ++k) {
    const RigJoint& tj = rl.joints[k];
    const id::JointResult& jr = r.joints[k];
    ASSERT_EQ(jr.joint, tj.name);
    ++t.joints;
    if (jr.fitted && jr.converged) ++t.converged;
    const double truth[4] = {tj.K, tj.D, tj.J, tj.Fc};
    std::string line =
        fmt::format("seed {} {} {}: {} ({} it, {})", seed, rigFrictionName(friction), tj.name,
                    jr.converged ? "converged" : "NOT converged", jr.iterations, jr.termination);
    for (int i = 0; i < 4; ++i) {
      const identification::ParamEstimate& p = jr.params[static_cast<std::size_t>(i)];
      const double rel = std::abs(p.value / truth[i] - 1.0);
      const double z = p.sigma > 0 ? (p.value - truth[i]) / p.sigma : 1e9;
      ++t.params;
      if (p.identifiable && std::abs(z) <= 3.0) ++t.covered;
      if (i == 0 && tj.name.rfind("ankle", 0) != 0) t.worst_k_hip_knee = std::max(t.worst_k_hip_knee, rel);
      if (i == 0)
        t.worst_k = std::max(t.worst_k, rel);
      else
        t.worst_other = std::max(t.worst_other, rel);
      line += fmt::format(" | {} {:.4g}/{:.4g} ({:+.2f} %, z {:+.1f}{})", p.name, p.value, truth[i],
                          100 * (p.value / truth[i] - 1), z, p.identifiable ? "" : ", n/i");
    }
    line += fmt::format(" | nrmse {:.4f}/{:.4f} {}", jr.nrmse_deflection, jr.nrmse_rate, jr.friction_law);
    if (verbose) std::printf("%s\n", line.c_str());
    if (!jr.message.empty() && verbose) std::printf("    %s\n", jr.message.c_str());
  }
}

}  // namespace bruce::test
