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
  int params = 0, covered = 0;      ///< truth within 3 sigma
  int covered_sandwich = 0;         ///< ... of the larger of sigma_model and sigma_robust alone (before)
  int covered_no_law = 0;           ///< ... of the bootstrap-inclusive sigma without the law spread
  int covered_no_input = 0;         ///< ... of the sigma without the input-noise spread (sigma_input)
  double worst_k = 0;               ///< worst relative K error
  double worst_other = 0;           ///< worst relative D, J, F_c error
  double worst_k_hip_knee = 0;      ///< worst relative K error without the ankle
  double worst_other_hip_knee = 0;  ///< worst relative D, J, F_c error without the ankle
};

/// Compare a fit with the generator's truth (joints in the same order); accumulate into `t`.
inline void tallyRigFit(const std::vector<RigJoint>& truth, const identification::IdentifyResult& r,
                        const std::string& label, RigTally& t, bool verbose = true) {
  ASSERT_EQ(r.joints.size(), truth.size());
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const RigJoint& tj = truth[k];
    const identification::JointResult& jr = r.joints[k];
    ASSERT_EQ(jr.joint, tj.name);
    ++t.joints;
    if (jr.fitted && jr.converged) ++t.converged;
    const double tv[4] = {tj.K, tj.D, tj.J, tj.Fc};
    std::string line =
        fmt::format("{} {}: {} ({} it, {})", label, tj.name, jr.converged ? "converged" : "NOT converged",
                    jr.iterations, jr.termination);
    for (int i = 0; i < 4; ++i) {
      const identification::ParamEstimate& p = jr.params[static_cast<std::size_t>(i)];
      const double rel = std::abs(p.value / tv[i] - 1.0);
      const double z = p.sigma > 0 ? (p.value - tv[i]) / p.sigma : 1e9;
      ++t.params;
      if (p.identifiable && std::abs(z) <= 3.0) ++t.covered;
      const double s_sand = std::max(p.sigma_model, p.sigma_robust);
      const double s_nolaw = std::max(s_sand, p.sigma_bootstrap);
      if (p.identifiable && std::abs(p.value - tv[i]) <= 3.0 * s_sand) ++t.covered_sandwich;
      if (p.identifiable && std::abs(p.value - tv[i]) <= 3.0 * s_nolaw) ++t.covered_no_law;
      if (p.identifiable && std::abs(p.value - tv[i]) <= 3.0 * std::hypot(s_nolaw, p.sigma_law))
        ++t.covered_no_input;
      if (i == 0 && tj.name.rfind("ankle", 0) != 0) t.worst_k_hip_knee = std::max(t.worst_k_hip_knee, rel);
      if (i == 0)
        t.worst_k = std::max(t.worst_k, rel);
      else
        t.worst_other = std::max(t.worst_other, rel);
      if (i > 0 && tj.name.rfind("ankle", 0) != 0)
        t.worst_other_hip_knee = std::max(t.worst_other_hip_knee, rel);
      line += fmt::format(
          " | {} {:.4g}/{:.4g} ({:+.2f} %, z {:+.1f}{}; sigma {:.3g}: model {:.3g} sandwich {:.3g} "
          "bootstrap {:.3g} input {:.3g} law {:.3g})",
          p.name, p.value, tv[i], 100 * (p.value / tv[i] - 1), z, p.identifiable ? "" : ", n/i", p.sigma,
          p.sigma_model, p.sigma_robust, p.sigma_bootstrap, p.sigma_input, p.sigma_law);
    }
    line += fmt::format(" | nrmse {:.4f}/{:.4f} {}", jr.nrmse_deflection, jr.nrmse_rate, jr.friction_law);
    for (const auto& c : jr.friction_candidates)
      line += fmt::format(" [{}{} AIC {:.6g} K {:.4g} D {:.3g} F_c {:.3g}]", c.law,
                          c.converged ? "" : " (n/c)", c.aic, c.values[0], c.values[1], c.values[3]);
    if (jr.friction_law == "stribeck")
      line += fmt::format(" F_s {:.3g} v_st {:.3g}", jr.stribeck_excess, jr.stribeck_velocity);
    if (verbose) std::printf("%s\n", line.c_str());
    if (!jr.message.empty() && verbose) std::printf("    %s\n", jr.message.c_str());
  }
}

/// Write a generated log as CSV into the temporary folder, read it back (the fit sees only the file).
inline identification::MotorLog rigLogThroughCsv(const RigLog& rl, const std::string& tag) {
  const std::string path =
      fmt::format("{}/bruce_rig_{}_{}.csv", std::filesystem::temp_directory_path().string(), tag, rl.seed);
  writeRigCsv(rl, path);
  identification::MotorLog log = identification::readMotorLog(path);
  std::remove(path.c_str());
  return log;
}

/// Generate, write, read, identify one log; accumulate the figures into `t`. The fit's friction
/// law matching the generator's (smooth) is `matched`.
inline void fitRigLog(unsigned long seed, RigFriction friction, const RigOptions& ro,
                      const identification::IdentifyOptions& io, RigTally& t, bool verbose = true) {
  namespace id = bruce::identification;
  const RigLog rl = generateRigLog(rigJoints(seed, friction), ro, seed);
  const id::MotorLog log =
      rigLogThroughCsv(rl, fmt::format("{}_{}", rigFrictionName(friction), static_cast<int>(ro.rate)));
  const model::PlantParams nominal = model::loadPlantParams(plantYaml());
  const id::IdentifyResult r = id::identify({log}, nominal, io);
  tallyRigFit(rl.joints, r, fmt::format("seed {} {}", seed, rigFrictionName(friction)), t, verbose);
}

}  // namespace bruce::test
