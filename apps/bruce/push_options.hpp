#pragma once
// The push overrides push and verify share: --force (along +x), --direction and --impulse (the
// campaigns' way to give a push), and the force they make in the ground plane.
#include "option_checks.hpp"

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <cmath>
#include <optional>

namespace bruce::app {

/// Adds --force, --direction and --impulse to `sub`, bound to the three fields.
inline void addPushOverrides(CLI::App* sub, double& force, std::optional<double>& direction,
                             std::optional<double>& impulse) {
  sub->add_option("--force", force, "push amplitude along +x [N] (default: the config's)")
      ->check(finiteIn(-1e6, 1e6));
  sub->add_option("--direction", direction,
                  "push direction in the ground plane [deg from +x towards +y] (campaigns; default +x)")
      ->check(finiteIn(-360, 360));
  sub->add_option("--impulse", impulse, "push impulse [N s], its duration the config's (campaigns)")
      ->check(finiteIn(0, 1e4));
}

/// The force of amplitude `amplitude` [N] in the ground plane, `direction_deg` from +x towards +y.
inline Eigen::Vector3d groundForce(double amplitude, double direction_deg) {
  const double rad = direction_deg * 3.14159265358979323846 / 180.0;
  return Eigen::Vector3d(amplitude * std::cos(rad), amplitude * std::sin(rad), 0);
}

}  // namespace bruce::app
